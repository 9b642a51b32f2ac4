/* la: the BLAS/LAPACK wrappers, LAPACK's info mapped to error codes once
 * (lapack_status), and the numeric utilities beside them; see la.h. */
#include "analysis/la.h"

#include <cblas.h>
#include <dirent.h>
#include <lapacke.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#define LA_DEFAULT_SEED 0x9E3779B97F4A7C15ULL

/* LAPACKE's info as a return code: 0 is success; LAPACK_WORK_MEMORY_ERROR
 * (LAPACKE could not allocate its workspace) is MR_ENOMEM, reported as
 * "<who>: out of memory", with " (n <n>)" when n > 0; any other value is
 * MR_ENUMERIC, reported with fmt and its arguments. */
#if defined(__GNUC__)
__attribute__((format(printf, 5, 6)))
#endif
static int lapack_status(lapack_int info, const char *who, int n, mr_err *err, const char *fmt,
                         ...)
{
    if (info == 0)
        return 0;
    if (info == LAPACK_WORK_MEMORY_ERROR)
        return n > 0 ? mr_err_set(err, MR_ENOMEM, NULL, 0, "%s: out of memory (n %d)", who, n)
                     : mr_err_set(err, MR_ENOMEM, NULL, 0, "%s: out of memory", who);
    va_list ap;
    va_start(ap, fmt);
    int ret = mr_err_setv(err, MR_ENUMERIC, NULL, 0, fmt, ap);
    va_end(ap);
    return ret;
}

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

void la_trmm_right_upper(int m, int n, const double *A, int lda, double *B, int ldb)
{
    if (m <= 0 || n <= 0)
        return;
    cblas_dtrmm(CblasColMajor, CblasRight, CblasUpper, CblasNoTrans, CblasNonUnit, m, n, 1.0, A,
                lda, B, ldb);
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
    lapack_int info;
    if (U && VT) {
        info = LAPACKE_dgesdd(LAPACK_COL_MAJOR, 'S', m, n, A, lda, s, U, ldu, VT, ldvt);
    } else {
        double dummy = 0.0;
        info = LAPACKE_dgesdd(LAPACK_COL_MAJOR, 'N', m, n, A, lda, s, &dummy, 1, &dummy, 1);
    }
    return lapack_status(info, "la_svd_thin", 0, err, "dgesdd failed (info %d) on %d x %d",
                         (int)info, m, n);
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
    return lapack_status(info, "la_svd_right", 0, err, "dgesvd failed (info %d) on %d x %d",
                         (int)info, m, n);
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
    return lapack_status(info, who, 0, err, "dsyevd failed (info %d), n = %d", (int)info, n);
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
    /* fewer pairs than asked for is a failure too */
    if ((ret = lapack_status(info != 0 ? info : m != k, "dsyevr", n, err,
                             "dsyevr failed (info %d, %d of %d pairs)", (int)info, (int)m, k)) < 0)
        goto fail;
    memcpy(w, wall, (size_t)k * sizeof *w);
    reverse_pairs(n, k, w, V, ldv);
fail:
    free(Ac);
    free(wall);
    free(isuppz);
    return ret;
}

