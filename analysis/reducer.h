/* reducer: one interface over PCA, Gaussian kernel PCA and Isomap.
 *
 * The pipeline, the study mode and the sweeps treat every method the same:
 * fit once on training poses, project new poses into the reduced space,
 * reconstruct poses from the first rr reduced coordinates.
 *
 *     reducer *rd = NULL;
 *     mr_err err = {0};
 *     reducer_desc d = { .method = REDUCER_KPCA, .r = 20 };
 *     if (reducer_fit(&d, X, n, n, dim, &rd, &err) < 0) { ... err.msg ... }
 *     reducer_project(rd, Xt, nt, nt, Y, nt, &err);          // Y: nt x rank
 *     reducer_reconstruct(rd, 5, Y, nt, nt, Xhat, nt, &err); // first 5 coords
 *     reducer_destroy(rd);
 *
 * Matrices are column-major with an explicit leading dimension (LAPACK
 * layout): element (i, j) of X is X[i + j * ldx]. Poses are rows, features
 * (e.g. DOF angles in degrees) are columns. The caller allocates every
 * output; the reducer copies what it needs from X at fit time, so the caller
 * may free X afterwards.
 *
 * Errors: every int function returns 0 or a negative MR_E* code and fills
 * *err when err is non-NULL (MR_EARG for bad sizes or NULL arrays, MR_ENOMEM,
 * MR_ENUMERIC when a factorisation fails, MR_EGRAPH for a disconnected
 * Isomap graph). On failure the out-parameters are left unset (reducer_fit
 * leaves *out NULL). A fitted reducer is immutable: project/reconstruct may
 * be called from several threads at once.
 *
 * A fit with r components serves every smaller rr (truncate), so a sweep fits
 * once at its largest r, except for a method that is not nested
 * (reducer_method_nested: the GP-LVM, analysis/gplvm.h), which a sweep fits
 * once per r.
 */
#ifndef MR_REDUCER_H
#define MR_REDUCER_H

#include "analysis/kpca.h"     /* kernel_type */
#include "analysis/preimage.h" /* preimage_method */
#include "core/err.h"

typedef enum reducer_method { REDUCER_PCA, REDUCER_KPCA, REDUCER_ISOMAP, REDUCER_GPLVM } reducer_method;

/* Zero means default for every field. */
typedef struct reducer_desc {
    reducer_method method;
    int r;                /* components to fit (the largest r of a sweep). 0: PCA keeps the
                             var_fraction count, or all min(n, dim) components when var_fraction is
                             0 too; KPCA and Isomap fit min(20, n - 1) */
    double var_fraction;  /* PCA only: if r == 0, keep the fewest components explaining this fraction (0<f<=1) */
    int uncentered;       /* PCA: 1 -> no mean subtraction: SVD of X itself, y = V^T p, p^ = V y */
    kernel_type kernel;   /* KPCA: Gaussian (default) or linear (the pre-image is then exact and
                             `preimage` is ignored; equals PCA) */
    double sigma;         /* Gaussian width, k = exp(-|x-y|^2/(2 sigma^2)); 0 -> sigma_scale x median pairwise distance */
    double sigma_scale;   /* 0 -> 1 */
    preimage_method preimage; /* 0 -> KWOK_TSANG for KPCA, BARYCENTRIC for Isomap (PCA ignores it) */
    int preimage_k;       /* neighbours used by Kwok-Tsang / barycentric; 0 -> 10 */
    int fp_max_iter;      /* fixed point: 0 -> 100 */
    double fp_tol;        /* fixed point: relative step tolerance, 0 -> 1e-6 */
    double ridge;         /* learned pre-image: kernel ridge lambda added to the reduced-space Gaussian
                             Gram matrix (unit diagonal), 0 -> 1e-3; barycentric: regulariser of the
                             local Gram matrix, relative to its trace, 0 -> 1e-2 (see analysis/isomap.h) */
    int neighbors;        /* Isomap k-NN (also the out-of-sample neighbours); 0 -> 10 */
    double eig_tol;       /* KPCA/Isomap eigen-solver: residual |A v - l v| <= eig_tol * |l_1|, 0 -> 1e-8 */
    int threads;          /* Isomap shortest paths / kernel build threads; 0 -> 2 */
    int landmarks;        /* KPCA, Isomap: 0 exact (n x n kernel or geodesics); m > 0 landmark
                             (Nystroem) kernel PCA (analysis/kpca_nys.h) or landmark Isomap
                             (analysis/isomap.h) with min(m, n) landmarks, memory O(n m);
                             REDUCER_LANDMARKS_AUTO: see reducer_landmarks */
    int inducing;         /* GP-LVM: 0 -> REDUCER_GPLVM_INDUCING inducing inputs (variational
                             DTC); REDUCER_GPLVM_EXACT (or >= n): the exact model */
    int iterations;       /* GP-LVM: L-BFGS iteration cap, 0 -> GPLVM_DEFAULT_ITERATIONS */
    int scale;            /* GP-LVM: 1 -> features divided by their standard deviations */
    int landmark_choice;  /* KPCA, Isomap with landmarks: enum landmarks_choice
                             (analysis/landmarks.h); 0 -> random */
} reducer_desc;

