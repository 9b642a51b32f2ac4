#include "analysis/la.h"

#include <cblas.h>
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>

#define LA_DEFAULT_SEED 0x9E3779B97F4A7C15ULL

static CBLAS_TRANSPOSE tr(char t)
{
    return (t == 'T' || t == 't') ? CblasTrans : CblasNoTrans;
}

void la_gemm(char transa, char transb, int m, int n, int k, double alpha,
             const double *A, int lda, const double *B, int ldb, double beta,
             double *C, int ldc)
{
    if (m <= 0 || n <= 0)
        return;
    if (k <= 0) {
        for (int j = 0; j < n; j++)
            for (int i = 0; i < m; i++)
                C[i + (size_t)j * ldc] = beta == 0.0 ? 0.0 : beta * C[i + (size_t)j * ldc];
        return;
    }
    cblas_dgemm(CblasColMajor, tr(transa), tr(transb), m, n, k, alpha, A, lda, B, ldb,
                beta, C, ldc);
}

void la_syrk_upper(char trans, int n, int k, double alpha, const double *A, int lda,
                   double beta, double *C, int ldc)
{
    if (n <= 0)
        return;
    cblas_dsyrk(CblasColMajor, CblasUpper, tr(trans), n, k, alpha, A, lda, beta, C, ldc);
}

void la_symm_upper(int m, int n, double alpha, const double *A, int lda,
                   const double *B, int ldb, double beta, double *C, int ldc)
{
    if (m <= 0 || n <= 0)
        return;
    cblas_dsymm(CblasColMajor, CblasLeft, CblasUpper, m, n, alpha, A, lda, B, ldb, beta,
                C, ldc);
}

void la_mirror_upper(int n, double *A, int lda)
{
    /* Blocked so both the read (row of the upper part) and the write stay in
     * cache. */
    const int bs = 64;
    for (int jb = 0; jb < n; jb += bs)
        for (int ib = 0; ib <= jb; ib += bs) {
            int je = jb + bs < n ? jb + bs : n;
            int ie = ib + bs < n ? ib + bs : n;
            for (int j = jb; j < je; j++)
                for (int i = ib; i < ie && i < j; i++)
                    A[j + (size_t)i * lda] = A[i + (size_t)j * lda];
        }
}

void la_row_sqnorms(const double *A, int lda, int n, int d, double *out)
{
    for (int i = 0; i < n; i++)
        out[i] = 0.0;
    for (int j = 0; j < d; j++) {
        const double *c = A + (size_t)j * lda;
        for (int i = 0; i < n; i++)
            out[i] += c[i] * c[i];
    }
}

int la_sqdist(const double *A, int lda, int na, const double *B, int ldb, int nb, int d,
              const double *aa, const double *bb, double *D, int ldd, mr_err *err)
{
    double *sa = NULL, *sb = NULL;
    if (na <= 0 || nb <= 0)
        return 0;
    if (!aa) {
        sa = malloc((size_t)na * sizeof *sa);
        if (!sa)
            goto nomem;
        la_row_sqnorms(A, lda, na, d, sa);
        aa = sa;
    }
    if (!bb) {
        sb = malloc((size_t)nb * sizeof *sb);
        if (!sb)
            goto nomem;
        la_row_sqnorms(B, ldb, nb, d, sb);
        bb = sb;
    }
    la_gemm('N', 'T', na, nb, d, -2.0, A, lda, B, ldb, 0.0, D, ldd);
    for (int j = 0; j < nb; j++) {
        double *c = D + (size_t)j * ldd;
        for (int i = 0; i < na; i++) {
            double v = c[i] + aa[i] + bb[j];
            c[i] = v > 0.0 ? v : 0.0;
        }
    }
    free(sa);
    free(sb);
    return 0;
nomem:
    free(sa);
    free(sb);
    return mr_err_set(err, MR_ENOMEM, NULL, 0, "la_sqdist: out of memory (%d x %d)", na, nb);
}

int la_svd_thin(int m, int n, double *A, int lda, double *s, double *U, int ldu,
                double *VT, int ldvt, mr_err *err)
{
    if (m <= 0 || n <= 0 || lda < m)
        return mr_err_set(err, MR_EARG, NULL, 0, "la_svd_thin: bad size %d x %d (lda %d)",
                          m, n, lda);
    int p = m < n ? m : n;
    lapack_int info;
    if (U && VT) {
        info = LAPACKE_dgesdd(LAPACK_COL_MAJOR, 'S', m, n, A, lda, s, U, ldu, VT, ldvt);
    } else {
        double dummy = 0.0;
        info = LAPACKE_dgesdd(LAPACK_COL_MAJOR, 'N', m, n, A, lda, s, &dummy, 1, &dummy, 1);
    }
    (void)p;
    if (info == -1010)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "la_svd_thin: out of memory");
    if (info != 0)
        return mr_err_set(err, MR_ENUMERIC, NULL, 0, "dgesdd failed (info %d) on %d x %d",
                          (int)info, m, n);
    return 0;
}

