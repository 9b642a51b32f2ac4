/* fold: one method on one fold, for the single run and the study. See fold.h. */
#include "app/fold.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/metrics.h"
#include "core/clock.h"

mmat_desc fold_matrix_desc(const cfg *c, int encoding)
{
    return (mmat_desc){ .root_xz = c->root_xz, .encoding = encoding,
                        .allow_mixed = 1 /* app/pipeline.c checks the skeletons */, .carry_ty = !c->root_y };
}

reducer_desc fold_method_desc(const cfg_method *cm, int r)
{
    reducer_desc d = {0};
    d.method = cm->type == CFG_PCA ? REDUCER_PCA
             : cm->type == CFG_KPCA ? REDUCER_KPCA
             : cm->type == CFG_GPLVM ? REDUCER_GPLVM : REDUCER_ISOMAP;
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
    d.landmarks = cm->auto_landmarks ? REDUCER_LANDMARKS_AUTO : cm->landmarks;
    d.inducing = cm->inducing > 0 ? cm->inducing : REDUCER_GPLVM_EXACT;
    d.iterations = cm->iterations;
    d.landmark_choice = cm->landmark_choice;
    return d;
}

void fold_method_note(const cfg_method *cm, int n, char *buf, size_t cap)
{
    reducer_desc d = fold_method_desc(cm, 0);
    int m = reducer_landmarks(&d, n);
    buf[0] = '\0';
    if (cm->type == CFG_GPLVM) {
        if (cm->auto_inducing || cm->auto_iterations)
            snprintf(buf, cap, ", inducing inputs %s, iterations %s (the study's inner "
                     "cross-validation), one fit per dim", cm->auto_inducing ? "auto" : "fixed",
                     cm->auto_iterations ? "auto" : "fixed");
        else if (cm->inducing > 0 && cm->inducing < n)
            snprintf(buf, cap, ", %d inducing inputs (variational DTC), one fit per dim",
                     cm->inducing);
        else
            snprintf(buf, cap, ", exact%s, one fit per dim",
                     cm->inducing > 0 ? " (inducing >= training poses)" : "");
        return;
    }
    if (cm->type == CFG_PCA || (!cm->auto_landmarks && cm->landmarks == 0))
        return;
    if (cm->auto_landmarks && m == 0)
        snprintf(buf, cap, ", exact (landmarks = auto: %d training poses, at most %d)", n,
                 REDUCER_AUTO_EXACT_MAX);
    else if (cm->auto_landmarks)
        snprintf(buf, cap, ", %d landmarks (landmarks = auto: %d training poses, over %d)", m,
                 n, REDUCER_AUTO_EXACT_MAX);
    else
        snprintf(buf, cap, ", %d landmarks%s", m, m == n ? " (every training pose)" : "");
}

int fold_uses_k(const cfg_method *cm)
{
    return cm->type != CFG_PCA && cm->type != CFG_GPLVM && !cm->kernel_linear && cm->preimage != CFG_PRE_LEARNED;
}

int fold_uses_ridge(const cfg_method *cm)
{
    return cm->type != CFG_PCA && cm->type != CFG_GPLVM && !cm->kernel_linear &&
           (cm->preimage == CFG_PRE_LEARNED || cm->preimage == CFG_PRE_BARYCENTRIC);
}

int fold_matrices(const fold_ctx *x, const mr_motion *const *tr, int ntr,
                  const mr_motion *const *te, int nte, mmat *mtr, mmat *mte, mr_err *err)
{
    mmat_desc md = fold_matrix_desc(x->c, x->encoding);
    int ret = mmat_build(tr, ntr, &md, NULL, mtr, err), is_test = 0;
    if (ret == 0 && nte > 0) {
        is_test = 1;
        ret = mmat_build(te, nte, &md, mtr, mte, err);
    }
    /* out of memory for a matrix: the motions (or their frame rate) to cut */
    const cfg_file *f = is_test && x->c->ntest ? x->c->test : x->c->train;
    if (ret == MR_ENOMEM && err && !err->file[0] && (is_test ? x->c->ntest : x->c->ntrain))
        ret = fold_err_at(err, ret, x->c->path, f->line,
                          is_test ? "[data] test: " : "[data] train: ");
    if (ret < 0) {
        mmat_free(mtr);
        mmat_free(mte);
    }
    return ret;
}

