/* gplvm: fit (PCA start, L-BFGS on gplvm_obj), out-of-sample projection and
 * reconstruction of the GP-LVM; see gplvm.h. */
#include "analysis/gplvm.h"

#include <float.h>
#include <lbfgs.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/gplvm_int.h"
#include "analysis/la.h"
#include "analysis/pca.h"
#include "core/clock.h"

struct gplvm_model {
    int n, dim, q;
    int np;         /* points the prediction runs over: n (exact) or m (sparse) */
    double *mean;   /* dim: the mean training pose */
    double *scale;  /* dim: the feature scale divided out (1 without desc.scale) */
    double *Yc;     /* n x dim: training poses centred (and scaled) */
    double *Xl;     /* n x q: training latent points */
    double *Zp;     /* np x q: the points k(x) is taken against */
    double *alpha;  /* np x dim: posterior mean weights, mu(x) = k(x)^T alpha */
    double *Q;      /* np x np: s(x) = s_f^2 - k^T Q k + 1/beta */
    double sf2, beta, *w;
    int project_variance; /* gplvm_desc.project_variance */
    gplvm_stats st;
};

/* ---- the fit's L-BFGS ---------------------------------------------------- */

#define STOP_PAST 5      /* stop when L fell by less than */
#define STOP_DELTA 1e-7  /* STOP_DELTA max(|L|, 1) over the last STOP_PAST steps */

typedef struct fit_run {
    gplvm_obj *obj;
    const gplvm_desc *d;
    int evals, iters;
    double past[STOP_PAST];
    mr_err err; /* the last evaluation failure */
} fit_run;

static lbfgsfloatval_t fit_eval(void *inst, const lbfgsfloatval_t *x, lbfgsfloatval_t *g,
                                const int n, const lbfgsfloatval_t step)
{
    (void)step;
    fit_run *fr = inst;
    double f;
    fr->evals++;
    if (gplvm_obj_eval(fr->obj, x, &f, g, &fr->err) < 0 || !isfinite(f)) {
        /* a covariance that is not positive definite: a step too long, which
         * the backtracking line search shortens */
        memset(g, 0, (size_t)n * sizeof *g);
        return DBL_MAX;
    }
    return f;
}

static int fit_progress(void *inst, const lbfgsfloatval_t *x, const lbfgsfloatval_t *g,
                        const lbfgsfloatval_t fx, const lbfgsfloatval_t xnorm,
                        const lbfgsfloatval_t gnorm, const lbfgsfloatval_t step, int n, int k,
                        int ls)
{
    (void)x, (void)g, (void)xnorm, (void)gnorm, (void)step, (void)n, (void)ls;
    fit_run *fr = inst;
    fr->iters = k;
    if (fr->d->on_iter)
        fr->d->on_iter(fr->d->ud, k, fx);
    /* libLBFGS's own test (past, delta) divides by L and so stops at once
     * when L is negative, as a log density often is */
    double *old = &fr->past[k % STOP_PAST];
    int stop = k > STOP_PAST && *old - fx < STOP_DELTA * fmax(fabs(fx), 1.0);
    *old = fx;
    return stop;
}

/* libLBFGS's codes that leave a usable point (the best one found). */
static int lbfgs_usable(int st)
{
    return st == LBFGS_SUCCESS || st == LBFGS_STOP || st == 1 /* fit_progress */ || st == LBFGS_ALREADY_MINIMIZED ||
           st == LBFGSERR_MAXIMUMITERATION || st == LBFGSERR_ROUNDING_ERROR ||
           st == LBFGSERR_MINIMUMSTEP || st == LBFGSERR_MAXIMUMSTEP ||
           st == LBFGSERR_MAXIMUMLINESEARCH || st == LBFGSERR_WIDTHTOOSMALL ||
           st == LBFGSERR_INCREASEGRADIENT;
}

static lbfgs_parameter_t lbfgs_params(int iterations)
{
    lbfgs_parameter_t p;
    lbfgs_parameter_init(&p);
    p.m = 10;
    p.max_iterations = iterations;
    p.epsilon = 1e-6;
    p.linesearch = LBFGS_LINESEARCH_BACKTRACKING_WOLFE;
    p.max_linesearch = 40;
    return p;
}

/* ---- the start: centring, PCA latent points, hyper-parameters -------------- */

