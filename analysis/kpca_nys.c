/* kpca_nys: landmark (Nystroem) kernel PCA: the landmarks, the two passes
 * over blocks of training rows, projection and pre-images; see kpca_nys.h. */
#include "analysis/kpca_nys.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/la.h"
#include "analysis/la_eig.h"
#include "analysis/landmarks.h"
#include "analysis/preimage.h"
#include "core/clock.h"
#include "core/par.h"

/* Added to K_mm's diagonal, relative to its largest entry, before the
 * Cholesky factor (the Gaussian kernel of close poses is near singular). */
#define NYS_JITTER 1e-10
/* Linear kernel: eigenvalues of K_mm below this share of the largest are
 * dropped from the feature map (their S^-1/2 would amplify rounding). */
#define NYS_KMM_TOL 1e-10
/* Rows of the training (or query) block: about 2^22 doubles (32 MB) of kernel. */
#define NYS_BLOCK_DOUBLES ((size_t)1 << 22)

struct kpca_nys {
    int n, dim, m, mk, rank, threads;
    kernel_type kernel;
    double sigma;
    int *lidx;       /* m landmark indices into the training rows, ascending */
    double *X;       /* n x dim training poses, ld n (Kwok-Tsang) */
    double *XL;      /* m x dim landmark poses, ld m */
    double *xxL;     /* m: their row norms squared */
    double *T;       /* m x mk: R^-1 (mk = m), or U S^-1/2 for the linear kernel; the
                        feature map is f(x) = T^T k_m(x) */
    double *W;       /* mk x rank: the principal axes in feature space */
    double *P;       /* m x rank: T W, so y = P^T k_m(x) - c */
    double *c;       /* rank: P^T s / n */
    double *fbar;    /* mk: mean training feature */
    double *g0;      /* m: T fbar, the landmark weights of the mean feature */
    double *Ytr;     /* n x rank: training embedding */
    double *YL;      /* m x rank: the landmarks' rows of Ytr */
    double *kcdiag;  /* n: |f_c(x_i)|^2, the centred Nystroem kernel's diagonal */
    double *lam;     /* rank */
    double trace;
    double *mu;      /* dim: mean training pose */
    double *Vin;     /* dim x rank: linear kernel, X_m^T P */
    double build_s, eig_s;
};

static int nomem(const char *where, int n, int m, mr_err *err)
{
    return mr_err_set(err, MR_ENOMEM, NULL, 0, "%s: out of memory (n %d, %d landmarks: %.0f MB "
                      "for the m x m matrices)", where, n, m, 4.0 * m * m * 8 / 1e6);
}

/* v[i] = exp(f v[i]) for i < len, split over threads (part t of nt). */
typedef struct exp_block {
    double *v;
    size_t len;
    double f;
} exp_block;

static void exp_part(void *arg, int t, int nt)
{
    const exp_block *e = arg;
    size_t lo = e->len * t / nt, hi = e->len * (t + 1) / nt;
    for (size_t i = lo; i < hi; i++)
        e->v[i] = exp(e->v[i] * e->f);
}

/* The kernel between the nb rows of Xb (ldx) and the landmarks: out (nb x m, ld nb). */
static int kernel_block(const kpca_nys *md, const double *Xb, int ldx, int nb, double *out,
                        mr_err *err)
{
    int m = md->m, ret;
    if (md->kernel != KERNEL_GAUSSIAN) {
        la_gemm('N', 'T', nb, m, md->dim, 1.0, Xb, ldx, md->XL, m, 0.0, out, nb);
        return 0;
    }
    if ((ret = la_sqdist(Xb, ldx, nb, md->XL, m, m, md->dim, NULL, md->xxL, out, nb, err)) < 0)
        return ret;
    exp_block ex = { out, (size_t)nb * m, -1.0 / (2.0 * md->sigma * md->sigma) };
    par_run(md->threads, exp_part, &ex);
    return 0;
}

