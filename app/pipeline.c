/* pipeline: the run as a whole: the motions loaded and checked, the plan,
 * the staging folder, and then either the study (app/study.h) or the single
 * run: every method fitted on every fold (app/fold.h), its reconstructions
 * written as AMC or BVH files (app/motion_out.h) and measured into the
 * results table (app/results.h) and the comparison video (app/show.h). See pipeline.h. */
#include "app/pipeline.h"
#include "app/pipeline_int.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/la.h"
#include "analysis/reducer.h"
#include "render/layout.h"
#include "app/video_lib.h"
#include "model/amc.h"
#include "model/asf.h"
#include "model/bvh.h"
#include "model/mmat.h"
#include "model/motion.h"
#include "model/skel.h"
#include "core/clock.h"
#include "core/fileio.h"
#include "core/path.h"
#include "app/baseline.h"
#include "app/cfg.h"
#include "app/dump.h"
#include "app/fold.h"
#include "app/load.h"
#include "app/manifest.h"
#include "app/motion_out.h"
#include "app/merge.h"
#include "app/outputs.h"
#include "app/part.h"
#include "app/positions.h"
#include "app/regress.h"
#include "app/report.h"
#include "app/results.h"
#include "app/show.h"
#include "app/stage.h"
#include "app/study.h"
#include "app/study_table.h"
#include "app/timing.h"
#include "app/units.h"

void pipeline_log(const run *R, int level, const char *fmt, ...)
{
    if (!R->o->log || R->o->verbosity < level)
        return;
    va_list ap;
    va_start(ap, fmt);
    vfprintf(R->o->log, fmt, ap);
    va_end(ap);
}

int pipeline_interrupted(const run *R, mr_err *err)
{
    if (R->o->cancel && *R->o->cancel)
        return mr_err_set(err, MR_EINTR, NULL, 0, "interrupted");
    return 0;
}

/* The run's manifest.json into the staging folder (its files are all
 * there, nothing of the old folder yet), then stage_commit, its failures
 * reported at the output folder. */
int pipeline_commit(run *R, mr_err *err)
{
    /* the earlier run's files this run reads (an `amc:` panel) stay */
    manifest_input *in = NULL;
    const char **paths = NULL;
    int nin = 0, ret = manifest_inputs(R->c, &in, &nin);
    if (ret < 0 || !(paths = malloc(sizeof *paths * (size_t)(nin ? nin : 1)))) {
        free(in);
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    }
    for (int i = 0; i < nin; i++)
        paths[i] = in[i].path;
    ret = stage_keep_inputs(&R->st, paths, nin, err);
    free(paths);
    free(in);
    if (ret == 0)
        ret = manifest_write(R->st.dir, R->c, err);
    if (ret == 0)
        ret = stage_commit(&R->st, err);
    if (ret == MR_EIO && err && !err->file[0])
        return fold_err_at(err, ret, R->final_dir, 0, "");
    return ret;
}

/* ---- loading ------------------------------------------------------------ */

/* Every motion and its skeleton, checked; the video's motion; the motion
 * lists (tr holds every training motion). */
int pipeline_load_all(run *R, mr_err *err)
{
    const cfg *c = R->c;
    double t0 = mr_now_s();
    int ret = load_motions(c, R->o->progress && R->o->verbosity == 0 ? R->o->log : NULL, &R->ls,
                           err);
    if (ret == 0)
        pipeline_log(R, 1, "loaded %d motions (%d ASF skeleton%s) in %.3f s\n",
                     c->ntrain + c->ntest, R->ls.nasf, R->ls.nasf == 1 ? "" : "s",
                     mr_now_s() - t0);
    R->train = R->ls.train;
    R->ntrain = R->ls.ntrain;
    R->test = R->ls.test;
    R->ntest = R->ls.ntest;
    if (ret < 0)
        return ret;
    R->fps = R->train[0].m.fps;
    if (c->video.enabled) {
        const mr_motion *m = c->video.motion_test >= 0 ? &R->test[c->video.motion_test].m
                                                       : &R->train[c->video.motion_train].m;
        const mr_motion **all = calloc((size_t)(c->ntrain + c->ntest), sizeof *all);
        for (int i = 0; all && i < c->ntrain + c->ntest; i++)
            all[i] = i < c->ntrain ? &R->train[i].m : &R->test[i - c->ntrain].m;
        ret = all ? show_init(&R->show, c, m, R->fps, err)
                  : mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        if (ret == 0)
            ret = show_prepare(&R->show, c, all, err);
        free(all);
        if (ret < 0)
            return ret;
    }
    R->tr = calloc((size_t)c->ntrain + 1, sizeof *R->tr);
    R->te = calloc((size_t)c->ntest + 1, sizeof *R->te);
    if (!R->tr || !R->te)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    for (int i = 0; i < c->ntrain; i++)
        R->tr[i] = &R->train[i].m;
    for (int i = 0; i < c->ntest; i++)
        R->te[i] = &R->test[i].m;
    return 0;
}

