/* pipeline_study: the [study] mode. See pipeline_int.h.
 *
 * For every encoding and every outer fold h (motion h held out, the others
 * train): the baselines (mean training pose; nearest training pose in
 * feature space; nearest training pose in joint-position space) and every
 * method section at every one of its dims. A method with `auto` values first
 * runs an inner cross-validation on the fold's training motions only: they
 * are split into inner_folds groups (motion i in group i mod K), and each
 * candidate (fit parameter: sigma multiple or Isomap k; pre-image parameter:
 * neighbours, ridge) is scored by the mean held-out position RMS over the
 * training motions. Every dimension takes its own best candidate. The held-out
 * motion h is never seen before the final fit on the fold's training set.
 *
 * One fit serves every dim and every pre-image parameter (the reducer fits at
 * the method's largest dim and reconstructs smaller ones by truncation), so
 * a search costs one fit per fit parameter per inner fold.
 */
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <cjson/cJSON.h>

#include "analysis/knn.h"
#include "analysis/la.h"
#include "analysis/metrics.h"
#include "analysis/reducer.h"
#include "render/plot.h"
#include "app/cfg.h"
#include "model/mmat.h"
#include "model/motion.h"
#include "core/fileio.h"
#include "app/pipeline_int.h"
#include "model/skel.h"
#include "core/clock.h"
#include "core/path.h"

/* Baseline rows use these negative method indices. */
enum { B_MEAN = -1, B_NN_FEATURE = -2, B_NN_POSITION = -3, NBASE = 3 };

typedef struct fitkey {   /* what needs a fit of its own */
    double sigma;         /* kpca: > 0 a fixed width */
    double sigma_scale;   /* kpca: multiple of the median (when sigma == 0) */
    int neighbors;        /* isomap: k of the graph */
} fitkey;

typedef struct prekey {   /* what one fit serves */
    int k;                /* pre-image neighbours */
    double ridge;         /* pre-image regulariser (0: the method default) */
} prekey;

typedef struct meas {
    double ang, pos, mpjpe; /* degrees, cm, cm */
} meas;

typedef struct srow {     /* one per (encoding, method or baseline, dim, fold) */
    int enc;              /* index into c->study.encodings */
    int method;           /* index into c->methods, or B_* */
    int dim;              /* 0 for baselines */
    int fold;             /* 1-based */
    const char *motion;
    int frames;
    meas m;
    fitkey fk;            /* chosen */
    prekey pk;            /* chosen */
    double sigma_used;    /* kpca: the width actually used (feature units) */
    double time_s;        /* search + final fit + reconstruction of this method in this fold */
} srow;

typedef struct study {
    const cfg *c;
    const pipeline_opts *o;
    int enc;                  /* current encoding index */
    int skip_root;            /* position errors leave out joint 0 */
    int threads;              /* analysis threads per fit (0: the reducer's default) */
    srow *rows;
    int nrows, caprows;
} study;

static int add_row(study *S, const srow *r, mr_err *err)
{
    if (S->nrows == S->caprows) {
        int cap = S->caprows ? 2 * S->caprows : 256;
        srow *p = realloc(S->rows, sizeof *p * (size_t)cap);
        if (!p)
            return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        S->rows = p;
        S->caprows = cap;
    }
    S->rows[S->nrows++] = *r;
    return 0;
}

/* The motion matrix options of this pass: the config's, in its encoding. */
static mmat_desc enc_desc(const study *S)
{
    return pipeline_matrix_desc(S->c, (int)S->c->study.encodings[S->enc]);
}

/* Decodes motion t's rows of Xhat (ld ldx) and measures it against te. */
static int measure(const study *S, const mmat *mte, int t, const double *Xhat, int ldx,
                   const mr_motion *te, const double *pos_o, meas *out, mr_err *err)
{
    mr_motion rec = {0};
    int ret = mmat_decode(mte, t, Xhat + mte->start[t], ldx, NULL, &rec, err);
    if (ret < 0)
        return ret;
    double *pos_r = motion_fk(&rec, te);
    if (!pos_r) {
        motion_free(&rec);
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    }
    metrics_positions_from(pos_o, pos_r, rec.nframes, rec.skel->nbones, S->skip_root, &out->pos,
                           &out->mpjpe);
    out->ang = motion_angle_rms(te, &rec);
    free(pos_r);
    motion_free(&rec);
    return 0;
}

/* The config's method with this fit's chosen sigma and neighbourhood. */
static reducer_desc method_desc(const cfg_method *cm, const fitkey *fk)
{
    reducer_desc d = pipeline_method_desc(cm, cm->dims[cm->ndims - 1]);
    d.var_fraction = 0;
    d.sigma = fk->sigma;
    d.sigma_scale = fk->sigma_scale;
    d.neighbors = fk->neighbors;
    return d;
}

/* Original joint positions of each motion (the caller frees each and the array). */
static double **fk_all(const mr_motion *const *m, int n)
{
    double **p = calloc((size_t)n + 1, sizeof *p);
    if (!p)
        return NULL;
    for (int i = 0; i < n; i++)
        if (!(p[i] = motion_fk(m[i], NULL))) {
            for (int j = 0; j < i; j++)
                free(p[j]);
            free(p);
            return NULL;
        }
    return p;
}

static void free_all(double **p, int n)
{
    for (int i = 0; p && i < n; i++)
        free(p[i]);
    free(p);
}

/* Fits cm with fit key fk on the motions tr and reconstructs the motions te
 * at every (pre-image key p, dim di) with need[p * ndims + di] set (need NULL:
 * all): out[(p * ndims + di) * nte + t]. *sigma_used: the kernel width used
 * (kpca), else 0. A disconnected Isomap graph returns MR_EGRAPH. */