/* The model with copies of X, the landmarks and the mean pose. */
static int model_new(const double *X, int ldx, int n, int dim, int m, kernel_type kernel,
                     int choice, int threads, kpca_nys **out)
{
    kpca_nys *md = calloc(1, sizeof *md);
    if (!md)
        return MR_ENOMEM;
    *out = md;
    md->n = n;
    md->dim = dim;
    md->m = m;
    md->kernel = kernel;
    md->threads = threads > 0 ? threads : 2;
    md->lidx = malloc((size_t)m * sizeof *md->lidx);
    md->X = malloc((size_t)n * dim * sizeof *md->X);
    md->XL = malloc((size_t)m * dim * sizeof *md->XL);
    md->xxL = malloc((size_t)m * sizeof *md->xxL);
    md->mu = calloc((size_t)dim, sizeof *md->mu);
    md->kcdiag = malloc((size_t)n * sizeof *md->kcdiag);
    if (!md->lidx || !md->X || !md->XL || !md->xxL || !md->mu || !md->kcdiag ||
        landmarks_choose(choice, X, ldx, n, dim, m, md->lidx) < 0)
        return MR_ENOMEM;
    for (int j = 0; j < dim; j++) {
        const double *src = X + (size_t)j * ldx;
        memcpy(md->X + (size_t)j * n, src, (size_t)n * sizeof *md->X);
        double s = 0.0;
        for (int i = 0; i < n; i++)
            s += src[i];
        md->mu[j] = s / n;
        for (int l = 0; l < m; l++)
            md->XL[l + (size_t)j * m] = src[md->lidx[l]];
    }
    la_row_sqnorms(md->XL, m, m, dim, md->xxL);
    return 0;
}

/* sigma: the given one, or scale x the median pairwise distance among the landmarks. */
static int pick_sigma(kpca_nys *md, const kpca_desc *d, mr_err *err)
{
    int m = md->m, ret = 0;
    if (md->kernel != KERNEL_GAUSSIAN || d->sigma > 0.0) {
        md->sigma = md->kernel == KERNEL_GAUSSIAN ? d->sigma : 0.0;
        return 0;
    }
    if (m < 2)
        return mr_err_set(err, MR_EARG, NULL, 0, "kpca: sigma = median needs 2 landmarks or more");
    double *D = la_big_alloc((size_t)m * m * sizeof *D);
    if (!D)
        return nomem("kpca_fit", md->n, m, err);
    if ((ret = la_sqdist(md->XL, m, m, md->XL, m, m, md->dim, md->xxL, md->xxL, D, m, err)) < 0)
        goto done;
    size_t c = 0, np = (size_t)m * (m - 1) / 2;
    for (int j = 1; j < m; j++) /* the strict upper triangle, packed in place */
        for (int i = 0; i < j; i++)
            D[c++] = D[i + (size_t)j * m];
    md->sigma = (d->sigma_scale > 0 ? d->sigma_scale : 1.0) * sqrt(la_select(D, np, np / 2));
    if (!(md->sigma > 0.0))
        ret = mr_err_set(err, MR_ENUMERIC, NULL, 0, "kpca_fit: median pairwise distance of the "
                         "%d landmarks is 0; give sigma explicitly", m);
done:
    la_big_free(D);
    return ret;
}

/* The linear kernel's K_mm has rank <= dim, which a jitter would bias: T = U
 * S^-1/2 over its eigenvalues above NYS_KMM_TOL of the largest (mk of them). */
static int feature_map_eig(kpca_nys *md, mr_err *err)
{
    int m = md->m, ret;
    double *K = la_big_alloc((size_t)m * m * sizeof *K);
    double *s = malloc((size_t)m * sizeof *s);
    md->T = la_big_alloc((size_t)m * m * sizeof *md->T);
    if (!K || !s || !md->T) {
        ret = nomem("kpca_fit", md->n, m, err);
        goto done;
    }
    if ((ret = kernel_block(md, md->XL, m, m, K, err)) < 0 ||
        (ret = la_eig_top_dsyevr(m, K, m, m, s, md->T, m, err)) < 0)
        goto done;
    int mk = 0;
    while (mk < m && s[mk] > NYS_KMM_TOL * s[0])
        mk++;
    if (mk == 0) {
        ret = mr_err_set(err, MR_ENUMERIC, NULL, 0, "kpca_fit: the landmarks' kernel has no "
                         "positive eigenvalue (sigma = %g); use sigma = median", md->sigma);
        goto done;
    }
    for (int k = 0; k < mk; k++) {
        double f = 1.0 / sqrt(s[k]);
        for (int i = 0; i < m; i++)
            md->T[i + (size_t)k * m] *= f;
    }
    md->mk = mk;
done:
    la_big_free(K);
    free(s);
    return ret;
}

