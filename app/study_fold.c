/* study_fold: the baselines and the methods of one outer fold. See
 * study_fold.h. */
#include "app/study_fold.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/clock.h"
#include "app/baseline.h"

/* ---- baselines ----------------------------------------------------------- */

/* A baseline's row of the held-out motion. */
static int add_baseline(void *ud, int b, int t, const fold_meas *m, double time_s, mr_err *err)
{
    (void)t;
    const study_fold *f = ud;
    study_row r = { .enc = f->enc, .method = -1 - b, .dim = 0, .fold = f->fold,
                    .motion = f->test->name, .frames = f->test->nframes, .m = *m,
                    .time_s = time_s };
    return study_table_add(f->rows, &r, err);
}

int study_fold_baselines(const study_fold *f, mr_err *err)
{
    mmat mtr = {0}, mte = {0};
    int ret = fold_matrices(&f->x, f->train, f->ntrain, &f->test, 1, &mtr, &mte, err);
    if (ret < 0)
        return ret;
    double *pos[1] = { f->test_pos };
    baseline_job j = { .train = &mtr, .test = &mte, .train_motions = f->train,
                       .ntrain = f->ntrain, .motions = &f->test, .pos = pos,
                       .on_meas = add_baseline, .ud = (void *)f };
    ret = baseline_eval(&f->x, &j, err);
    mmat_free(&mtr);
    mmat_free(&mte);
    return ret;
}

/* ---- one method: candidates, inner cross-validation, final fits ------------ */

/* The candidates of a method: fit keys (each needs a fit) times pre-image
 * settings (one fit serves them all). A single entry where nothing is auto. */
typedef struct grid {
    study_fit *fk;
    int nfk;
    fold_pre *pk;
    int npk;
} grid;

static int make_grid(const cfg *c, const cfg_method *cm, grid *g, mr_err *err)
{
    int nf = 1, nk = 1, nr = 1;
    if (cm->type == CFG_KPCA && cm->auto_sigma)
        nf = c->study.nsigma;
    if (cm->type == CFG_ISOMAP && cm->auto_neighbors)
        nf = c->study.nneighbors;
    int nit = cm->type == CFG_GPLVM && cm->auto_iterations ? c->study.niterations : 1;
    if (cm->type == CFG_GPLVM)
        nf = (cm->auto_inducing ? c->study.ninducing : 1) * nit;
    if (cm->auto_k && fold_uses_k(cm))
        nk = c->study.nk;
    if (cm->auto_ridge && fold_uses_ridge(cm))
        nr = c->study.nridge;
    g->fk = calloc((size_t)nf, sizeof *g->fk);
    g->pk = calloc((size_t)nk * nr, sizeof *g->pk);
    if (!g->fk || !g->pk)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    for (int i = 0; i < nf; i++) {
        study_fit *f = &g->fk[i];
        f->sigma = cm->auto_sigma ? 0 : cm->sigma;
        f->sigma_scale = cm->auto_sigma ? c->study.sigma_grid[i] : cm->sigma_scale;
        f->neighbors = cm->type == CFG_ISOMAP && cm->auto_neighbors ? c->study.neighbors_grid[i]
                                                                    : cm->neighbors;
        if (cm->type != CFG_KPCA)
            f->sigma = f->sigma_scale = 0;
        if (cm->type != CFG_ISOMAP)
            f->neighbors = 0;
        if (cm->type == CFG_GPLVM) { /* inducing-major: i = inducing index * nit + iterations index */
            f->inducing = cm->auto_inducing ? c->study.inducing_grid[i / nit] : cm->inducing;
            f->iterations = cm->auto_iterations ? c->study.iterations_grid[i % nit]
                                                : cm->iterations;
        }
    }
    for (int a = 0; a < nk; a++)
        for (int b = 0; b < nr; b++) {
            fold_pre *q = &g->pk[a * nr + b];
            q->k = nk > 1 ? c->study.k_grid[a] : cm->preimage_k;
            q->ridge = nr > 1 ? c->study.ridge_grid[b] : cm->ridge;
        }
    g->nfk = nf;
    g->npk = nk * nr;
    return 0;
}

