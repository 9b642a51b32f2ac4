/* pipeline: config -> motions -> matrices -> reducers -> errors, AMC, table,
 * plot, video. See pipeline.h. The only file that sees all three wings. */
#include "app/pipeline.h"
#include "app/pipeline_int.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <cjson/cJSON.h>

#include "analysis/la.h"
#include "analysis/metrics.h"
#include "analysis/reducer.h"
#include "render/plot.h"
#include "render/video.h"
#include "model/amc.h"
#include "model/asf.h"
#include "model/bvh.h"
#include "app/cfg.h"
#include "model/mmat.h"
#include "model/motion.h"
#include "core/fileio.h"
#include "core/path.h"
#include "model/skel.h"
#include "app/stage.h"
#include "core/clock.h"

/* One loaded motion file, resampled to the analysis rate. */
typedef struct loaded {
    const cfg_file *file;
    mr_skel *own_skel;  /* BVH files carry their own skeleton; NULL for AMC */
    mr_motion m;
} loaded;

/* One row of the results table. */
typedef struct result {
    int method;        /* index into cfg.methods */
    int dim;
    int fold;          /* leave-one-out fold, or 0 */
    const char *motion;
    double angle_rms;  /* degrees, over every rotational DOF */
    double pos_rms;    /* cm, RMS over frames and joints of |p - p^| */
    double mpjpe;      /* cm, mean over frames and joints of |p - p^| */
    double fit_s;      /* seconds for the fit (at the method's largest dim) */
    double evr;        /* cumulative explained-variance share at dim */
} result;

/* Joint positions of the motion shown in the video, per panel. */
typedef struct shown {
    double *orig;      /* nframes x njoints x 3, cm */
    double **panel;    /* per cfg panel: positions, or NULL until computed */
    double *panel_err; /* per panel: position RMS (cm) for the label */
    double *panel_ang; /* per panel: angle RMS (degrees) */
    int *panel_dim;    /* per panel: the dimension shown */
    int nframes, njoints;
    double fps;
    const mr_skel *skel;
    const mr_motion *motion; /* the original shown motion */
} shown;

typedef struct run {
    const cfg *c;
    const pipeline_opts *o;
    const char *final_dir;  /* the output folder (for messages) */
    const char *out_dir;    /* where outputs are written: final_dir, then from
                               stage_open on the staging folder inside it */
    stage st;               /* moved into final_dir when the whole run succeeded */
    mr_skel *skel;          /* the ASF skeleton, NULL when every motion is BVH */
    loaded *train; int ntrain;
    loaded *test; int ntest;
    result *res; int nres, capres;
    shown show;
    int nfeatures;          /* feature columns of the training matrix */
} run;

/* Re-reports the message in *err (without its "error: " or location prefix)
 * at file:line with code and a prefix ("[kpca] "), so that a failure deep in
 * the analysis names the config section to change. Returns code. */
static int err_at(mr_err *err, int code, const char *file, int line, const char *prefix)
{
    char m[sizeof err->msg];
    const char *s = strstr(err->msg, "error: ");
    snprintf(m, sizeof m, "%s", s ? s + 7 : err->msg);
    return mr_err_set(err, code, file, line, "%s%s", prefix, m);
}

/* What to change when a method's numbers go wrong. */
static const char *numeric_advice(cfg_method_type t)
{
    switch (t) {
    case CFG_KPCA: return "try sigma = median, a smaller r, or preimage = kwok_tsang";
    case CFG_ISOMAP: return "try more neighbors or a smaller r";
    default: return "check the input motions for extreme values";
    }
}

/* MR_ENUMERIC naming the method's section when n values are not all
 * finite; 0 when they are. */
static int check_finite(const cfg *c, const cfg_method *cm, const char *what, const double *v,
                        size_t n, mr_err *err)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return mr_err_set(err, MR_ENUMERIC, c->path, cm->line,
                              "[%s] %s is not finite (NaN or infinite); %s", cm->id, what,
                              numeric_advice(cm->type));
    return 0;
}