/* T = R^-1 with K_mm + eps I = R^T R (Cholesky), eps = NYS_JITTER x the
 * largest diagonal entry, 100 times more on each retry while the sum is not
 * numerically positive definite; the linear kernel: feature_map_eig. */
static int feature_map(kpca_nys *md, mr_err *err)
{
    int m = md->m, ret;
    if (md->kernel == KERNEL_LINEAR)
        return feature_map_eig(md, err);
    double *K = la_big_alloc((size_t)m * m * sizeof *K);
    md->T = la_big_alloc((size_t)m * m * sizeof *md->T);
    if (!K || !md->T) {
        ret = nomem("kpca_fit", md->n, m, err);
        goto done;
    }
    if ((ret = kernel_block(md, md->XL, m, m, K, err)) < 0)
        goto done;
    double dmax = 0.0, eps = 0.0;
    for (int i = 0; i < m; i++)
        dmax = fmax(dmax, K[i + (size_t)i * m]);
    ret = MR_ENUMERIC;
    for (int t = 0; t < 5 && ret == MR_ENUMERIC; t++) {
        eps = NYS_JITTER * dmax * pow(100.0, t);
        memcpy(md->T, K, (size_t)m * m * sizeof *K);
        for (int i = 0; i < m; i++)
            md->T[i + (size_t)i * m] += eps;
        ret = la_chol_inv_upper(m, md->T, m, NULL);
    }
    if (ret < 0)
        ret = mr_err_set(err, ret, NULL, 0, "kpca_fit: the %d landmarks' kernel is not positive "
                         "definite even with %g added to its diagonal (sigma = %g)", m, eps,
                         md->sigma);
    md->mk = m;
done:
    la_big_free(K);
    return ret;
}

/* Rows per block for a kernel against m landmarks. */
static int block_rows(int n, int m)
{
    size_t b = NYS_BLOCK_DOUBLES / (size_t)m;
    return b < 1 ? 1 : b > (size_t)n ? n : (int)b;
}

/* Pass 1: M = K_mn K_nm (upper triangle, m x m) and s = K_nm^T 1. */
static int pass_gram(const kpca_nys *md, double *M, double *s, mr_err *err)
{
    int n = md->n, m = md->m, bs = block_rows(n, m), ret = 0;
    double *Kb = la_big_alloc((size_t)bs * m * sizeof *Kb);
    if (!Kb)
        return nomem("kpca_fit", n, m, err);
    memset(s, 0, (size_t)m * sizeof *s);
    for (int b0 = 0; b0 < n; b0 += bs) {
        int nb = n - b0 < bs ? n - b0 : bs;
        if ((ret = kernel_block(md, md->X + b0, n, nb, Kb, err)) < 0)
            break;
        la_syrk_upper('T', m, nb, 1.0, Kb, nb, b0 ? 1.0 : 0.0, M, m);
        for (int j = 0; j < m; j++) {
            double a = 0.0;
            for (int i = 0; i < nb; i++)
                a += Kb[i + (size_t)j * nb];
            s[j] += a;
        }
    }
    la_big_free(Kb);
    return ret;
}

/* The eigen step: C = T^T (M - s s^T / n) T, its top r pairs; W, lam, rank,
 * P = T W, fbar = T^T s / n, c = W^T fbar, g0 = T fbar. */
