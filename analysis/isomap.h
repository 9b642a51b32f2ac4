/* isomap: Isomap embedding (Tenenbaum et al. 2000) with out-of-sample
 * extension (Bengio et al. 2004) and pre-images.
 *
 * Fit: symmetrised k-NN graph of the training poses (edge weight = Euclidean
 * distance), geodesic distances D along it (analysis/geodesic.h, sources
 * split over threads), classical MDS: B = -1/2 J D^2 J with
 * J = I - 11^T/n, top r eigenpairs (lambda_k, v_k), embedding
 * y_ik = sqrt(lambda_k) v_ik.
 *
 * Out-of-sample for a pose x: geodesics through its k nearest training poses,
 * g_j = min_i (|x - x_i| + D(i, j)); centred like the training double
 * centring with the TRAINING column means c_j = mean_i D^2(i, j) and
 * c = mean_j c_j: b_j = 1/2 (c_j - g_j^2 + mean_j' g_j'^2 - c); then
 * y_k = (1 / sqrt(lambda_k)) sum_j v_jk b_j. A training pose maps to its own
 * embedding (b = its row of B, and B v_k = lambda_k v_k).
 *
 * A disconnected graph is an MR_EGRAPH error naming the component count and
 * the smallest k that connects it.
 *
 * Landmark Isomap (de Silva & Tenenbaum 2003; iso_desc.landmarks = m > 0):
 * m training poses drawn at random from a fixed seed (analysis/landmarks.h)
 * are the landmarks; Dijkstra runs from them only (D: n x m), classical MDS
 * on the m x m landmark geodesics, and every training pose is placed by the
 * same extension as a new pose (distance-based triangulation: b_j from its
 * geodesics to the landmarks); new poses get geodesics to the landmarks
 * through their k nearest training poses. Barycentric pre-images search all
 * n training embeddings; the learned one regresses from the landmarks'
 * (m x m). With m = n the result is exact Isomap's, to rounding and up to
 * signs. Memory O(n m).
 *
 * Memory: the model keeps D (n x n doubles, needed by the out-of-sample
 * geodesics); the fit also holds B (n x n) while solving. Matrices
 * column-major (analysis/reducer.h); functions return 0 or a negative code.
 */
#ifndef MR_ISOMAP_H
#define MR_ISOMAP_H

#include "analysis/preimage.h"
#include "core/err.h"

typedef struct iso_model iso_model; /* opaque */

typedef struct iso_desc {  /* zero means default */
    int r;                 /* components; 0 -> min(20, n - 1) */
    int neighbors;         /* k of the graph and of out-of-sample; 0 -> 10 */
    double eig_tol;        /* 0 -> 1e-8 (see la_eig_opts) */
    int threads;           /* Dijkstra threads; 0 -> 2 */
    int landmarks;         /* 0: exact; m > 0: landmark Isomap with min(m, n) landmarks */
    int landmark_choice;   /* which (enum landmarks_choice, analysis/landmarks.h); 0 -> random */
} iso_desc;

/* Fits on X: n x dim (ldx >= n), n >= 3. Components with non-positive
 * eigenvalues (or below 1e-10 of the largest) are dropped. */
int iso_fit(const iso_desc *d, const double *X, int ldx, int n, int dim, iso_model **out,
            mr_err *err);

int iso_rank(const iso_model *m);
int iso_dim(const iso_model *m);
int iso_neighbors(const iso_model *m);
int iso_landmarks(const iso_model *m); /* 0 for the exact fit */
void iso_timings(const iso_model *m, double *build_s, double *eig_s);

/* Out-of-sample projection of the rows of X into Y (n x rank). */
int iso_project(const iso_model *m, const double *X, int ldx, int n, double *Y, int ldy,
                mr_err *err);

/* Pre-image from the first rr columns of Y: PREIMAGE_BARYCENTRIC (default,
 * k neighbours, ridge relative to the local Gram trace; ridge <= 0 -> 1e-2)
 * or PREIMAGE_LEARNED (kernel ridge, lambda = ridge; ridge <= 0 -> 1e-3).
 * k <= 0 -> 10. The barycentric default is 1e-2 rather than LLE's usual 1e-3:
 * with k = 10 neighbours in up to 20 dimensions, 1e-3 gave noisy weights and
 * a held-out walk error that rose from r = 5 to r = 10 on subject 07. */
/* 0 when Isomap has the pre-image method pm (BARYCENTRIC, LEARNED; DEFAULT
 * is BARYCENTRIC); otherwise MR_EARG, the message naming the ones it has. */
int iso_check_preimage(preimage_method pm, mr_err *err);

int iso_reconstruct(const iso_model *m, preimage_method pm, int k, double ridge, int rr,
                    const double *Y, int ldy, int n, double *Xhat, int ldxh, mr_err *err);

/* lambda_k / (sum of the positive eigenvalues of B); returns the count
 * written, or MR_ENOMEM / MR_ENUMERIC. Needs the whole spectrum of B: it
 * rebuilds B from the geodesics (n^2 doubles, freed before returning) and
 * computes all its eigenvalues (values only), ~1-2 s at n = 4000, ~0.05 s at
 * n = 1000. */
int iso_explained_variance(const iso_model *m, double *ratio, int k);

/* Training embedding (n x rank, ld n) and geodesic matrix (n x n, ld n; n x
 * landmarks with landmarks, column j from landmark j), owned by m. */
const double *iso_train_embedding(const iso_model *m);
const double *iso_geodesics(const iso_model *m);

void iso_destroy(iso_model *m); /* NULL ok */

#endif