static void logf_(const run *R, int level, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
static void logf_(const run *R, int level, const char *fmt, ...)
{
    if (!R->o->log || R->o->verbosity < level)
        return;
    va_list ap;
    va_start(ap, fmt);
    vfprintf(R->o->log, fmt, ap);
    va_end(ap);
}

/* ---- loading ------------------------------------------------------------ */

static int load_one(run *R, const cfg_file *f, loaded *L, mr_err *err)
{
    int ret;
    mr_motion raw = {0};
    L->file = f;
    if (f->is_bvh)
        ret = bvh_load(f->path, &L->own_skel, &raw, err);
    else
        ret = amc_load(f->path, R->skel, 120, &raw, err);
    if (ret < 0)
        return ret;
    if (R->c->fps > 0 && fabs(raw.fps - R->c->fps) > 1e-9 * R->c->fps) {
        ret = motion_resample(&raw, R->c->fps, &L->m, err);
        motion_free(&raw);
        if (ret < 0)
            return ret;
    } else {
        L->m = raw;
    }
    return 0;
}

static int load_set(run *R, const cfg_file *files, int n, loaded **out, mr_err *err)
{
    *out = calloc((size_t)(n ? n : 1), sizeof **out);
    if (!*out)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    for (int i = 0; i < n; i++) {
        int ret = load_one(R, &files[i], &(*out)[i], err);
        if (ret < 0)
            return ret;
    }
    return 0;
}

/* Every motion must share the first training motion's skeleton (unless
 * mixing is allowed) and frame rate: checked here, so that the error names
 * the config line of the motion that differs. */
static int check_motions(const run *R, mr_err *err)
{
    const cfg *c = R->c;
    const mr_motion *m0 = &R->train[0].m;
    for (int s = 0; s < 2; s++) {
        const loaded *set = s ? R->test : R->train;
        int n = s ? R->ntest : R->ntrain;
        for (int i = 0; i < n; i++) {
            const mr_motion *m = &set[i].m;
            const cfg_file *f = set[i].file;
            const char *key = s ? "test" : "train";
            if (m->skel != m0->skel && !c->allow_mixed_skeletons)
                return mr_err_set(err, MR_ESKEL, c->path, f->line,
                                  "[data] %s: motion '%s' uses skeleton '%s', but '%s' uses '%s' "
                                  "(a motion for another skeleton; set [data] "
                                  "allow_mixed_skeletons = true to mix skeletons with the same "
                                  "DOF layout)", key, f->stem, m->skel->name ? m->skel->name : "?",
                                  R->train[0].file->stem, m0->skel->name ? m0->skel->name : "?");
            if (fabs(m->fps - m0->fps) > 1e-9 * m0->fps)
                return mr_err_set(err, MR_ECONFIG, c->path, f->line,
                                  "[data] %s: motion '%s' is at %g fps, but '%s' is at %g fps; set "
                                  "[data] fps to resample them to one rate", key, f->stem, m->fps,
                                  R->train[0].file->stem, m0->fps);
        }
    }
    return 0;
}

static void free_set(loaded *s, int n)
{
    for (int i = 0; s && i < n; i++) {
        motion_free(&s[i].m);
        skel_destroy(s[i].own_skel);
    }
    free(s);
}

/* ---- per-motion measurements ------------------------------------------- */

/* FK of every frame of m into a new nframes x nbones x 3 array (cm). When
 * path is non-NULL, its root TX/TZ (the original floor-plane path) replace
 * m's before FK, so the error scores the pose, not the path. */

/* RMS over every rotational DOF value, differences wrapped to +-180. */

static int add_result(run *R, const result *r, mr_err *err)
{
    if (R->nres == R->capres) {
        int cap = R->capres ? 2 * R->capres : 64;
        result *p = realloc(R->res, sizeof *p * (size_t)cap);
        if (!p)
            return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        R->res = p;
        R->capres = cap;
    }
    R->res[R->nres++] = *r;
    return 0;
}

/* ---- one fold: fit every method on `tr`, reconstruct `te` --------------- */

mmat_desc pipeline_matrix_desc(const cfg *c, int encoding)
{
    return (mmat_desc){ .root_xz = c->root_xz, .encoding = encoding,
                        .allow_mixed = c->allow_mixed_skeletons, .carry_ty = !c->root_y };
}

reducer_desc pipeline_method_desc(const cfg_method *cm, int r)
{
    reducer_desc d = {0};
    d.method = cm->type == CFG_PCA ? REDUCER_PCA
             : cm->type == CFG_KPCA ? REDUCER_KPCA : REDUCER_ISOMAP;
    d.r = r;
    d.var_fraction = cm->var_fraction;
    d.uncentered = cm->uncentered;
    d.kernel = cm->kernel_linear ? KERNEL_LINEAR : KERNEL_GAUSSIAN;
    d.sigma = cm->sigma;
    d.sigma_scale = cm->sigma_scale;
    switch (cm->preimage) {
    case CFG_PRE_KWOK_TSANG:  d.preimage = PREIMAGE_KWOK_TSANG; break;
    case CFG_PRE_FIXED_POINT: d.preimage = PREIMAGE_FIXED_POINT; break;
    case CFG_PRE_LEARNED:     d.preimage = PREIMAGE_LEARNED; break;
    case CFG_PRE_BARYCENTRIC: d.preimage = PREIMAGE_BARYCENTRIC; break;
    default:                  d.preimage = PREIMAGE_DEFAULT; break;
    }
    d.preimage_k = cm->preimage_k;
    d.fp_max_iter = cm->max_iter;
    d.fp_tol = cm->tol;
    d.ridge = cm->ridge;
    d.neighbors = cm->neighbors;
    return d;
}

static int is_shown(const run *R, const char *stem)
{
    return R->c->video.enabled && R->c->video.motion && strcmp(stem, R->c->video.motion) == 0;
}

static int write_amc(const run *R, const mr_motion *rec, const char *motion,
                     const cfg_method *cm, int dim, mr_err *err)
{
    if (!R->c->write_amc || rec->skel->bvh)
        return 0;
    char name[512];
    snprintf(name, sizeof name, "amc/%s_%s_r%d.amc", motion, cm->id, dim);
    char *path = path_join(R->out_dir, name);
    if (!path)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    int ret = amc_save(path, rec, err);
    free(path);
    return ret;
}

static int run_fold(run *R, int fold, const mr_motion *const *tr, int ntr,
                    const mr_motion *const *te, int nte, mr_err *err)
{
    const cfg *c = R->c;
    int ret = 0;
    mmat mtr = {0}, mte = {0};
    mmat_desc md = pipeline_matrix_desc(c, (int)c->encoding);
    double *Y = NULL, *Xhat = NULL;
    reducer *rd = NULL;
    mr_motion rec = {0};
    double *pos_o = NULL, *pos_r = NULL;
    double *evr = NULL;

    if ((ret = mmat_build(tr, ntr, &md, NULL, &mtr, err)) < 0)
        goto fail;
    if ((ret = mmat_build(te, nte, &md, &mtr, &mte, err)) < 0)
        goto fail;
    R->nfeatures = mtr.d;
    Y = malloc(sizeof(double) * (size_t)mte.n * (size_t)mtr.d);
    Xhat = malloc(sizeof(double) * (size_t)mte.n * (size_t)mtr.d);
    if (!Y || !Xhat) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory for %d poses", mte.n);
        goto fail;
    }

    for (int mi = 0; mi < c->nmethods; mi++) {
        const cfg_method *cm = &c->methods[mi];
        int rmax = cm->ndims ? cm->dims[cm->ndims - 1] : 0;
        char pre[160]; /* "[kpca.fixed] ": prefixes analysis errors */
        snprintf(pre, sizeof pre, "[%s] ", cm->id);
        if (R->o->cancel && *R->o->cancel) {
            ret = mr_err_set(err, MR_EINTR, NULL, 0, "interrupted");
            goto fail;
        }
        if (rmax > mtr.d || rmax >= mtr.n) {
            ret = mr_err_set(err, MR_ERANGE, c->path, cm->line,
                             "[%s] dims: %d exceeds the %d features / %d training poses",
                             cm->id, rmax, mtr.d, mtr.n);
            goto fail;
        }
        /* neighbourhoods larger than the training set: k must be < N */
        int kn = cm->type == CFG_ISOMAP ? cm->neighbors : 0;
        const char *kkey = "neighbors";
        if (cm->type != CFG_PCA && cm->preimage != CFG_PRE_LEARNED && cm->preimage_k > kn) {
            kn = cm->preimage_k;
            kkey = "preimage_k";
        }
        if (kn >= mtr.n) {
            ret = mr_err_set(err, MR_ERANGE, c->path, cm->line,
                             "[%s] %s: %d, but there are only %d training poses (k must be "
                             "smaller than N)", cm->id, kkey, kn, mtr.n);
            goto fail;
        }
        reducer_desc d = pipeline_method_desc(cm, rmax);
        logf_(R, 1, "fitting %s (r = %d) on %d poses x %d features\n", cm->id, rmax, mtr.n, mtr.d);
        if (R->o->progress && R->o->log && R->o->verbosity == 0) {
            /* one line, redrawn: the fit in progress (terminals only) */
            int nfold = R->c->leave_one_out ? R->c->ntrain : 1;
            fprintf(R->o->log, "\ranalysis: fold %d/%d, method %d/%d (%s, r = %d, %d poses)   ",
                    fold ? fold : 1, nfold, mi + 1, c->nmethods, cm->id, rmax, mtr.n);
            fflush(R->o->log);
        }
        double t0 = mr_now_s();
        if ((ret = reducer_fit(&d, mtr.X, mtr.n, mtr.n, mtr.d, &rd, err)) < 0) {
            if (ret == MR_ENUMERIC || ret == MR_EGRAPH) /* name the section to change */
                ret = err_at(err, ret, c->path, cm->line, pre);
            goto fail;
        }
        double fit_s = mr_now_s() - t0;
        int rank = reducer_rank(rd);
        free(evr);
        evr = calloc((size_t)rank, sizeof *evr);
        if (!evr) {
            ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
            goto fail;
        }
        /* Explained variance is reported for PCA only (for Isomap it needs
         * the whole spectrum, which the fit never computes). */
        if (cm->type == CFG_PCA) {
            reducer_explained_variance(rd, evr, rank);
            for (int k = 1; k < rank; k++)
                evr[k] += evr[k - 1];
        }

        /* dims: the configured ones, or the variance-chosen rank */
        int ndims = cm->ndims ? cm->ndims : 1;
        if ((ret = reducer_project(rd, mte.X, mte.n, mte.n, Y, mte.n, err)) < 0 ||
            (ret = check_finite(c, cm, "the projection of the test poses", Y,
                                (size_t)mte.n * (size_t)rank, err)) < 0) {
            if (ret == MR_ENUMERIC && err->line == 0)
                ret = err_at(err, ret, c->path, cm->line, pre);
            goto fail;
        }
        for (int di = 0; di < ndims; di++) {
            int dim = cm->ndims ? cm->dims[di] : rank;
            if (dim > rank) {
                ret = mr_err_set(err, MR_ERANGE, c->path, cm->line,
                                 "[%s] dims: %d, but the fit found only %d components",
                                 cm->id, dim, rank);
                goto fail;
            }
            char what[96];
            snprintf(what, sizeof what, "the reconstruction at r = %d", dim);
            if ((ret = reducer_reconstruct(rd, dim, Y, mte.n, mte.n, Xhat, mte.n, err)) < 0 ||
                (ret = check_finite(c, cm, what, Xhat, (size_t)mte.n * (size_t)mtr.d, err)) < 0) {
                if (ret == MR_ENUMERIC && err->line == 0)
                    ret = err_at(err, ret, c->path, cm->line, pre);
                goto fail;
            }
            for (int k = 0; k < mte.nmotions; k++) {
                char name[512];
                snprintf(name, sizeof name, "%s_%s_r%d", mte.names[k], cm->id, dim);
                if ((ret = mmat_decode(&mte, k, Xhat + mte.start[k], mte.n, name, &rec, err)) < 0) {
                    goto fail;
                }
                pos_o = motion_fk(te[k], NULL);
                pos_r = motion_fk(&rec, te[k]);
                if (!pos_o || !pos_r) {
                    ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
                    goto fail;
                }
                result r = { .method = mi, .dim = dim, .fold = fold, .motion = te[k]->name,
                             .angle_rms = motion_angle_rms(te[k], &rec), .fit_s = fit_s,
                             .evr = dim <= rank ? evr[dim - 1] : NAN };
                metrics_positions(pos_o, pos_r, rec.nframes, rec.skel->nbones,
                                  &r.pos_rms, &r.mpjpe);
                double errs[3] = { r.angle_rms, r.pos_rms, r.mpjpe };
                snprintf(what, sizeof what, "the error of '%s' at r = %d", te[k]->name, dim);
                if ((ret = check_finite(c, cm, what, errs, 3, err)) < 0)
                    goto fail;
                if ((ret = add_result(R, &r, err)) < 0) {
                    goto fail;
                }
                if (!R->o->dry_run && (ret = write_amc(R, &rec, te[k]->name, cm, dim, err)) < 0) {
                    goto fail;
                }
                if (is_shown(R, te[k]->name)) {
                    for (int p = 0; p < c->video.npanels; p++) {
                        const cfg_panel *cp = &c->video.panels[p];
                        int pdim = cp->dim ? cp->dim : rank;
                        if (cp->method == mi && pdim == dim && !R->show.panel[p]) {
                            R->show.panel[p] = pos_r;
                            R->show.panel_err[p] = r.pos_rms;
                            R->show.panel_ang[p] = r.angle_rms;
                            R->show.panel_dim[p] = dim;
                            pos_r = NULL;
                        }
                    }
                }
                free(pos_o);
                free(pos_r);
                pos_o = pos_r = NULL;
                motion_free(&rec);
            }
        }
        logf_(R, 1, "  %s: fit %.3f s\n", cm->id, fit_s);
        reducer_destroy(rd);
        rd = NULL;
    }
fail:
    free(evr);
    free(pos_o);
    free(pos_r);
    motion_free(&rec);
    reducer_destroy(rd);
    free(Y);
    free(Xhat);
    mmat_free(&mte);
    mmat_free(&mtr);
    return ret;
}

