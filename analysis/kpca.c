/* kpca: the fit (kernel build, median sigma, centring, eigen step), the
 * projection of new poses with the training kernel's centring, and the
 * pre-images (Kwok-Tsang, fixed point, learned); see kpca.h. */
#include "analysis/kpca.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/la.h"
#include "analysis/la_eig.h"
#include "analysis/kpca_nys.h"
#include "analysis/preimage.h"
#include "core/clock.h"
#include "core/par.h"

struct kpca_model {
    int n, dim, rank;
    kernel_type kernel;
    double sigma;
    double *X;       /* n x dim training poses, ld n */
    double *xx;      /* n row norms squared */
    double *A;       /* n x rank: alpha_k = u_k / sqrt(lambda_k) */
    double *Ytr;     /* n x rank: sqrt(lambda_k) u_k */
    double *lam;     /* rank */
    double *colmean; /* n: column means of the uncentred training kernel */
    double allmean;  /* mean of all entries of K */
    double *kcdiag;  /* n: diagonal of the centred kernel */
    double trace;    /* trace of the centred kernel */
    double *mu;      /* dim: mean pose (linear-kernel pre-image) */
    double *Vin;     /* dim x rank: input-space components (linear kernel) */
    double build_s, eig_s;
    kpca_nys *nys;   /* landmark fit: every other field unused */
};

/* A pass over the upper triangle of K, split over threads by columns so
 * each part holds about the same number of entries: part t of nt has
 * columns [n sqrt(t / nt), n sqrt((t + 1) / nt)). mode 0: squared distances
 * from the Gram matrix; mode 1: exp(-d2 * inv) in place. */
typedef struct kpass {
    double *K;
    const double *xx;
    int n, mode;
    double inv;
} kpass;

static int kpass_col(int n, int t, int nt)
{
    return t == nt ? n : t == 0 ? 0 : (int)(n * sqrt((double)t / nt));
}

static void kpass_part(void *arg, int t, int nt)
{
    const kpass *kp = arg;
    int n = kp->n;
    for (int j = kpass_col(n, t, nt); j < kpass_col(n, t + 1, nt); j++) {
        double *c = kp->K + (size_t)j * n;
        if (kp->mode == 0) {
            double xj = kp->xx[j];
            for (int i = 0; i < j; i++) {
                double v = kp->xx[i] + xj - 2.0 * c[i];
                c[i] = v > 0.0 ? v : 0.0;
            }
            c[j] = 0.0;
        } else {
            double inv = -kp->inv;
            for (int i = 0; i <= j; i++)
                c[i] = exp(c[i] * inv);
        }
    }
}

static void upper_pass(double *K, const double *xx, int n, int mode, double inv, int threads)
{
    par_run(threads, kpass_part, &(kpass){K, xx, n, mode, inv});
}

/* Out of memory anywhere in the fit: one message, naming the kernel's size. */
static int fit_nomem(int n, mr_err *err)
{
    return mr_err_set(err, MR_ENOMEM, NULL, 0, "kpca_fit: out of memory (n %d: the kernel needs "
                      "%.0f MB)", n, (double)n * n * 8 / 1e6);
}

/* A new model holding a copy of the n training poses X, their mean pose and
 * row norms squared, with room for the kernel's column means and centred
 * diagonal; NULL when out of memory. */
static kpca_model *model_new(const double *X, int ldx, int n, int dim, kernel_type kernel)
{
    kpca_model *m = calloc(1, sizeof *m);
    if (!m)
        return NULL;
    m->n = n;
    m->dim = dim;
    m->kernel = kernel;
    m->X = malloc((size_t)n * dim * sizeof *m->X);
    m->xx = malloc((size_t)n * sizeof *m->xx);
    m->colmean = calloc((size_t)n, sizeof *m->colmean);
    m->kcdiag = malloc((size_t)n * sizeof *m->kcdiag);
    m->mu = calloc((size_t)dim, sizeof *m->mu);
    if (!m->X || !m->xx || !m->colmean || !m->kcdiag || !m->mu) {
        kpca_destroy(m);
        return NULL;
    }
    for (int j = 0; j < dim; j++) {
        memcpy(m->X + (size_t)j * n, X + (size_t)j * ldx, (size_t)n * sizeof *m->X);
        double s = 0.0;
        for (int i = 0; i < n; i++)
            s += X[i + (size_t)j * ldx];
        m->mu[j] = s / n;
    }
    la_row_sqnorms(m->X, n, n, dim, m->xx);
    return m;
}