int fold_check_features(const fold_ctx *x, const cfg_method *cm, int r, int d, mr_err *err)
{
    if (r > d)
        return mr_err_set(err, MR_ERANGE, x->c->path, cm->line,
                          "[%s] dims: %d exceeds the %d features", cm->id, r, d);
    return 0;
}

int fold_check_r(const fold_ctx *x, const cfg_method *cm, int r, const mmat *mtr, mr_err *err)
{
    int ret = fold_check_features(x, cm, r, mtr->d, err);
    if (ret < 0)
        return ret;
    if (r >= mtr->n)
        return mr_err_set(err, MR_ERANGE, x->c->path, cm->line,
                          "[%s] dims: %d needs more than %d training poses (at most %d dims)",
                          cm->id, r, mtr->n, mtr->n - 1);
    return 0;
}

/* Neighbourhoods larger than the training set of n poses: k must be < N. */
static int check_neighbours(const fold_ctx *x, const cfg_method *cm, int n, mr_err *err)
{
    int kn = cm->type == CFG_ISOMAP ? cm->neighbors : 0;
    const char *kkey = "neighbors";
    if (cm->type != CFG_PCA && cm->preimage != CFG_PRE_LEARNED && cm->preimage_k > kn) {
        kn = cm->preimage_k;
        kkey = "preimage_k";
    }
    if (kn >= n)
        return mr_err_set(err, MR_ERANGE, x->c->path, cm->line,
                          "[%s] %s: %d, but there are only %d training poses (k must be "
                          "smaller than N)", cm->id, kkey, kn, n);
    return 0;
}

/* "282,579": n with thousands separators into buf (cap >= 16). */
static const char *thousands(int n, char *buf, size_t cap)
{
    char t[16];
    int len = snprintf(t, sizeof t, "%d", n), o = 0;
    for (int i = 0; i < len && (size_t)o + 2 < cap; i++) {
        buf[o++] = t[i];
        if (t[i] != '-' && i < len - 1 && (len - 1 - i) % 3 == 0)
            buf[o++] = ',';
    }
    buf[o] = '\0';
    return buf;
}

/* An exact kernel PCA or Isomap whose n x n matrices (reducer_exact_bytes)
 * would pass cm's memory_limit: MR_ERANGE at cm's section, before any
 * allocation, naming what it needs and what to set. */
static int check_memory(const fold_ctx *x, const cfg_method *cm, int n, mr_err *err)
{
    reducer_desc d = fold_method_desc(cm, 0);
    double need = reducer_exact_bytes(&d, n), lim = cm->memory_limit * 1e9;
    if (need <= lim || lim <= 0.0)
        return 0;
    char nb[32], sz[32];
    if (need >= 1e9)
        snprintf(sz, sizeof sz, "%.*f GB", need < 1e10 ? 1 : 0, need / 1e9);
    else
        snprintf(sz, sizeof sz, "%.0f MB", need / 1e6);
    int m = n < 2000 ? n / 2 : 2000;
    if (cm->type == CFG_KPCA)
        return mr_err_set(err, MR_ERANGE, x->c->path, cm->line,
                          "[%s] exact kernel PCA needs %s for %s poses (memory_limit = %g GB): "
                          "set landmarks = %d (or memory_limit)", cm->id, sz,
                          thousands(n, nb, sizeof nb), cm->memory_limit, m);
    return mr_err_set(err, MR_ERANGE, x->c->path, cm->line,
                      "[%s] exact Isomap needs %s for %s poses (memory_limit = %g GB): set "
                      "landmarks = %d (or memory_limit)", cm->id, sz,
                      thousands(n, nb, sizeof nb), cm->memory_limit, m);
}