/* ---- outputs ------------------------------------------------------------ */

static int write_table(const run *R, mr_err *err)
{
    const cfg *c = R->c;
    int ret = 0;
    char *csv = NULL, *json = NULL, *path = NULL;
    size_t cap = 256 + (size_t)R->nres * 256, len = 0;
    cJSON *root = NULL;
    csv = malloc(cap);
    if (!csv)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    len += (size_t)snprintf(csv + len, cap - len,
        "method,type,preimage,dim,fold,motion,angle_rms_deg,pos_rms_cm,mpjpe_cm,fit_s,explained_variance\n");
    root = cJSON_CreateObject();
    cJSON *rows = cJSON_AddArrayToObject(root, "results");
    cJSON_AddStringToObject(root, "config", c->path);
    cJSON_AddNumberToObject(root, "fps", R->show.fps);
    cJSON_AddNumberToObject(root, "features", R->nfeatures);
    cJSON_AddBoolToObject(root, "leave_one_out", c->leave_one_out);
    for (int i = 0; i < R->nres; i++) {
        const result *r = &R->res[i];
        const cfg_method *cm = &c->methods[r->method];
        const char *pre = cm->type == CFG_PCA ? "linear" : cfg_preimage_name(cm->preimage);
        char ev[32] = "";
        if (cm->type == CFG_PCA && isfinite(r->evr))
            snprintf(ev, sizeof ev, "%.6f", r->evr);
        len += (size_t)snprintf(csv + len, cap - len, "%s,%s,%s,%d,%d,%s,%.6f,%.6f,%.6f,%.6f,%s\n",
                                cm->id, cfg_method_type_name(cm->type), pre, r->dim, r->fold,
                                r->motion, r->angle_rms, r->pos_rms, r->mpjpe, r->fit_s, ev);
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "method", cm->id);
        cJSON_AddStringToObject(o, "type", cfg_method_type_name(cm->type));
        cJSON_AddStringToObject(o, "preimage", pre);
        cJSON_AddNumberToObject(o, "dim", r->dim);
        cJSON_AddNumberToObject(o, "fold", r->fold);
        cJSON_AddStringToObject(o, "motion", r->motion);
        cJSON_AddNumberToObject(o, "angle_rms_deg", r->angle_rms);
        cJSON_AddNumberToObject(o, "pos_rms_cm", r->pos_rms);
        cJSON_AddNumberToObject(o, "mpjpe_cm", r->mpjpe);
        cJSON_AddNumberToObject(o, "fit_s", r->fit_s);
        if (*ev)
            cJSON_AddNumberToObject(o, "explained_variance", r->evr);
        cJSON_AddItemToArray(rows, o);
    }
    if (!(path = path_join(R->out_dir, "errors.csv"))) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        goto fail;
    }
    if ((ret = fio_write_atomic(path, csv, len, err)) < 0)
        goto fail;
    free(path);
    json = cJSON_Print(root);
    if (!json || !(path = path_join(R->out_dir, "errors.json"))) {
        path = NULL;
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        goto fail;
    }
    size_t jl = strlen(json);
    char *nl = realloc(json, jl + 2); /* end the file with a newline */
    if (!nl) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        goto fail;
    }
    json = nl;
    json[jl++] = '\n';
    json[jl] = 0;
    ret = fio_write_atomic(path, json, jl, err);