void pipeline_run_free(run *R)
{
    stage_close(&R->st);
    free(R->tr);
    free(R->te);
    show_free(&R->show);
    results_free(&R->res);
    load_free(&R->ls);
    positions_free(&R->pos);
    regress_free(&R->reg);
}

/* The single run's fold context: the config's encoding, every joint,
 * non-finite values checked. */
static fold_ctx single_ctx(const run *R)
{
    return (fold_ctx){ .c = R->c, .encoding = (int)R->c->encoding, .check = 1 };
}

/* One fold of the single run: fold (0 without leave-one-out, else 1-based),
 * its training motions tr and held-out (or reconstructed) motions te. */
typedef int (*fold_fn)(run *R, int fold, const mr_motion *const *tr, int ntr,
                       const mr_motion *const *te, int nte, mr_err *err);

/* fn on every fold of the single run, in order, as the analysis runs them:
 * without leave-one-out one fold (the test motions, or without them the
 * training motions reconstructed in-sample); with it one per training
 * motion held out. */
static int each_fold(run *R, fold_fn fn, mr_err *err)
{
    const cfg *c = R->c;
    int ret;
    if (!c->leave_one_out)
        return fn(R, 0, R->tr, c->ntrain, c->ntest ? R->te : R->tr,
                  c->ntest ? c->ntest : c->ntrain, err);
    for (int h = 0; h < c->ntrain; h++) {
        int n = 0;
        for (int i = 0; i < c->ntrain; i++)
            if (i != h)
                R->tr[n++] = &R->train[i].m;
        const mr_motion *held = &R->train[h].m;
        if ((ret = fn(R, h + 1, R->tr, n, &held, 1, err)) < 0)
            return ret;
    }
    return 0;
}

/* A fold checked as the analysis will find it, without fitting
 * (fold_check); the first fold's feature count is the plan's. */
static int check_fold(run *R, int fold, const mr_motion *const *tr, int ntr,
                      const mr_motion *const *te, int nte, mr_err *err)
{
    fold_ctx x = single_ctx(R);
    int d = 0, ret = fold_check(&x, tr, ntr, te, nte, &d, err);
    if (fold <= 1)
        R->nfeatures = d;
    return ret;
}

/* The video's panel grid in its frame, as the renderer will lay it out
 * (render/layout.h): found here, at the config line to change, not after
 * the analysis. */
static int check_grid(const run *R, mr_err *err)
{
    const cfg *c = R->c;
    layout L;
    int ret = layout_compute(&(layout_desc){ .width = c->video.width, .height = c->video.height,
                                             .npanels = c->video.npanels, .rows = c->video.rows,
                                             .cols = c->video.cols }, &L, err);
    return ret < 0 ? fold_err_at(err, ret, c->path, c->video.grid_line, "[video] ") : 0;
}

/* Before the analysis, in a dry run and a real one alike: everything that
 * can be checked without a fit, each error at its config line; then the
 * plan (on the log). */
static int check_all(run *R, mr_err *err)
{
    int ret = R->c->study.enabled ? study_check(R->c, R->tr, R->c->ntrain, &R->nfeatures, err)
            : R->c->render_only   ? 0 /* no analysis: no matrix to check */
                                  : each_fold(R, check_fold, err);
    if (ret == 0 && R->c->video.enabled)
        ret = check_grid(R, err);
    if (ret == 0)
        pipeline_print_plan(R);
    return ret;
}

/* ---- the single run: every method on every fold --------------------------- */