int la_svd_right(int m, int n, double *A, int lda, double *s, double *VT, int ldvt, mr_err *err)
{
    int p = m < n ? m : n;
    if (m <= 0 || n <= 0 || lda < m || !VT || ldvt < p)
        return mr_err_set(err, MR_EARG, NULL, 0, "la_svd_right: bad size %d x %d (lda %d, ldvt %d)",
                          m, n, lda, ldvt);
    double *superb = malloc(sizeof *superb * (size_t)(p > 1 ? p - 1 : 1));
    if (!superb)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "la_svd_right: out of memory");
    double dummy = 0.0;
    lapack_int info = LAPACKE_dgesvd(LAPACK_COL_MAJOR, 'N', 'S', m, n, A, lda, s, &dummy, 1, VT, ldvt,
                                     superb);
    free(superb);
    if (info == -1010)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "la_svd_right: out of memory");
    if (info != 0)
        return mr_err_set(err, MR_ENUMERIC, NULL, 0, "dgesvd failed (info %d) on %d x %d",
                          (int)info, m, n);
    return 0;
}

/* Reverses eigenvalue order (ascending -> descending) and the matching
 * columns. */
static void reverse_pairs(int n, int k, double *w, double *V, int ldv)
{
    for (int a = 0, b = k - 1; a < b; a++, b--) {
        double t = w[a];
        w[a] = w[b];
        w[b] = t;
        if (V) {
            double *ca = V + (size_t)a * ldv, *cb = V + (size_t)b * ldv;
            for (int i = 0; i < n; i++) {
                t = ca[i];
                ca[i] = cb[i];
                cb[i] = t;
            }
        }
    }
}

/* dsyevd on the n x n symmetric A (upper triangle): eigenvalues into w
 * (ascending), with jobz 'V' the eigenvectors into A. who names the caller
 * in messages. */
static int syevd(char jobz, int n, double *A, int lda, double *w, const char *who, mr_err *err)
{
    if (n <= 0 || lda < n)
        return mr_err_set(err, MR_EARG, NULL, 0, "%s: bad size %d", who, n);
    lapack_int info = LAPACKE_dsyevd(LAPACK_COL_MAJOR, jobz, 'U', n, A, lda, w);
    if (info == -1010)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "%s: out of memory", who);
    if (info != 0)
        return mr_err_set(err, MR_ENUMERIC, NULL, 0, "dsyevd failed (info %d), n = %d",
                          (int)info, n);
    return 0;
}

int la_eig_all_desc(int n, double *A, int lda, double *w, mr_err *err)
{
    int ret = syevd('V', n, A, lda, w, "la_eig_all_desc", err);
    if (ret == 0)
        reverse_pairs(n, n, w, A, lda);
    return ret;
}

int la_eigvals_sym(int n, double *A, int lda, double *w, mr_err *err)
{
    return syevd('N', n, A, lda, w, "la_eigvals_sym", err);
}

int la_eig_top_dsyevr(int n, const double *A, int lda, int k, double *w, double *V,
                      int ldv, mr_err *err)
{
    int ret = 0;
    double *Ac = NULL, *wall = NULL;
    lapack_int *isuppz = NULL;
    if (n <= 0 || k <= 0 || k > n || lda < n || ldv < n)
        return mr_err_set(err, MR_EARG, NULL, 0, "la_eig_top_dsyevr: bad size n %d k %d", n, k);
    Ac = malloc((size_t)n * n * sizeof *Ac);
    wall = malloc((size_t)n * sizeof *wall);
    isuppz = malloc(2 * (size_t)k * sizeof *isuppz);
    if (!Ac || !wall || !isuppz) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "la_eig_top_dsyevr: out of memory (n %d)", n);
        goto fail;
    }
    for (int j = 0; j < n; j++)
        memcpy(Ac + (size_t)j * n, A + (size_t)j * lda, (size_t)(j + 1) * sizeof *Ac);
    lapack_int m = 0;
    lapack_int info = LAPACKE_dsyevr(LAPACK_COL_MAJOR, 'V', 'I', 'U', n, Ac, n, 0.0, 0.0,
                                     n - k + 1, n, 0.0, &m, wall, V, ldv, isuppz);
    if (info == -1010) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "dsyevr: out of memory (n %d)", n);
        goto fail;
    }
    if (info != 0 || m != k) {
        ret = mr_err_set(err, MR_ENUMERIC, NULL, 0, "dsyevr failed (info %d, %d of %d pairs)",
                         (int)info, (int)m, k);
        goto fail;
    }
    memcpy(w, wall, (size_t)k * sizeof *w);
    reverse_pairs(n, k, w, V, ldv);