int fold_check_method(const fold_ctx *x, const cfg_method *cm, const mmat *mtr, mr_err *err)
{
    int rmax = cm->ndims ? cm->dims[cm->ndims - 1] : 0, ret;
    if ((ret = fold_check_r(x, cm, rmax, mtr, err)) < 0 ||
        (ret = check_neighbours(x, cm, mtr->n, err)) < 0 ||
        (ret = check_memory(x, cm, mtr->n, err)) < 0 ||
        (ret = fold_check_poses(x, mtr, err)) < 0)
        return ret;
    return 0;
}

int fold_check(const fold_ctx *x, const mr_motion *const *tr, int ntr,
               const mr_motion *const *te, int nte, int *nfeatures, mr_err *err)
{
    mmat mtr = {0}, mte = {0};
    int ret = fold_matrices(x, tr, ntr, te, nte, &mtr, &mte, err);
    if (ret < 0)
        return ret;
    *nfeatures = mtr.d;
    for (int mi = 0; ret == 0 && mi < x->c->nmethods; mi++)
        ret = fold_check_method(x, &x->c->methods[mi], &mtr, err);
    mmat_free(&mtr);
    mmat_free(&mte);
    return ret;
}

double **fold_fk_all(const mr_motion *const *m, int n)
{
    double **p = calloc((size_t)n + 1, sizeof *p);
    if (!p)
        return NULL;
    for (int i = 0; i < n; i++)
        if (!(p[i] = motion_fk(m[i], NULL))) {
            fold_fk_free(p, i);
            return NULL;
        }
    return p;
}

void fold_fk_free(double **p, int n)
{
    for (int i = 0; p && i < n; i++)
        free(p[i]);
    free(p);
}

int fold_err_at(mr_err *err, int code, const char *file, int line, const char *prefix)
{
    char m[sizeof err->msg];
    const char *s = strstr(err->msg, "error: ");
    snprintf(m, sizeof m, "%s", s ? s + 7 : err->msg);
    return mr_err_set(err, code, file, line, "%s%s", prefix, m);
}

/* The analysis error in *err reported at cm's section ("[kpca.fixed] ..."). */
static int at_method(const fold_ctx *x, const cfg_method *cm, int code, mr_err *err)
{
    char pre[160];
    snprintf(pre, sizeof pre, "[%s] ", cm->id);
    return fold_err_at(err, code, x->c->path, cm->line, pre);
}

/* What to change when a method's numbers go wrong. */
static const char *numeric_advice(cfg_method_type t)
{
    switch (t) {
    case CFG_KPCA: return "try sigma = median, a smaller r, or preimage = kwok_tsang";
    case CFG_ISOMAP: return "try more neighbors or a smaller r";
    case CFG_GPLVM: return "try fewer iterations, more inducing inputs or a smaller r";
    default: return "check the input motions for extreme values";
    }
}

/* With x->check: MR_ENUMERIC naming the method's section when the n values
 * are not all finite. 0 when they are, or without x->check. */
static int check_finite(const fold_ctx *x, const cfg_method *cm, const char *what,
                        const double *v, size_t n, mr_err *err)
{
    for (size_t i = 0; x->check && i < n; i++)
        if (!isfinite(v[i]))
            return mr_err_set(err, MR_ENUMERIC, x->c->path, cm->line,
                              "[%s] %s is not finite (NaN or infinite); %s", cm->id, what,
                              numeric_advice(cm->type));
    return 0;
}

/* A numerical failure of a projection or a reconstruction that carries no
 * location of its own is reported at the method's section (x->check), and
 * so is running out of memory in one. */
static int locate(const fold_ctx *x, const cfg_method *cm, int ret, mr_err *err)
{
    if ((x->check && ret == MR_ENUMERIC && err->line == 0) ||
        (ret == MR_ENOMEM && err && !err->file[0]))
        return at_method(x, cm, ret, err);
    return ret;
}

int fold_measure(const fold_ctx *x, const mmat *mte, int t, const double *Xhat, int ldx,
                 const char *name, const mr_motion *orig, const double *pos_o, fold_recon *r,
                 mr_err *err)
{
    int ret = mmat_decode(mte, t, Xhat + mte->start[t], ldx, name, &r->rec, err);
    if (ret < 0)
        return ret;
    if (!(r->pos = motion_fk(&r->rec, orig)))
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory for the joint positions of "
                          "'%s'", orig->name);
    int nf = r->rec.nframes, nj = r->rec.skel->nbones;
    if (x->skip_root)
        metrics_positions_from(pos_o, r->pos, nf, nj, 1, &r->m.pos, &r->m.mpjpe);
    else
        metrics_positions(pos_o, r->pos, nf, nj, &r->m.pos, &r->m.mpjpe);
    r->m.ang = motion_angle_rms(orig, &r->rec);
    return 0;
}