static int center(gplvm_model *md, const double *X, int ldx, int scale)
{
    int n = md->n, D = md->dim;
    for (int j = 0; j < D; j++) {
        const double *c = X + (size_t)j * ldx;
        double s = 0.0, v = 0.0;
        for (int i = 0; i < n; i++)
            s += c[i];
        md->mean[j] = s / n;
        for (int i = 0; i < n; i++)
            v += (c[i] - md->mean[j]) * (c[i] - md->mean[j]);
        double sd = sqrt(v / n);
        md->scale[j] = scale && sd > 1e-12 ? sd : 1.0;
        for (int i = 0; i < n; i++)
            md->Yc[i + (size_t)j * n] = (c[i] - md->mean[j]) / md->scale[j];
    }
    return 0;
}

/* theta's start: PCA latent points (unit variance each), inducing inputs at
 * evenly spaced latent points, s_f^2 = mean feature variance, w = 1 (10 / q
 * above q = 10: the typical squared distance of two unit-variance latent
 * points is 2q, and at w = 1 and q = 20 every kernel value started near
 * exp(-20), from which the fit fell to the prior mean), 1/beta =
 * the mean variance PCA at q leaves. (PCA keeps min(q, n, dim) = q
 * components, so every latent coordinate has its scores.) */
static int init_theta(const gplvm_model *md, int m, double *theta, mr_err *err)
{
    int n = md->n, D = md->dim, q = md->q, ret;
    pca_model *pca = NULL;
    double *Rc = malloc(sizeof *Rc * (size_t)n * D);
    if (!Rc)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "gplvm: out of memory");
    if ((ret = pca_fit(md->Yc, n, n, D, q, 0.0, 0, &pca, err)) < 0 ||
        (ret = pca_project(pca, md->Yc, n, n, theta, n, err)) < 0 ||
        (ret = pca_reconstruct(pca, q, theta, n, n, Rc, n, err)) < 0)
        goto fail;
    double tot = 0.0, res = 0.0;
    for (size_t i = 0; i < (size_t)n * D; i++) {
        tot += md->Yc[i] * md->Yc[i];
        res += (md->Yc[i] - Rc[i]) * (md->Yc[i] - Rc[i]);
    }
    for (int c = 0; c < q; c++) {
        double *x = theta + (size_t)c * n, v = 0.0;
        for (int i = 0; i < n; i++)
            v += x[i] * x[i];
        double sd = sqrt(v / n);
        for (int i = 0; i < n && sd > 0; i++)
            x[i] /= sd;
    }
    double *Z = theta + (size_t)n * q, *hp = Z + (size_t)m * q;
    for (int c = 0; c < q; c++)
        for (int j = 0; j < m; j++)
            Z[j + (size_t)c * m] = theta[(size_t)j * n / m + (size_t)c * n];
    double sf2 = tot / ((double)n * D), noise = res / ((double)n * D);
    if (noise < 1e-4 * sf2)
        noise = 1e-4 * sf2;
    hp[0] = log(sf2 > 0 ? sf2 : 1.0);
    for (int c = 0; c < q; c++)
        hp[1 + c] = q > 10 ? log(10.0 / q) : 0.0;
    hp[q + 1] = -log(noise > 0 ? noise : 1.0);
fail:
    pca_destroy(pca);
    free(Rc);
    return ret;
}

/* ---- the predictive quantities of the fitted model ------------------------- */

/* Exact: alpha = K^-1 Y, Q = K^-1 over the training latent points. */
static int predictive_exact(gplvm_model *md, mr_err *err)
{
    int n = md->n, D = md->dim;
    gplvm_rbf(md->Xl, n, n, md->Xl, n, n, md->q, md->sf2, md->w, md->Q, n);
    for (int i = 0; i < n; i++)
        md->Q[i + (size_t)i * n] += 1.0 / md->beta;
    int ret = la_spd_inverse(n, md->Q, n, NULL, err);
    if (ret == 0)
        la_symm_upper(n, D, 1.0, md->Q, n, md->Yc, n, 0.0, md->alpha, n);
    return ret;
}

/* DTC: Sigma = K_mm + beta K_mn K_nm; alpha = beta Sigma^-1 K_mn Y,
 * Q = K_mm^-1 - Sigma^-1. */