static int eval_fit(const study *S, const cfg_method *cm, const fitkey *fk, const prekey *pk,
                    int npk, const unsigned char *need, const mr_motion *const *tr, int ntr,
                    const mr_motion *const *te, int nte, double *const *pos_o, meas *out,
                    double *sigma_used, mr_err *err)
{
    int ret = 0, nd = cm->ndims;
    mmat mtr = {0}, mte = {0};
    mmat_desc md = enc_desc(S);
    reducer *rd = NULL;
    double *Y = NULL, *Xh = NULL;
    if ((ret = mmat_build(tr, ntr, &md, NULL, &mtr, err)) < 0 ||
        (ret = mmat_build(te, nte, &md, &mtr, &mte, err)) < 0)
        goto fail;
    int rmax = cm->dims[nd - 1];
    if (rmax > mtr.d || rmax >= mtr.n) {
        ret = mr_err_set(err, MR_ERANGE, S->c->path, cm->line,
                         "[%s] dims: %d exceeds the %d features / %d training poses", cm->id,
                         rmax, mtr.d, mtr.n);
        goto fail;
    }
    reducer_desc d = method_desc(cm, fk);
    d.threads = S->threads;
    if ((ret = reducer_fit(&d, mtr.X, mtr.n, mtr.n, mtr.d, &rd, err)) < 0)
        goto fail;
    reducer_stats st;
    reducer_get_stats(rd, &st);
    *sigma_used = st.sigma;
    int rank = reducer_rank(rd);
    Y = malloc(sizeof *Y * (size_t)mte.n * (size_t)rank);
    Xh = malloc(sizeof *Xh * (size_t)mte.n * (size_t)mtr.d);
    if (!Y || !Xh) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        goto fail;
    }
    if ((ret = reducer_project(rd, mte.X, mte.n, mte.n, Y, mte.n, err)) < 0)
        goto fail;
    for (int p = 0; p < npk; p++)
        for (int di = 0; di < nd; di++) {
            if (need && !need[p * nd + di])
                continue;
            int dim = cm->dims[di];
            if (dim > rank) {
                ret = mr_err_set(err, MR_ERANGE, S->c->path, cm->line,
                                 "[%s] dims: %d, but the fit found only %d components", cm->id,
                                 dim, rank);
                goto fail;
            }
            if ((ret = reducer_reconstruct_pre(rd, pk[p].k, pk[p].ridge, dim, Y, mte.n, mte.n,
                                               Xh, mte.n, err)) < 0)
                goto fail;
            for (int t = 0; t < nte; t++)
                if ((ret = measure(S, &mte, t, Xh, mte.n, te[t], pos_o[t],
                                   &out[((size_t)p * nd + di) * nte + t], err)) < 0)
                    goto fail;
        }
fail:
    reducer_destroy(rd);
    free(Y);
    free(Xh);
    mmat_free(&mtr);
    mmat_free(&mte);
    return ret;
}

static int uses_k(const cfg_method *cm)
{
    return cm->type != CFG_PCA && !cm->kernel_linear && cm->preimage != CFG_PRE_LEARNED;
}

static int uses_ridge(const cfg_method *cm)
{
    return cm->type != CFG_PCA && !cm->kernel_linear &&
           (cm->preimage == CFG_PRE_LEARNED || cm->preimage == CFG_PRE_BARYCENTRIC);
}

/* The candidate grids of method cm (a single entry where nothing is auto). */
static int grids(const cfg *c, const cfg_method *cm, fitkey **fks, int *nfk, prekey **pks,
                 int *npk, mr_err *err)
{
    int nf = 1, nk = 1, nr = 1;
    if (cm->type == CFG_KPCA && cm->auto_sigma)
        nf = c->study.nsigma;
    if (cm->type == CFG_ISOMAP && cm->auto_neighbors)
        nf = c->study.nneighbors;
    if (cm->auto_k && uses_k(cm))
        nk = c->study.nk;
    if (cm->auto_ridge && uses_ridge(cm))
        nr = c->study.nridge;
    *fks = calloc((size_t)nf, sizeof **fks);
    *pks = calloc((size_t)nk * nr, sizeof **pks);
    if (!*fks || !*pks)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    for (int i = 0; i < nf; i++) {
        fitkey *f = &(*fks)[i];
        f->sigma = cm->auto_sigma ? 0 : cm->sigma;
        f->sigma_scale = cm->auto_sigma ? c->study.sigma_grid[i] : cm->sigma_scale;
        f->neighbors = cm->type == CFG_ISOMAP && cm->auto_neighbors ? c->study.neighbors_grid[i]
                                                                    : cm->neighbors;
        if (cm->type != CFG_KPCA)
            f->sigma = f->sigma_scale = 0;
        if (cm->type != CFG_ISOMAP)
            f->neighbors = 0;
    }
    for (int a = 0; a < nk; a++)
        for (int b = 0; b < nr; b++) {
            prekey *q = &(*pks)[a * nr + b];
            q->k = nk > 1 ? c->study.k_grid[a] : cm->preimage_k;
            q->ridge = nr > 1 ? c->study.ridge_grid[b] : cm->ridge;
        }
    *nfk = nf;
    *npk = nk * nr;
    return 0;
}

/* One outer fold of method cm: the inner search when a grid has more than
 * one candidate, then the final fit(s) on tr and the measurements of the
 * held-out motion te, one row per dim. */
