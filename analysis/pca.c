/* pca: the fit by SVD of the centred (or uncentred) poses, projection,
 * reconstruction and explained variance; see pca.h. */
#include "analysis/pca.h"

#include <stdlib.h>
#include <string.h>

#include "analysis/la.h"

struct pca_model {
    int dim, rank, p;
    double *mean; /* dim */
    double *V;    /* dim x rank, ld dim */
    double *s2;   /* p squared singular values, descending */
    double s2sum;
};

int pca_fit(const double *X, int ldx, int n, int dim, int r, double var_fraction,
            int uncentered, pca_model **out, mr_err *err)
{
    int ret = 0;
    pca_model *m = NULL;
    double *A = NULL, *s = NULL, *VT = NULL;
    if (out)
        *out = NULL;
    if (!X || !out || n <= 0 || dim <= 0 || ldx < n || r < 0)
        return mr_err_set(err, MR_EARG, NULL, 0, "pca_fit: bad arguments (n %d, dim %d, ldx %d, r %d)",
                          n, dim, ldx, r);
    if (r == 0 && (var_fraction < 0.0 || var_fraction > 1.0))
        return mr_err_set(err, MR_EARG, NULL, 0, "pca_fit: var_fraction %g is not in (0, 1]",
                          var_fraction);
    int p = n < dim ? n : dim;
    m = calloc(1, sizeof *m);
    A = malloc((size_t)n * dim * sizeof *A);
    s = malloc((size_t)p * sizeof *s);
    VT = malloc((size_t)p * dim * sizeof *VT);
    if (m) {
        m->mean = calloc((size_t)dim, sizeof *m->mean);
        m->s2 = malloc((size_t)p * sizeof *m->s2);
    }
    if (!m || !A || !s || !VT || !m->mean || !m->s2) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "pca_fit: out of memory (%d x %d)", n, dim);
        goto fail;
    }
    m->dim = dim;
    m->p = p;
    for (int j = 0; j < dim; j++) {
        const double *c = X + (size_t)j * ldx;
        double mu = 0.0;
        if (!uncentered) {
            for (int i = 0; i < n; i++)
                mu += c[i];
            mu /= n;
        }
        m->mean[j] = mu;
        double *a = A + (size_t)j * n;
        for (int i = 0; i < n; i++)
            a[i] = c[i] - mu;
    }
    if ((ret = la_svd_right(n, dim, A, n, s, VT, p, err)) < 0)
        goto fail;
    m->s2sum = 0.0;
    for (int i = 0; i < p; i++) {
        m->s2[i] = s[i] * s[i];
        m->s2sum += m->s2[i];
    }
    int keep = p;
    if (r > 0) {
        keep = r < p ? r : p;
    } else if (var_fraction > 0.0) {
        double acc = 0.0;
        keep = p;
        for (int i = 0; i < p; i++) {
            acc += m->s2sum > 0 ? m->s2[i] / m->s2sum : 1.0;
            if (acc >= var_fraction * (1.0 - 1e-12)) {
                keep = i + 1;
                break;
            }
        }
    }
    m->rank = keep;
    m->V = malloc((size_t)dim * keep * sizeof *m->V);
    if (!m->V) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "pca_fit: out of memory");
        goto fail;
    }
    for (int k = 0; k < keep; k++)
        for (int j = 0; j < dim; j++)
            m->V[j + (size_t)k * dim] = VT[k + (size_t)j * p];
    *out = m;
    m = NULL;
fail:
    pca_destroy(m);
    free(A);
    free(s);
    free(VT);
    return ret;
}

int pca_rank(const pca_model *m) { return m ? m->rank : 0; }
int pca_dim(const pca_model *m) { return m ? m->dim : 0; }
const double *pca_mean(const pca_model *m) { return m ? m->mean : NULL; }
const double *pca_basis(const pca_model *m) { return m ? m->V : NULL; }

int pca_project(const pca_model *m, const double *X, int ldx, int n, double *Y, int ldy,
                mr_err *err)
{
    if (!m || !X || !Y || n <= 0 || ldx < n || ldy < n)
        return mr_err_set(err, MR_EARG, NULL, 0, "pca_project: bad arguments (n %d)", n);
    double *A = malloc((size_t)n * m->dim * sizeof *A);
    if (!A)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "pca_project: out of memory");
    for (int j = 0; j < m->dim; j++)
        for (int i = 0; i < n; i++)
            A[i + (size_t)j * n] = X[i + (size_t)j * ldx] - m->mean[j];
    la_gemm('N', 'N', n, m->rank, m->dim, 1.0, A, n, m->V, m->dim, 0.0, Y, ldy);
    free(A);
    return 0;
}

int pca_reconstruct(const pca_model *m, int rr, const double *Y, int ldy, int n,
                    double *Xhat, int ldxh, mr_err *err)
{
    if (!m || !Y || !Xhat || n <= 0 || ldy < n || ldxh < n || rr < 1 || rr > m->rank)
        return mr_err_set(err, MR_EARG, NULL, 0,
                          "pca_reconstruct: bad arguments (n %d, rr %d, rank %d)", n, rr,
                          m ? m->rank : 0);
    for (int j = 0; j < m->dim; j++)
        for (int i = 0; i < n; i++)
            Xhat[i + (size_t)j * ldxh] = m->mean[j];
    la_gemm('N', 'T', n, m->dim, rr, 1.0, Y, ldy, m->V, m->dim, 1.0, Xhat, ldxh);
    return 0;
}

int pca_explained_variance(const pca_model *m, double *ratio, int k)
{
    if (!m || !ratio || k < 0)
        return MR_EARG;
    int w = k < m->rank ? k : m->rank;
    for (int i = 0; i < k; i++)
        ratio[i] = (i < w && m->s2sum > 0) ? m->s2[i] / m->s2sum : 0.0;
    return w;
}

void pca_destroy(pca_model *m)
{
    if (!m)
        return;
    free(m->mean);
    free(m->V);
    free(m->s2);
    free(m);
}
