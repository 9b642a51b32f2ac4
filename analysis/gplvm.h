/* gplvm: the Gaussian-process latent variable model (Lawrence 2005).
 *
 * Each pose y_i (a row of Y, centred: the mean training pose subtracted) is
 * the value at a latent point x_i in R^q of D independent Gaussian processes
 * sharing one kernel, an RBF with ARD,
 *     k(x, x') = s_f^2 exp(-1/2 sum_j w_j (x_j - x'_j)^2),
 * plus Gaussian noise of variance 1/beta. The latent points X (n x q), the
 * kernel's s_f^2 and w_1..w_q and the noise precision beta are learned
 * jointly by minimising the negative log marginal likelihood plus a unit
 * Gaussian prior on every latent point, 1/2 |x_i|^2 (as GPy's GPLVM with
 * its default prior; it fixes the scale the likelihood leaves free).
 * Hyper-parameters are optimised in log space.
 *
 * Exact model (inducing = 0, or >= n): K = K_nn + I/beta,
 *     L = nD/2 log 2pi + D/2 log|K| + 1/2 tr(K^-1 Y Y^T) + prior;
 * O(n^3) per evaluation.
 *
 * Sparse model (0 < inducing = m < n): the variational DTC bound of Titsias
 * (2009) with the latent points as point estimates (GPy's SparseGPLVM), over
 * m inducing inputs Z (m x q) that are optimised too:
 *     L = -log N(Y | 0, Q_nn + I/beta) + beta D/2 tr(K_nn - Q_nn) + prior,
 *     Q_nn = K_nm K_mm^-1 K_mn;
 * O(n m^2) per evaluation. DTC rather than FITC: it is a bound on the exact
 * marginal likelihood (it never overfits the inducing inputs, which FITC is
 * known to do with a heteroscedastic noise it invents), it has one trace
 * term instead of FITC's n-vector of diagonal corrections (fewer operations
 * per evaluation, and the anchors put DTC ahead: 121 against 161 ms), and
 * with Z = X (m = n) its bound equals the exact likelihood up to the jitter,
 * which the tests check. Z starts at evenly spaced training latent points
 * (rows i * n / m: the training poses in their order, so spread over every
 * motion and every phase of it).
 *
 * Fit: the latent points start from PCA (the first q principal scores, each
 * scaled to unit variance), s_f^2 from the mean feature variance, w_j = 1,
 * 1/beta from the mean variance PCA leaves unexplained at q; then L-BFGS
 * (libLBFGS) for `iterations` iterations at most.
 *
 * Out of sample (gplvm_project): each new pose's latent point is optimised
 * (L-BFGS again) against the GP's density of that pose, mean
 * mu(x) = k(x)^T alpha, plus the prior:
 *     min_x D/2 log s + |y - mu(x)|^2 / (2 s) + |x|^2 / 2,
 * started from the latent point of the nearest training pose (in the
 * fitted feature space). By default s = 1/beta, the noise: the pose's
 * likelihood given the posterior mean. With project_variance, s(x) =
 * s_f^2 - k(x)^T Q k(x) + 1/beta, the full predictive variance: on the
 * walks that pulls the points towards where the GP is sure rather than
 * where it fits (the held-out 07_01 through 100 inducing inputs, q = 2:
 * 3.06 degrees RMS with the noise alone, 3.68 with the predictive variance
 * after 300 iterations; 2.33 against 2.58 at q = 5), so it is off.
 *
 * Reconstruction is the GP posterior mean mu(x) plus the mean pose. A
 * GP-LVM is not nested like PCA: the coordinates of a q = 5 fit are not those
 * of a q = 2 fit plus three more. Reconstructing from the first rr < q
 * coordinates sets the other q - rr to 0, the prior mean; a sweep over
 * dimensions should fit one model per dimension (reducer_method_nested).
 *
 * The model is immutable after gplvm_fit: project and reconstruct may run on
 * several threads at once (each call has its own scratch). Matrices are
 * column-major with explicit leading dimensions (analysis/reducer.h);
 * functions return 0 or a negative MR_E* code with *err filled.
 */
#ifndef MR_GPLVM_H
#define MR_GPLVM_H

#include "core/err.h"