/* Where one fit's measurements go: out[(pre * nd + di) * nte + motion]. */
typedef struct keep {
    fold_meas *out;
    int nd, nte;
    double sigma_used;  /* kpca: the width the fit used */
} keep;

static int keep_sigma(void *ud, const reducer *rd, double fit_s, mr_err *err)
{
    (void)fit_s;
    (void)err;
    reducer_stats st;
    reducer_get_stats(rd, &st);
    ((keep *)ud)->sigma_used = st.sigma;
    return 0;
}

static int keep_meas(void *ud, fold_recon *r, mr_err *err)
{
    (void)err;
    keep *k = ud;
    k->out[((size_t)r->pre * k->nd + r->di) * k->nte + r->motion] = r->m;
    return 0;
}

/* Fits cm with fit key fk on the motions tr and reconstructs the motions te
 * (joint positions pos) at every (pre-image setting p, dim di) with
 * need[p * ndims + di] set (need NULL: all): out[(p * ndims + di) * nte + t].
 * *sigma_used: the kernel width used (kpca), else 0. A disconnected Isomap
 * graph returns MR_EGRAPH. */
static int eval_fit(const fold_ctx *x, const cfg_method *cm, const study_fit *fk, const grid *g,
                    const unsigned char *need, const mr_motion *const *tr, int ntr,
                    const mr_motion *const *te, int nte, double *const *pos, fold_meas *out,
                    double *sigma_used, mr_err *err)
{
    mmat mtr = {0}, mte = {0};
    int ret = fold_matrices(x, tr, ntr, te, nte, &mtr, &mte, err);
    if (ret < 0)
        return ret;
    keep k = { .out = out, .nd = cm->ndims, .nte = nte };
    fold_job j = { .cm = cm, .desc = fold_method_desc(cm, cm->dims[cm->ndims - 1]),
                   .train = &mtr, .test = &mte, .motions = te, .pos = pos,
                   .pre = g->pk, .npre = g->npk, .need = need,
                   .on_fit = keep_sigma, .on_recon = keep_meas, .ud = &k };
    j.desc.var_fraction = 0;
    j.desc.sigma = fk->sigma;
    j.desc.sigma_scale = fk->sigma_scale;
    j.desc.neighbors = fk->neighbors;
    if (cm->type == CFG_GPLVM) {
        j.desc.inducing = fk->inducing > 0 ? fk->inducing : REDUCER_GPLVM_EXACT;
        j.desc.iterations = fk->iterations;
    }
    ret = fold_eval(x, &j, err);
    if (ret == 0)
        *sigma_used = k.sigma_used;
    mmat_free(&mtr);
    mmat_free(&mte);
    return ret;
}

/* The inner cross-validation's working set: the fold's training motions as
 * scored (every inner_stride-th frame) with their joint positions, and the
 * motions of one inner fold. */
typedef struct inner {
    mr_motion *sub;            /* the training motions as scored */
    double **pos;              /* their joint positions */
    const mr_motion **itr;     /* an inner fold's training motions */
    const mr_motion **ite;     /* its held-out ones (from sub) */
    double **ipos;             /* and their positions */
    fold_meas *out;            /* one fit's measurements */
    unsigned char *bad;        /* per fit key: cannot serve every inner fold */
    double *score;             /* per (fit key, pre-image setting, dim): summed position RMS */
} inner;

static void inner_free(inner *in, int ntr)
{
    for (int i = 0; in->sub && i < ntr; i++)
        motion_free(&in->sub[i]);
    free(in->sub);
    fold_fk_free(in->pos, ntr);
    free(in->itr);
    free(in->ite);
    free(in->ipos);
    free(in->out);
    free(in->bad);
    free(in->score);
}