static int principal_axes(kpca_nys *md, double *M, const double *s, int r, double eig_tol,
                          mr_err *err)
{
    int n = md->n, m = md->m, mk = md->mk, ret = 0;
    if (r > mk)
        r = mk;
    double *Tm = la_big_alloc((size_t)m * mk * sizeof *Tm);
    double *C = la_big_alloc((size_t)mk * mk * sizeof *C);
    md->W = malloc((size_t)mk * r * sizeof *md->W);
    md->lam = malloc((size_t)r * sizeof *md->lam);
    md->fbar = malloc((size_t)mk * sizeof *md->fbar);
    md->g0 = malloc((size_t)m * sizeof *md->g0);
    if (!Tm || !C || !md->W || !md->lam || !md->fbar || !md->g0) {
        ret = nomem("kpca_fit", n, m, err);
        goto done;
    }
    for (int j = 0; j < m; j++)
        for (int i = 0; i <= j; i++)
            M[i + (size_t)j * m] -= s[i] * s[j] / n;
    la_symm_upper(m, mk, 1.0, M, m, md->T, m, 0.0, Tm, m);
    la_gemm('T', 'N', mk, mk, m, 1.0, md->T, m, Tm, m, 0.0, C, mk);
    if ((ret = la_eig_top(mk, C, mk, r, &(la_eig_opts){.tol = eig_tol}, md->lam, md->W, mk, NULL,
                          err)) < 0)
        goto done;
    int rank = 0;
    while (rank < r && md->lam[rank] > 0.0 && md->lam[rank] > 1e-10 * md->lam[0])
        rank++;
    if (rank == 0) {
        ret = mr_err_set(err, MR_ENUMERIC, NULL, 0, "kpca_fit: the centred landmark kernel has "
                         "no positive eigenvalue: the poses are identical, or sigma = %g is far "
                         "larger than their distances; use sigma = median", md->sigma);
        goto done;
    }
    md->rank = rank;
    md->P = malloc((size_t)m * rank * sizeof *md->P);
    md->c = malloc((size_t)rank * sizeof *md->c);
    if (!md->P || !md->c) {
        ret = nomem("kpca_fit", n, m, err);
        goto done;
    }
    la_gemm('N', 'N', m, rank, mk, 1.0, md->T, m, md->W, mk, 0.0, md->P, m);
    la_gemm('T', 'N', mk, 1, m, 1.0 / n, md->T, m, s, m, 0.0, md->fbar, mk);
    la_gemm('T', 'N', rank, 1, mk, 1.0, md->W, mk, md->fbar, mk, 0.0, md->c, rank);
    la_gemm('N', 'N', m, 1, mk, 1.0, md->T, m, md->fbar, mk, 0.0, md->g0, m);
done:
    la_big_free(Tm);
    la_big_free(C);
    return ret;
}

/* Pass 2: each training row's centred feature f_c = T^T k_m(x) - fbar, its
 * squared norm (kcdiag) and embedding W^T f_c (Ytr); the trace; YL. */
static int pass_embed(kpca_nys *md, mr_err *err)
{
    int n = md->n, m = md->m, mk = md->mk, rank = md->rank, bs = block_rows(n, m), ret = 0;
    double *Kb = la_big_alloc((size_t)bs * m * sizeof *Kb);
    /* The linear kernel's T (m x mk) is a full matrix: F = Kb T in Fb; the
     * Gaussian's T = R^-1 is upper triangular (feature_map): F = Kb T in place. */
    int lin = md->kernel == KERNEL_LINEAR;
    double *Fb = lin ? la_big_alloc((size_t)bs * mk * sizeof *Fb) : Kb;
    md->Ytr = malloc((size_t)n * rank * sizeof *md->Ytr);
    md->YL = malloc((size_t)m * rank * sizeof *md->YL);
    if (!Kb || !Fb || !md->Ytr || !md->YL) {
        ret = nomem("kpca_fit", n, m, err);
        goto done;
    }
    md->trace = 0.0;
    for (int b0 = 0; b0 < n; b0 += bs) {
        int nb = n - b0 < bs ? n - b0 : bs;
        if ((ret = kernel_block(md, md->X + b0, n, nb, Kb, err)) < 0)
            goto done;
        if (lin)
            la_gemm('N', 'N', nb, mk, m, 1.0, Kb, nb, md->T, m, 0.0, Fb, nb);
        else
            la_trmm_right_upper(nb, m, md->T, m, Kb, nb);
        for (int k = 0; k < mk; k++)
            for (int i = 0; i < nb; i++)
                Fb[i + (size_t)k * nb] -= md->fbar[k];
        la_row_sqnorms(Fb, nb, nb, mk, md->kcdiag + b0);
        la_gemm('N', 'N', nb, rank, mk, 1.0, Fb, nb, md->W, mk, 0.0, md->Ytr + b0, n);
        for (int i = 0; i < nb; i++)
            md->trace += md->kcdiag[b0 + i];
    }
    for (int k = 0; k < rank; k++)
        for (int l = 0; l < m; l++)
            md->YL[l + (size_t)k * m] = md->Ytr[md->lidx[l] + (size_t)k * n];
done:
    if (Fb != Kb)
        la_big_free(Fb);
    la_big_free(Kb);
    return ret;
}