fail:
    free(Ac);
    free(wall);
    free(isuppz);
    return ret;
}

/* Orthonormalises the columns of Q (n x b) in place by Householder QR. */
static int orth(int n, int b, double *Q, int ldq, double *tau, mr_err *err)
{
    lapack_int info = LAPACKE_dgeqrf(LAPACK_COL_MAJOR, n, b, Q, ldq, tau);
    if (info == 0)
        info = LAPACKE_dorgqr(LAPACK_COL_MAJOR, n, b, b, Q, ldq, tau);
    if (info == -1010)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "QR: out of memory");
    if (info != 0)
        return mr_err_set(err, MR_ENUMERIC, NULL, 0, "QR failed (info %d)", (int)info);
    return 0;
}

/* orth, also reporting min |R_ii| / max |R_ii| of the QR factor (0 when the
 * block is exactly rank deficient). */
static int orth_rdiag(int n, int b, double *Q, int ldq, double *tau, double *rmin, mr_err *err)
{
    lapack_int info = LAPACKE_dgeqrf(LAPACK_COL_MAJOR, n, b, Q, ldq, tau);
    if (info == 0) {
        double lo = INFINITY, hi = 0.0;
        for (int i = 0; i < b; i++) {
            double r = fabs(Q[i + (size_t)i * ldq]);
            lo = r < lo ? r : lo;
            hi = r > hi ? r : hi;
        }
        *rmin = hi > 0.0 ? lo / hi : 0.0;
        info = LAPACKE_dorgqr(LAPACK_COL_MAJOR, n, b, b, Q, ldq, tau);
    }
    if (info == -1010)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "QR: out of memory");
    if (info != 0)
        return mr_err_set(err, MR_ENUMERIC, NULL, 0, "QR failed (info %d)", (int)info);
    return 0;
}

static unsigned long long xorshift(unsigned long long *s)
{
    unsigned long long x = *s;
    x ^= x >> 12;
    x ^= x << 25;
    x ^= x >> 27;
    *s = x;
    return x * 0x2545F4914F6CDD1DULL;
}

void la_randn(unsigned long long *state, double *out, size_t n)
{
    if (*state == 0)
        *state = LA_DEFAULT_SEED;
    for (size_t i = 0; i < n; i += 2) {
        /* Box-Muller on two uniforms in (0, 1]. */
        double u1 = ((double)(xorshift(state) >> 11) + 1.0) * (1.0 / 9007199254740992.0);
        double u2 = (double)(xorshift(state) >> 11) * (1.0 / 9007199254740992.0);
        double rad = sqrt(-2.0 * log(u1));
        out[i] = rad * cos(2.0 * M_PI * u2);
        if (i + 1 < n)
            out[i + 1] = rad * sin(2.0 * M_PI * u2);
    }
}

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

