/* la: the linear algebra the analysis wing needs, on top of BLAS/LAPACK.
 *
 * la.c is the only file of the project that includes cblas.h / lapacke.h;
 * the rest of analysis/ reaches BLAS and LAPACK through here. Everything
 * is column-major with an explicit leading dimension: element (i, j) of A is
 * A[i + j * lda]. Functions return 0 or a negative MR_E* code (MR_EARG for
 * bad sizes, MR_ENOMEM, MR_ENUMERIC when LAPACK reports a failure) and fill
 * *err when it is non-NULL. No globals: every function is reentrant (the
 * random numbers come from a caller-visible seed).
 * The block Krylov eigen-solver built on these is analysis/la_eig.h.
 *
 *     double *D = malloc((size_t)na * nb * sizeof *D); // squared distances
 *     la_sqdist(A, na, na, B, nb, nb, d, NULL, NULL, D, na, &err);
 */
#ifndef MR_LA_H
#define MR_LA_H

#include <stddef.h>

#include "core/err.h"

/* C = alpha * op(A) op(B) + beta * C, op(X) = X or X^T (transa/transb 'N'
 * or 'T'); C is m x n, the inner dimension k. */
void la_gemm(char transa, char transb, int m, int n, int k, double alpha,
             const double *A, int lda, const double *B, int ldb, double beta,
             double *C, int ldc);

/* C (n x n) = alpha * A A^T + beta * C for A: n x k ('N'), or alpha * A^T A +
 * beta * C for A: k x n ('T'). Only the upper triangle of C is written. */
void la_syrk_upper(char trans, int n, int k, double alpha, const double *A, int lda,
                   double beta, double *C, int ldc);

/* B (m x n) = B A in place, A (n x n) upper triangular (its upper
 * triangle is read, the rest ignored): half the work of la_gemm. */
void la_trmm_right_upper(int m, int n, const double *A, int lda, double *B, int ldb);

/* C = alpha * A B + beta * C with A (m x m) symmetric, upper triangle used;
 * B, C: m x n. */
void la_symm_upper(int m, int n, double alpha, const double *A, int lda,
                   const double *B, int ldb, double beta, double *C, int ldc);

/* Copies the upper triangle of the n x n matrix A into its lower triangle. */
void la_mirror_upper(int n, double *A, int lda);

/* Sets how many threads BLAS may use inside one call (OpenBLAS; n >= 1) and
 * returns the previous count. Process-wide: a caller that runs several
 * analyses at once on its own threads sets 1, so the two kinds of threads do
 * not compete for the cores (OpenBLAS threads spin while they wait). */
int la_set_blas_threads(int n);

/* The address space OpenBLAS needs per thread that calls it: one buffer of
 * this many bytes, mapped on the thread's first call and kept for the rest
 * of the process (OpenBLAS 0.3.21 on x86-64: BUFFER_SIZE, 32 << 22 bytes;
 * seen as one mmap of exactly that size), plus a little for its bookkeeping.
 * OpenBLAS's own threads map theirs when the library loads. */
#define LA_BLAS_BUFFER_BYTES (((size_t)128 << 20) + ((size_t)1 << 20))

/* Under an address-space limit (RLIMIT_AS, `ulimit -v`), makes sure that
 * BLAS will find the buffers it needs: OpenBLAS 0.3.21 retries a buffer
 * whose mmap fails forever, so a run that lacks the room would hang rather
 * than fail. callers: how many of the caller's threads will call BLAS at
 * once (>= 1); extra: bytes the run needs besides at the same time. Waits
 * (up to 2 s) for the library's threads to have mapped their buffers (seen
 * asleep in /proc; those it cannot see so count as still to be mapped),
 * checks that the rest, the callers' buffers and extra fit under the limit,
 * and has the buffers mapped now (one small product), so later BLAS calls
 * from the calling thread map nothing. Process-wide: call it once, from
 * main, before the program starts threads of its own. Without a limit it
 * does nothing. Returns 0, or MR_ENOMEM with a message naming the limit. */
int la_prepare(int callers, size_t extra, mr_err *err);

/* 1 when the process runs under an address-space limit that leaves no room
 * for one more BLAS buffer: an OpenBLAS thread may then be retrying its
 * buffer forever, and the library's exit handler, which waits for its
 * threads, would never return; the program should then flush its streams
 * and leave with _exit. 0 otherwise. */
int la_exit_would_hang(void);

/* Squared Euclidean distances between the rows of A (na x d) and the rows of
 * B (nb x d) into D (na x nb, ldd >= na), via the Gram trick (one dgemm);
 * rounding can leave ~1e-13 relative errors, negative results are clamped to
 * 0. aa/bb: optional precomputed row norms squared (NULL: computed). Returns
 * MR_ENOMEM if it needs scratch and cannot get it. */
int la_sqdist(const double *A, int lda, int na, const double *B, int ldb, int nb, int d,
              const double *aa, const double *bb, double *D, int ldd, mr_err *err);

/* Row norms squared of A (n x d) into out[0..n-1]. */
void la_row_sqnorms(const double *A, int lda, int n, int d, double *out);