int kpca_nys_fit(const kpca_desc *d, int m, const double *X, int ldx, int n, int dim,
                 kpca_nys **out, mr_err *err)
{
    kpca_desc dd = d ? *d : (kpca_desc){0};
    kpca_nys *md = NULL;
    double *M = NULL, *s = NULL;
    double t0 = mr_now_s();
    if (out)
        *out = NULL;
    if (!X || !out || n < 2 || dim < 1 || ldx < n || m < 1 || dd.r < 0 || dd.sigma < 0)
        return mr_err_set(err, MR_EARG, NULL, 0, "kpca_fit: bad arguments (n %d, dim %d, "
                          "landmarks %d)", n, dim, m);
    if (m > n)
        m = n;
    int r = dd.r ? dd.r : 20, ret;
    if (r > n - 1)
        r = n - 1;
    if ((ret = model_new(X, ldx, n, dim, m, dd.kernel, dd.landmark_choice, dd.threads, &md)) < 0) {
        ret = nomem("kpca_fit", n, m, err);
        goto fail;
    }
    M = la_big_alloc((size_t)m * m * sizeof *M);
    s = malloc((size_t)m * sizeof *s);
    if (!M || !s) {
        ret = nomem("kpca_fit", n, m, err);
        goto fail;
    }
    if ((ret = pick_sigma(md, &dd, err)) < 0 || (ret = feature_map(md, err)) < 0 ||
        (ret = pass_gram(md, M, s, err)) < 0)
        goto fail;
    double t1 = mr_now_s();
    if ((ret = principal_axes(md, M, s, r, dd.eig_tol, err)) < 0)
        goto fail;
    md->eig_s = mr_now_s() - t1;
    if ((ret = pass_embed(md, err)) < 0)
        goto fail;
    if (md->kernel == KERNEL_LINEAR) {
        if (!(md->Vin = malloc((size_t)dim * md->rank * sizeof *md->Vin))) {
            ret = nomem("kpca_fit", n, m, err);
            goto fail;
        }
        la_gemm('T', 'N', dim, md->rank, m, 1.0, md->XL, m, md->P, m, 0.0, md->Vin, dim);
    }
    md->build_s = mr_now_s() - t0 - md->eig_s;
    *out = md;
    md = NULL;
fail:
    kpca_nys_destroy(md);
    la_big_free(M);
    free(s);
    return ret;
}

int kpca_nys_rank(const kpca_nys *m) { return m ? m->rank : 0; }
int kpca_nys_landmarks(const kpca_nys *m) { return m ? m->m : 0; }
int kpca_nys_dim(const kpca_nys *m) { return m ? m->dim : 0; }
double kpca_nys_sigma(const kpca_nys *m) { return m ? m->sigma : 0.0; }
const double *kpca_nys_train_embedding(const kpca_nys *m) { return m ? m->Ytr : NULL; }

void kpca_nys_timings(const kpca_nys *m, double *build_s, double *eig_s)
{
    if (build_s)
        *build_s = m ? m->build_s : 0.0;
    if (eig_s)
        *eig_s = m ? m->eig_s : 0.0;
}

int kpca_nys_project(const kpca_nys *md, const double *X, int ldx, int q, double *Y, int ldy,
                     mr_err *err)
{
    if (!md || !X || !Y || q <= 0 || ldx < q || ldy < q)
        return mr_err_set(err, MR_EARG, NULL, 0, "kpca_project: bad arguments (n %d)", q);
    int m = md->m, bs = block_rows(q, m), ret = 0;
    double *Kb = la_big_alloc((size_t)bs * m * sizeof *Kb);
    if (!Kb)
        return nomem("kpca_project", q, m, err);
    for (int b0 = 0; b0 < q; b0 += bs) {
        int nb = q - b0 < bs ? q - b0 : bs;
        if ((ret = kernel_block(md, X + b0, ldx, nb, Kb, err)) < 0)
            break;
        la_gemm('N', 'N', nb, md->rank, m, 1.0, Kb, nb, md->P, m, 0.0, Y + b0, ldy);
        for (int k = 0; k < md->rank; k++)
            for (int i = 0; i < nb; i++)
                Y[b0 + i + (size_t)k * ldy] -= md->c[k];
    }
    la_big_free(Kb);
    return ret;
}

/* The fixed point over the landmarks from the Kwok-Tsang result in Xhat, in
 * blocks of queries: G = Y P^T + 1 g0^T (weights of the landmarks). */