int la_eig_top(int n, const double *A, int lda, int k, const la_eig_opts *opts,
               double *w, double *V, int ldv, la_eig_info *info, mr_err *err)
{
    /* Block Krylov (block Lanczos with full reorthogonalisation) with thick
     * restarts: the basis [Q0, A Q0, A^2 Q0, ...] grows a block of b columns
     * per product with A, up to mmax columns; after each block a Rayleigh-Ritz
     * step gives Ritz pairs and their true residuals |A u - theta u| (A u is
     * known from the stored products, no extra multiply). When the basis is
     * full it restarts from the best b Ritz vectors (and their images). */
    int ret = 0;
    double *Q = NULL, *W = NULL, *T = NULL, *Tf = NULL, *U = NULL, *AU = NULL, *theta = NULL,
           *tau = NULL, *C = NULL;
    la_eig_info inf = {0};
    if (n <= 0 || k <= 0 || k > n || lda < n || ldv < n)
        return mr_err_set(err, MR_EARG, NULL, 0, "la_eig_top: bad size n %d k %d", n, k);
    double tol = opts && opts->tol > 0 ? opts->tol : 1e-8;
    int max_iter = opts && opts->max_iter > 0 ? opts->max_iter : 60;
    int p = opts && opts->oversample > 0 ? opts->oversample : 10;
    unsigned long long seed = opts && opts->seed ? opts->seed : LA_DEFAULT_SEED;
    int b = k + p;
    int mmax = 6 * b;
    if (mmax < 3 * b + 60)
        mmax = 3 * b + 60;
    mmax = (mmax / b) * b;
    if (n <= 2 * mmax)
        goto fallback;

    Q = la_big_alloc((size_t)n * mmax * sizeof *Q);
    W = la_big_alloc((size_t)n * mmax * sizeof *W);
    U = malloc((size_t)n * b * sizeof *U);
    AU = malloc((size_t)n * b * sizeof *AU);
    T = malloc((size_t)mmax * mmax * sizeof *T);
    Tf = malloc((size_t)mmax * mmax * sizeof *Tf);
    C = malloc((size_t)mmax * b * sizeof *C);
    theta = malloc((size_t)mmax * sizeof *theta);
    tau = malloc((size_t)b * sizeof *tau);
    if (!Q || !W || !U || !AU || !T || !Tf || !C || !theta || !tau) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "la_eig_top: out of memory (n %d, basis %d)",
                         n, mmax);
        goto fail;
    }
    la_randn(&seed, Q, (size_t)n * b);
    if ((ret = orth(n, b, Q, n, tau, err)) < 0)
        goto fail;
    la_symm_upper(n, b, 1.0, A, lda, Q, n, 0.0, W, n);
    inf.iterations = 1;
    int m = b;  /* columns in the basis */
    int m0 = 0; /* columns of Tf already filled */
    for (;;) {
        extend_t(n, m0, m, mmax, Q, W, Tf);
        for (int j = 0; j < m; j++)
            memcpy(T + (size_t)j * m, Tf + (size_t)j * mmax, (size_t)m * sizeof *T);
        if ((ret = la_eig_all_desc(m, T, m, theta, err)) < 0)
            goto fail;
        m0 = m;
        /* Top k Ritz vectors and their images. */
        la_gemm('N', 'N', n, k, m, 1.0, Q, n, T, m, 0.0, U, n);
        la_gemm('N', 'N', n, k, m, 1.0, W, n, T, m, 0.0, AU, n);
        double scale = fabs(theta[0]) > fabs(theta[m - 1]) ? fabs(theta[0]) : fabs(theta[m - 1]);
        if (scale == 0.0)
            scale = 1.0;
        double worst = 0.0;
        for (int j = 0; j < k; j++) {
            double ss = 0.0;
            const double *u = U + (size_t)j * n, *au = AU + (size_t)j * n;
            for (int i = 0; i < n; i++) {
                double r = au[i] - theta[j] * u[i];
                ss += r * r;
            }
            ss = sqrt(ss) / scale;
            if (ss > worst)
                worst = ss;
        }
        inf.max_resid = worst;
        if (worst <= tol) {
            for (int j = 0; j < k; j++) {
                w[j] = theta[j];
                memcpy(V + (size_t)j * ldv, U + (size_t)j * n, (size_t)n * sizeof *V);
            }
            goto done;
        }
        if (inf.iterations >= max_iter)
            break;
        if (m + b > mmax) {
            /* Thick restart: keep the best b Ritz vectors and A times them. */
            double *Qn = malloc((size_t)n * b * sizeof *Qn);
            double *Wn = malloc((size_t)n * b * sizeof *Wn);
            if (!Qn || !Wn) {
                free(Qn);
                free(Wn);
                ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "la_eig_top: out of memory");
                goto fail;
            }
            la_gemm('N', 'N', n, b, m, 1.0, Q, n, T, m, 0.0, Qn, n);
            la_gemm('N', 'N', n, b, m, 1.0, W, n, T, m, 0.0, Wn, n);
            memcpy(Q, Qn, (size_t)n * b * sizeof *Q);
            memcpy(W, Wn, (size_t)n * b * sizeof *W);
            free(Qn);
            free(Wn);
            /* In the Ritz basis Q^T A Q is diagonal. */
            for (int j = 0; j < b; j++)
                for (int i = 0; i < b; i++)
                    Tf[i + (size_t)j * mmax] = i == j ? theta[j] : 0.0;
            m = b;
            m0 = b;
        }
        /* Next block: A times the last block, orthogonalised against the
         * basis twice (classical Gram-Schmidt, twice is enough), then QR. */
        double *Z = Q + (size_t)m * n;
        memcpy(Z, W + (size_t)(m - b) * n, (size_t)n * b * sizeof *Z);
        for (int pass = 0; pass < 2; pass++) {
            la_gemm('T', 'N', m, b, n, 1.0, Q, n, Z, n, 0.0, C, m);
            la_gemm('N', 'N', n, b, m, -1.0, Q, n, C, m, 1.0, Z, n);
        }
        double rmin = 0.0;
        if ((ret = orth_rdiag(n, b, Z, n, tau, &rmin, err)) < 0)
            goto fail;
        if (rmin < 1e-6) {
            /* A (nearly) rank-deficient block: QR completes it with columns
             * that need not be orthogonal to the basis, so project once more
             * (the Krylov space is close to invariant here). */
            la_gemm('T', 'N', m, b, n, 1.0, Q, n, Z, n, 0.0, C, m);
            la_gemm('N', 'N', n, b, m, -1.0, Q, n, C, m, 1.0, Z, n);
            if ((ret = orth(n, b, Z, n, tau, err)) < 0)
                goto fail;
        }
        la_symm_upper(n, b, 1.0, A, lda, Z, n, 0.0, W + (size_t)m * n, n);
        inf.iterations++;
        m += b;
    }
    la_big_free(Q);
    la_big_free(W);
    free(U);
    free(AU);
    free(T);
    free(Tf);
    free(C);
    free(theta);
    free(tau);
    Q = W = U = AU = T = Tf = C = theta = tau = NULL;
