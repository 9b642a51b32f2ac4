/* kpca: kernel PCA with a Gaussian (or linear) kernel, and its pre-images.
 *
 * k(x, y) = exp(-|x - y|^2 / (2 sigma^2)); sigma given, or sigma_scale x the
 * median pairwise distance of the training poses. The training kernel K is
 * centred, Kc = (I - 11^T/n) K (I - 11^T/n); its leading eigenpairs
 * (lambda_k, u_k) give alpha_k = u_k / sqrt(lambda_k) and the training
 * embedding y_ik = sqrt(lambda_k) u_ik. A new pose x is centred with the
 * TRAINING kernel's column means: kc(x, x_i) = k(x, x_i) - m_i - mean_j k(x, x_j)
 * + mean(m), then y_k = sum_i alpha_ik kc(x, x_i).
 *
 * Pre-images (Gaussian kernel): Kwok-Tsang, Mika's fixed point started from
 * Kwok-Tsang, or the learned kernel-ridge map (see analysis/preimage.h). With
 * the linear kernel the pre-image is exact (x = mu + sum_k y_k V_k) and
 * equals PCA's reconstruction.
 *
 * With kpca_desc.landmarks = m > 0 the fit is landmark (Nystroem) kernel PCA
 * (analysis/kpca_nys.h): memory O(n m), the same functions below.
 *
 * Memory: the fit holds one n x n kernel (plus n^2/2 doubles while finding
 * the median distance); the model keeps O(n (dim + r)). Matrices column-major
 * (analysis/reducer.h); functions return 0 or a negative MR_E* code.
 */
#ifndef MR_KPCA_H
#define MR_KPCA_H

#include "analysis/preimage.h"
#include "core/err.h"

/* The kernel: Gaussian (the default) or linear, k(x, y) = x . y (then kernel
 * PCA equals PCA and the pre-image is exact). */
typedef enum kernel_type { KERNEL_GAUSSIAN = 0, KERNEL_LINEAR } kernel_type;

typedef struct kpca_model kpca_model; /* opaque */

typedef struct kpca_desc {  /* zero means default */
    kernel_type kernel;
    int r;                  /* components; 0 -> min(20, n - 1) */
    double sigma;           /* 0 -> sigma_scale x median pairwise distance */
    double sigma_scale;     /* 0 -> 1 */
    double eig_tol;         /* 0 -> 1e-8 (see la_eig_opts) */
    int threads;            /* kernel build threads; 0 -> 2 */
    int landmarks;          /* 0: exact (n x n kernel); m > 0: Nystroem with min(m, n)
                               landmarks, memory O(n m) (analysis/kpca_nys.h) */
    int landmark_choice;    /* which (enum landmarks_choice, analysis/landmarks.h); 0 -> random */
} kpca_desc;

typedef struct kpca_preimage_opts { /* zero means default */
    preimage_method method; /* 0 -> KWOK_TSANG */
    int k;                  /* Kwok-Tsang neighbours; 0 -> 10 */
    int fp_max_iter;        /* 0 -> 100 */
    double fp_tol;          /* 0 -> 1e-6 */
    double ridge;           /* learned: 0 -> 1e-3 */
} kpca_preimage_opts;

/* Fits on X: n x dim (ldx >= n), n >= 2. Components whose eigenvalue is below
 * 1e-10 of the largest are dropped, so the rank may be below r. */
int kpca_fit(const kpca_desc *d, const double *X, int ldx, int n, int dim, kpca_model **out,
             mr_err *err);

int kpca_rank(const kpca_model *m);
int kpca_landmarks(const kpca_model *m);        /* 0 for the exact fit */
int kpca_dim(const kpca_model *m);
double kpca_sigma(const kpca_model *m);          /* 0 for the linear kernel */
void kpca_timings(const kpca_model *m, double *build_s, double *eig_s);

/* Y (n x rank, ldy >= n): projections of the rows of X. */
int kpca_project(const kpca_model *m, const double *X, int ldx, int n, double *Y, int ldy,
                 mr_err *err);

/* 0 when kernel PCA has the pre-image method pm (KWOK_TSANG, FIXED_POINT,
 * LEARNED; DEFAULT is KWOK_TSANG); otherwise MR_EARG, the message naming
 * the ones it has. */
int kpca_check_preimage(preimage_method pm, mr_err *err);

/* Xhat (n x dim) from the first rr columns of Y. */
int kpca_reconstruct(const kpca_model *m, const kpca_preimage_opts *o, int rr, const double *Y,
                     int ldy, int n, double *Xhat, int ldxh, mr_err *err);

/* lambda_k / trace(Kc) for k < min(k, rank); returns the count written. */
int kpca_explained_variance(const kpca_model *m, double *ratio, int k);

/* The training embedding (n x rank, leading dimension n), owned by m. */
const double *kpca_train_embedding(const kpca_model *m);

void kpca_destroy(kpca_model *m); /* NULL ok */

#endif