/* reducer_desc.inducing: the default count, and the value for the exact
 * GP-LVM. */
#define REDUCER_GPLVM_INDUCING 100
#define REDUCER_GPLVM_EXACT (-1)

/* reducer_desc.landmarks = auto: exact up to REDUCER_AUTO_EXACT_MAX training
 * poses, REDUCER_AUTO_LANDMARKS landmarks above. */
#define REDUCER_LANDMARKS_AUTO (-1)
#define REDUCER_AUTO_EXACT_MAX 5000
#define REDUCER_AUTO_LANDMARKS 2000

/* The landmarks a fit of d on n training poses uses: 0 for an exact fit
 * (and for PCA), else min(m, n); auto resolved as above. */
int reducer_landmarks(const reducer_desc *d, int n);

typedef struct reducer reducer; /* opaque */

/* Fits a reducer on X: n x dim (ldx >= n), training poses in rows. Copies what
 * it needs. On success *out owns a new reducer (free with reducer_destroy);
 * on failure *out is NULL. The fitted rank may be smaller than d->r when the
 * data have fewer non-negligible components (see reducer_rank). */
int reducer_fit(const reducer_desc *d, const double *X, int ldx, int n, int dim,
                reducer **out, mr_err *err);

/* 1 when a fit of method m at r serves every rr < r as well as a fit at rr
 * would (PCA, kernel PCA, Isomap: their coordinates are nested); 0 for the
 * GP-LVM, whose reconstruction from rr < r coordinates sets the others to
 * 0 (see analysis/gplvm.h), so a sweep fits it once per r. */
int reducer_method_nested(reducer_method m);

/* Components fitted (>= 1); 0 for NULL. */
int reducer_rank(const reducer *r);

/* Dimension of the poses the reducer was fitted on; 0 for NULL. */
int reducer_dim(const reducer *r);

/* Projects X: n x dim (ldx >= n) into Y: n x rank (ldy >= n). */
int reducer_project(const reducer *r, const double *X, int ldx, int n,
                    double *Y, int ldy, mr_err *err);

/* Reconstructs poses from the first `rr` (1..rank) columns of Y (n x >= rr,
 * ldy >= n) into Xhat: n x dim (ldxh >= n). Xhat must not overlap Y. */
int reducer_reconstruct(const reducer *r, int rr, const double *Y, int ldy, int n,
                        double *Xhat, int ldxh, mr_err *err);

/* As reducer_reconstruct, with the pre-image's neighbours k and regulariser
 * ridge given for this call instead of the fit's (k <= 0 or ridge <= 0 keep
 * the fit's value), so a parameter search over the pre-image needs one fit.
 * PCA, the GP-LVM and the linear kernel ignore both. */
int reducer_reconstruct_pre(const reducer *r, int k, double ridge, int rr, const double *Y,
                            int ldy, int n, double *Xhat, int ldxh, mr_err *err);

/* PCA: explained-variance ratio of the first k components into ratio[0..k-1];
 * GP-LVM: 0 (no such ratio; returns 0 ratios written);
 * KPCA: share of the centred kernel's eigenvalue sum (its trace); Isomap:
 * share of the sum of the positive MDS eigenvalues (this one computes the
 * whole spectrum of the n x n MDS matrix: ~1-2 s at n = 4000). Entries past
 * rank are 0. Returns the number of ratios written (min(k, rank)), or a
 * negative code (NULL arguments: MR_EARG; Isomap: MR_ENOMEM/MR_ENUMERIC). */
int reducer_explained_variance(const reducer *r, double *ratio, int k);

/* Fit-time breakdown in seconds (kernel/graph build, eigen-solve or SVD, whole
 * fit), the Gaussian sigma actually used (0 for PCA/Isomap/linear) and the
 * neighbours used (Isomap; 0 otherwise). NULL r gives all zeros. */
typedef struct reducer_stats {
    double build_s, eig_s, total_fit_s;
    double sigma;
    int neighbors;
    int landmarks;        /* landmarks of a landmark fit; 0 for an exact one */
    int inducing;         /* GP-LVM: inducing inputs of a sparse fit, 0 for an exact one */
    int iterations;       /* GP-LVM: L-BFGS iterations run */
    double objective;     /* GP-LVM: the final negative log joint density (analysis/gplvm.h) */
} reducer_stats;
void reducer_get_stats(const reducer *r, reducer_stats *st);

/* The bytes of the n x n matrices an exact fit of d on n training poses
 * holds at once, its peak memory to within O(n (dim + r)): kernel PCA one
 * kernel (n^2 doubles) plus, for a Gaussian kernel with a median-based sigma,
 * the n(n-1)/2 squared distances the median is selected from (1.5 n^2 in
 * all); Isomap the geodesic matrix the model keeps plus the MDS matrix
 * (2 n^2). 0 for PCA and for landmark fits (d->landmarks > 0, or auto above
 * its threshold), whose memory grows with n, not n^2. */
double reducer_exact_bytes(const reducer_desc *d, int n);

/* Frees r; NULL is a no-op. */
void reducer_destroy(reducer *r);

/* "pca", "kpca", "isomap", "gplvm" ("?" for an unknown value). */
const char *reducer_method_name(reducer_method m);

#endif