/* sigma = scale x the median pairwise distance, from the squared distances
 * in the strict upper triangle of K (n x n). */
static int median_sigma(const double *K, int n, double scale, double *sigma, mr_err *err)
{
    size_t np = (size_t)n * (n - 1) / 2, c = 0;
    double *buf = la_big_alloc(np * sizeof *buf);
    if (!buf)
        return fit_nomem(n, err);
    for (int j = 1; j < n; j++) {
        memcpy(buf + c, K + (size_t)j * n, (size_t)j * sizeof *buf);
        c += (size_t)j;
    }
    double med2 = la_select(buf, np, np / 2);
    la_big_free(buf);
    *sigma = scale * sqrt(med2);
    if (!(*sigma > 0.0))
        return mr_err_set(err, MR_ENUMERIC, NULL, 0,
                          "kpca_fit: median pairwise distance is 0 (more than half the "
                          "%d poses are identical); give sigma explicitly", n);
    return 0;
}

/* The uncentred training kernel into the upper triangle of K (n x n): the
 * Gram matrix, which the Gaussian kernel turns into squared distances, then
 * exp(-d^2 / (2 sigma^2)) once sigma is known (m->sigma). */
static int kernel_build(kpca_model *m, const kpca_desc *dd, double *K, mr_err *err)
{
    int n = m->n, ret;
    int threads = dd->threads > 0 ? dd->threads : 2;
    la_syrk_upper('N', n, m->dim, 1.0, m->X, n, 0.0, K, n);
    if (m->kernel != KERNEL_GAUSSIAN)
        return 0;
    upper_pass(K, m->xx, n, 0, 0.0, threads);
    double sigma = dd->sigma;
    if (sigma == 0.0 &&
        (ret = median_sigma(K, n, dd->sigma_scale > 0 ? dd->sigma_scale : 1.0, &sigma, err)) < 0)
        return ret;
    m->sigma = sigma;
    double inv = 1.0 / (2.0 * sigma * sigma);
    if (!isfinite(inv) || !(inv > 0.0))
        return mr_err_set(err, MR_ENUMERIC, NULL, 0,
                          "kpca_fit: sigma = %g cannot be used (1/(2 sigma^2) is %g); use "
                          "sigma = median", sigma, inv);
    upper_pass(K, m->xx, n, 1, inv, threads);
    return 0;
}

/* Centres K (upper triangle) in place, keeping what projections need: the
 * column means, their mean, the centred diagonal and its trace. Column
 * means come from the upper triangle; the largest off-diagonal entry tells
 * a usable Gaussian kernel from one that is the identity (every pose
 * orthogonal to every other). */
static int kernel_centre(kpca_model *m, double *K, mr_err *err)
{
    int n = m->n;
    double all = 0.0, kmax = 0.0;
    int finite = 1;
    for (int j = 0; j < n; j++) {
        const double *c = K + (size_t)j * n;
        double s = 0.0;
        for (int i = 0; i < j; i++) {
            s += c[i];
            m->colmean[i] += c[i];
            if (c[i] > kmax)
                kmax = c[i];
        }
        m->colmean[j] += s + c[j];
        finite &= isfinite(s + c[j]);
    }
    if (!finite)
        return mr_err_set(err, MR_ENUMERIC, NULL, 0,
                          "kpca_fit: the kernel matrix is not finite (extreme feature values?)");
    if (m->kernel == KERNEL_GAUSSIAN && kmax < 1e-12)
        return mr_err_set(err, MR_ENUMERIC, NULL, 0,
                          "kpca_fit: the kernel has no usable spectrum: with sigma = %g even the "
                          "two closest of the %d poses have kernel value %.3g, so every pose is "
                          "orthogonal to every other and nothing can be learned; use "
                          "sigma = median or a larger sigma", m->sigma, n, kmax);
    for (int i = 0; i < n; i++) {
        m->colmean[i] /= n;
        all += m->colmean[i];
    }
    all /= n;
    m->allmean = all;
    m->trace = 0.0;
    for (int j = 0; j < n; j++) {
        double *c = K + (size_t)j * n;
        double mj = m->colmean[j] - all;
        for (int i = 0; i <= j; i++)
            c[i] -= m->colmean[i] + mj;
        m->kcdiag[j] = c[j];
        m->trace += c[j];
    }
    return 0;
}