fail:
    free(path);
    free(csv);
    free(json);
    cJSON_Delete(root);
    return ret;
}

/* Mean position RMS over motions and folds per (method, dim): one line per
 * method. */
static int write_plot(const run *R, mr_err *err)
{
    const cfg *c = R->c;
    int ret = 0;
    plot_series *s = calloc((size_t)c->nmethods, sizeof *s);
    double *xs = calloc((size_t)R->nres + 1, sizeof *xs);
    double *ys = calloc((size_t)R->nres + 1, sizeof *ys);
    char *path = path_join(R->out_dir, "errors.png");
    if (!s || !xs || !ys || !path) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        goto fail;
    }
    int used = 0;
    for (int mi = 0; mi < c->nmethods; mi++) {
        s[mi].name = c->methods[mi].id;
        s[mi].x = xs + used;
        s[mi].y = ys + used;
        for (int i = 0; i < R->nres; i++) {
            if (R->res[i].method != mi)
                continue;
            int dim = R->res[i].dim, j;
            for (j = 0; j < s[mi].n && xs[used + j] != dim; j++)
                ;
            if (j == s[mi].n) {
                xs[used + j] = dim;
                double sum = 0;
                int cnt = 0;
                for (int q = 0; q < R->nres; q++)
                    if (R->res[q].method == mi && R->res[q].dim == dim) {
                        sum += R->res[q].pos_rms;
                        cnt++;
                    }
                ys[used + j] = sum / cnt;
                s[mi].n++;
            }
        }
        used += s[mi].n;
    }
    char title[256];
    snprintf(title, sizeof title, "Reconstruction error against dimension (%s%s)",
             R->ntest == 1 || c->leave_one_out ? "" : "mean over test motions",
             c->leave_one_out ? "leave-one-motion-out mean" : R->ntest == 1 ? R->test[0].m.name : "");
    ret = plot_png(&(plot_desc){ .path = path, .title = title,
                                 .xlabel = "dimension r (components)",
                                 .ylabel = "joint position RMS error (cm)",
                                 .series = s, .nseries = c->nmethods }, err);