/* An inner held-out motion is scored on every inner_stride-th frame (it is
 * still learned from at every frame when it trains). The copy keeps the fps
 * label: only the matrix builder reads it. */
static int inner_init(const study_fold *f, const grid *g, int nd, inner *in, mr_err *err)
{
    const cfg *c = f->x.c;
    int ntr = f->ntrain, ret;
    size_t ncand = (size_t)g->nfk * g->npk * nd;
    in->score = calloc(ncand, sizeof *in->score);
    in->bad = calloc((size_t)g->nfk, 1);
    in->itr = calloc((size_t)ntr, sizeof *in->itr);
    in->ite = calloc((size_t)ntr, sizeof *in->ite);
    in->ipos = calloc((size_t)ntr, sizeof *in->ipos);
    in->sub = calloc((size_t)ntr, sizeof *in->sub);
    in->out = malloc(sizeof *in->out * (size_t)g->npk * nd * (size_t)(ntr > 1 ? ntr : 1));
    if (!in->score || !in->bad || !in->itr || !in->ite || !in->ipos || !in->sub || !in->out)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    int stride = c->study.inner_stride > 0 ? c->study.inner_stride : 1;
    for (int i = 0; i < ntr; i++) {
        const mr_motion *m = f->train[i];
        int nf = (m->nframes + stride - 1) / stride, nv = m->skel->ndof;
        if ((ret = motion_alloc(&in->sub[i], m->skel, m->name, nf, m->fps, err)) < 0)
            return ret;
        for (int fr = 0; fr < nf; fr++)
            memcpy(in->sub[i].data + (size_t)fr * nv, m->data + (size_t)fr * stride * nv,
                   sizeof(double) * (size_t)nv);
        in->ite[i] = &in->sub[i];
    }
    if (!(in->pos = fold_fk_all(in->ite, ntr)))
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    return 0;
}

/* Inner fold grp of K: every fit key not yet found bad, fitted on the other
 * groups and scored on this one. */
static int inner_fold(const study_fold *f, const cfg_method *cm, const grid *g, int grp, int K,
                      inner *in, mr_err *err)
{
    int a = 0, b = 0, nd = cm->ndims;
    for (int i = 0; i < f->ntrain; i++) {
        if (i % K == grp) {
            in->ipos[b] = in->pos[i];
            in->ite[b++] = &in->sub[i];
        } else {
            in->itr[a++] = f->train[i];
        }
    }
    for (int fk = 0; fk < g->nfk; fk++) {
        if (in->bad[fk])
            continue;
        double su;
        mr_err e2 = {0};
        int r = eval_fit(&f->x, cm, &g->fk[fk], g, NULL, in->itr, a, in->ite, b, in->ipos,
                         in->out, &su, &e2);
        if (r == MR_EGRAPH) {
            in->bad[fk] = 1; /* this k cannot serve every inner fold */
            continue;
        }
        if (r < 0) {
            *err = e2;
            return r;
        }
        for (int p = 0; p < g->npk; p++)
            for (int di = 0; di < nd; di++)
                for (int t = 0; t < b; t++)
                    in->score[((size_t)fk * g->npk + p) * nd + di] +=
                        in->out[((size_t)p * nd + di) * b + t].pos;
    }
    return 0;
}

/* The inner cross-validation on the fold's training motions only: the best
 * candidate per dim into best_f[di] (fit key) and best_p[di] (pre-image
 * setting). */