/* The top r eigenpairs of the centred kernel K: the rank, the eigenvalues,
 * the training embedding sqrt(lambda_k) u_k and alpha_k = u_k / sqrt(lambda_k). */
static int kernel_embed(kpca_model *m, const double *K, int r, double eig_tol, mr_err *err)
{
    int n = m->n;
    m->A = malloc((size_t)n * r * sizeof *m->A);
    m->Ytr = malloc((size_t)n * r * sizeof *m->Ytr);
    m->lam = malloc((size_t)r * sizeof *m->lam);
    if (!m->A || !m->Ytr || !m->lam)
        return fit_nomem(n, err);
    int rank = la_eig_embed(n, K, n, r, eig_tol, m->lam, m->A, n, m->Ytr, n, err);
    if (rank == 0)
        return mr_err_set(err, MR_ENUMERIC, NULL, 0,
                          "kpca_fit: the centred kernel has no positive eigenvalue: the %d poses "
                          "are identical, or sigma = %g is far larger than their distances; use "
                          "sigma = median", n, m->sigma);
    if (rank < 0)
        return rank;
    m->rank = rank;
    for (int k = 0; k < rank; k++) {
        double sq = sqrt(m->lam[k]);
        for (int i = 0; i < n; i++)
            m->A[i + (size_t)k * n] /= sq;
    }
    return 0;
}

/* Linear kernel: the input-space components V_k = sum_j alpha_jk (x_j - mu)
 * (dim x rank), which make its pre-image exact. */
static int linear_basis(kpca_model *m, mr_err *err)
{
    int n = m->n, dim = m->dim;
    double *Xc = malloc((size_t)n * dim * sizeof *Xc);
    m->Vin = malloc((size_t)dim * m->rank * sizeof *m->Vin);
    if (!Xc || !m->Vin) {
        free(Xc);
        return fit_nomem(n, err);
    }
    for (int j = 0; j < dim; j++)
        for (int i = 0; i < n; i++)
            Xc[i + (size_t)j * n] = m->X[i + (size_t)j * n] - m->mu[j];
    la_gemm('T', 'N', dim, m->rank, n, 1.0, Xc, n, m->A, n, 0.0, m->Vin, dim);
    free(Xc);
    return 0;
}

int kpca_fit(const kpca_desc *d, const double *X, int ldx, int n, int dim, kpca_model **out,
             mr_err *err)
{
    int ret = 0;
    kpca_model *m = NULL;
    double *K = NULL;
    kpca_desc dd = d ? *d : (kpca_desc){0};
    double t0 = mr_now_s();
    if (out)
        *out = NULL;
    if (!X || !out || n < 2 || dim < 1 || ldx < n || dd.r < 0 || dd.sigma < 0 || dd.sigma_scale < 0)
        return mr_err_set(err, MR_EARG, NULL, 0, "kpca_fit: bad arguments (n %d, dim %d, r %d)",
                          n, dim, dd.r);
    if (dd.landmarks > 0) {
        if (!(m = calloc(1, sizeof *m)))
            return fit_nomem(n, err);
        if ((ret = kpca_nys_fit(&dd, dd.landmarks, X, ldx, n, dim, &m->nys, err)) < 0)
            goto fail;
        *out = m;
        return 0;
    }
    int r = dd.r ? dd.r : 20;
    if (r > n - 1)
        r = n - 1;
    m = model_new(X, ldx, n, dim, dd.kernel);
    K = la_big_alloc((size_t)n * n * sizeof *K);
    if (!m || !K) {
        ret = fit_nomem(n, err);
        goto fail;
    }
    if ((ret = kernel_build(m, &dd, K, err)) < 0 || (ret = kernel_centre(m, K, err)) < 0)
        goto fail;
    double t1 = mr_now_s();
    m->build_s = t1 - t0;
    if ((ret = kernel_embed(m, K, r, dd.eig_tol, err)) < 0)
        goto fail;
    la_big_free(K);
    K = NULL;
    if (m->kernel == KERNEL_LINEAR && (ret = linear_basis(m, err)) < 0)
        goto fail;
    m->eig_s = mr_now_s() - t1;
    *out = m;
    m = NULL;
fail:
    kpca_destroy(m);
    la_big_free(K);
    return ret;
}

