/* reducer: the defaults of a reducer_desc, and dispatch to pca, kpca or
 * isomap; see reducer.h. */
#include "analysis/reducer.h"

#include <stdlib.h>

#include "analysis/gplvm.h"
#include "analysis/isomap.h"
#include "analysis/kpca.h"
#include "analysis/pca.h"
#include "core/clock.h"

struct reducer {
    reducer_desc d; /* defaults filled in */
    int dim;
    pca_model *pca;
    kpca_model *kpca;
    iso_model *iso;
    gplvm_model *gp;
    reducer_stats st;
};

const char *reducer_method_name(reducer_method m)
{
    switch (m) {
    case REDUCER_PCA: return "pca";
    case REDUCER_KPCA: return "kpca";
    case REDUCER_ISOMAP: return "isomap";
    case REDUCER_GPLVM: return "gplvm";
    }
    return "?";
}

int reducer_method_nested(reducer_method m)
{
    return m != REDUCER_GPLVM;
}

/* The GP-LVM fit of d (defaults filled in) on X into r. */
static int fit_gplvm(reducer *r, const reducer_desc *d, const double *X, int ldx, int n, int dim,
                     mr_err *err)
{
    int m = d->inducing == 0 ? REDUCER_GPLVM_INDUCING : d->inducing < 0 ? 0 : d->inducing;
    int q = d->r > 0 ? d->r : 2;
    int ret = gplvm_fit(&(gplvm_desc){ .q = q, .inducing = m, .iterations = d->iterations,
                                       .scale = d->scale },
                        X, ldx, n, dim, &r->gp, err);
    if (ret == 0) {
        gplvm_stats gs;
        gplvm_get_stats(r->gp, &gs);
        r->st.inducing = gs.inducing;
        r->st.iterations = gs.iterations;
        r->st.objective = gs.objective;
        r->st.eig_s = gs.fit_s;
    }
    return ret;
}

int reducer_fit(const reducer_desc *d, const double *X, int ldx, int n, int dim,
                reducer **out, mr_err *err)
{
    int ret = 0;
    double t0 = mr_now_s();
    if (out)
        *out = NULL;
    if (!d || !X || !out || n <= 0 || dim <= 0 || ldx < n)
        return mr_err_set(err, MR_EARG, NULL, 0, "reducer_fit: bad arguments (n %d, dim %d, ldx %d)",
                          n, dim, ldx);
    reducer *r = calloc(1, sizeof *r);
    if (!r)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "reducer_fit: out of memory");
    r->d = *d;
    r->dim = dim;
    reducer_desc *dd = &r->d;
    if (dd->preimage == PREIMAGE_DEFAULT)
        dd->preimage = dd->method == REDUCER_ISOMAP ? PREIMAGE_BARYCENTRIC : PREIMAGE_KWOK_TSANG;
    if (dd->preimage_k <= 0)
        dd->preimage_k = 10;
    if (dd->fp_max_iter <= 0)
        dd->fp_max_iter = 100;
    if (dd->fp_tol <= 0)
        dd->fp_tol = 1e-6;
    if (dd->ridge < 0)
        dd->ridge = 0; /* 0: each pre-image applies its own default */
    if (dd->neighbors <= 0)
        dd->neighbors = 10;
    if (dd->sigma_scale <= 0)
        dd->sigma_scale = 1.0;
    switch (dd->method) {
    case REDUCER_PCA:
        ret = pca_fit(X, ldx, n, dim, dd->r, dd->var_fraction, dd->uncentered, &r->pca, err);
        break;
    case REDUCER_KPCA:
        if ((ret = kpca_check_preimage(dd->preimage, err)) < 0)
            break;
        ret = kpca_fit(&(kpca_desc){.kernel = dd->kernel, .r = dd->r, .sigma = dd->sigma,
                                    .sigma_scale = dd->sigma_scale, .eig_tol = dd->eig_tol,
                                    .threads = dd->threads,
                                    .landmarks = reducer_landmarks(dd, n),
                                    .landmark_choice = dd->landmark_choice},
                       X, ldx, n, dim, &r->kpca, err);
        if (ret == 0) {
            kpca_timings(r->kpca, &r->st.build_s, &r->st.eig_s);
            r->st.sigma = kpca_sigma(r->kpca);
            r->st.landmarks = kpca_landmarks(r->kpca);
        }
        break;
    case REDUCER_ISOMAP:
        if ((ret = iso_check_preimage(dd->preimage, err)) < 0)
            break;
        ret = iso_fit(&(iso_desc){.r = dd->r, .neighbors = dd->neighbors, .eig_tol = dd->eig_tol,
                                  .threads = dd->threads, .landmarks = reducer_landmarks(dd, n),
                                  .landmark_choice = dd->landmark_choice},
                      X, ldx, n, dim, &r->iso, err);
        if (ret == 0) {
            iso_timings(r->iso, &r->st.build_s, &r->st.eig_s);
            r->st.neighbors = iso_neighbors(r->iso);
            r->st.landmarks = iso_landmarks(r->iso);
        }
        break;
    case REDUCER_GPLVM:
        ret = fit_gplvm(r, dd, X, ldx, n, dim, err);
        break;
    default:
        ret = mr_err_set(err, MR_EARG, NULL, 0, "reducer_fit: unknown method %d", (int)dd->method);
    }
    if (ret < 0) {
        reducer_destroy(r);
        return ret;
    }
    r->st.total_fit_s = mr_now_s() - t0;
    if (dd->method == REDUCER_PCA)
        r->st.eig_s = r->st.total_fit_s;
    *out = r;
    return 0;
}

