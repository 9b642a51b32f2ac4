/* la_eig: see la_eig.h. The phases of the block Krylov iteration, each a
 * function over its state (struct krylov), and la_eig_top driving them. */
#include "analysis/la_eig.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/la.h"

/* Extends Tf = Q^T A Q (ld mmax) with the columns m0..m-1: Tf[:, m0:m] =
 * Q^T W[:, m0:m], mirrored into the rows (symmetric by construction). */
static void extend_t(int n, int m0, int m, int mmax, const double *Q, const double *W, double *Tf)
{
    la_gemm('T', 'N', m, m - m0, n, 1.0, Q, n, W + (size_t)m0 * n, n, 0.0,
            Tf + (size_t)m0 * mmax, mmax);
    for (int j = m0; j < m; j++)
        for (int i = 0; i < m0; i++)
            Tf[j + (size_t)i * mmax] = Tf[i + (size_t)j * mmax];
    for (int j = m0; j < m; j++)
        for (int i = m0; i < j; i++)
            Tf[i + (size_t)j * mmax] = Tf[j + (size_t)i * mmax] =
                0.5 * (Tf[i + (size_t)j * mmax] + Tf[j + (size_t)i * mmax]);
}

/* la_eig_top's block Krylov iteration (block Lanczos with full
 * reorthogonalisation) with thick restarts: the basis [Q0, A Q0, A^2 Q0, ...]
 * grows a block of b columns per product with A, up to mmax columns; after
 * each block a Rayleigh-Ritz step gives Ritz pairs and their true residuals
 * |A u - theta u| (A u is known from the stored products, no extra
 * multiply). When the basis is full it restarts from the best b Ritz
 * vectors (and their images). */
typedef struct krylov {
    int n, k, b, mmax;
    const double *A;
    int lda;
    double *Q, *W;   /* n x mmax: the basis and A times it */
    double *T;       /* m x m: the Ritz problem, then its eigenvectors */
    double *Tf;      /* mmax x mmax: Q^T A Q as far as it is filled */
    double *U, *AU;  /* n x b: the leading Ritz vectors and their images */
    double *C;       /* mmax x b: Gram-Schmidt coefficients */
    double *theta;   /* mmax: Ritz values, descending */
    double *tau;     /* b: QR scalars */
} krylov;

static void krylov_free(krylov *kr)
{
    la_big_free(kr->Q);
    la_big_free(kr->W);
    free(kr->U);
    free(kr->AU);
    free(kr->T);
    free(kr->Tf);
    free(kr->C);
    free(kr->theta);
    free(kr->tau);
    kr->Q = kr->W = kr->U = kr->AU = kr->T = kr->Tf = kr->C = kr->theta = kr->tau = NULL;
}

static int krylov_alloc(krylov *kr, mr_err *err)
{
    int n = kr->n, b = kr->b, mmax = kr->mmax;
    kr->Q = la_big_alloc((size_t)n * mmax * sizeof *kr->Q);
    kr->W = la_big_alloc((size_t)n * mmax * sizeof *kr->W);
    kr->U = malloc((size_t)n * b * sizeof *kr->U);
    kr->AU = malloc((size_t)n * b * sizeof *kr->AU);
    kr->T = malloc((size_t)mmax * mmax * sizeof *kr->T);
    kr->Tf = malloc((size_t)mmax * mmax * sizeof *kr->Tf);
    kr->C = malloc((size_t)mmax * b * sizeof *kr->C);
    kr->theta = malloc((size_t)mmax * sizeof *kr->theta);
    kr->tau = malloc((size_t)b * sizeof *kr->tau);
    if (!kr->Q || !kr->W || !kr->U || !kr->AU || !kr->T || !kr->Tf || !kr->C || !kr->theta ||
        !kr->tau)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "la_eig_top: out of memory (n %d, basis %d)",
                          n, mmax);
    return 0;
}