static int run_method(study *S, int mi, int fold, const mr_motion *const *tr, int ntr,
                      const mr_motion *te, double *pos_te, mr_err *err)
{
    const cfg *c = S->c;
    const cfg_method *cm = &c->methods[mi];
    int nd = cm->ndims, ret = 0, nfk = 0, npk = 0;
    fitkey *fks = NULL;
    prekey *pks = NULL;
    double *score = NULL;
    meas *out = NULL;
    unsigned char *need = NULL, *bad = NULL;
    const mr_motion **itr = NULL, **ite = NULL;
    mr_motion *sub = NULL; /* the training motions as scored by the inner CV */
    double **ipos = NULL;
    int *best_f = NULL, *best_p = NULL;
    double t0 = mr_now_s(), sigma_used = 0;
    if ((ret = grids(c, cm, &fks, &nfk, &pks, &npk, err)) < 0)
        goto fail;
    size_t ncand = (size_t)nfk * npk * nd;
    best_f = calloc((size_t)nd, sizeof *best_f);
    best_p = calloc((size_t)nd, sizeof *best_p);
    need = calloc((size_t)npk * nd, 1);
    out = malloc(sizeof *out * (size_t)npk * nd * (size_t)(ntr > 1 ? ntr : 1));
    if (!best_f || !best_p || !need || !out) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        goto fail;
    }
    if (nfk * npk > 1) {
        /* Inner cross-validation on the fold's training motions only. */
        int K = c->study.inner_folds < ntr ? c->study.inner_folds : ntr;
        score = calloc(ncand, sizeof *score);
        bad = calloc((size_t)nfk, 1);
        itr = calloc((size_t)ntr, sizeof *itr);
        ite = calloc((size_t)ntr, sizeof *ite);
        sub = calloc((size_t)ntr, sizeof *sub);
        if (!score || !bad || !itr || !ite || !sub) {
            ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
            goto fail;
        }
        /* An inner held-out motion is scored on every inner_stride-th frame
         * (it is still learned from at every frame when it trains). The copy
         * keeps the fps label: only the matrix builder reads it. */
        int stride = c->study.inner_stride > 0 ? c->study.inner_stride : 1;
        for (int i = 0; i < ntr; i++) {
            const mr_motion *m = tr[i];
            int nf = (m->nframes + stride - 1) / stride, nv = m->skel->ndof;
            if ((ret = motion_alloc(&sub[i], m->skel, m->name, nf, m->fps, err)) < 0)
                goto fail;
            for (int f = 0; f < nf; f++)
                memcpy(sub[i].data + (size_t)f * nv, m->data + (size_t)f * stride * nv,
                       sizeof(double) * (size_t)nv);
            ite[i] = &sub[i];
        }
        if (!(ipos = fk_all(ite, ntr))) {
            ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
            goto fail;
        }
        for (int g = 0; g < K; g++) {
            int a = 0, b = 0;
            double *gpos[64], **gp = gpos;
            double **heap = NULL;
            if (ntr > 64 && !(heap = malloc(sizeof *heap * (size_t)ntr))) {
                ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
                goto fail;
            }
            if (heap)
                gp = heap;
            for (int i = 0; i < ntr; i++) {
                if (i % K == g) {
                    gp[b] = ipos[i];
                    ite[b++] = &sub[i];
                } else {
                    itr[a++] = tr[i];
                }
            }
            for (int f = 0; f < nfk && ret == 0; f++) {
                if (bad[f])
                    continue;
                double su;
                mr_err e2 = {0};
                int r = eval_fit(S, cm, &fks[f], pks, npk, NULL, itr, a, ite, b, gp, out, &su,
                                 &e2);
                if (r == MR_EGRAPH) {
                    bad[f] = 1; /* this k cannot serve every inner fold */
                    continue;
                }
                if (r < 0) {
                    *err = e2;
                    ret = r;
                    break;
                }
                for (int p = 0; p < npk; p++)
                    for (int di = 0; di < nd; di++)
                        for (int t = 0; t < b; t++)
                            score[((size_t)f * npk + p) * nd + di] +=
                                out[((size_t)p * nd + di) * b + t].pos;
            }
            free(heap);
            if (ret < 0)
                goto fail;
        }
        for (int di = 0; di < nd; di++) {
            double best = INFINITY;
            for (int f = 0; f < nfk; f++)
                for (int p = 0; p < npk && !bad[f]; p++) {
                    double v = score[((size_t)f * npk + p) * nd + di];
                    if (v < best) {
                        best = v;
                        best_f[di] = f;
                        best_p[di] = p;
                    }
                }
            if (!isfinite(best)) {
                ret = mr_err_set(err, MR_EGRAPH, c->path, cm->line,
                                 "[%s]: no candidate of the grid works on fold %d's inner folds "
                                 "(every neighbourhood graph is disconnected): raise "
                                 "neighbors_grid", cm->id, fold);
                goto fail;
            }
        }
    }
    /* Final fits on the fold's training set, one per chosen fit key. */
    for (int f = 0; f < nfk; f++) {
        memset(need, 0, (size_t)npk * nd);
        int any = 0;
        for (int di = 0; di < nd; di++)
            if (best_f[di] == f) {
                need[best_p[di] * nd + di] = 1;
                any = 1;
            }
        if (!any)
            continue;
        const mr_motion *tel[1] = { te };
        double *pl[1] = { pos_te };
        if ((ret = eval_fit(S, cm, &fks[f], pks, npk, need, tr, ntr, tel, 1, pl, out,
                            &sigma_used, err)) < 0)
            goto fail;
        for (int di = 0; di < nd; di++) {
            if (best_f[di] != f)
                continue;
            srow r = { .enc = S->enc, .method = mi, .dim = cm->dims[di], .fold = fold,
                       .motion = te->name, .frames = te->nframes,
                       .m = out[(size_t)best_p[di] * nd + di], .fk = fks[f],
                       .pk = pks[best_p[di]], .sigma_used = sigma_used };
            if ((ret = add_row(S, &r, err)) < 0)
                goto fail;
        }
    }
    /* the method's time in this fold, on each of its rows */
    double dt = mr_now_s() - t0;
    for (int i = S->nrows - nd; i < S->nrows; i++)
        S->rows[i].time_s = dt;
fail:
    free(fks);
    free(pks);
    free(score);
    free(out);
    free(need);
    free(bad);
    free(itr);
    free(ite);
    for (int i = 0; sub && i < ntr; i++)
        motion_free(&sub[i]);
    free(sub);
    free_all(ipos, ntr);
    free(best_f);
    free(best_p);
    return ret;
}

/* FK of every frame of m with the carried root DOFs (TX, TZ, and TY when
 * carried) set to 0: positions that differ from the placed ones by one
 * translation per frame, the same for any pose given that frame's path. */