int kpca_rank(const kpca_model *m) { return m && m->nys ? kpca_nys_rank(m->nys) : m ? m->rank : 0; }
int kpca_landmarks(const kpca_model *m) { return m ? kpca_nys_landmarks(m->nys) : 0; }

int kpca_dim(const kpca_model *m)
{
    return m && m->nys ? kpca_nys_dim(m->nys) : m ? m->dim : 0;
}

double kpca_sigma(const kpca_model *m)
{
    if (m && m->nys)
        return kpca_nys_sigma(m->nys);
    return m && m->kernel == KERNEL_GAUSSIAN ? m->sigma : 0.0;
}

const double *kpca_train_embedding(const kpca_model *m)
{
    return m && m->nys ? kpca_nys_train_embedding(m->nys) : m ? m->Ytr : NULL;
}

void kpca_timings(const kpca_model *m, double *build_s, double *eig_s)
{
    if (m && m->nys) {
        kpca_nys_timings(m->nys, build_s, eig_s);
        return;
    }
    if (build_s)
        *build_s = m ? m->build_s : 0.0;
    if (eig_s)
        *eig_s = m ? m->eig_s : 0.0;
}

/* Centred kernel rows between the m rows of X and the training poses:
 * Kq (m x n, ld m). */
static int centred_kernel_rows(const kpca_model *md, const double *X, int ldx, int m,
                               double *Kq, mr_err *err)
{
    int n = md->n, ret;
    if (md->kernel == KERNEL_GAUSSIAN) {
        if ((ret = la_sqdist(X, ldx, m, md->X, n, n, md->dim, NULL, md->xx, Kq, m, err)) < 0)
            return ret;
        double inv = 1.0 / (2.0 * md->sigma * md->sigma);
        for (size_t i = 0; i < (size_t)m * n; i++)
            Kq[i] = exp(-Kq[i] * inv);
    } else {
        la_gemm('N', 'T', m, n, md->dim, 1.0, X, ldx, md->X, n, 0.0, Kq, m);
    }
    for (int q = 0; q < m; q++) {
        double s = 0.0;
        for (int i = 0; i < n; i++)
            s += Kq[q + (size_t)i * m];
        double rm = s / n - md->allmean;
        for (int i = 0; i < n; i++)
            Kq[q + (size_t)i * m] -= md->colmean[i] + rm;
    }
    return 0;
}

int kpca_project(const kpca_model *md, const double *X, int ldx, int m, double *Y, int ldy,
                 mr_err *err)
{
    if (md && md->nys)
        return kpca_nys_project(md->nys, X, ldx, m, Y, ldy, err);
    if (!md || !X || !Y || m <= 0 || ldx < m || ldy < m)
        return mr_err_set(err, MR_EARG, NULL, 0, "kpca_project: bad arguments (n %d)", m);
    int ret = 0;
    /* Blocks of rows bound the scratch to 512 x n. */
    int bs = m < 512 ? m : 512;
    double *Kq = la_big_alloc((size_t)bs * md->n * sizeof *Kq);
    if (!Kq)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "kpca_project: out of memory");
    for (int b0 = 0; b0 < m; b0 += bs) {
        int nb = m - b0 < bs ? m - b0 : bs;
        if ((ret = centred_kernel_rows(md, X + b0, ldx, nb, Kq, err)) < 0)
            break;
        la_gemm('N', 'N', nb, md->rank, md->n, 1.0, Kq, nb, md->A, md->n, 0.0, Y + b0, ldy);
    }
    la_big_free(Kq);
    return ret;
}

int kpca_check_preimage(preimage_method pm, mr_err *err)
{
    if (pm == PREIMAGE_DEFAULT || pm == PREIMAGE_KWOK_TSANG || pm == PREIMAGE_FIXED_POINT ||
        pm == PREIMAGE_LEARNED)
        return 0;
    return mr_err_set(err, MR_EARG, NULL, 0, "kernel PCA has no '%s' pre-image (use "
                      "kwok_tsang, fixed_point or learned)", preimage_method_name(pm));
}