/* One method on one fold, as fold_eval's callbacks see it. */
typedef struct method_fit {
    run *R;
    int mi, fold;
    const mr_motion *const *te;  /* the fold's test motions */
    double fit_s;                /* the fit's seconds */
    int rank;                    /* components fitted */
    double *evr;                 /* rank cumulative explained-variance shares (PCA) */
} method_fit;

static int on_fit(void *ud, const reducer *rd, double fit_s, mr_err *err)
{
    method_fit *u = ud;
    u->fit_s = fit_s;
    u->rank = reducer_rank(rd);
    free(u->evr); /* a method fitted once per dim (reducer_method_nested) */
    if (!(u->evr = calloc((size_t)u->rank, sizeof *u->evr)))
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    if (u->R->c->methods[u->mi].type == CFG_GPLVM) { /* one fit per dim: each one's figures */
        reducer_stats st;
        reducer_get_stats(rd, &st);
        char m[40] = "exact";
        if (st.inducing)
            snprintf(m, sizeof m, "%d inducing inputs", st.inducing);
        pipeline_log(u->R, 1, "  %s: r = %d fitted in %.3f s (%s, %d L-BFGS iterations, "
                     "objective %.6g)\n", u->R->c->methods[u->mi].id, u->rank, fit_s, m,
                     st.iterations, st.objective);
    }
    /* Explained variance is reported for PCA only (for Isomap it needs
     * the whole spectrum, which the fit never computes). */
    if (u->R->c->methods[u->mi].type == CFG_PCA) {
        reducer_explained_variance(rd, u->evr, u->rank);
        for (int k = 1; k < u->rank; k++)
            u->evr[k] += u->evr[k - 1];
    }
    return 0;
}

/* A reconstruction: its row of the table, its AMC or BVH file, and the video's
 * panel when it shows this motion. */
static int on_recon(void *ud, fold_recon *r, mr_err *err)
{
    method_fit *u = ud;
    run *R = u->R;
    const mr_motion *orig = u->te[r->motion];
    int ret;
    result row = { .method = u->mi, .dim = r->dim, .fold = u->fold, .motion = orig->name,
                   .angle_rms = r->m.ang, .pos_rms = r->m.pos, .mpjpe = r->m.mpjpe,
                   .fit_s = u->fit_s, .evr = r->dim <= u->rank ? u->evr[r->dim - 1] : NAN };
    if ((ret = results_add(&R->res, &row, err)) < 0)
        return ret;
    if ((ret = motion_out_write(R->c, R->out_dir, &r->rec, orig->name, &R->c->methods[u->mi],
                                r->dim, err)) < 0 ||
        (ret = positions_add(&R->pos, R->c, R->out_dir, orig, &R->c->methods[u->mi], r, err)) < 0)
        return ret;
    show_take(&R->show, R->c, orig->name, u->mi, u->rank, r);
    return 0;
}

/* A baseline's row of the table (baseline_job.on_meas). */
static int on_baseline(void *ud, int b, int t, const fold_meas *m, double time_s, mr_err *err)
{
    (void)time_s;
    const method_fit *u = ud;
    result row = { .method = -1 - b, .fold = u->fold, .motion = u->te[t]->name,
                   .angle_rms = m->ang, .pos_rms = m->pos, .mpjpe = m->mpjpe, .fit_s = NAN,
                   .evr = NAN };
    return results_add(&u->R->res, &row, err);
}

/* One line, redrawn: the fit in progress (terminals only). */
static void progress_line(const run *R, int fold, int mi, int r, int n)
{
    if (!R->o->progress || !R->o->log || R->o->verbosity != 0)
        return;
    int nfold = R->c->leave_one_out ? R->c->ntrain : 1;
    fprintf(R->o->log, "\ranalysis: fold %d/%d, method %d/%d (%s, r = %d, %d poses)   ",
            fold ? fold : 1, nfold, mi + 1, R->c->nmethods, R->c->methods[mi].id, r, n);
    fflush(R->o->log);
}

/* Method mi fitted on the fold's training matrix, the test motions te
 * (matrix mte, joint positions pos) reconstructed at each of its dims. */