/* The first block: b random columns, orthonormalised, and A times them. */
static int krylov_start(krylov *kr, unsigned long long seed, mr_err *err)
{
    int n = kr->n, b = kr->b, ret;
    la_randn(&seed, kr->Q, (size_t)n * b);
    if ((ret = la_orth(n, b, kr->Q, n, kr->tau, NULL, err)) < 0)
        return ret;
    la_symm_upper(n, b, 1.0, kr->A, kr->lda, kr->Q, n, 0.0, kr->W, n);
    return 0;
}

/* Rayleigh-Ritz on the first m basis columns (Tf known up to column m0):
 * Ritz values theta, the top k Ritz vectors U and their images AU, and the
 * largest relative residual |A u - theta u| / max|theta| of those k. */
static int krylov_ritz(krylov *kr, int m0, int m, double *worst, mr_err *err)
{
    int n = kr->n, k = kr->k, mmax = kr->mmax, ret;
    extend_t(n, m0, m, mmax, kr->Q, kr->W, kr->Tf);
    for (int j = 0; j < m; j++)
        memcpy(kr->T + (size_t)j * m, kr->Tf + (size_t)j * mmax, (size_t)m * sizeof *kr->T);
    if ((ret = la_eig_all_desc(m, kr->T, m, kr->theta, err)) < 0)
        return ret;
    la_gemm('N', 'N', n, k, m, 1.0, kr->Q, n, kr->T, m, 0.0, kr->U, n);
    la_gemm('N', 'N', n, k, m, 1.0, kr->W, n, kr->T, m, 0.0, kr->AU, n);
    const double *theta = kr->theta;
    double scale = fabs(theta[0]) > fabs(theta[m - 1]) ? fabs(theta[0]) : fabs(theta[m - 1]);
    if (scale == 0.0)
        scale = 1.0;
    *worst = 0.0;
    for (int j = 0; j < k; j++) {
        double ss = 0.0;
        const double *u = kr->U + (size_t)j * n, *au = kr->AU + (size_t)j * n;
        for (int i = 0; i < n; i++) {
            double r = au[i] - theta[j] * u[i];
            ss += r * r;
        }
        ss = sqrt(ss) / scale;
        if (ss > *worst)
            *worst = ss;
    }
    return 0;
}

/* Thick restart from the m-column basis: keep the best b Ritz vectors and
 * A times them; in that basis Q^T A Q is diagonal. */
static int krylov_restart(krylov *kr, int m, mr_err *err)
{
    int n = kr->n, b = kr->b, mmax = kr->mmax;
    double *Qn = malloc((size_t)n * b * sizeof *Qn);
    double *Wn = malloc((size_t)n * b * sizeof *Wn);
    if (!Qn || !Wn) {
        free(Qn);
        free(Wn);
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "la_eig_top: out of memory");
    }
    la_gemm('N', 'N', n, b, m, 1.0, kr->Q, n, kr->T, m, 0.0, Qn, n);
    la_gemm('N', 'N', n, b, m, 1.0, kr->W, n, kr->T, m, 0.0, Wn, n);
    memcpy(kr->Q, Qn, (size_t)n * b * sizeof *kr->Q);
    memcpy(kr->W, Wn, (size_t)n * b * sizeof *kr->W);
    free(Qn);
    free(Wn);
    for (int j = 0; j < b; j++)
        for (int i = 0; i < b; i++)
            kr->Tf[i + (size_t)j * mmax] = i == j ? kr->theta[j] : 0.0;
    return 0;
}

/* Z (columns m .. m + b - 1 of the basis) -= Q Q^T Z over the first m. */
static void krylov_project(krylov *kr, int m, double *Z)
{
    int n = kr->n, b = kr->b;
    la_gemm('T', 'N', m, b, n, 1.0, kr->Q, n, Z, n, 0.0, kr->C, m);
    la_gemm('N', 'N', n, b, m, -1.0, kr->Q, n, kr->C, m, 1.0, Z, n);
}

/* The next block after the first m columns: A times the last block,
 * orthogonalised against the basis twice (classical Gram-Schmidt, twice is
 * enough), then QR; and A times it. */