static double *fk_unplaced(const mr_motion *m, const mmat *ref)
{
    const mr_skel *s = m->skel;
    double *pos = malloc(sizeof(double) * 3 * (size_t)s->nbones * (size_t)m->nframes);
    double *frame = malloc(sizeof(double) * (size_t)s->ndof);
    if (!pos || !frame) {
        free(pos);
        free(frame);
        return NULL;
    }
    for (int f = 0; f < m->nframes; f++) {
        memcpy(frame, m->data + (size_t)f * s->ndof, sizeof(double) * (size_t)s->ndof);
        for (int cc = 0; cc < ref->ncarry; cc++)
            frame[ref->carry_dof[cc]] = 0;
        skel_fk(s, frame, pos + (size_t)f * 3 * s->nbones);
    }
    free(frame);
    return pos;
}

/* The three baselines of one fold. */
static int run_baselines(study *S, int fold, const mr_motion *const *tr, int ntr,
                         const mr_motion *te, const double *pos_te, mr_err *err)
{
    int ret = 0;
    mmat mtr = {0}, mte = {0};
    mmat_desc md = enc_desc(S);
    double *Xh = NULL, *Ptr = NULL, *Pte = NULL;
    int *idx = NULL;
    if ((ret = mmat_build(tr, ntr, &md, NULL, &mtr, err)) < 0 ||
        (ret = mmat_build(&te, 1, &md, &mtr, &mte, err)) < 0)
        goto fail;
    int n = mtr.n, d = mtr.d, m = mte.n;
    int nj = te->skel->nbones, j0 = S->skip_root ? 1 : 0, pd = 3 * (nj - j0);
    Xh = malloc(sizeof *Xh * (size_t)m * d);
    idx = malloc(sizeof *idx * (size_t)m);
    Ptr = malloc(sizeof *Ptr * (size_t)n * pd);
    Pte = malloc(sizeof *Pte * (size_t)m * pd);
    if (!Xh || !idx || !Ptr || !Pte) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        goto fail;
    }
    for (int b = 0; b < NBASE; b++) {
        double t0 = mr_now_s();
        if (b == 0) { /* the mean training pose (in feature space) */
            for (int j = 0; j < d; j++) {
                double s = 0;
                for (int i = 0; i < n; i++)
                    s += mtr.X[i + (size_t)j * n];
                for (int q = 0; q < m; q++)
                    Xh[q + (size_t)j * m] = s / n;
            }
        } else {
            if (b == 1) {
                if ((ret = knn_query(mtr.X, n, n, d, mte.X, m, m, 1, idx, NULL, err)) < 0)
                    goto fail;
            } else {
                /* joint positions (root path removed), one row per pose */
                int row = 0;
                for (int k = 0; k <= ntr; k++) {
                    const mr_motion *mm = k < ntr ? tr[k] : te;
                    double *P = fk_unplaced(mm, &mtr);
                    if (!P) {
                        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
                        goto fail;
                    }
                    double *dst = k < ntr ? Ptr : Pte;
                    int ld = k < ntr ? n : m, r0 = k < ntr ? row : 0;
                    for (int f = 0; f < mm->nframes; f++)
                        for (int c = 0; c < pd; c++)
                            dst[r0 + f + (size_t)c * ld] = P[(size_t)f * 3 * nj + 3 * j0 + c];
                    if (k < ntr)
                        row += mm->nframes;
                    free(P);
                }
                if ((ret = knn_query(Ptr, n, n, pd, Pte, m, m, 1, idx, NULL, err)) < 0)
                    goto fail;
            }
            for (int j = 0; j < d; j++)
                for (int q = 0; q < m; q++)
                    Xh[q + (size_t)j * m] = mtr.X[idx[q] + (size_t)j * n];
        }
        srow r = { .enc = S->enc, .method = -1 - b, .dim = 0, .fold = fold, .motion = te->name,
                   .frames = te->nframes };
        if ((ret = measure(S, &mte, 0, Xh, m, te, pos_te, &r.m, err)) < 0)
            goto fail;
        r.time_s = mr_now_s() - t0;
        if ((ret = add_row(S, &r, err)) < 0)
            goto fail;
    }
fail:
    mmat_free(&mtr);
    mmat_free(&mte);
    free(Xh);
    free(idx);
    free(Ptr);
    free(Pte);
    return ret;
}

/* ---- labels and outputs -------------------------------------------------- */

static const char *enc_name(cfg_encoding e)
{
    return e == CFG_ENC_SINCOS ? "sincos" : "euler";
}

static const char *row_id(const cfg *c, int method)
{
    static const char *const base[NBASE] = { "mean_pose", "nn_feature", "nn_position" };
    return method < 0 ? base[-1 - method] : c->methods[method].id;
}

/* The row label with its parameters: "kernel PCA (sigma auto x median,
 * kwok_tsang, k auto)". */
static void row_label(const cfg *c, int method, char *buf, size_t cap)
{
    static const char *const base[NBASE] = { "mean training pose",
                                             "nearest training pose (features)",
                                             "nearest training pose (joint positions)" };
    if (method < 0) {
        snprintf(buf, cap, "%s", base[-1 - method]);
        return;
    }
    const cfg_method *m = &c->methods[method];
    size_t o = 0;
#define ADD(...) (o += (size_t)snprintf(buf + o, o < cap ? cap - o : 0, __VA_ARGS__))
    if (m->type == CFG_PCA) {
        ADD("PCA%s", m->uncentered ? " (uncentred)" : "");
        return;
    }
    if (m->type == CFG_KPCA) {
        if (m->kernel_linear) {
            ADD("kernel PCA (linear)");
            return;
        }
        if (m->auto_sigma)
            ADD("kernel PCA (sigma auto");
        else if (m->sigma > 0)
            ADD("kernel PCA (sigma %g", m->sigma);
        else
            ADD("kernel PCA (sigma %g x median", m->sigma_scale);
    } else {
        if (m->auto_neighbors)
            ADD("Isomap (k auto");
        else
            ADD("Isomap (k %d", m->neighbors);
    }
    ADD(", %s", cfg_preimage_name(m->preimage));
    if (uses_k(m)) {
        if (m->auto_k)
            ADD(" k auto");
        else
            ADD(" k %d", m->preimage_k);
    }
    if (uses_ridge(m)) {
        if (m->auto_ridge)
            ADD(" ridge auto");
        else if (m->ridge > 0)
            ADD(" ridge %g", m->ridge);
    }
    ADD(")");
#undef ADD
}