static int fit_method(run *R, int mi, int fold, const mmat *mtr, const mmat *mte,
                      const mr_motion *const *te, double *const *pos, mr_err *err)
{
    const cfg_method *cm = &R->c->methods[mi];
    int rmax = cm->ndims ? cm->dims[cm->ndims - 1] : 0, ret;
    fold_ctx x = single_ctx(R);
    if ((ret = pipeline_interrupted(R, err)) < 0 || (ret = fold_check_method(&x, cm, mtr, err)) < 0)
        return ret;
    pipeline_log(R, 1, "fitting %s (r = %d) on %d poses x %d features\n", cm->id, rmax, mtr->n, mtr->d);
    progress_line(R, fold, mi, rmax, mtr->n);
    method_fit u = { .R = R, .mi = mi, .fold = fold, .te = te };
    fold_times t = {0};
    fold_job j = { .cm = cm, .desc = fold_method_desc(cm, rmax), .train = mtr, .test = mte,
                   .motions = te, .pos = pos, .on_fit = on_fit, .on_recon = on_recon, .ud = &u,
                   .times = &t };
    ret = fold_eval(&x, &j, err);
    free(u.evr);
    if (ret == 0 && R->o->verbosity > 0)
        timing_fit(R->o->log, cm->id, cm->type != CFG_PCA, &t);
    return ret;
}

/* One fold: every method fitted on the motions tr, the motions te
 * reconstructed and measured (in a shard, the fold's units of the shard). */
static int run_fold(run *R, int fold, const mr_motion *const *tr, int ntr,
                    const mr_motion *const *te, int nte, mr_err *err)
{
    fold_ctx x = single_ctx(R);
    mmat mtr = {0}, mte = {0};
    double **pos = NULL;
    int held = fold || R->c->ntest, any = held && pipeline_wanted(R, fold, UNIT_BASELINES);
    for (int mi = 0; mi < R->c->nmethods; mi++)
        any |= pipeline_wanted(R, fold, mi);
    if (!any)
        return 0;
    if (fold)
        pipeline_log(R, 1, "fold %d/%d: holding out %s\n", fold, R->c->ntrain, te[0]->name);
    double t0 = mr_now_s();
    int ret = fold_matrices(&x, tr, ntr, te, nte, &mtr, &mte, err);
    if (ret < 0)
        return ret;
    R->nfeatures = mtr.d;
    if (fold == 0 && (ret = dump_matrices(&mtr, &mte, err)) < 0)
        goto done;
    pipeline_log(R, 1, "  matrices: %d training and %d test poses x %d features, %.3f s\n",
                 mtr.n, mte.n, mtr.d, mr_now_s() - t0);
    t0 = mr_now_s();
    if (!(pos = fold_fk_all(te, nte)))
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    if (ret == 0 && held && pipeline_wanted(R, fold, UNIT_BASELINES)) /* held out: what to beat */
        ret = baseline_eval(&x, &(baseline_job){ .train = &mtr, .test = &mte,
                                                 .train_motions = tr, .ntrain = ntr,
                                                 .motions = te, .pos = pos,
                                                 .on_meas = on_baseline,
                                                 .ud = &(method_fit){ .R = R, .fold = fold,
                                                                      .te = te } }, err);
    if (ret == 0 && held)
        pipeline_log(R, 1, "  baselines (mean pose, nearest poses): %.3f s\n", mr_now_s() - t0);
    for (int mi = 0; ret == 0 && mi < R->c->nmethods; mi++)
        if (pipeline_wanted(R, fold, mi))
            ret = fit_method(R, mi, fold, &mtr, &mte, te, pos, err);
    fold_fk_free(pos, nte);
done:
    mmat_free(&mte);
    mmat_free(&mtr);
    return ret;
}

/* The single run's outputs once its rows are in R->res (the analysis', or
 * a merge's), analysis_s its seconds: the table, the plot, the video and
 * the report; committed when all succeeded, then the results table. */
