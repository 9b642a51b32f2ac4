/* kpca_nys: kernel PCA with m landmarks (Nystroem), memory O(n m) instead
 * of O(n^2). kpca.c calls it when kpca_desc.landmarks > 0; users go through
 * analysis/kpca.h or analysis/reducer.h and never see this header.
 *
 * Landmarks: m of the n training poses drawn uniformly at random without
 * replacement from a fixed seed (the same data give the same landmarks),
 * kept in training order; m >= n takes every pose. sigma = median: the
 * median pairwise distance among the landmarks (all the poses when m = n,
 * so the exact fit's sigma).
 *
 * The fit is kernel PCA of the Nystroem kernel K~ = K_nm K_mm^+ K_mn through
 * its explicit m-dimensional feature map f(x) = T^T k_m(x), T = R^-1 with
 * K_mm + eps I = R^T R (Cholesky; eps = 1e-10 of K_mm's largest diagonal
 * entry, so f(x)^T f(y) = k_m(x)^T K_mm^-1 k_m(y) to that jitter) and k_m(x)
 * the kernel between x and the landmarks. The linear kernel's K_mm has
 * rank <= dim: there T = U S^-1/2 over K_mm = U S U^T's eigenvalues above
 * 1e-10 of the largest. Centring happens in that feature
 * space, over all n training poses: f_c = f - mean_i f(x_i), which is the
 * exact centring of K~ (H K~ H = F_c F_c^T); kernel PCA of K~ is then PCA of
 * the f_c: C = F_c^T F_c (m x m) = T^T (K_mn K_nm - s s^T / n) T with
 * s the column sums of K_nm, top eigenpairs (lambda_k, w_k; la_eig_top),
 * embedding y_i = W^T f_c(x_i). K_nm is never held whole: two passes over
 * blocks of rows (one to accumulate K_mn K_nm and s, one for the embedding
 * and the centred diagonal |f_c(x_i)|^2), so memory is O(m^2 + n (dim + r))
 * and time O(n m dim + n m^2 + m^3) (one Cholesky, one triangular inverse
 * and two products of m x m matrices). With m = n the result is exact kernel
 * PCA's (K~ = K), to rounding and up to the sign of each component.
 *
 * A new pose: y = P^T k_m(x) - c with P = T W (m x r) and c = P^T s / n.
 * Pre-images: Kwok-Tsang searches the k nearest of all n training poses in
 * the embedding (feature distances |y|^2 + |f_c(x_i)|^2 - 2 y . y_i, O(n r)
 * per query); the fixed point iterates over the landmarks, the projected
 * point being sum_j g_j phi(l_j) with g = T mean(f) + P y; the learned
 * pre-image is a kernel ridge regression from the landmarks' embedding to
 * the landmark poses (an m x m system). The linear kernel's pre-image is
 * exact (x = mu + X_m^T P y).
 *
 * Functions return 0 or a negative MR_E* code with *err filled.
 */
#ifndef MR_KPCA_NYS_H
#define MR_KPCA_NYS_H

#include "analysis/kpca.h"
#include "core/err.h"

typedef struct kpca_nys kpca_nys; /* opaque */

/* Fits on X (n x dim, ldx >= n) with min(m, n) landmarks (m >= 1). */
int kpca_nys_fit(const kpca_desc *d, int m, const double *X, int ldx, int n, int dim,
                 kpca_nys **out, mr_err *err);

int kpca_nys_rank(const kpca_nys *m);
int kpca_nys_landmarks(const kpca_nys *m); /* 0 for NULL */
int kpca_nys_dim(const kpca_nys *m);
double kpca_nys_sigma(const kpca_nys *m); /* 0 for the linear kernel */
void kpca_nys_timings(const kpca_nys *m, double *build_s, double *eig_s);
const double *kpca_nys_train_embedding(const kpca_nys *m); /* n x rank, ld n */

/* As kpca_project / kpca_reconstruct. */
int kpca_nys_project(const kpca_nys *md, const double *X, int ldx, int n, double *Y, int ldy,
                     mr_err *err);
int kpca_nys_reconstruct(const kpca_nys *md, const kpca_preimage_opts *o, int rr,
                         const double *Y, int ldy, int n, double *Xhat, int ldxh, mr_err *err);
/* The rank eigenvalues of the centred Nystroem kernel, its trace into *trace. */
const double *kpca_nys_eigenvalues(const kpca_nys *m, double *trace);

void kpca_nys_destroy(kpca_nys *m); /* NULL ok */

#endif