/* The values chosen over the folds of one summary cell, as text:
 * "sigma 1x median (7), 1.5x (4); k 10 (11)". Empty when nothing is auto. */
static void chosen_text(const cfg *c, const srow *const *rs, int n, char *buf, size_t cap)
{
    buf[0] = 0;
    if (n < 1 || rs[0]->method < 0)
        return;
    const cfg_method *m = &c->methods[rs[0]->method];
    size_t o = 0;
    for (int what = 0; what < 3; what++) {
        int on = what == 0 ? (m->type == CFG_KPCA && m->auto_sigma) ||
                             (m->type == CFG_ISOMAP && m->auto_neighbors)
               : what == 1 ? m->auto_k && uses_k(m) : m->auto_ridge && uses_ridge(m);
        if (!on)
            continue;
        const char *name = what == 0 ? (m->type == CFG_KPCA ? "sigma" : "k")
                         : what == 1 ? "preimage_k" : "ridge";
        o += (size_t)snprintf(buf + o, o < cap ? cap - o : 0, "%s%s", o ? "; " : "", name);
        double seen[64];
        int nseen = 0;
        for (int i = 0; i < n && nseen < 64; i++) {
            double v = what == 0 ? (m->type == CFG_KPCA ? rs[i]->fk.sigma_scale
                                                        : rs[i]->fk.neighbors)
                     : what == 1 ? rs[i]->pk.k : rs[i]->pk.ridge;
            int dup = 0;
            for (int j = 0; j < nseen; j++)
                dup |= seen[j] == v;
            if (dup)
                continue;
            seen[nseen++] = v;
            int cnt = 0;
            for (int j = 0; j < n; j++) {
                double w = what == 0 ? (m->type == CFG_KPCA ? rs[j]->fk.sigma_scale
                                                            : rs[j]->fk.neighbors)
                         : what == 1 ? rs[j]->pk.k : rs[j]->pk.ridge;
                cnt += w == v;
            }
            o += (size_t)snprintf(buf + o, o < cap ? cap - o : 0, " %g%s (%d)", v,
                                  what == 0 && m->type == CFG_KPCA ? "x median" : "", cnt);
        }
    }
}

typedef struct cell {       /* one summary row */
    int enc, method, dim;
    int n;                  /* folds */
    double pos_mean, pos_std, ang_mean, ang_std, mpjpe_mean, time_s;
    char chosen[256];
} cell;

static double sd(const double *v, int n, double mean)
{
    if (n < 2)
        return 0;
    double s = 0;
    for (int i = 0; i < n; i++)
        s += (v[i] - mean) * (v[i] - mean);
    return sqrt(s / (n - 1));
}

static int row_cmp(const void *pa, const void *pb)
{
    const srow *a = pa, *b = pb;
    int ka = a->method < 0 ? -1 - a->method : NBASE + a->method;
    int kb = b->method < 0 ? -1 - b->method : NBASE + b->method;
    if (a->enc != b->enc)
        return a->enc - b->enc;
    if (ka != kb)
        return ka - kb;
    if (a->dim != b->dim)
        return a->dim - b->dim;
    return a->fold - b->fold;
}

/* Summary cells in row order of first appearance (encoding, baselines,
 * methods in file order, dims ascending). */
static int summarise(const study *S, cell **out, int *nout, mr_err *err)
{
    cell *cs = calloc((size_t)S->nrows + 1, sizeof *cs);
    const srow **sel = malloc(sizeof *sel * ((size_t)S->nrows + 1));
    double *pv = malloc(sizeof *pv * ((size_t)S->nrows + 1));
    double *av = malloc(sizeof *av * ((size_t)S->nrows + 1));
    if (!cs || !sel || !pv || !av) {
        free(cs);
        free(sel);
        free(pv);
        free(av);
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    }
    int nc = 0;
    for (int i = 0; i < S->nrows; i++) {
        const srow *r = &S->rows[i];
        int j;
        for (j = 0; j < nc; j++)
            if (cs[j].enc == r->enc && cs[j].method == r->method && cs[j].dim == r->dim)
                break;
        if (j < nc)
            continue;
        cell *c = &cs[nc++];
        c->enc = r->enc;
        c->method = r->method;
        c->dim = r->dim;
        double sp = 0, sa = 0, sm = 0, st = 0;
        for (int q = i; q < S->nrows; q++) {
            const srow *x = &S->rows[q];
            if (x->enc != r->enc || x->method != r->method || x->dim != r->dim)
                continue;
            sel[c->n] = x;
            pv[c->n] = x->m.pos;
            av[c->n] = x->m.ang;
            sp += x->m.pos;
            sa += x->m.ang;
            sm += x->m.mpjpe;
            st += x->time_s;
            c->n++;
        }
        c->pos_mean = sp / c->n;
        c->ang_mean = sa / c->n;
        c->mpjpe_mean = sm / c->n;
        c->pos_std = sd(pv, c->n, c->pos_mean);
        c->ang_std = sd(av, c->n, c->ang_mean);
        c->time_s = st;
        chosen_text(S->c, sel, c->n, c->chosen, sizeof c->chosen);
    }
    free(sel);
    free(pv);
    free(av);
    *out = cs;
    *nout = nc;
    return 0;
}

/* A growing text buffer. */
typedef struct sbuf {
    char *s;
    size_t len, cap;
    int oom;
} sbuf;

static void sb_printf(sbuf *b, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
static void sb_printf(sbuf *b, const char *fmt, ...)
{
    if (b->oom)
        return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int k = vsnprintf(b->s ? b->s + b->len : NULL, b->s ? b->cap - b->len : 0, fmt, ap);
        va_end(ap);
        if (k < 0) {
            b->oom = 1;
            return;
        }
        if (b->s && b->len + (size_t)k < b->cap) {
            b->len += (size_t)k;
            return;
        }
        size_t nc = b->cap ? 2 * b->cap : 4096;
        while (nc <= b->len + (size_t)k)
            nc *= 2;
        char *q = realloc(b->s, nc);
        if (!q) {
            b->oom = 1;
            return;
        }
        b->s = q;
        b->cap = nc;
    }
}