static int predictive_sparse(gplvm_model *md, mr_err *err)
{
    int n = md->n, m = md->np, D = md->dim, q = md->q, ret = 0;
    size_t mm = (size_t)m * m;
    double *Knm = malloc(sizeof *Knm * (size_t)n * m), *S = malloc(sizeof *S * mm),
           *C = malloc(sizeof *C * (size_t)m * D);
    if (!Knm || !S || !C) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "gplvm: out of memory");
        goto fail;
    }
    gplvm_rbf(md->Zp, m, m, md->Zp, m, m, q, md->sf2, md->w, md->Q, m);
    for (int i = 0; i < m; i++)
        md->Q[i + (size_t)i * m] += GPLVM_JITTER * md->sf2;
    gplvm_rbf(md->Xl, n, n, md->Zp, m, m, q, md->sf2, md->w, Knm, n);
    memcpy(S, md->Q, mm * sizeof *S);
    la_syrk_upper('T', m, n, md->beta, Knm, n, 1.0, S, m);
    la_gemm('T', 'N', m, D, n, 1.0, Knm, n, md->Yc, n, 0.0, C, m);
    if ((ret = la_spd_inverse(m, md->Q, m, NULL, err)) < 0 ||
        (ret = la_spd_inverse(m, S, m, NULL, err)) < 0)
        goto fail;
    la_gemm('N', 'N', m, D, m, md->beta, S, m, C, m, 0.0, md->alpha, m);
    for (size_t i = 0; i < mm; i++)
        md->Q[i] -= S[i];
fail:
    free(Knm);
    free(S);
    free(C);
    return ret;
}

/* ---- fit ---------------------------------------------------------------- */

static int alloc_model(gplvm_model *md, int m, mr_err *err)
{
    size_t n = (size_t)md->n, D = (size_t)md->dim, q = (size_t)md->q, np = (size_t)md->np;
    if (!(md->mean = malloc(D * sizeof(double))) || !(md->scale = malloc(D * sizeof(double))) ||
        !(md->Yc = malloc(n * D * sizeof(double))) || !(md->Xl = malloc(n * q * sizeof(double))) ||
        !(md->alpha = malloc(np * D * sizeof(double))) ||
        !(md->Q = malloc(np * np * sizeof(double))) || !(md->w = malloc(q * sizeof(double))) ||
        (m && !(md->Zp = malloc(np * q * sizeof(double)))))
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "gplvm: out of memory for the model");
    return 0;
}

/* Runs L-BFGS from theta (in place) and keeps the result in md. */
static int optimise(gplvm_model *md, const gplvm_desc *d, int m, double *theta, mr_err *err)
{
    int n = md->n, q = md->q, ret;
    fit_run fr = { .d = d };
    if ((ret = gplvm_obj_new(md->Yc, n, n, md->dim, q, m, &fr.obj, err)) < 0)
        return ret;
    int np = gplvm_obj_nparams(fr.obj);
    double *g = malloc(sizeof *g * (size_t)np), f0;
    if (!g) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "gplvm: out of memory");
        goto fail;
    }
    if ((ret = gplvm_obj_eval(fr.obj, theta, &f0, g, err)) < 0)
        goto fail;
    lbfgs_parameter_t p = lbfgs_params(d->iterations > 0 ? d->iterations : GPLVM_DEFAULT_ITERATIONS);
    lbfgsfloatval_t fx = f0;
    int st = lbfgs(np, theta, &fx, fit_eval, fit_progress, &fr, &p);
    if (!lbfgs_usable(st) || !isfinite(fx)) {
        ret = mr_err_set(err, st == LBFGSERR_OUTOFMEMORY ? MR_ENOMEM : MR_ENUMERIC, NULL, 0,
                         "gplvm: L-BFGS failed (status %d)", st);
        goto fail;
    }
    md->st = (gplvm_stats){ .objective = fx, .objective0 = f0, .iterations = fr.iters,
                            .evaluations = fr.evals, .status = st, .inducing = m };
fail:
    free(g);
    gplvm_obj_free(fr.obj);
    return ret;
}