static int inner_cv(const study_fold *f, const cfg_method *cm, const grid *g, int *best_f,
                    int *best_p, mr_err *err)
{
    int ntr = f->ntrain, nd = cm->ndims, ret;
    int K = f->x.c->study.inner_folds < ntr ? f->x.c->study.inner_folds : ntr;
    inner in = {0};
    if ((ret = inner_init(f, g, nd, &in, err)) < 0)
        goto fail;
    for (int grp = 0; grp < K; grp++)
        if ((ret = inner_fold(f, cm, g, grp, K, &in, err)) < 0)
            goto fail;
    for (int di = 0; di < nd; di++) {
        double best = INFINITY;
        for (int fk = 0; fk < g->nfk; fk++)
            for (int p = 0; p < g->npk && !in.bad[fk]; p++) {
                double v = in.score[((size_t)fk * g->npk + p) * nd + di];
                if (v < best) {
                    best = v;
                    best_f[di] = fk;
                    best_p[di] = p;
                }
            }
        if (!isfinite(best)) {
            ret = mr_err_set(err, MR_EGRAPH, f->x.c->path, cm->line,
                             "[%s]: no candidate of the grid works on fold %d's inner folds "
                             "(every neighbourhood graph is disconnected): raise "
                             "neighbors_grid", cm->id, f->fold);
            goto fail;
        }
    }
fail:
    inner_free(&in, ntr);
    return ret;
}

/* Final fits on the fold's training set, one per chosen fit key, and the
 * rows of method mi. */
static int final_fits(const study_fold *f, int mi, const grid *g, const int *best_f,
                      const int *best_p, mr_err *err)
{
    const cfg_method *cm = &f->x.c->methods[mi];
    int nd = cm->ndims, ret = 0;
    unsigned char *need = calloc((size_t)g->npk * nd, 1);
    fold_meas *out = malloc(sizeof *out * (size_t)g->npk * nd);
    if (!need || !out) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        goto fail;
    }
    for (int fk = 0; fk < g->nfk; fk++) {
        memset(need, 0, (size_t)g->npk * nd);
        int any = 0;
        for (int di = 0; di < nd; di++)
            if (best_f[di] == fk) {
                need[best_p[di] * nd + di] = 1;
                any = 1;
            }
        if (!any)
            continue;
        double sigma_used = 0;
        double *pl[1] = { f->test_pos };
        if ((ret = eval_fit(&f->x, cm, &g->fk[fk], g, need, f->train, f->ntrain, &f->test, 1, pl,
                            out, &sigma_used, err)) < 0)
            goto fail;
        for (int di = 0; di < nd; di++) {
            if (best_f[di] != fk)
                continue;
            study_row r = { .enc = f->enc, .method = mi, .dim = cm->dims[di], .fold = f->fold,
                            .motion = f->test->name, .frames = f->test->nframes,
                            .m = out[(size_t)best_p[di] * nd + di], .fk = g->fk[fk],
                            .pk = g->pk[best_p[di]], .sigma_used = sigma_used };
            if ((ret = study_table_add(f->rows, &r, err)) < 0)
                goto fail;
        }
    }
fail:
    free(need);
    free(out);
    return ret;
}

int study_fold_method(const study_fold *f, int mi, mr_err *err)
{
    const cfg_method *cm = &f->x.c->methods[mi];
    int nd = cm->ndims, ret = 0;
    grid g = {0};
    double t0 = mr_now_s();
    int *best_f = calloc((size_t)nd, sizeof *best_f);
    int *best_p = calloc((size_t)nd, sizeof *best_p);
    if (!best_f || !best_p) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        goto fail;
    }
    if ((ret = make_grid(f->x.c, cm, &g, err)) < 0)
        goto fail;
    if (g.nfk * g.npk > 1 && (ret = inner_cv(f, cm, &g, best_f, best_p, err)) < 0)
        goto fail;
    if ((ret = final_fits(f, mi, &g, best_f, best_p, err)) < 0)
        goto fail;
    /* the method's time in this fold, on each of its rows */
    double dt = mr_now_s() - t0;
    for (int i = f->rows->n - nd; i < f->rows->n; i++)
        f->rows->rows[i].time_s = dt;
fail:
    free(g.fk);
    free(g.pk);
    free(best_f);
    free(best_p);
    return ret;
}
