/* la_eig: the k largest eigenpairs of a large symmetric matrix, the eigen
 * step of kernel PCA and Isomap (n x n kernels and MDS matrices, n in the
 * thousands, k about 20), by randomized block Krylov on top of analysis/la.h;
 * LAPACK's dsyevr (la_eig_top_dsyevr) is the reference and the fallback.
 *
 *     double w[20], *V = malloc(n * 20 * sizeof *V);
 *     la_eig_info info;
 *     la_eig_top(n, K, n, 20, &(la_eig_opts){0}, w, V, n, &info, &err);
 *
 * Column-major with explicit leading dimensions, as in la.h; functions
 * return 0 (la_eig_embed: a count) or a negative MR_E* code with *err filled.
 * Reentrant: the start block comes from a seed in the options.
 */
#ifndef MR_LA_EIG_H
#define MR_LA_EIG_H

#include "core/err.h"

/* Options of la_eig_top; zero means default. */
typedef struct la_eig_opts {
    double tol;         /* residual |A v - l v| <= tol * max|l| for every pair; 0 -> 1e-8 */
    int max_iter;       /* block products with A before falling back to dsyevr; 0 -> 60 */
    int oversample;     /* extra block columns; 0 -> 10 */
    unsigned long long seed; /* start block; 0 -> a fixed constant (deterministic) */
} la_eig_opts;

typedef struct la_eig_info {
    int iterations;     /* block products A Q done */
    int fell_back;      /* 1: the subspace iteration did not converge (or n was
                           too small for it to pay) and dsyevr answered */
    double max_resid;   /* largest relative residual of the returned pairs */
} la_eig_info;

/* The k largest (algebraic) eigenpairs of the symmetric n x n matrix A (upper
 * triangle read, A unchanged): w[0..k-1] descending, V: n x k (ldv >= n),
 * orthonormal columns. Randomized block Krylov (block Lanczos with full
 * reorthogonalisation and thick restarts) from a random start block of
 * k + oversample columns, a Rayleigh-Ritz step after every block product, so
 * the cost follows k: O(n^2 (k + p)) per product, typically 5-15 products.
 * Convergence is checked on the true residuals; if it does not converge in
 * max_iter products (or n is too small for it to pay, n <= 2 x basis size) it
 * falls back to dsyevr. Fixed seed: the same input gives the same output.
 * info may be NULL. */
int la_eig_top(int n, const double *A, int lda, int k, const la_eig_opts *opts,
               double *w, double *V, int ldv, la_eig_info *info, mr_err *err);

/* The eigen step of a spectral embedding (kernel PCA, MDS): the top k pairs
 * of the symmetric n x n matrix A by la_eig_top with residual tolerance tol
 * (w, V as there), of which the leading ones whose eigenvalue is positive
 * and above 1e-10 of the largest are kept; for those, Y (n x k, ldy >= n)
 * receives the embedding y_ik = sqrt(w_k) v_ik. Returns how many were kept
 * (0: no positive eigenvalue, Y untouched), or la_eig_top's error. */
int la_eig_embed(int n, const double *A, int lda, int k, double tol, double *w, double *V,
                 int ldv, double *Y, int ldy, mr_err *err);

#endif