static int krylov_extend(krylov *kr, int m, mr_err *err)
{
    int n = kr->n, b = kr->b, ret;
    double *Z = kr->Q + (size_t)m * n;
    memcpy(Z, kr->W + (size_t)(m - b) * n, (size_t)n * b * sizeof *Z);
    for (int pass = 0; pass < 2; pass++)
        krylov_project(kr, m, Z);
    double rmin = 0.0;
    if ((ret = la_orth(n, b, Z, n, kr->tau, &rmin, err)) < 0)
        return ret;
    if (rmin < 1e-6) {
        /* A (nearly) rank-deficient block: QR completes it with columns
         * that need not be orthogonal to the basis, so project once more
         * (the Krylov space is close to invariant here). */
        krylov_project(kr, m, Z);
        if ((ret = la_orth(n, b, Z, n, kr->tau, NULL, err)) < 0)
            return ret;
    }
    la_symm_upper(n, b, 1.0, kr->A, kr->lda, Z, n, 0.0, kr->W + (size_t)m * n, n);
    return 0;
}

int la_eig_top(int n, const double *A, int lda, int k, const la_eig_opts *opts,
               double *w, double *V, int ldv, la_eig_info *info, mr_err *err)
{
    int ret = 0;
    krylov kr = {0};
    la_eig_info inf = {0};
    if (n <= 0 || k <= 0 || k > n || lda < n || ldv < n)
        return mr_err_set(err, MR_EARG, NULL, 0, "la_eig_top: bad size n %d k %d", n, k);
    double tol = opts && opts->tol > 0 ? opts->tol : 1e-8;
    int max_iter = opts && opts->max_iter > 0 ? opts->max_iter : 60;
    int p = opts && opts->oversample > 0 ? opts->oversample : 10;
    unsigned long long seed = opts ? opts->seed : 0; /* 0: la_randn's fixed default */
    int b = k + p;
    int mmax = 6 * b;
    if (mmax < 3 * b + 60)
        mmax = 3 * b + 60;
    mmax = (mmax / b) * b;
    if (n <= 2 * mmax)
        goto fallback;
    kr = (krylov){.n = n, .k = k, .b = b, .mmax = mmax, .A = A, .lda = lda};
    if ((ret = krylov_alloc(&kr, err)) < 0 || (ret = krylov_start(&kr, seed, err)) < 0)
        goto fail;
    inf.iterations = 1;
    int m = b;  /* columns in the basis */
    int m0 = 0; /* columns of Tf already filled */
    for (;;) {
        if ((ret = krylov_ritz(&kr, m0, m, &inf.max_resid, err)) < 0)
            goto fail;
        m0 = m;
        if (inf.max_resid <= tol) {
            for (int j = 0; j < k; j++) {
                w[j] = kr.theta[j];
                memcpy(V + (size_t)j * ldv, kr.U + (size_t)j * n, (size_t)n * sizeof *V);
            }
            goto done;
        }
        if (inf.iterations >= max_iter)
            break;
        if (m + b > mmax) {
            if ((ret = krylov_restart(&kr, m, err)) < 0)
                goto fail;
            m = m0 = b;
        }
        if ((ret = krylov_extend(&kr, m, err)) < 0)
            goto fail;
        inf.iterations++;
        m += b;
    }
    krylov_free(&kr);
fallback:
    inf.fell_back = 1;
    if ((ret = la_eig_top_dsyevr(n, A, lda, k, w, V, ldv, err)) < 0)
        goto fail;
    inf.max_resid = 0.0; /* not measured for dsyevr */
done:
    if (info)
        *info = inf;
fail:
    krylov_free(&kr);
    return ret;
}

int la_eig_embed(int n, const double *A, int lda, int k, double tol, double *w, double *V,
                 int ldv, double *Y, int ldy, mr_err *err)
{
    int ret = la_eig_top(n, A, lda, k, &(la_eig_opts){.tol = tol}, w, V, ldv, NULL, err);
    if (ret < 0)
        return ret;
    int rank = 0;
    while (rank < k && w[rank] > 0.0 && w[rank] > 1e-10 * w[0])
        rank++;
    for (int q = 0; q < rank; q++) {
        double sq = sqrt(w[q]);
        for (int i = 0; i < n; i++)
            Y[i + (size_t)q * ldy] = V[i + (size_t)q * ldv] * sq;
    }
    return rank;
}