static int write_file(const char *dir, const char *name, sbuf *b, mr_err *err)
{
    if (b->oom)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    char *path = path_join(dir, name);
    if (!path)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    int ret = fio_write_atomic(path, b->s ? b->s : "", b->len, err);
    free(path);
    return ret;
}

/* CSV field: quoted (labels hold commas). */
static void csv_str(sbuf *b, const char *s)
{
    sb_printf(b, "\"");
    for (; *s; s++)
        sb_printf(b, *s == '"' ? "\"\"" : "%c", *s);
    sb_printf(b, "\"");
}

static int write_tables(const study *S, const cell *cs, int nc, double total_s,
                        const char *dir, mr_err *err)
{
    const cfg *c = S->c;
    sbuf a = {0}, f = {0};
    char label[256];
    int ret = 0;
    sb_printf(&a, "encoding,method,label,dim,folds,pos_rms_mean_cm,pos_rms_std_cm,"
                  "angle_rms_mean_deg,angle_rms_std_deg,mpjpe_mean_cm,time_s,chosen\n");
    for (int i = 0; i < nc; i++) {
        const cell *x = &cs[i];
        row_label(c, x->method, label, sizeof label);
        sb_printf(&a, "%s,%s,", enc_name(c->study.encodings[x->enc]), row_id(c, x->method));
        csv_str(&a, label);
        sb_printf(&a, ",%d,%d,%.6f,%.6f,%.6f,%.6f,%.6f,%.3f,", x->dim, x->n, x->pos_mean,
                  x->pos_std, x->ang_mean, x->ang_std, x->mpjpe_mean, x->time_s);
        csv_str(&a, x->chosen);
        sb_printf(&a, "\n");
    }
    sb_printf(&f, "encoding,method,label,dim,fold,motion,frames,angle_rms_deg,pos_rms_cm,"
                  "mpjpe_cm,sigma,sigma_scale,neighbors,preimage_k,ridge,time_s\n");
    cJSON *root = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "config", c->path);
    cJSON_AddNumberToObject(root, "fps", c->fps);
    cJSON_AddNumberToObject(root, "folds", c->ntrain);
    cJSON_AddNumberToObject(root, "inner_folds", c->study.inner_folds);
    cJSON_AddBoolToObject(root, "root_joint", c->study.root_joint);
    cJSON_AddBoolToObject(root, "root_y_feature", c->root_y);
    cJSON_AddNumberToObject(root, "time_s", total_s);
    cJSON *sum = cJSON_AddArrayToObject(root, "summary");
    cJSON *rows = cJSON_AddArrayToObject(root, "folds_rows");
    for (int i = 0; i < nc; i++) {
        const cell *x = &cs[i];
        row_label(c, x->method, label, sizeof label);
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "encoding", enc_name(c->study.encodings[x->enc]));
        cJSON_AddStringToObject(o, "method", row_id(c, x->method));
        cJSON_AddStringToObject(o, "label", label);
        cJSON_AddNumberToObject(o, "dim", x->dim);
        cJSON_AddNumberToObject(o, "folds", x->n);
        cJSON_AddNumberToObject(o, "pos_rms_mean_cm", x->pos_mean);
        cJSON_AddNumberToObject(o, "pos_rms_std_cm", x->pos_std);
        cJSON_AddNumberToObject(o, "angle_rms_mean_deg", x->ang_mean);
        cJSON_AddNumberToObject(o, "angle_rms_std_deg", x->ang_std);
        cJSON_AddNumberToObject(o, "mpjpe_mean_cm", x->mpjpe_mean);
        cJSON_AddNumberToObject(o, "time_s", x->time_s);
        cJSON_AddStringToObject(o, "chosen", x->chosen);
        cJSON_AddItemToArray(sum, o);
    }
    for (int i = 0; i < S->nrows; i++) {
        const srow *r = &S->rows[i];
        const cfg_method *m = r->method >= 0 ? &c->methods[r->method] : NULL;
        row_label(c, r->method, label, sizeof label);
        int kp = m && m->type == CFG_KPCA && !m->kernel_linear;
        int iso = m && m->type == CFG_ISOMAP;
        sb_printf(&f, "%s,%s,", enc_name(c->study.encodings[r->enc]), row_id(c, r->method));
        csv_str(&f, label);
        sb_printf(&f, ",%d,%d,%s,%d,%.6f,%.6f,%.6f,", r->dim, r->fold, r->motion, r->frames,
                  r->m.ang, r->m.pos, r->m.mpjpe);
        if (kp)
            sb_printf(&f, "%.6g,%.6g,", r->sigma_used, r->fk.sigma > 0 ? 0 : r->fk.sigma_scale);
        else
            sb_printf(&f, ",,");
        if (iso)
            sb_printf(&f, "%d,", r->fk.neighbors);
        else
            sb_printf(&f, ",");
        if (m && uses_k(m))
            sb_printf(&f, "%d,", r->pk.k);
        else
            sb_printf(&f, ",");
        if (m && uses_ridge(m))
            sb_printf(&f, "%.6g,", r->pk.ridge);
        else
            sb_printf(&f, ",");
        sb_printf(&f, "%.4f\n", r->time_s);
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "encoding", enc_name(c->study.encodings[r->enc]));
        cJSON_AddStringToObject(o, "method", row_id(c, r->method));
        cJSON_AddNumberToObject(o, "dim", r->dim);
        cJSON_AddNumberToObject(o, "fold", r->fold);
        cJSON_AddStringToObject(o, "motion", r->motion);
        cJSON_AddNumberToObject(o, "frames", r->frames);
        cJSON_AddNumberToObject(o, "angle_rms_deg", r->m.ang);
        cJSON_AddNumberToObject(o, "pos_rms_cm", r->m.pos);
        cJSON_AddNumberToObject(o, "mpjpe_cm", r->m.mpjpe);
        if (kp) {
            cJSON_AddNumberToObject(o, "sigma", r->sigma_used);
            if (!(r->fk.sigma > 0))
                cJSON_AddNumberToObject(o, "sigma_scale", r->fk.sigma_scale);
        }
        if (iso)
            cJSON_AddNumberToObject(o, "neighbors", r->fk.neighbors);
        if (m && uses_k(m))
            cJSON_AddNumberToObject(o, "preimage_k", r->pk.k);
        if (m && uses_ridge(m))
            cJSON_AddNumberToObject(o, "ridge", r->pk.ridge);
        cJSON_AddNumberToObject(o, "time_s", r->time_s);
        cJSON_AddItemToArray(rows, o);
    }
    char *js = cJSON_Print(root);
    sbuf j = {0};
    if (!js)
        j.oom = 1;
    else
        sb_printf(&j, "%s\n", js);
    free(js);
    cJSON_Delete(root);
    if ((ret = write_file(dir, "study.csv", &a,
                          err)) < 0 ||
        (ret = write_file(dir, "study_folds.csv",
                          &f, err)) < 0 ||
        (ret = write_file(dir, "study.json", &j,
                          err)) < 0)
        goto fail;