fail:
    free(path);
    free(s);
    free(xs);
    free(ys);
    return ret;
}

static void on_progress(const video_progress *p, void *ud)
{
    FILE *log = ud;
    fprintf(log, "\rvideo: %d/%d frames  %.0f fps  %.1f s left   ", p->done, p->total, p->fps, p->eta_s);
    if (p->done == p->total)
        fputc('\n', log);
    fflush(log);
}

static const char *method_label(cfg_method_type t)
{
    return t == CFG_PCA ? "PCA" : t == CFG_KPCA ? "Kernel PCA" : "Isomap";
}

/* An `amc:<file>` panel: a motion read back from an AMC file (an earlier
 * run's reconstruction, say) at the analysis frame rate, measured against
 * the shown motion with its root path put back. */
static int load_amc_panel(const run *R, const cfg_panel *cp, int p, char *label, size_t cap,
                          mr_err *err)
{
    const shown *S = &R->show;
    mr_motion m = {0};
    int ret;
    if (!R->skel || S->skel != R->skel)
        return mr_err_set(err, MR_ECONFIG, R->c->path, cp->line,
                          "panel %d: '%s' is an AMC motion, but the shown motion '%s' is not on "
                          "[data] skeleton", p + 1, cp->amc_path, R->c->video.motion);
    if ((ret = amc_load(cp->amc_path, R->skel, S->fps, &m, err)) < 0)
        return ret;
    if (m.nframes != S->nframes) {
        ret = mr_err_set(err, MR_ECONFIG, R->c->path, cp->line,
                         "panel %d: '%s' has %d frames, the shown motion '%s' has %d at %g fps",
                         p + 1, cp->amc_path, m.nframes, R->c->video.motion, S->nframes, S->fps);
        motion_free(&m);
        return ret;
    }
    double *pos = motion_fk(&m, S->motion);
    if (!pos) {
        motion_free(&m);
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    }
    double rms, mean;
    metrics_positions(S->orig, pos, S->nframes, S->njoints, &rms, &mean);
    snprintf(label, cap, "%s   %.2f cm  %.1f\u00b0", m.name, rms, motion_angle_rms(S->motion, &m));
    S->panel[p] = pos;
    motion_free(&m);
    return 0;
}