int gplvm_fit(const gplvm_desc *d, const double *X, int ldx, int n, int dim, gplvm_model **out,
              mr_err *err)
{
    double t0 = mr_now_s();
    if (out)
        *out = NULL;
    if (!d || !X || !out || n < 2 || dim < 1 || ldx < n || d->q < 1 || d->q > dim ||
        d->q >= n || d->inducing < 0 || d->iterations < 0)
        return mr_err_set(err, MR_EARG, NULL, 0,
                          "gplvm_fit: bad arguments (n %d, dim %d, q %d, inducing %d)", n, dim,
                          d ? d->q : 0, d ? d->inducing : 0);
    int m = d->inducing >= n ? 0 : d->inducing, q = d->q, ret;
    gplvm_model *md = calloc(1, sizeof *md);
    double *theta = NULL;
    if (!md)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "gplvm: out of memory");
    md->n = n;
    md->dim = dim;
    md->q = q;
    md->np = m ? m : n;
    md->project_variance = d->project_variance;
    size_t ntheta = (size_t)(n + m) * q + q + 2;
    if ((ret = alloc_model(md, m, err)) < 0)
        goto fail;
    if (!(theta = malloc(sizeof *theta * ntheta))) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "gplvm: out of memory");
        goto fail;
    }
    center(md, X, ldx, d->scale);
    if ((ret = init_theta(md, m, theta, err)) < 0 || (ret = optimise(md, d, m, theta, err)) < 0)
        goto fail;
    const double *hp = theta + (size_t)(n + m) * q;
    memcpy(md->Xl, theta, sizeof *md->Xl * (size_t)n * q);
    if (m)
        memcpy(md->Zp, theta + (size_t)n * q, sizeof *md->Zp * (size_t)m * q);
    md->sf2 = exp(hp[0]);
    for (int c = 0; c < q; c++)
        md->w[c] = exp(hp[1 + c]);
    md->beta = exp(hp[q + 1]);
    if ((ret = m ? predictive_sparse(md, err) : predictive_exact(md, err)) < 0)
        goto fail;
    md->st.sf2 = md->sf2;
    md->st.noise_var = 1.0 / md->beta;
    md->st.fit_s = mr_now_s() - t0;
    free(theta);
    *out = md;
    return 0;
fail:
    free(theta);
    gplvm_destroy(md);
    return ret;
}

int gplvm_rank(const gplvm_model *m)
{
    return m ? m->q : 0;
}

int gplvm_dim(const gplvm_model *m)
{
    return m ? m->dim : 0;
}

void gplvm_get_stats(const gplvm_model *m, gplvm_stats *st)
{
    if (st)
        *st = m ? m->st : (gplvm_stats){0};
}

int gplvm_latent(const gplvm_model *m, double *Y, int ldy, mr_err *err)
{
    if (!m || !Y || ldy < m->n)
        return mr_err_set(err, MR_EARG, NULL, 0, "gplvm_latent: bad arguments");
    for (int c = 0; c < m->q; c++)
        memcpy(Y + (size_t)c * ldy, m->Xl + (size_t)c * m->n, sizeof *Y * (size_t)m->n);
    return 0;
}

void gplvm_destroy(gplvm_model *m)
{
    if (!m)
        return;
    double *p[] = { m->mean, m->scale, m->Yc, m->Xl, m->Zp, m->alpha, m->Q, m->w };
    for (size_t i = 0; i < sizeof p / sizeof p[0]; i++)
        free(p[i]);
    free(m);
}

/* The points the prediction is taken against. */
static const double *pred_points(const gplvm_model *m)
{
    return m->Zp ? m->Zp : m->Xl;
}

/* ---- out of sample ----------------------------------------------------- */

typedef struct proj_run {
    const gplvm_model *m;
    const double *y;  /* dim: the pose, centred and scaled */
    double *k, *Qk, *mu, *r, *ar, *gk; /* np, np, dim, dim, np, np */
} proj_run;

/* -log of the predictive density of the pose at x (with the variance s(x),
 * or the noise 1/beta alone), plus the prior, and its gradient. */
static lbfgsfloatval_t proj_eval(void *inst, const lbfgsfloatval_t *x, lbfgsfloatval_t *g,
                                 const int q, const lbfgsfloatval_t step)
{
    (void)step;
    proj_run *pr = inst;
    const gplvm_model *m = pr->m;
    int np = m->np, D = m->dim;
    const double *Zp = pred_points(m);
    gplvm_rbf(x, 1, 1, Zp, np, np, q, m->sf2, m->w, pr->k, 1);
    la_gemm('T', 'N', D, 1, np, 1.0, m->alpha, np, pr->k, np, 0.0, pr->mu, D);
    la_gemm('N', 'N', np, 1, np, 1.0, m->Q, np, pr->k, np, 0.0, pr->Qk, np);
    double kQk = 0.0, E = 0.0, xx = 0.0;
    for (int j = 0; j < np; j++)
        kQk += pr->k[j] * pr->Qk[j];
    double v = m->sf2 - kQk, dsdk = -2.0;
    if (v < 0 || !m->project_variance) { /* s = 1/beta: the noise alone */
        v = 0;
        dsdk = 0;
    }
    double s = v + 1.0 / m->beta;
    for (int i = 0; i < D; i++) {
        pr->r[i] = pr->y[i] - pr->mu[i];
        E += pr->r[i] * pr->r[i];
    }
    for (int c = 0; c < q; c++)
        xx += x[c] * x[c];
    la_gemm('N', 'N', np, 1, D, 1.0, m->alpha, np, pr->r, D, 0.0, pr->ar, np);
    double dfds = 0.5 * D / s - 0.5 * E / (s * s);
    for (int j = 0; j < np; j++)
        pr->gk[j] = (-pr->ar[j] / s + dfds * dsdk * pr->Qk[j]) * pr->k[j];
    for (int c = 0; c < q; c++) {
        double acc = 0.0;
        for (int j = 0; j < np; j++)
            acc += pr->gk[j] * (x[c] - Zp[j + (size_t)c * np]);
        g[c] = -m->w[c] * acc + x[c];
    }
    return 0.5 * D * log(s) + 0.5 * E / s + 0.5 * xx;
}