void fold_recon_free(fold_recon *r)
{
    motion_free(&r->rec);
    free(r->pos);
    r->pos = NULL;
}

/* Every test motion reconstructed in Xh at (pre-image setting p, dim index
 * di, dimension dim), measured and handed to on_recon. */
static int measure_all(const fold_ctx *x, const fold_job *j, int p, int di, int dim,
                       const double *Xh, mr_err *err)
{
    const mmat *mte = j->test;
    const cfg_method *cm = j->cm;
    int ret = 0;
    for (int t = 0; t < mte->nmotions && ret == 0; t++) {
        fold_recon r = { .pre = p, .di = di, .dim = dim, .motion = t };
        const mr_motion *orig = j->motions[t];
        char name[512], what[96];
        snprintf(name, sizeof name, "%s_%s_r%d", mte->names[t], cm->id, dim);
        ret = fold_measure(x, mte, t, Xh, mte->n, name, orig, j->pos[t], &r, err);
        if (ret < 0)
            ret = locate(x, cm, ret, err);
        if (ret == 0) {
            double errs[3] = { r.m.ang, r.m.pos, r.m.mpjpe };
            snprintf(what, sizeof what, "the error of '%s' at r = %d", orig->name, dim);
            ret = check_finite(x, cm, what, errs, 3, err);
        }
        if (ret == 0)
            ret = j->on_recon(j->ud, &r, err);
        fold_recon_free(&r);
    }
    return ret;
}

/* Reconstructs the projections Y at dim with pre-image setting p (none
 * without j->pre) into Xh and measures every test motion. */
static int reconstruct(const fold_ctx *x, const fold_job *j, const reducer *rd, int p, int di,
                       int dim, const double *Y, double *Xh, mr_err *err)
{
    const mmat *mte = j->test;
    const cfg_method *cm = j->cm;
    int rank = reducer_rank(rd), n = mte->n, ret;
    if (dim > rank)
        return mr_err_set(err, MR_ERANGE, x->c->path, cm->line,
                          "[%s] dims: %d, but the fit found only %d components", cm->id, dim,
                          rank);
    double t0 = mr_now_s();
    if (j->npre)
        ret = reducer_reconstruct_pre(rd, j->pre[p].k, j->pre[p].ridge, dim, Y, n, n, Xh, n, err);
    else
        ret = reducer_reconstruct(rd, dim, Y, n, n, Xh, n, err);
    double t1 = mr_now_s();
    char what[96];
    snprintf(what, sizeof what, "the reconstruction at r = %d", dim);
    if (ret == 0)
        ret = check_finite(x, cm, what, Xh, (size_t)n * (size_t)j->train->d, err);
    if (ret < 0)
        return locate(x, cm, ret, err);
    ret = measure_all(x, j, p, di, dim, Xh, err);
    if (j->times) {
        j->times->reconstruct_s += t1 - t0;
        j->times->measure_s += mr_now_s() - t1;
        j->times->nrecon += mte->nmotions;
    }
    return ret;
}

/* MR_ECONFIG at the config's [data] train when the training poses are all
 * one pose (every column's spread within rounding of its values): no
 * method can learn a pose space from them, and each would otherwise fail
 * its own way (PCA with no components, kernel PCA with no kernel width,
 * Isomap with no positive eigenvalue), with different exit statuses. */