#define GPLVM_DEFAULT_ITERATIONS 100
#define GPLVM_PROJECT_ITERATIONS 100
/* K_mm's jitter, relative to s_f^2 */
#define GPLVM_JITTER 1e-6

typedef struct gplvm_desc {
    int q;           /* latent dimension, 1 <= q <= min(dim, n - 1) */
    int inducing;    /* 0 (or >= n): exact model; m in 1..n-1: variational DTC, m inducing inputs */
    int iterations;  /* L-BFGS iteration cap; 0 -> GPLVM_DEFAULT_ITERATIONS */
    int scale;       /* 1: each feature divided by its training standard deviation too */
    int project_variance; /* 1: gplvm_project weighs the pose by the predictive variance s(x)
                             instead of the noise alone (see above) */
    /* optional: called after every accepted L-BFGS step k (1-based) with the objective */
    void (*on_iter)(void *ud, int k, double f);
    void *ud;
} gplvm_desc;

typedef struct gplvm_model gplvm_model; /* opaque */

/* Fits on X: n x dim (ldx >= n). On success *out owns the model
 * (gplvm_destroy); on failure *out is NULL. MR_EARG for bad sizes or NULL
 * arrays, MR_ENUMERIC when the initial point's covariance cannot be
 * factorised. */
int gplvm_fit(const gplvm_desc *d, const double *X, int ldx, int n, int dim, gplvm_model **out,
              mr_err *err);

int gplvm_rank(const gplvm_model *m); /* q; 0 for NULL */
int gplvm_dim(const gplvm_model *m);  /* feature count; 0 for NULL */

/* The fitted latent points of the training poses into Y: n x q (ldy >= n). */
int gplvm_latent(const gplvm_model *m, double *Y, int ldy, mr_err *err);

/* Latent points of the poses X: n x dim (ldx >= n) into Y: n x q (ldy >= n). */
int gplvm_project(const gplvm_model *m, const double *X, int ldx, int n, double *Y, int ldy,
                  mr_err *err);

/* Poses (posterior mean plus the mean pose) at the latent points given by
 * the first rr (1..q) columns of Y (n x >= rr, ldy >= n), the other q - rr
 * coordinates taken as 0, into Xhat: n x dim (ldxh >= n). */
int gplvm_reconstruct(const gplvm_model *m, int rr, const double *Y, int ldy, int n,
                      double *Xhat, int ldxh, mr_err *err);

typedef struct gplvm_stats {
    double fit_s;       /* the whole fit, seconds */
    double objective;   /* final L (negative log joint density, with the prior) */
    double objective0;  /* L at the PCA start */
    int iterations;     /* L-BFGS iterations run */
    int evaluations;    /* objective-and-gradient evaluations */
    int status;         /* libLBFGS's return code */
    int inducing;       /* m of a sparse fit, 0 for an exact one */
    double sf2, noise_var; /* the fitted s_f^2 and 1/beta (in fitted feature units) */
} gplvm_stats;
void gplvm_get_stats(const gplvm_model *m, gplvm_stats *st); /* zeros for NULL */

void gplvm_destroy(gplvm_model *m); /* NULL: no-op */

/* ---- the objective alone, for the tests and the benchmark --------------
 * Parameters theta (gplvm_obj_nparams values): X (n x q, column-major,
 * ld n), then Z (m x q, ld m; absent for the exact model), then log s_f^2,
 * log w_1 .. log w_q, log beta. Y is used as given (already centred). */
typedef struct gplvm_obj gplvm_obj;

/* m = 0: exact; m > 0: DTC with m inducing inputs (m >= n too: the tests
 * put Z = X). Copies Y (n x dim, ldy >= n). */
int gplvm_obj_new(const double *Y, int ldy, int n, int dim, int q, int m, gplvm_obj **out,
                  mr_err *err);
int gplvm_obj_nparams(const gplvm_obj *o);
/* K_mm's jitter relative to s_f^2 (default GPLVM_JITTER). */
void gplvm_obj_set_jitter(gplvm_obj *o, double jitter);
/* *f = L(theta) and grad (nparams values) = its gradient. MR_ENUMERIC when a
 * covariance is not positive definite at theta. Not thread-safe on one o. */
int gplvm_obj_eval(gplvm_obj *o, const double *theta, double *f, double *grad, mr_err *err);
void gplvm_obj_free(gplvm_obj *o); /* NULL: no-op */

#endif
