/* preimage: from reduced coordinates back to poses.
 *
 * The method-independent pieces: the Kwok & Tsang (2004) local linear solve
 * from distances to a few neighbours, the Mika et al. (1999) fixed-point
 * iteration for a Gaussian kernel expansion, LLE-style barycentric weights in
 * the embedding, and the learned map (kernel ridge regression from the
 * embedding to the poses, Bakir et al. 2004). kpca.c and isomap.c compose
 * them. Matrices column-major (see analysis/reducer.h); functions return 0
 * or a negative MR_E* code with *err filled.
 */
#ifndef MR_PREIMAGE_H
#define MR_PREIMAGE_H

#include "core/err.h"

/* The pre-image methods, as a reducer_desc (analysis/reducer.h) and the
 * config name them; kpca.c and isomap.c each accept their own subset. */
typedef enum preimage_method {
    PREIMAGE_DEFAULT = 0,  /* KWOK_TSANG for KPCA, BARYCENTRIC for Isomap */
    PREIMAGE_KWOK_TSANG,   /* KPCA: distance-based local linear solve (Kwok & Tsang 2004) */
    PREIMAGE_FIXED_POINT,  /* KPCA: Mika et al. (1999) iteration from the Kwok-Tsang result */
    PREIMAGE_LEARNED,      /* KPCA, Isomap: kernel ridge regression reduced -> poses (Bakir et al. 2004) */
    PREIMAGE_BARYCENTRIC   /* Isomap: LLE-style weights of the k nearest training embeddings */
} preimage_method;

/* "default", "kwok_tsang", "fixed_point", "learned", "barycentric" ("?" otherwise). */
const char *preimage_method_name(preimage_method p);

/* Kwok-Tsang: the point x of the affine span of the k training rows nb[] of X
 * (n x dim, ldx) whose squared distances to them best match d2[0..k-1]:
 * SVD of the centred neighbour matrix H = U L V^T, x = mean + U z with
 * z = -1/2 L^-1 V^T (d2 - d0), d0_j the squared norm of centred neighbour j.
 * Directions with singular values below 1e-10 of the largest are dropped. */
int preimage_local_linear(const double *X, int ldx, int dim, const int *nb, const double *d2,
                          int k, double *x, mr_err *err);

/* Kwok-Tsang for Gaussian kernel PCA, m queries at once: for each query
 * (row of Y, its first rr coordinates) the feature-space squared distances to
 * the n training poses, |y|^2 + kcdiag_i - 2 y . y_i (Ytr: their embedding,
 * n x >= rr, kcdiag: their centred kernel diagonal), the k nearest turned
 * into input-space distances (-2 sigma^2 ln(1 - d^2/2), the Gaussian's
 * |phi(x) - phi(x_i)|^2 = 2 - 2 k(x, x_i)) and preimage_local_linear over
 * those rows of X (n x dim): Xhat (m x dim). Scratch O(n) whatever m is.
 * The search is brute force (blocks of queries against all n) where
 * knn_uses_index(NULL, n, m) is 0 (below 10,000 poses or 1,000 queries);
 * above, the same k nearest come from knn_query's exact kd-tree over the
 * points (y_i, sqrt(kcdiag_i - |y_i|^2)) in rr + 1 dimensions, whose
 * Euclidean distance to (y, 0) is that feature-space distance; scratch
 * O((n + m) rr). */
int preimage_kwok_tsang_gauss(const double *X, int ldx, int n, int dim, const double *Ytr,
                              int ldyt, const double *kcdiag, double sigma, int k, int rr,
                              const double *Y, int ldy, int m, double *Xhat, int ldxh,
                              mr_err *err);

/* preimage_kwok_tsang_gauss with its search chosen (enum knn_mode of
 * analysis/knn.h): KNN_AUTO as above, KNN_EXACT brute force, KNN_TREE (or
 * KNN_FOREST) the kd-tree at any size. Both searches find the same
 * neighbours (up to ties); tests compare them. */
int preimage_kwok_tsang_gauss_search(int search, const double *X, int ldx, int n, int dim,
                                     const double *Ytr, int ldyt, const double *kcdiag,
                                     double sigma, int k, int rr, const double *Y, int ldy,
                                     int m, double *Xhat, int ldxh, mr_err *err);

/* Mika et al. fixed point for a Gaussian kernel of width sigma: iterates
 * z <- sum_i g_i k(z, x_i) x_i / sum_i g_i k(z, x_i) over the n training rows
 * of X from z (dim values, updated in place), at most max_iter steps, until
 * the step is <= tol * max(|z|, 1e-12). If the denominator vanishes
 * (|sum| <= 1e-12 sum |g_i k_i|) or an iterate is not finite, z keeps the last
 * good iterate. Returns the number of steps taken (>= 0) or a negative code. */
int preimage_fixed_point(const double *X, int ldx, int n, int dim, const double *g,
                         double sigma, int max_iter, double tol, double *z, mr_err *err);

/* The same iteration for m queries at once, with BLAS: G (m x n, ldg) holds
 * each query's weights g, Z (m x dim, ldz) its start, updated in place. Each
 * query stops on its own (same rules as preimage_fixed_point) and is then
 * left alone; the squared distances come from the Gram trick (la_sqdist), so
 * the result agrees with m calls of preimage_fixed_point to rounding. Returns
 * the largest number of steps any query took (>= 0) or a negative code. */
int preimage_fixed_point_batch(const double *X, int ldx, int n, int dim, const double *G,
                               int ldg, int m, double sigma, int max_iter, double tol,
                               double *Z, int ldz, mr_err *err);

/* Barycentric: for each of the m query rows of Yq (m x rr), the k nearest
 * rows of Ytr (n x rr, ldyt), weights w minimising |y - sum w_j y_j|^2 with
 * sum w = 1 (local Gram matrix plus ridge * trace I), applied to the matching
 * rows of Xtr (n x dim): Xhat (m x dim). ridge > 0. */
int preimage_barycentric(const double *Ytr, int ldyt, int n, int rr, const double *Xtr, int ldxt,
                         int dim, const double *Yq, int ldyq, int m, int k, double ridge,
                         double *Xhat, int ldxh, mr_err *err);

/* Learned: kernel ridge regression from Ytr (n x rr) to Xtr (n x dim) with a
 * Gaussian kernel whose width is the median pairwise distance of the rows of
 * Ytr; (Kappa + ridge I) B = Xtr, then Xhat = kappa(Yq, Ytr) B. ridge > 0.
 * Cost: n^2 memory and one n x n Cholesky per call. */
int preimage_learned(const double *Ytr, int ldyt, int n, int rr, const double *Xtr, int ldxt,
                     int dim, const double *Yq, int ldyq, int m, double ridge, double *Xhat,
                     int ldxh, mr_err *err);

#endif