fail:
    free(a.s);
    free(f.s);
    free(j.s);
    return ret;
}

/* study_<encoding>.png: mean position RMS against dim with +-1 std bars,
 * one line per method; baselines as flat lines over the dims range. */
static int write_plots(const study *S, const cell *cs, int nc, const char *dir, mr_err *err)
{
    const cfg *c = S->c;
    int ret = 0;
    int ns = NBASE + c->nmethods;
    plot_series *s = calloc((size_t)ns, sizeof *s);
    double *buf = calloc((size_t)ns * 3 * ((size_t)nc + 2), sizeof *buf);
    char (*names)[96] = calloc((size_t)ns, sizeof *names);
    if (!s || !buf || !names) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        goto fail;
    }
    int dlo = 1 << 30, dhi = 0;
    for (int i = 0; i < nc; i++)
        if (cs[i].dim > 0) {
            dlo = cs[i].dim < dlo ? cs[i].dim : dlo;
            dhi = cs[i].dim > dhi ? cs[i].dim : dhi;
        }
    for (int e = 0; e < c->study.nencodings && ret == 0; e++) {
        int used = 0, k = 0;
        for (int q = 0; q < ns; q++) {
            int method = q < NBASE ? -1 - q : q - NBASE;
            plot_series *ps = &s[k];
            memset(ps, 0, sizeof *ps);
            double *x = buf + used, *y = x + nc + 2, *ye = y + nc + 2;
            for (int i = 0; i < nc; i++) {
                if (cs[i].enc != e || cs[i].method != method)
                    continue;
                if (method < 0) { /* a flat line over the dims */
                    x[0] = dlo;
                    x[1] = dhi;
                    y[0] = y[1] = cs[i].pos_mean;
                    ye[0] = ye[1] = 0;
                    ps->n = 2;
                } else {
                    x[ps->n] = cs[i].dim;
                    y[ps->n] = cs[i].pos_mean;
                    ye[ps->n] = cs[i].pos_std;
                    ps->n++;
                }
            }
            if (!ps->n)
                continue;
            used += 3 * (nc + 2);
            snprintf(names[k], sizeof names[k], "%s", row_id(c, method));
            ps->name = names[k];
            ps->x = x;
            ps->y = y;
            ps->yerr = method < 0 ? NULL : ye;
            k++;
        }
        if (!k || dhi == 0)
            continue;
        char name[64], title[160];
        snprintf(name, sizeof name, "study_%s.png", enc_name(c->study.encodings[e]));
        snprintf(title, sizeof title, "Leave-one-motion-out, %d folds (%s): mean \u00b1 std",
                 c->ntrain, enc_name(c->study.encodings[e]));
        char *path = path_join(dir, name);
        if (!path) {
            ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
            goto fail;
        }
        ret = plot_png(&(plot_desc){ .path = path, .title = title,
                                     .xlabel = "dimension r (components)",
                                     .ylabel = "joint position RMS error (cm)",
                                     .series = s, .nseries = k, .width = 1000, .height = 640 },
                       err);
        free(path);
    }
fail:
    free(s);
    free(buf);
    free(names);
    return ret;
}

static void print_summary(const study *S, const cell *cs, int nc, double total_s)
{
    FILE *L = S->o ? S->o->log : NULL;
    if (!L || (S->o && S->o->verbosity < 0))
        return;
    const cfg *c = S->c;
    char label[256];
    fprintf(L, "%s: study, %d folds (leave one motion out), %d inner folds\n", c->path,
            c->ntrain, c->study.inner_folds);
    fprintf(L, "%-7s %-52s %4s  %16s  %16s  %s\n", "enc", "method", "r", "position (cm)",
            "angle (deg)", "chosen");
    for (int i = 0; i < nc; i++) {
        const cell *x = &cs[i];
        row_label(c, x->method, label, sizeof label);
        char r[16] = "-";
        if (x->dim)
            snprintf(r, sizeof r, "%d", x->dim);
        fprintf(L, "%-7s %-52s %4s  %7.3f +- %5.3f  %7.3f +- %5.3f  %s\n",
                enc_name(c->study.encodings[x->enc]), label, r, x->pos_mean, x->pos_std,
                x->ang_mean, x->ang_std, x->chosen);
    }
    fprintf(L, "study %.2f s\n", total_s);
}

/* One task: one (encoding, fold); its rows are kept apart so the merged
 * table does not depend on which thread ran what. */
typedef struct task {
    int enc, h;
    study S;             /* rows of this task */
    int ret;
    mr_err err;
} task;

typedef struct pool {
    const cfg *c;
    const pipeline_opts *o;
    const mr_motion *const *motions;
    double *const *pos;
    int n;
    task *tasks;
    int ntasks;
    atomic_int next;
    atomic_int failed;
    pthread_mutex_t log_mu;
} pool;