int fold_check_poses(const fold_ctx *x, const mmat *mtr, mr_err *err)
{
    for (int j = 0; j < mtr->d; j++) {
        const double *col = mtr->X + (size_t)j * (size_t)mtr->n;
        double lo = col[0], hi = col[0];
        for (int i = 1; i < mtr->n; i++) {
            lo = fmin(lo, col[i]);
            hi = fmax(hi, col[i]);
        }
        if (hi - lo > 1e-9 * (1 + fmax(fabs(lo), fabs(hi))))
            return 0;
    }
    return mr_err_set(err, MR_ECONFIG, x->c->path, x->c->ntrain ? x->c->train[0].line : 0,
                      "[data] train: the %d training poses are all identical (every frame is "
                      "the same pose), so there is nothing to learn; train on motions that move",
                      mtr->n);
}

/* Fits j's method at r on the training poses, projects the test poses and
 * reconstructs them at each configured dim (only at dim r when `only_r`). */
static int eval_at(const fold_ctx *x, const fold_job *j, int r, int only_r, mr_err *err)
{
    const cfg_method *cm = j->cm;
    const mmat *mtr = j->train, *mte = j->test;
    reducer *rd = NULL;
    double *Y = NULL, *Xh = NULL;
    int ret;
    reducer_desc d = j->desc;
    d.r = r;
    d.threads = x->threads;
    double t0 = mr_now_s();
    if ((ret = reducer_fit(&d, mtr->X, mtr->n, mtr->n, mtr->d, &rd, err)) < 0) {
        if ((x->check && (ret == MR_ENUMERIC || ret == MR_EGRAPH)) || /* name the section */
            (ret == MR_ENOMEM && err && !err->file[0]))                       /* ... to change */
            ret = at_method(x, cm, ret, err);
        goto fail;
    }
    double fit_s = mr_now_s() - t0;
    if (j->times)
        j->times->fit_s += fit_s;
    if (j->on_fit && (ret = j->on_fit(j->ud, rd, fit_s, err)) < 0)
        goto fail;
    int rank = reducer_rank(rd);
    Y = malloc(sizeof *Y * (size_t)mte->n * (size_t)rank);
    Xh = malloc(sizeof *Xh * (size_t)mte->n * (size_t)mtr->d);
    if (!Y || !Xh) {
        ret = mr_err_set(err, MR_ENOMEM, x->c->path, cm->line,
                         "[%s] out of memory for the projections of %d test poses", cm->id,
                         mte->n);
        goto fail;
    }
    double tp = mr_now_s();
    ret = reducer_project(rd, mte->X, mte->n, mte->n, Y, mte->n, err);
    if (j->times)
        j->times->project_s += mr_now_s() - tp;
    if (ret < 0 ||
        (ret = check_finite(x, cm, "the projection of the test poses", Y,
                            (size_t)mte->n * (size_t)rank, err)) < 0) {
        ret = locate(x, cm, ret, err);
        goto fail;
    }
    /* dims: the configured ones, or the variance-chosen rank */
    int nd = cm->ndims ? cm->ndims : 1, npre = j->npre ? j->npre : 1;
    for (int p = 0; p < npre; p++)
        for (int di = 0; di < nd; di++) {
            if (j->need && !j->need[p * nd + di])
                continue;
            int dim = cm->ndims ? cm->dims[di] : rank;
            if (only_r && dim != r)
                continue;
            if ((ret = reconstruct(x, j, rd, p, di, dim, Y, Xh, err)) < 0)
                goto fail;
        }
fail:
    reducer_destroy(rd);
    free(Y);
    free(Xh);
    return ret;
}

int fold_eval(const fold_ctx *x, const fold_job *j, mr_err *err)
{
    const cfg_method *cm = j->cm;
    int ret;
    if ((ret = fold_check_r(x, cm, j->desc.r, j->train, err)) < 0 ||
        (ret = fold_check_poses(x, j->train, err)) < 0)
        return ret;
    if (reducer_method_nested(j->desc.method) || !cm->ndims)
        return eval_at(x, j, j->desc.r, 0, err);
    /* not nested (the GP-LVM): one fit per dim */
    int nd = cm->ndims, npre = j->npre ? j->npre : 1;
    for (int di = 0; di < nd && ret == 0; di++) {
        int wanted = !j->need;
        for (int p = 0; p < npre && !wanted; p++)
            wanted = j->need[p * nd + di];
        if (wanted)
            ret = eval_at(x, j, cm->dims[di], 1, err);
    }
    return ret;
}