int kpca_reconstruct(const kpca_model *md, const kpca_preimage_opts *o, int rr, const double *Y,
                     int ldy, int m, double *Xhat, int ldxh, mr_err *err)
{
    if (md && md->nys)
        return kpca_nys_reconstruct(md->nys, o, rr, Y, ldy, m, Xhat, ldxh, err);
    if (!md || !Y || !Xhat || m <= 0 || ldy < m || ldxh < m || rr < 1 || rr > md->rank)
        return mr_err_set(err, MR_EARG, NULL, 0,
                          "kpca_reconstruct: bad arguments (n %d, rr %d, rank %d)", m, rr,
                          md ? md->rank : 0);
    kpca_preimage_opts po = o ? *o : (kpca_preimage_opts){0};
    int n = md->n, dim = md->dim, ret = 0;
    if (md->kernel == KERNEL_LINEAR) {
        for (int c = 0; c < dim; c++)
            for (int q = 0; q < m; q++)
                Xhat[q + (size_t)c * ldxh] = md->mu[c];
        la_gemm('N', 'T', m, dim, rr, 1.0, Y, ldy, md->Vin, dim, 1.0, Xhat, ldxh);
        return 0;
    }
    preimage_method pm = po.method ? po.method : PREIMAGE_KWOK_TSANG;
    int k = po.k > 0 ? po.k : 10;
    if (k > n)
        k = n;
    if ((ret = kpca_check_preimage(pm, err)) < 0)
        return ret;
    if (pm == PREIMAGE_LEARNED)
        return preimage_learned(md->Ytr, n, n, rr, md->X, n, dim, Y, ldy, m,
                                po.ridge > 0 ? po.ridge : 1e-3, Xhat, ldxh, err);
    if ((ret = preimage_kwok_tsang_gauss(md->X, n, n, dim, md->Ytr, n, md->kcdiag, md->sigma, k,
                                         rr, Y, ldy, m, Xhat, ldxh, err)) < 0)
        return ret;
    if (pm == PREIMAGE_KWOK_TSANG)
        return 0;
    /* Fixed point from the Kwok-Tsang result, all queries at once. The
     * projected point is sum_i g_i phi(x_i) with g = A y + (1 - sum A y) / n
     * (centring undone): G = Y A^T (m x n), then each row shifted. */
    double *G = la_big_alloc((size_t)m * n * sizeof *G);
    if (!G)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "kpca_reconstruct: out of memory");
    la_gemm('N', 'T', m, n, rr, 1.0, Y, ldy, md->A, n, 0.0, G, m);
    for (int q = 0; q < m; q++) {
        double sg = 0.0;
        for (int i = 0; i < n; i++)
            sg += G[q + (size_t)i * m];
        double sh = (1.0 - sg) / n;
        for (int i = 0; i < n; i++)
            G[q + (size_t)i * m] += sh;
    }
    int max_iter = po.fp_max_iter > 0 ? po.fp_max_iter : 100;
    double tol = po.fp_tol > 0 ? po.fp_tol : 1e-6;
    int it = preimage_fixed_point_batch(md->X, n, n, dim, G, m, m, md->sigma, max_iter, tol,
                                        Xhat, ldxh, err);
    la_big_free(G);
    if (it < 0)
        return it;
    if (it >= max_iter) /* some pose still moving at the cap: not a pre-image */
        return mr_err_set(err, MR_ENUMERIC, NULL, 0,
                          "kpca: the fixed-point pre-image did not converge in max_iter = %d "
                          "iterations (tol = %g); raise max_iter or tol, or use "
                          "preimage = kwok_tsang or learned", max_iter, tol);
    return 0;
}

int kpca_explained_variance(const kpca_model *m, double *ratio, int k)
{
    if (!m || !ratio || k < 0)
        return MR_EARG;
    double trace = m->trace;
    const double *lam = m->nys ? kpca_nys_eigenvalues(m->nys, &trace) : m->lam;
    int rank = kpca_rank(m), w = k < rank ? k : rank;
    for (int i = 0; i < k; i++)
        ratio[i] = (i < w && trace > 0) ? lam[i] / trace : 0.0;
    return w;
}

void kpca_destroy(kpca_model *m)
{
    if (!m)
        return;
    kpca_nys_destroy(m->nys);
    free(m->X);
    free(m->xx);
    free(m->A);
    free(m->Ytr);
    free(m->lam);
    free(m->colmean);
    free(m->kcdiag);
    free(m->mu);
    free(m->Vin);
    free(m);
}