int la_orth(int n, int b, double *Q, int ldq, double *tau, double *rmin, mr_err *err)
{
    lapack_int info = LAPACKE_dgeqrf(LAPACK_COL_MAJOR, n, b, Q, ldq, tau);
    if (info == 0 && rmin) {
        double lo = INFINITY, hi = 0.0;
        for (int i = 0; i < b; i++) {
            double r = fabs(Q[i + (size_t)i * ldq]);
            lo = r < lo ? r : lo;
            hi = r > hi ? r : hi;
        }
        *rmin = hi > 0.0 ? lo / hi : 0.0;
    }
    if (info == 0)
        info = LAPACKE_dorgqr(LAPACK_COL_MAJOR, n, b, b, Q, ldq, tau);
    return lapack_status(info, "QR", 0, err, "QR failed (info %d)", (int)info);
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

int la_solve_spd(int n, int nrhs, double *A, int lda, double *B, int ldb, mr_err *err)
{
    if (n <= 0 || nrhs <= 0 || lda < n || ldb < n)
        return mr_err_set(err, MR_EARG, NULL, 0, "la_solve_spd: bad size n %d nrhs %d", n, nrhs);
    lapack_int info = LAPACKE_dposv(LAPACK_COL_MAJOR, 'U', n, nrhs, A, lda, B, ldb);
    return lapack_status(info, "dposv", n, err,
                         "dposv failed (info %d): matrix of order %d is not positive definite",
                         (int)info, n);
}

int la_chol_inv_upper(int n, double *A, int lda, mr_err *err)
{
    if (n <= 0 || lda < n)
        return mr_err_set(err, MR_EARG, NULL, 0, "la_chol_inv_upper: bad size n %d", n);
    lapack_int info = LAPACKE_dpotrf(LAPACK_COL_MAJOR, 'U', n, A, lda);
    if (info == 0)
        info = LAPACKE_dtrtri(LAPACK_COL_MAJOR, 'U', 'N', n, A, lda);
    if (info == 0)
        for (int j = 0; j < n; j++) /* the strict lower triangle: zeros */
            memset(A + (size_t)j * lda + j + 1, 0, (size_t)(n - j - 1) * sizeof *A);
    return lapack_status(info, "dpotrf", n, err,
                         "dpotrf/dtrtri failed (info %d): matrix of order %d is not positive "
                         "definite", (int)info, n);
}

int la_spd_inverse(int n, double *A, int lda, double *logdet, mr_err *err)
{
    int ret = la_spd_inverse_upper(n, A, lda, logdet, err);
    if (ret == 0)
        la_mirror_upper(n, A, lda);
    return ret;
}

int la_spd_inverse_upper(int n, double *A, int lda, double *logdet, mr_err *err)
{
    if (n <= 0 || lda < n)
        return mr_err_set(err, MR_EARG, NULL, 0, "la_spd_inverse: bad size n %d", n);
    lapack_int info = LAPACKE_dpotrf(LAPACK_COL_MAJOR, 'U', n, A, lda);
    if (info == 0 && logdet) {
        double s = 0.0;
        for (int i = 0; i < n; i++)
            s += log(A[i + (size_t)i * lda]);
        *logdet = 2.0 * s;
    }
    if (info == 0)
        info = LAPACKE_dpotri(LAPACK_COL_MAJOR, 'U', n, A, lda);
    return lapack_status(info, "dpotrf", n, err,
                         "dpotrf/dpotri failed (info %d): matrix of order %d is not positive "
                         "definite", (int)info, n);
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

/* The address-space limit in bytes, or 0 when there is none. */
static size_t as_limit(void)
{
    struct rlimit rl;
    if (getrlimit(RLIMIT_AS, &rl) != 0 || rl.rlim_cur == RLIM_INFINITY)
        return 0;
    return rl.rlim_cur < 1 ? 1 : (size_t)rl.rlim_cur;
}

/* Whether `bytes` more of address space fit under the limit: maps them
 * without access or backing store (the limit counts such mappings too) and
 * unmaps them again. */
static int as_room(size_t bytes)
{
    void *p = mmap(NULL, bytes, PROT_NONE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
    if (p == MAP_FAILED)
        return 0;
    munmap(p, bytes);
    return 1;
}

static int as_short(size_t limit, size_t need, mr_err *err)
{
    return mr_err_set(err, MR_ENOMEM, NULL, 0,
                      "out of memory: BLAS needs about %zu MB more address space than the "
                      "limit (ulimit -v) of %zu MB leaves; raise it",
                      (need >> 20) + 1, limit >> 20);
}

/* 1 when thread tid of this process sleeps (state S in its /proc stat). */
static int thread_sleeps(const char *tid)
{
    char path[64], line[512];
    snprintf(path, sizeof path, "/proc/self/task/%s/stat", tid);
    FILE *f = fopen(path, "r");
    if (!f)
        return 0;
    size_t n = fread(line, 1, sizeof line - 1, f);
    fclose(f);
    line[n] = '\0';
    const char *e = strrchr(line, ')');   /* "tid (name) S ..." */
    return e && e[1] == ' ' && e[2] == 'S';
}

/* 1 when every thread but the calling one sleeps, waiting up to 2 s for it.
 * Called before the program starts threads of its own, those are
 * OpenBLAS's, which sleep once they have mapped their buffer (and spun a
 * moment for work); one retrying a buffer it cannot map never does. 0 on
 * the deadline or without /proc. */
static int library_threads_settled(void)
{
    char self[32];
    snprintf(self, sizeof self, "%ld", (long)syscall(SYS_gettid));
    for (int tries = 0; tries < 200; tries++) {
        DIR *d = opendir("/proc/self/task");
        if (!d)
            return 0;
        int awake = 0;
        for (struct dirent *e; (e = readdir(d)) != NULL;)
            if (e->d_name[0] != '.' && strcmp(e->d_name, self) != 0 && !thread_sleeps(e->d_name))
                awake = 1;
        closedir(d);
        if (!awake)
            return 1;
        nanosleep(&(struct timespec){ 0, 10 * 1000 * 1000 }, NULL);
    }
    return 0;
}

int la_prepare(int callers, size_t extra, mr_err *err)
{
    size_t limit = as_limit();
    if (!limit)
        return 0;
    /* OpenBLAS's own threads map their buffers when the library loads;
     * until they are seen asleep, theirs count as still to be mapped, with
     * the calling thread's: all of a threaded call's. */
    int lib = openblas_get_num_threads();
    size_t first = (size_t)(lib > 1 && !library_threads_settled() ? lib : 1) * LA_BLAS_BUFFER_BYTES;
    size_t rest = (size_t)(callers > 1 ? callers - 1 : 0) * LA_BLAS_BUFFER_BYTES + extra;
    if (!as_room(first))
        return as_short(limit, first + rest, err);
    /* A product large enough to run on all of OpenBLAS's threads: it maps
     * the calling thread's buffer and returns only when the library's
     * threads, past their own start-up, have done their parts. */
    enum { N = 256 };
    double *a = calloc((size_t)3 * N * N, sizeof *a);
    if (!a)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, N, N, N, 1.0, a, N, a + N * N, N,
                0.0, a + 2 * N * N, N);
    free(a);
    if (rest && !as_room(rest))
        return as_short(limit, rest, err);
    return 0;
}

int la_exit_would_hang(void)
{
    return as_limit() && !as_room(LA_BLAS_BUFFER_BYTES);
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

/* ---- versions ------------------------------------------------------------ */

const char *la_blas_version(void)
{
    const char *s = openblas_get_config();
    return s ? s : "OpenBLAS (no configuration string)";
}

void la_lapack_version(char *buf, size_t cap)
{
    lapack_int major = 0, minor = 0, patch = 0;
    LAPACKE_ilaver(&major, &minor, &patch);
    snprintf(buf, cap, "%d.%d.%d", (int)major, (int)minor, (int)patch);
}