static int write_video(const run *R, mr_err *err)
{
    const cfg *c = R->c;
    const shown *S = &R->show;
    int n = c->video.npanels, ret = 0;
    video_panel *vp = calloc((size_t)n, sizeof *vp);
    char (*labels)[160] = calloc((size_t)n, sizeof *labels);
    int *parent = malloc(sizeof(int) * (size_t)S->njoints);
    int *stills = malloc(sizeof(int) * (size_t)(c->video.nstills + 1));
    char *path = path_join(R->out_dir, c->video.file);
    char *stills_pattern = NULL;
    if (!vp || !labels || !parent || !stills || !path) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        goto fail;
    }
    for (int j = 0; j < S->njoints; j++)
        parent[j] = S->skel->bones[j].parent;
    for (int p = 0; p < n; p++) {
        const cfg_panel *cp = &c->video.panels[p];
        if (cp->method == CFG_PANEL_AMC) {
            if ((ret = load_amc_panel(R, cp, p, labels[p], sizeof labels[p], err)) < 0)
                goto fail;
            vp[p] = (video_panel){ .label = labels[p], .role = VIDEO_ROLE_RECON,
                                   .joints = S->panel[p],
                                   .ghost = c->video.overlay ? S->orig : NULL };
        } else if (cp->method < 0) {
            snprintf(labels[p], sizeof labels[p], "original");
            vp[p] = (video_panel){ .label = labels[p], .role = VIDEO_ROLE_ORIGINAL, .joints = S->orig };
        } else {
            const cfg_method *cm = &c->methods[cp->method];
            if (!S->panel[p]) {
                ret = mr_err_set(err, MR_ECONFIG, c->path, cp->line,
                                 "panel %d (%s) has no reconstruction of '%s'", p + 1, cm->id,
                                 c->video.motion);
                goto fail;
            }
            snprintf(labels[p], sizeof labels[p], "%s%s%s r=%d   %.2f cm  %.1f\u00b0",
                     method_label(cm->type), strchr(cm->id, '.') ? " " : "",
                     strchr(cm->id, '.') ? strchr(cm->id, '.') + 1 : "",
                     S->panel_dim[p], S->panel_err[p], S->panel_ang[p]);
            vp[p] = (video_panel){ .label = labels[p], .role = VIDEO_ROLE_RECON,
                                   .joints = S->panel[p],
                                   .ghost = c->video.overlay ? S->orig : NULL };
        }
    }
    /* "held out" only when the space was learned without this motion */
    int in_train = 0;
    for (int i = 0; i < c->ntrain; i++)
        in_train |= strcmp(c->train[i].path, S->motion->name) == 0 ||
                    strcmp(c->train[i].stem, c->video.motion) == 0;
    char title[256];
    snprintf(title, sizeof title, "%s (%s)", c->video.motion,
             c->leave_one_out ? "held out in turn" : in_train ? "in the training set" : "held out");
    int nout = video_output_frames(S->nframes, S->fps, c->video.fps);
    for (int i = 0; i < c->video.nstills; i++) {
        if (c->video.stills[i] > nout) {
            ret = mr_err_set(err, MR_ERANGE, c->path, 0,
                             "[video] stills: frame %d is past the video's last frame (%d)",
                             c->video.stills[i], nout);
            goto fail;
        }
        stills[i] = c->video.stills[i] - 1;
    }
    if (c->video.nstills) {
        char *stem = path_stem(c->video.file);
        if (!stem) {
            ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
            goto fail;
        }
        char rel[512];
        snprintf(rel, sizeof rel, "stills/%s_%%d.png", stem);
        free(stem);
        stills_pattern = path_join(R->out_dir, rel);
        char *dir = path_join(R->out_dir, "stills");
        if (!stills_pattern || !dir) {
            free(dir);
            ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
            goto fail;
        }
        ret = fio_mkdirs(dir, err);
        free(dir);
        if (ret < 0)
            goto fail;
    }
    int head = skel_find_bone(S->skel, "head");
    if (head < 0)
        head = skel_find_bone(S->skel, "Head");
    video_desc vd = {
        .path = path, .width = c->video.width, .height = c->video.height,
        .fps = c->video.fps, .src_fps = S->fps, .nframes = S->nframes, .njoints = S->njoints,
        .parent = parent, .root_joint = 0, .head_joint = head,
        .panels = vp, .npanels = n, .rows = c->video.rows, .cols = c->video.cols,
        .title = title, .camera_fixed = c->video.camera_fixed, .camera_set = 1,
        .azimuth_deg = c->video.azimuth, .elevation_deg = c->video.elevation,
        .distance_cm = c->video.distance, .fov_deg = c->video.fov,
        .crf = c->video.crf, .preset = c->video.preset, .threads = c->video.threads,
        .no_antialias = !c->video.antialias,
        .stills = stills, .nstills = c->video.nstills, .stills_pattern = stills_pattern,
        .stills_number_base = 1,
        .progress = R->o->progress && R->o->log ? on_progress : NULL, .progress_ud = R->o->log,
        .cancel = R->o->cancel,
    };
    ret = video_render(&vd, err);
fail:
    free(vp);
    free(labels);
    free(parent);
    free(stills);
    free(path);
    free(stills_pattern);
    return ret;
}

/* ---- plan and summary --------------------------------------------------- */