static int run_task(pool *P, task *T)
{
    const cfg *c = P->c;
    int n = P->n, ntr = 0, ret = 0;
    const mr_motion **tr = calloc((size_t)n, sizeof *tr);
    if (!tr)
        return mr_err_set(&T->err, MR_ENOMEM, NULL, 0, "out of memory");
    for (int i = 0; i < n; i++)
        if (i != T->h)
            tr[ntr++] = P->motions[i];
    const pipeline_opts *o = P->o;
    if (o->log && (o->verbosity > 0 || (o->progress && o->verbosity == 0))) {
        pthread_mutex_lock(&P->log_mu);
        if (o->verbosity > 0)
            fprintf(o->log, "study: %s, fold %d/%d (holding out %s)\n",
                    enc_name(c->study.encodings[T->enc]), T->h + 1, n, P->motions[T->h]->name);
        else
            fprintf(o->log, "\rstudy: %s, fold %d/%d   ", enc_name(c->study.encodings[T->enc]),
                    T->h + 1, n);
        fflush(o->log);
        pthread_mutex_unlock(&P->log_mu);
    }
    if (c->study.baselines)
        ret = run_baselines(&T->S, T->h + 1, tr, ntr, P->motions[T->h], P->pos[T->h], &T->err);
    for (int mi = 0; ret == 0 && mi < c->nmethods; mi++) {
        if ((o->cancel && *o->cancel) || atomic_load(&P->failed)) {
            ret = mr_err_set(&T->err, MR_EINTR, NULL, 0, "interrupted");
            break;
        }
        ret = run_method(&T->S, mi, T->h + 1, tr, ntr, P->motions[T->h], P->pos[T->h], &T->err);
    }
    free(tr);
    return ret;
}

static void *worker(void *arg)
{
    pool *P = arg;
    for (;;) {
        int t = atomic_fetch_add(&P->next, 1);
        if (t >= P->ntasks || atomic_load(&P->failed))
            break;
        task *T = &P->tasks[t];
        T->ret = run_task(P, T);
        if (T->ret < 0)
            atomic_store(&P->failed, 1);
    }
    return NULL;
}

int pipeline_study(const cfg *c, const pipeline_opts *o, const char *out_dir,
                   const mr_motion *const *motions, int n, mr_err *err)
{
    pipeline_opts dflt = {0};
    study S = { .c = c, .o = o ? o : &dflt, .skip_root = !c->study.root_joint };
    int ret = 0, nc = 0, nth = c->study.threads > 0 ? c->study.threads : 1;
    cell *cs = NULL;
    pool P = { .c = c, .o = S.o, .motions = motions, .n = n,
               .ntasks = c->study.nencodings * n };
    pthread_t tid[16];
    int started[16] = {0};
    double **pos = fk_all(motions, n);
    P.pos = pos;
    P.tasks = calloc((size_t)P.ntasks, sizeof *P.tasks);
    if (!pos || !P.tasks) {
        free(P.tasks);
        free_all(pos, n);
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    }
    for (int e = 0; e < c->study.nencodings; e++)
        for (int h = 0; h < n; h++) {
            task *T = &P.tasks[e * n + h];
            T->enc = e;
            T->h = h;
            T->S = S;
            T->S.enc = e;
            T->S.threads = nth > 1 ? 1 : 0;
        }
    atomic_init(&P.next, 0);
    atomic_init(&P.failed, 0);
    pthread_mutex_init(&P.log_mu, NULL);
    /* The folds run on nth threads of ours; BLAS uses one thread each: its
     * matrices here are small, and its own threads spin while they wait. */
    int blas_prev = la_set_blas_threads(1);
    double t0 = mr_now_s();
    if (nth > P.ntasks)
        nth = P.ntasks;
    for (int t = 1; t < nth; t++)
        started[t] = pthread_create(&tid[t], NULL, worker, &P) == 0;
    worker(&P);
    for (int t = 1; t < nth; t++)
        if (started[t])
            pthread_join(tid[t], NULL);
    double total = mr_now_s() - t0;
    if (blas_prev > 0)
        la_set_blas_threads(blas_prev);
    pthread_mutex_destroy(&P.log_mu);
    if (S.o->log && S.o->progress && S.o->verbosity == 0)
        fprintf(S.o->log, "\r%-60s\r", "");
    /* the first failure in task order (an interruption of another task is
     * only its consequence) */
    for (int pass = 0; pass < 2 && ret == 0; pass++)
        for (int t = 0; t < P.ntasks && ret == 0; t++)
            if (P.tasks[t].ret < 0 && (pass || P.tasks[t].ret != MR_EINTR)) {
                ret = P.tasks[t].ret;
                *err = P.tasks[t].err;
            }
    if (ret == 0 && S.o->cancel && *S.o->cancel)
        ret = mr_err_set(err, MR_EINTR, NULL, 0, "interrupted");
    if (ret < 0)
        goto fail;
    for (int t = 0; t < P.ntasks && ret == 0; t++)
        for (int i = 0; i < P.tasks[t].S.nrows && ret == 0; i++)
            ret = add_row(&S, &P.tasks[t].S.rows[i], err);
    if (ret < 0)
        goto fail;
    /* encoding, then baselines and methods in file order, dims ascending, folds */
    qsort(S.rows, (size_t)S.nrows, sizeof *S.rows, row_cmp);
    if ((ret = summarise(&S, &cs, &nc, err)) < 0)
        goto fail;
    print_summary(&S, cs, nc, total);
    if (c->write_table && (ret = write_tables(&S, cs, nc, total, out_dir, err)) < 0)
        goto fail;
    if (c->write_plot && (ret = write_plots(&S, cs, nc, out_dir, err)) < 0)
        goto fail;
fail:
    for (int t = 0; t < P.ntasks; t++)
        free(P.tasks[t].S.rows);
    free(P.tasks);
    free_all(pos, n);
    free(cs);
    free(S.rows);
    return ret;
}
