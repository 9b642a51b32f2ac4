/* pca: principal component analysis of a pose matrix (Safonova et al. 2004).
 *
 * Thin SVD of the mean-centred n x dim matrix X - 1 mu^T = U S V^T (S and V
 * only: la_svd_right, U is never formed); the reduced coordinates of a pose p are y = V_r^T (p - mu) and its
 * reconstruction p^ = mu + V_r y. With `uncentered` the mean is taken as 0:
 * SVD of X itself, y = V^T p, p^ = V y (the original study's formula).
 * Matrices are column-major with explicit leading dimensions (see
 * analysis/reducer.h). Usually reached through reducer_fit; usable alone.
 * Functions return 0 or a negative MR_E* code with *err filled.
 */
#ifndef MR_PCA_H
#define MR_PCA_H

#include "core/err.h"

typedef struct pca_model pca_model; /* opaque */

/* Fits on X: n x dim (ldx >= n). r > 0 keeps min(r, min(n, dim))
 * components; r == 0 with 0 < var_fraction <= 1 keeps the fewest components
 * whose explained-variance ratios sum to at least var_fraction; both zero
 * keeps min(n, dim). On success *out owns the model (pca_destroy). */
int pca_fit(const double *X, int ldx, int n, int dim, int r, double var_fraction,
            int uncentered, pca_model **out, mr_err *err);

int pca_rank(const pca_model *m);
int pca_dim(const pca_model *m);

/* Y (n x rank, ldy >= n) = (X - 1 mu^T) V. */
int pca_project(const pca_model *m, const double *X, int ldx, int n, double *Y, int ldy,
                mr_err *err);

/* Xhat (n x dim) = 1 mu^T + Y[:, 0..rr) V[:, 0..rr)^T, 1 <= rr <= rank. */
int pca_reconstruct(const pca_model *m, int rr, const double *Y, int ldy, int n,
                    double *Xhat, int ldxh, mr_err *err);

/* s_i^2 / sum of all s^2 for the first k components (0 past rank); returns
 * the number of ratios written. */
int pca_explained_variance(const pca_model *m, double *ratio, int k);

/* The mean (dim values; zeros when uncentered) and the basis V (dim x rank,
 * leading dimension dim), owned by the model. */
const double *pca_mean(const pca_model *m);
const double *pca_basis(const pca_model *m);

void pca_destroy(pca_model *m); /* NULL ok */

#endif