static void print_plan(const run *R)
{
    const cfg *c = R->c;
    FILE *L = R->o->log;
    if (!L || R->o->verbosity < 0)
        return;
    int ntrf = 0, ntef = 0;
    for (int i = 0; i < R->ntrain; i++)
        ntrf += R->train[i].m.nframes;
    for (int i = 0; i < R->ntest; i++)
        ntef += R->test[i].m.nframes;
    fprintf(L, "%s: %d training motions (%d poses), %d test motions (%d poses), %g fps, %d features%s\n",
            c->path, R->ntrain, ntrf, R->ntest, ntef, R->show.fps, R->nfeatures,
            c->leave_one_out ? ", leave-one-motion-out" : "");
    for (int mi = 0; mi < c->nmethods; mi++) {
        const cfg_method *cm = &c->methods[mi];
        fprintf(L, "  method %-12s %-6s dims", cm->id, cfg_method_type_name(cm->type));
        for (int d = 0; d < cm->ndims; d++)
            fprintf(L, " %d", cm->dims[d]);
        if (!cm->ndims)
            fprintf(L, " (by variance %.3g)", cm->var_fraction);
        fprintf(L, "\n");
    }
    fprintf(L, "%s %s/:\n", R->o->dry_run ? "would write into" : "writing into", R->final_dir);
    if (c->write_amc)
        fprintf(L, "  amc/<motion>_<method>_r<dim>.amc (reconstructed motions)\n");
    if (c->write_table)
        fprintf(L, "  errors.csv, errors.json\n");
    if (c->write_plot)
        fprintf(L, "  errors.png\n");
    if (c->video.enabled)
        fprintf(L, "  %s (%d panels, %dx%d, %g fps, motion %s)\n", c->video.file,
                c->video.npanels, c->video.width, c->video.height, c->video.fps, c->video.motion);
}

static void print_summary(const run *R)
{
    FILE *L = R->o->log;
    if (!L || R->o->verbosity < 0)
        return;
    fprintf(L, "%-14s %4s  %-8s %10s %10s %10s %8s\n", "method", "r", "motion", "angle(deg)",
            "pos RMS", "MPJPE(cm)", "fit(s)");
    for (int i = 0; i < R->nres; i++) {
        const result *r = &R->res[i];
        fprintf(L, "%-14s %4d  %-8s %10.3f %10.3f %10.3f %8.3f\n", R->c->methods[r->method].id,
                r->dim, r->motion, r->angle_rms, r->pos_rms, r->mpjpe, r->fit_s);
    }
}

/* ---- driver ------------------------------------------------------------- */

/* The analysis proper: every fold's fits, reconstructions and errors. */
static int run_analysis(run *R, const mr_motion **tr, const mr_motion **te, mr_err *err)
{
    int ret;
    if (R->c->leave_one_out) {
        for (int h = 0; h < R->c->ntrain; h++) {
            int n = 0;
            for (int i = 0; i < R->c->ntrain; i++)
                if (i != h)
                    tr[n++] = &R->train[i].m;
            const mr_motion *held = &R->train[h].m;
            logf_(R, 1, "fold %d/%d: holding out %s\n", h + 1, R->c->ntrain, held->name);
            if ((ret = run_fold(R, h + 1, tr, n, &held, 1, err)) < 0)
                return ret;
        }
    } else {
        for (int i = 0; i < R->c->ntrain; i++)
            tr[i] = &R->train[i].m;
        /* Without test motions the training motions are reconstructed
         * (in-sample). */
        if ((ret = run_fold(R, 0, tr, R->c->ntrain, R->c->ntest ? te : tr,
                            R->c->ntest ? R->c->ntest : R->c->ntrain, err)) < 0)
            return ret;
    }
    return 0;
}