/* The index of the training pose nearest to y (centred and scaled). */
static int nearest(const gplvm_model *m, const double *y)
{
    int best = 0;
    double bd = INFINITY;
    for (int i = 0; i < m->n; i++) {
        double s = 0.0;
        for (int j = 0; j < m->dim && s < bd; j++) {
            double t = m->Yc[i + (size_t)j * m->n] - y[j];
            s += t * t;
        }
        if (s < bd) {
            bd = s;
            best = i;
        }
    }
    return best;
}

int gplvm_project(const gplvm_model *m, const double *X, int ldx, int n, double *Y, int ldy,
                  mr_err *err)
{
    if (!m || !X || !Y || n < 0 || ldx < n || ldy < n)
        return mr_err_set(err, MR_EARG, NULL, 0, "gplvm_project: bad arguments (n %d)", n);
    int np = m->np, D = m->dim, q = m->q, ret = 0;
    double *buf = malloc(sizeof *buf * ((size_t)4 * np + 3 * (size_t)D + (size_t)q));
    if (!buf)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "gplvm_project: out of memory");
    double *y = buf, *x = y + D;
    proj_run pr = { .m = m, .y = y, .k = x + q };
    pr.Qk = pr.k + np;
    pr.ar = pr.Qk + np;
    pr.gk = pr.ar + np;
    pr.mu = pr.gk + np;
    pr.r = pr.mu + D;
    lbfgs_parameter_t p = lbfgs_params(GPLVM_PROJECT_ITERATIONS);
    for (int t = 0; t < n; t++) {
        for (int j = 0; j < D; j++)
            y[j] = (X[t + (size_t)j * ldx] - m->mean[j]) / m->scale[j];
        int i0 = nearest(m, y);
        for (int c = 0; c < q; c++)
            x[c] = m->Xl[i0 + (size_t)c * m->n];
        lbfgsfloatval_t fx;
        int st = lbfgs(q, x, &fx, proj_eval, NULL, &pr, &p);
        if (!lbfgs_usable(st) || !isfinite(fx)) {
            ret = mr_err_set(err, st == LBFGSERR_OUTOFMEMORY ? MR_ENOMEM : MR_ENUMERIC, NULL, 0,
                             "gplvm_project: L-BFGS failed on pose %d (status %d)", t, st);
            break;
        }
        for (int c = 0; c < q; c++)
            Y[t + (size_t)c * ldy] = x[c];
    }
    free(buf);
    return ret;
}

int gplvm_reconstruct(const gplvm_model *m, int rr, const double *Y, int ldy, int n,
                      double *Xhat, int ldxh, mr_err *err)
{
    if (!m || !Y || !Xhat || n < 0 || rr < 1 || rr > m->q || ldy < n || ldxh < n)
        return mr_err_set(err, MR_EARG, NULL, 0,
                          "gplvm_reconstruct: bad arguments (rr %d of %d, n %d)", rr,
                          m ? m->q : 0, n);
    if (n == 0)
        return 0;
    int np = m->np, D = m->dim, q = m->q;
    double *Yq = calloc((size_t)n * q, sizeof *Yq), *K = malloc(sizeof *K * (size_t)n * np);
    if (!Yq || !K) {
        free(Yq);
        free(K);
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "gplvm_reconstruct: out of memory");
    }
    for (int c = 0; c < rr; c++)
        memcpy(Yq + (size_t)c * n, Y + (size_t)c * ldy, sizeof *Yq * (size_t)n);
    gplvm_rbf(Yq, n, n, pred_points(m), np, np, q, m->sf2, m->w, K, n);
    la_gemm('N', 'N', n, D, np, 1.0, K, n, m->alpha, np, 0.0, Xhat, ldxh);
    for (int j = 0; j < D; j++)
        for (int i = 0; i < n; i++)
            Xhat[i + (size_t)j * ldxh] = Xhat[i + (size_t)j * ldxh] * m->scale[j] + m->mean[j];
    free(Yq);
    free(K);
    return 0;
}