int pipeline_finish_single(run *R, double analysis_s, mr_err *err)
{
    const cfg *c = R->c;
    int ret;
    if (c->write_table &&
        (ret = results_write_table(&R->res, c, R->fps, R->nfeatures, R->out_dir, err)) < 0)
        return ret;
    if ((ret = positions_finish(&R->pos, R->out_dir, err)) < 0)
        return ret;
    if (c->write_plot && R->res.n &&
        (ret = results_write_plot(&R->res, c, R->ntest == 1 ? R->test[0].m.name : NULL,
                                  R->out_dir, err)) < 0)
        return ret;
    double t1 = mr_now_s();
    if (c->video.enabled &&
        (ret = show_write_video(&R->show, c, R->out_dir,
                                R->o->progress ? R->o->log : NULL, R->o->cancel, err)) < 0)
        return ret;
    if (c->video.enabled && R->o->verbosity > 0)
        timing_video(R->o->log, &R->show.stats);
    if ((ret = pipeline_interrupted(R, err)) < 0 || (ret = report_finish(&R->reg, &(report_job){
                            .c = c, .dir = R->out_dir, .res = &R->res,
                            .show = c->video.enabled ? &R->show : NULL, .reg = &R->reg,
                            .tol_set = R->o->tol_set, .tol_abs = R->o->tol_abs,
                            .tol_rel = R->o->tol_rel }, err)) < 0 ||
        (ret = pipeline_commit(R, err)) < 0)
        return ret;
    /* the table once every output is in place: stdout holds one only when
     * the run succeeded */
    results_print(&R->res, c, R->o->out);
    regress_print(&R->reg, &R->res, c, R->o->out);
    pipeline_log(R, 0, "analysis %.2f s, video %.2f s; outputs in %s/\n", analysis_s, mr_now_s() - t1,
          R->final_dir);
    return regress_status(&R->reg, &R->res, c, R->o->log, err);
}

/* The single run after the staging folder is open: the analysis, then the
 * outputs (finish_single), or in a shard its part (finish_part). */
static int run_single(run *R, mr_err *err)
{
    const cfg *c = R->c;
    int ret;
    /* Below about 2,000 poses OpenBLAS's second thread costs more than it
     * saves: between the small products it spins in sched_yield, and in the
     * default example that took 0.35 s of CPU from the OpenGL start-up
     * running beside the analysis (perf, 13 % of the run's CPU time, 2 % of
     * it in BLAS kernels). The results do not depend on it. */
    long nposes = 0;
    for (int i = 0; i < c->ntrain; i++)
        nposes += R->train[i].m.nframes;
    int blas_prev = nposes < 2000 ? la_set_blas_threads(1) : 0;
    double t0 = mr_now_s();
    ret = each_fold(R, run_fold, err);
    if (blas_prev > 0)
        la_set_blas_threads(blas_prev);
    if (ret < 0)
        return ret;
    double t_analysis = mr_now_s() - t0;
    if (R->o->progress && R->o->log && R->o->verbosity == 0)
        fprintf(R->o->log, "\r%-78s\r", "");
    return R->o->shard_n ? pipeline_finish_part(R, t_analysis, err) : pipeline_finish_single(R, t_analysis, err);
}

/* ---- driver ------------------------------------------------------------- */

/* dir/<the first n bytes of rel>, made with its parents. */
static int make_subdir(const char *dir, const char *rel, size_t n, mr_err *err)
{
    char *r = strndup(rel, n);
    char *d = r ? path_join(dir, r) : NULL;
    int ret = d ? fio_mkdirs(d, err) : mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    free(d);
    free(r);
    return ret;
}

/* Every output goes into a staging folder, moved into place only when the
 * whole run has succeeded: a failure leaves nothing behind. */
static int open_stage(run *R, mr_err *err)
{
    const cfg *c = R->c;
    /* main's signal handler learns the staging folder's path before it exists */
    int ret = stage_open(R->final_dir, &R->st, R->o->staging_path, R->o->staging_cap, err);
    if (ret == MR_EIO) /* a bad output folder is a usage or config error */
        return R->o->out_dir ? fold_err_at(err, MR_EUSAGE, "mocaprender", 0, "-o: ")
                             : fold_err_at(err, MR_ECONFIG, c->path, c->out_dir_line,
                                           "[output] dir: ");
    if (ret < 0)
        return ret;
    R->out_dir = R->st.dir;
    /* the folders of the AMC and BVH files and of the video (`file =
     * sub/x.mp4`), made before the analysis */
    const char *video = c->video.enabled ? c->video.file : NULL;
    const char *slash = video ? strrchr(video, '/') : NULL;
    ret = motion_out_dirs(c, R->out_dir, err);
    if (ret == 0 && slash)
        ret = make_subdir(R->out_dir, video, (size_t)(slash - video), err);
    return ret;
}