int pipeline_run(const cfg *c, const pipeline_opts *o, mr_err *err)
{
    pipeline_opts dflt = {0};
    run R = { .c = c, .o = o ? o : &dflt };
    const mr_motion **tr = NULL, **te = NULL;
    int ret = 0;
    if (!c)
        return mr_err_set(err, MR_EARG, NULL, 0, "pipeline_run: no configuration");
    R.final_dir = R.out_dir = R.o->out_dir ? R.o->out_dir : c->out_dir;
    /* The video's OpenGL start-up (~0.3 s) runs on a thread meanwhile. */
    if (c->video.enabled && !(o && o->dry_run))
        video_prepare(c->video.width, c->video.height);

    if (c->skeleton && (ret = asf_load(c->skeleton, &R.skel, err)) < 0)
        goto fail;
    R.ntrain = c->ntrain;
    R.ntest = c->ntest;
    if ((ret = load_set(&R, c->train, c->ntrain, &R.train, err)) < 0 ||
        (ret = load_set(&R, c->test, c->ntest, &R.test, err)) < 0 ||
        (ret = check_motions(&R, err)) < 0)
        goto fail;

    /* The motion shown in the video. */
    const mr_motion *shown_m = NULL;
    if (c->video.enabled) {
        shown_m = c->video.motion_test >= 0 ? &R.test[c->video.motion_test].m
                                            : &R.train[c->video.motion_train].m;
        R.show.skel = shown_m->skel;
        R.show.motion = shown_m;
        R.show.nframes = shown_m->nframes;
        R.show.njoints = shown_m->skel->nbones;
        R.show.panel = calloc((size_t)c->video.npanels, sizeof *R.show.panel);
        R.show.panel_err = calloc((size_t)c->video.npanels, sizeof *R.show.panel_err);
        R.show.panel_ang = calloc((size_t)c->video.npanels, sizeof *R.show.panel_ang);
        R.show.panel_dim = calloc((size_t)c->video.npanels, sizeof *R.show.panel_dim);
        R.show.orig = motion_fk(shown_m, NULL);
        if (!R.show.panel || !R.show.panel_err || !R.show.panel_ang || !R.show.panel_dim || !R.show.orig) {
            ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
            goto fail;
        }
    }
    R.show.fps = R.train[0].m.fps;

    tr = calloc((size_t)c->ntrain + 1, sizeof *tr);
    te = calloc((size_t)c->ntest + 1, sizeof *te);
    if (!tr || !te) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        goto fail;
    }
    for (int i = 0; i < c->ntest; i++)
        te[i] = &R.test[i].m;

    if (o && o->dry_run) {
        /* Validate the matrices (skeleton layouts, frame rates) and the
         * dims against the feature count without fitting anything. */
        mmat mtr = {0};
        mmat_desc md = pipeline_matrix_desc(c, (int)c->encoding);
        for (int i = 0; i < c->ntrain; i++)
            tr[i] = &R.train[i].m;
        if ((ret = mmat_build(tr, c->ntrain, &md, NULL, &mtr, err)) < 0)
            goto fail;
        R.nfeatures = mtr.d;
        if (c->ntest) {
            mmat mte = {0};
            ret = mmat_build(te, c->ntest, &md, &mtr, &mte, err);
            mmat_free(&mte);
        }
        for (int mi = 0; ret == 0 && mi < c->nmethods; mi++) {
            const cfg_method *cm = &c->methods[mi];
            if (cm->ndims && cm->dims[cm->ndims - 1] > mtr.d)
                ret = mr_err_set(err, MR_ERANGE, c->path, cm->line,
                                 "[%s] dims: %d exceeds the %d features", cm->id,
                                 cm->dims[cm->ndims - 1], mtr.d);
        }
        mmat_free(&mtr);
        if (ret == 0)
            print_plan(&R);
        goto fail;
    }

    /* Every output goes into a staging folder, moved into place only when
     * the whole run has succeeded: a failure leaves nothing behind. */
    if ((ret = stage_open(R.final_dir, &R.st, err)) < 0) {
        if (ret == MR_EIO) /* a bad output folder is a usage or config error */
            ret = R.o->out_dir ? err_at(err, MR_EUSAGE, "mocaprender", 0, "-o: ")
                               : err_at(err, MR_ECONFIG, c->path, c->out_dir_line, "[output] dir: ");
        goto fail;
    }
    R.out_dir = R.st.dir;
    if (c->write_amc) {
        char *d = path_join(R.out_dir, "amc");
        ret = d ? fio_mkdirs(d, err) : mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        free(d);
        if (ret < 0)
            goto fail;
    }

    if (c->study.enabled) {
        for (int i = 0; i < c->ntrain; i++)
            tr[i] = &R.train[i].m;
        if ((ret = pipeline_study(c, R.o, R.out_dir, tr, c->ntrain, err)) < 0)
            goto fail;
        if (R.o->cancel && *R.o->cancel) {
            ret = mr_err_set(err, MR_EINTR, NULL, 0, "interrupted");
            goto fail;
        }
        ret = stage_commit(&R.st, err);
        goto fail;
    }
    /* Below about 2,000 poses OpenBLAS's second thread costs more than it
     * saves: between the small products it spins in sched_yield, and in the
     * default example that took 0.35 s of CPU from the OpenGL start-up
     * running beside the analysis (perf, 13 % of the run's CPU time, 2 % of
     * it in BLAS kernels). The results do not depend on it. */
    long nposes = 0;
    for (int i = 0; i < c->ntrain; i++)
        nposes += R.train[i].m.nframes;
    int blas_prev = nposes < 2000 ? la_set_blas_threads(1) : 0;
    double t0 = mr_now_s();
    ret = run_analysis(&R, tr, te, err);
    if (blas_prev > 0)
        la_set_blas_threads(blas_prev);
    if (ret < 0)
        goto fail;
    double t_analysis = mr_now_s() - t0;
    if (R.o->progress && R.o->log && R.o->verbosity == 0)
        fprintf(R.o->log, "\r%-78s\r", "");
    print_plan(&R);
    print_summary(&R);

    if (c->write_table && (ret = write_table(&R, err)) < 0)
        goto fail;
    if (c->write_plot && R.nres && (ret = write_plot(&R, err)) < 0)
        goto fail;
    double t1 = mr_now_s();
    if (c->video.enabled && (ret = write_video(&R, err)) < 0)
        goto fail;
    if (R.o->cancel && *R.o->cancel) {
        ret = mr_err_set(err, MR_EINTR, NULL, 0, "interrupted");
        goto fail;
    }
    if ((ret = stage_commit(&R.st, err)) < 0)
        goto fail;
    logf_(&R, 0, "analysis %.2f s, video %.2f s; outputs in %s/\n", t_analysis, mr_now_s() - t1,
          R.final_dir);
fail:
    video_prepare_wait();
    stage_close(&R.st);
    free(tr);
    free(te);
    if (R.show.panel)
        for (int p = 0; p < c->video.npanels; p++)
            free(R.show.panel[p]);
    free(R.show.panel);
    free(R.show.panel_err);
    free(R.show.panel_ang);
    free(R.show.panel_dim);
    free(R.show.orig);
    free(R.res);
    free_set(R.train, R.ntrain);
    free_set(R.test, R.ntest);
    skel_destroy(R.skel);
    return ret;
}