int reducer_landmarks(const reducer_desc *d, int n)
{
    if (!d || d->method == REDUCER_PCA || d->method == REDUCER_GPLVM || d->landmarks == 0)
        return 0;
    int m = d->landmarks > 0 ? d->landmarks
          : n <= REDUCER_AUTO_EXACT_MAX ? 0 : REDUCER_AUTO_LANDMARKS;
    return m < n ? m : n;
}

double reducer_exact_bytes(const reducer_desc *d, int n)
{
    double nn = (double)n * n * sizeof(double);
    if (!d || n <= 0 || reducer_landmarks(d, n) > 0)
        return 0.0;
    if (d->method == REDUCER_KPCA)
        return d->kernel == KERNEL_GAUSSIAN && d->sigma == 0.0 ? 1.5 * nn : nn;
    if (d->method == REDUCER_ISOMAP)
        return 2.0 * nn;
    return 0.0;
}

int reducer_rank(const reducer *r)
{
    if (!r)
        return 0;
    if (r->pca)
        return pca_rank(r->pca);
    if (r->kpca)
        return kpca_rank(r->kpca);
    if (r->gp)
        return gplvm_rank(r->gp);
    return iso_rank(r->iso);
}

int reducer_dim(const reducer *r)
{
    return r ? r->dim : 0;
}

int reducer_project(const reducer *r, const double *X, int ldx, int n, double *Y, int ldy,
                    mr_err *err)
{
    if (!r)
        return mr_err_set(err, MR_EARG, NULL, 0, "reducer_project: NULL reducer");
    if (r->pca)
        return pca_project(r->pca, X, ldx, n, Y, ldy, err);
    if (r->kpca)
        return kpca_project(r->kpca, X, ldx, n, Y, ldy, err);
    if (r->gp)
        return gplvm_project(r->gp, X, ldx, n, Y, ldy, err);
    return iso_project(r->iso, X, ldx, n, Y, ldy, err);
}

int reducer_reconstruct(const reducer *r, int rr, const double *Y, int ldy, int n,
                        double *Xhat, int ldxh, mr_err *err)
{
    return reducer_reconstruct_pre(r, 0, 0.0, rr, Y, ldy, n, Xhat, ldxh, err);
}

int reducer_reconstruct_pre(const reducer *r, int k, double ridge, int rr, const double *Y,
                            int ldy, int n, double *Xhat, int ldxh, mr_err *err)
{
    if (!r)
        return mr_err_set(err, MR_EARG, NULL, 0, "reducer_reconstruct: NULL reducer");
    if (k <= 0)
        k = r->d.preimage_k;
    if (!(ridge > 0))
        ridge = r->d.ridge;
    if (r->pca)
        return pca_reconstruct(r->pca, rr, Y, ldy, n, Xhat, ldxh, err);
    if (r->gp)
        return gplvm_reconstruct(r->gp, rr, Y, ldy, n, Xhat, ldxh, err);
    if (r->kpca)
        return kpca_reconstruct(r->kpca,
                                &(kpca_preimage_opts){.method = r->d.preimage, .k = k,
                                                      .fp_max_iter = r->d.fp_max_iter,
                                                      .fp_tol = r->d.fp_tol, .ridge = ridge},
                                rr, Y, ldy, n, Xhat, ldxh, err);
    return iso_reconstruct(r->iso, r->d.preimage, k, ridge, rr, Y, ldy, n, Xhat, ldxh, err);
}

int reducer_explained_variance(const reducer *r, double *ratio, int k)
{
    if (!r || !ratio || k < 0)
        return MR_EARG;
    if (r->pca)
        return pca_explained_variance(r->pca, ratio, k);
    if (r->kpca)
        return kpca_explained_variance(r->kpca, ratio, k);
    if (r->gp) {
        for (int i = 0; i < k; i++)
            ratio[i] = 0.0;
        return 0;
    }
    return iso_explained_variance(r->iso, ratio, k);
}

void reducer_get_stats(const reducer *r, reducer_stats *st)
{
    if (!st)
        return;
    if (!r) {
        *st = (reducer_stats){0};
        return;
    }
    *st = r->st;
}

void reducer_destroy(reducer *r)
{
    if (!r)
        return;
    pca_destroy(r->pca);
    kpca_destroy(r->kpca);
    iso_destroy(r->iso);
    gplvm_destroy(r->gp);
    free(r);
}