/* The study, committed when it succeeded. */
static int run_study(run *R, mr_err *err)
{
    int ret = study_run(R->c, R->o, R->out_dir, R->tr, R->c->ntrain, err);
    if (ret == 0)
        ret = pipeline_interrupted(R, err);
    if (ret == 0)
        ret = pipeline_commit(R, err);
    return ret;
}

/* Without a method section: the motions rendered as they are, no analysis;
 * committed when the video is written. */
static int run_render(run *R, mr_err *err)
{
    const cfg *c = R->c;
    double t1 = mr_now_s();
    int ret = show_write_video(&R->show, c, R->out_dir, R->o->progress ? R->o->log : NULL,
                               R->o->cancel, err);
    if (ret == 0 && R->o->verbosity > 0)
        timing_video(R->o->log, &R->show.stats);
    if (ret == 0)
        ret = pipeline_interrupted(R, err);
    if (ret == 0)
        ret = pipeline_commit(R, err);
    if (ret == 0)
        pipeline_log(R, 0, "video %.2f s; outputs in %s/\n", mr_now_s() - t1, R->final_dir);
    return ret;
}

/* The run proper, into the staging folder: the study, the single run or
 * (without a method) the video alone. */
int pipeline_run_staged(run *R, part *all, mr_err *err)
{
    int ret = open_stage(R, err);
    if (ret == 0 && all) /* a merge: the parts are checked already */
        ret = pipeline_run_merge(R, all, err);
    else if (ret == 0) /* the checks and the plan, before the analysis */
        ret = check_all(R, err);
    if (ret == 0 && !all)
        ret = R->c->study.enabled ? run_study(R, err)
            : R->c->render_only   ? run_render(R, err)
                                  : run_single(R, err);
    if (ret < 0) /* name the outputs as the user knows them */
        stage_err_final(&R->st, err);
    return ret;
}

int pipeline_run(const cfg *c, const pipeline_opts *o, mr_err *err)
{
    pipeline_opts dflt = {0};
    run R = { .c = c, .o = o ? o : &dflt };
    if (!c)
        return mr_err_set(err, MR_EARG, NULL, 0, "pipeline_run: no configuration");
    R.final_dir = R.out_dir = R.o->out_dir ? R.o->out_dir : c->out_dir;
    char shard_dir[4200];
    if (R.o->shard_n && !R.o->out_dir) { /* a shard's part folder: <dir>.shards/K-of-N */
        snprintf(shard_dir, sizeof shard_dir, "%s.shards/%d-of-%d", c->out_dir, R.o->shard_k,
                 R.o->shard_n);
        R.final_dir = R.out_dir = shard_dir;
    }
    /* Where every output goes, before anything runs (in a dry run too): inside
     * the output folder, over none of the run's own inputs. */
    int ret = outputs_check(c, R.final_dir, R.o->out_dir != NULL, err);
    if (ret < 0)
        return ret;
    if ((R.o->shard_n || R.o->nparts) && !units_count(c))
        return mr_err_set(err, MR_EUSAGE, "mocaprender", 0, "%s has no method section: "
                          "no units to split into shards", c->path);
    if (R.o->nparts) /* a merge: the parts checked before anything is written */
        return pipeline_merge(&R, err);
    /* The video module's loading and OpenGL start-up (~0.4 s) run on a
     * thread meanwhile. */
    if (c->video.enabled && !R.o->dry_run && !R.o->shard_n) /* a shard draws no video */
        ret = video_lib_start(c->video.width, c->video.height, err);
    if (ret == 0)
        ret = report_baseline(&R.reg, c, R.o->baseline, err);
    if (ret == 0)
        ret = pipeline_load_all(&R, err);
    if (ret == 0)
        ret = R.o->dry_run ? check_all(&R, err) : pipeline_run_staged(&R, NULL, err);
    if (ret == 0 && R.o->dry_run) /* it wrote nothing: a signal at any point stops it */
        ret = pipeline_interrupted(&R, err);
    video_lib_finish();
    pipeline_run_free(&R);
    return ret;
}