fallback:
    inf.fell_back = 1;
    if ((ret = la_eig_top_dsyevr(n, A, lda, k, w, V, ldv, err)) < 0)
        goto fail;
    inf.max_resid = 0.0; /* not measured for dsyevr */
done:
    if (info)
        *info = inf;
fail:
    la_big_free(Q);
    la_big_free(W);
    free(U);
    free(AU);
    free(T);
    free(Tf);
    free(C);
    free(theta);
    free(tau);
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

int la_solve_spd(int n, int nrhs, double *A, int lda, double *B, int ldb, mr_err *err)
{
    if (n <= 0 || nrhs <= 0 || lda < n || ldb < n)
        return mr_err_set(err, MR_EARG, NULL, 0, "la_solve_spd: bad size n %d nrhs %d", n, nrhs);
    lapack_int info = LAPACKE_dposv(LAPACK_COL_MAJOR, 'U', n, nrhs, A, lda, B, ldb);
    if (info == -1010)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "dposv: out of memory (n %d)", n);
    if (info != 0)
        return mr_err_set(err, MR_ENUMERIC, NULL, 0,
                          "dposv failed (info %d): matrix of order %d is not positive definite",
                          (int)info, n);
    return 0;
}

double la_select(double *v, size_t n, size_t k)
{
    /* Hoare partition with signed indices (no unsigned wrap-around). */
    long lo = 0, hi = (long)n - 1, kk = (long)k;
    while (lo < hi) {
        long mid = lo + (hi - lo) / 2;
        double a = v[lo], b = v[mid], c = v[hi];
        double piv = (a < b) ? ((b < c) ? b : (a < c ? c : a)) : ((a < c) ? a : (b < c ? c : b));
        long i = lo, j = hi;
        while (i <= j) {
            while (v[i] < piv)
                i++;
            while (v[j] > piv)
                j--;
            if (i <= j) {
                double t = v[i];
                v[i] = v[j];
                v[j] = t;
                i++;
                j--;
            }
        }
        if (kk <= j)
            hi = j;
        else if (kk >= i)
            lo = i;
        else
            return v[kk];
    }
    return v[kk];
}

int la_set_blas_threads(int n)
{
    int prev = openblas_get_num_threads();
    openblas_set_num_threads(n < 1 ? 1 : n);
    return prev;
}

void *la_big_alloc(size_t bytes)
{
    const size_t huge = (size_t)2 << 20;
    if (bytes == 0)
        return NULL;
    if (bytes < huge)
        return malloc(bytes);
    size_t rounded = (bytes + huge - 1) / huge * huge;
    void *p = aligned_alloc(huge, rounded);
#ifdef MADV_HUGEPAGE
    if (p)
        (void)madvise(p, rounded, MADV_HUGEPAGE); /* a hint: failure changes nothing */
#endif
    return p;
}

void la_big_free(void *p)
{
    free(p);
}