static int fixed_point(const kpca_nys *md, const kpca_preimage_opts *po, int rr, const double *Y,
                       int ldy, int q, double *Xhat, int ldxh, mr_err *err)
{
    int m = md->m, bs = block_rows(q, m), it = 0;
    int max_iter = po->fp_max_iter > 0 ? po->fp_max_iter : 100;
    double tol = po->fp_tol > 0 ? po->fp_tol : 1e-6;
    double *G = la_big_alloc((size_t)bs * m * sizeof *G);
    if (!G)
        return nomem("kpca_reconstruct", q, m, err);
    for (int b0 = 0; b0 < q && it >= 0 && it < max_iter; b0 += bs) {
        int nb = q - b0 < bs ? q - b0 : bs;
        la_gemm('N', 'T', nb, m, rr, 1.0, Y + b0, ldy, md->P, m, 0.0, G, nb);
        for (int j = 0; j < m; j++)
            for (int i = 0; i < nb; i++)
                G[i + (size_t)j * nb] += md->g0[j];
        it = preimage_fixed_point_batch(md->XL, m, m, md->dim, G, nb, nb, md->sigma, max_iter,
                                        tol, Xhat + b0, ldxh, err);
    }
    la_big_free(G);
    if (it >= max_iter)
        return mr_err_set(err, MR_ENUMERIC, NULL, 0, "kpca (%d landmarks): the fixed-point "
                          "pre-image did not converge in max_iter = %d iterations (tol = %g); "
                          "raise max_iter or tol, or use preimage = kwok_tsang or learned", m,
                          max_iter, tol);
    return it < 0 ? it : 0;
}

int kpca_nys_reconstruct(const kpca_nys *md, const kpca_preimage_opts *o, int rr,
                         const double *Y, int ldy, int q, double *Xhat, int ldxh, mr_err *err)
{
    if (!md || !Y || !Xhat || q <= 0 || ldy < q || ldxh < q || rr < 1 || rr > md->rank)
        return mr_err_set(err, MR_EARG, NULL, 0,
                          "kpca_reconstruct: bad arguments (n %d, rr %d, rank %d)", q, rr,
                          md ? md->rank : 0);
    kpca_preimage_opts po = o ? *o : (kpca_preimage_opts){0};
    int n = md->n, dim = md->dim, ret;
    if (md->kernel == KERNEL_LINEAR) {
        for (int c = 0; c < dim; c++)
            for (int i = 0; i < q; i++)
                Xhat[i + (size_t)c * ldxh] = md->mu[c];
        la_gemm('N', 'T', q, dim, rr, 1.0, Y, ldy, md->Vin, dim, 1.0, Xhat, ldxh);
        return 0;
    }
    preimage_method pm = po.method ? po.method : PREIMAGE_KWOK_TSANG;
    if ((ret = kpca_check_preimage(pm, err)) < 0)
        return ret;
    if (pm == PREIMAGE_LEARNED)
        return preimage_learned(md->YL, md->m, md->m, rr, md->XL, md->m, dim, Y, ldy, q,
                                po.ridge > 0 ? po.ridge : 1e-3, Xhat, ldxh, err);
    int k = po.k > 0 ? po.k : 10;
    if (k > n)
        k = n;
    if ((ret = preimage_kwok_tsang_gauss(md->X, n, n, dim, md->Ytr, n, md->kcdiag, md->sigma, k,
                                         rr, Y, ldy, q, Xhat, ldxh, err)) < 0)
        return ret;
    return pm == PREIMAGE_FIXED_POINT ? fixed_point(md, &po, rr, Y, ldy, q, Xhat, ldxh, err) : 0;
}

const double *kpca_nys_eigenvalues(const kpca_nys *m, double *trace)
{
    *trace = m ? m->trace : 0.0;
    return m ? m->lam : NULL;
}

void kpca_nys_destroy(kpca_nys *m)
{
    if (!m)
        return;
    free(m->lidx);
    free(m->X);
    free(m->XL);
    free(m->xxL);
    la_big_free(m->T);
    free(m->W);
    free(m->P);
    free(m->c);
    free(m->fbar);
    free(m->g0);
    free(m->Ytr);
    free(m->YL);
    free(m->kcdiag);
    free(m->lam);
    free(m->mu);
    free(m->Vin);
    free(m);
}