/* Singular values (s, descending, p = min(m, n)) and right singular
 * vectors (VT: p x n, ldvt >= p) of A (m x n, destroyed), without U:
 * dgesvd with jobu 'N', which for PCA's tall matrices costs about half of
 * dgesdd with U (4,106 x 60: 3.6 against 6.2 ms). Rows of VT agree with
 * la_svd_thin's up to sign. */
int la_svd_right(int m, int n, double *A, int lda, double *s, double *VT, int ldvt, mr_err *err);

/* Thin SVD of A (m x n, destroyed): A = U diag(s) VT with p = min(m, n)
 * singular values in s (descending), U: m x p (ldu >= m), VT: p x n
 * (ldvt >= p). U and/or VT may be NULL when not wanted (then both are
 * skipped: values only). dgesdd. */
int la_svd_thin(int m, int n, double *A, int lda, double *s, double *U, int ldu,
                double *VT, int ldvt, mr_err *err);

/* All eigenpairs of the small symmetric n x n matrix A (upper triangle read,
 * A destroyed: it receives the eigenvectors), eigenvalues in w DESCENDING and
 * the columns of A reordered to match. dsyev. */
int la_eig_all_desc(int n, double *A, int lda, double *w, mr_err *err);

/* All eigenvalues (no vectors) of the symmetric n x n matrix A (upper
 * triangle read, A destroyed), ascending in w. dsyevd with jobz 'N':
 * tridiagonalisation plus dsterf, ~1-2 s at n = 4000. */
int la_eigvals_sym(int n, double *A, int lda, double *w, mr_err *err);

/* The k largest (algebraic) eigenpairs of the symmetric n x n matrix A (upper
 * triangle read, A unchanged) by LAPACK dsyevr with an index range: w[0..k-1]
 * descending, V: n x k (ldv >= n). The reference solver; cost is a full
 * tridiagonalisation (~2 s at n = 4000). */
int la_eig_top_dsyevr(int n, const double *A, int lda, int k, double *w, double *V,
                      int ldv, mr_err *err);

/* Orthonormalises the columns of Q (n x b, b <= n) in place by Householder
 * QR (dgeqrf, dorgqr); tau: b doubles of scratch. rmin, when non-NULL,
 * receives min |R_ii| / max |R_ii| of the QR factor (0 when the block is
 * exactly rank deficient). */
int la_orth(int n, int b, double *Q, int ldq, double *tau, double *rmin, mr_err *err);

/* Solves the symmetric positive definite system A X = B in place (A: n x n,
 * upper triangle used and overwritten by its Cholesky factor; B: n x nrhs,
 * overwritten by X). MR_ENUMERIC if A is not positive definite. dposv. */
int la_solve_spd(int n, int nrhs, double *A, int lda, double *B, int ldb, mr_err *err);

/* A (n x n, upper triangle read) = R^T R (Cholesky, dpotrf); A receives
 * R^-1 (upper triangular, dtrtri; the strict lower triangle zeroed).
 * MR_ENUMERIC if A is not positive definite. */
int la_chol_inv_upper(int n, double *A, int lda, mr_err *err);

/* The inverse of the symmetric positive definite n x n matrix A in place
 * (upper triangle read; the whole of A receives the symmetric inverse) and,
 * when logdet is non-NULL, log det A. dpotrf + dpotri. MR_ENUMERIC if A is
 * not positive definite (A is then destroyed). */
int la_spd_inverse(int n, double *A, int lda, double *logdet, mr_err *err);

/* As la_spd_inverse, but only the upper triangle receives the inverse: the
 * strict lower triangle is neither read nor written (it may hold another
 * matrix). */
int la_spd_inverse_upper(int n, double *A, int lda, double *logdet, mr_err *err);

/* Allocates `bytes` for a large matrix (n x n kernels, geodesics), 2 MB
 * aligned and, on Linux, advised to use transparent huge pages: on the
 * virtual machines this project runs on, first touch of 4 KB pages costs
 * ~20 us each (0.7 s for a 4,106^2 matrix), of 2 MB pages almost nothing.
 * Free with la_big_free. Returns NULL on failure or bytes == 0. */
void *la_big_alloc(size_t bytes);
void la_big_free(void *p);

/* The k-th smallest (0-based) of v[0..n-1] (quickselect; v is reordered).
 * n must be > 0 and k < n. */
double la_select(double *v, size_t n, size_t k);

/* Fills out[0..n-1] with standard normal numbers from the xorshift state
 * *state (updated; a zero state is replaced by a fixed constant). */
void la_randn(unsigned long long *state, double *out, size_t n);

/* The OpenBLAS the program runs with: openblas_get_config() ("OpenBLAS
 * 0.3.21 DYNAMIC_ARCH NO_AFFINITY Haswell MAX_THREADS=64"), a string the
 * library owns. */
const char *la_blas_version(void);

/* The LAPACK version the program runs with ("3.11.0", LAPACKE_ilaver()),
 * into buf of cap bytes. */
void la_lapack_version(char *buf, size_t cap);

#endif
