/* The GP-LVM (analysis/gplvm.h):
 * - the analytic gradient of the objective against central finite
 *   differences, to 1e-5 relative, for every latent point, inducing input
 *   and hyper-parameter, exact and sparse, on real poses;
 * - sparse with m = n inducing inputs at the latent points equals the exact
 *   likelihood (the DTC bound is tight there), up to the jitter;
 * - the fit's objective never rises between accepted L-BFGS steps;
 * - a 1-D curve embedded in 10-D: q = 1 recovers it, reconstruction error far
 *   below PCA's at q = 1;
 * - a real walk (subject 07) fitted, a held-out walk projected and
 *   reconstructed: below the mean pose's error and below PCA's at q = 2;
 * - a training pose projects near its own latent point; two threads
 *   projecting through one model at once get the serial result;
 * - bad arguments: MR_EARG.
 * Runs from the repository root. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/gplvm.h"
#include "analysis/pca.h"
#include "analysis/reducer.h"
#include "tests/analysis/helpers.h"

/* Appends the frame's values cur[0..nv) as row n of rows (d values). */
static void keep_row(double **rows, int *n, int *cap, int d, const double *cur, int nv)
{
    assert_int_equal(nv, d);
    if (*n == *cap) {
        *cap = *cap ? 2 * *cap : 256;
        assert_non_null(*rows = realloc(*rows, sizeof **rows * (size_t)*cap * d));
    }
    memcpy(*rows + (size_t)(*n)++ * d, cur, sizeof *cur * (size_t)d);
}

/* The DOF values of data/cmu/subjects/07/<name>.amc, every `stride`-th
 * frame, without the root's translation (its first three values): an n x d
 * column-major matrix (caller frees). A line that is one integer starts a
 * frame; any other line after the first frame is a bone and its values. */
static double *walk(const char *name, int stride, int *n_out, int *d_out)
{
    char path[256];
    snprintf(path, sizeof path, "data/cmu/subjects/07/%s.amc", name);
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    int cap = 0, n = 0, d = 0, nv = 0, frame = 0;
    double *rows = NULL, cur[128];
    char *line = NULL;
    size_t lcap = 0;
    while (getline(&line, &lcap, f) > 0) {
        char *e;
        long fr = strtol(line, &e, 10);
        while (*e == ' ' || *e == '\r' || *e == '\n')
            e++;
        if (e != line && *e == '\0') { /* a frame number */
            if (frame > 0 && (frame - 1) % stride == 0)
                keep_row(&rows, &n, &cap, d ? d : (d = nv), cur, nv);
            frame = (int)fr;
            nv = 0;
            continue;
        }
        if (frame == 0)
            continue;
        char *s = strchr(line, ' ');
        int root = !strncmp(line, "root ", 5);
        for (int j = 0; s; j++) {
            double v = strtod(s, &e);
            if (e == s)
                break;
            s = e;
            if (root && j < 3)
                continue;
            assert_true(nv < 128);
            cur[nv++] = v;
        }
    }
    if (frame > 0 && (frame - 1) % stride == 0)
        keep_row(&rows, &n, &cap, d ? d : (d = nv), cur, nv);
    free(line);
    fclose(f);
    double *X = malloc(sizeof *X * (size_t)n * d);
    assert_non_null(X);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < d; j++)
            X[i + (size_t)j * n] = rows[(size_t)i * d + j];
    free(rows);
    *n_out = n;
    *d_out = d;
    return X;
}

/* X with the column means subtracted, in place. */
static void center_cols(double *X, int n, int d)
{
    for (int j = 0; j < d; j++) {
        double s = 0.0;
        for (int i = 0; i < n; i++)
            s += X[i + (size_t)j * n];
        for (int i = 0; i < n; i++)
            X[i + (size_t)j * n] -= s / n;
    }
}

/* A start point: latent points from a seeded normal draw, Z at a few of them,
 * hyper-parameters of the data's size. */
static double *start_theta(const gplvm_obj *o, int n, int q, int m, double sf2, double noise)
{
    int np = gplvm_obj_nparams(o);
    double *th = malloc(sizeof *th * (size_t)np);
    assert_non_null(th);
    randn_fill(th, (size_t)n * q, 7);
    for (int c = 0; c < q; c++)
        for (int j = 0; j < m; j++)
            th[(size_t)n * q + j + (size_t)c * m] = th[(size_t)(j * n / m) + (size_t)c * n] + 0.1;
    double *hp = th + (size_t)(n + m) * q;
    hp[0] = log(sf2);
    for (int c = 0; c < q; c++)
        hp[1 + c] = log(0.5 + 0.3 * c);
    hp[q + 1] = -log(noise);
    return th;
}

/* Every component of the gradient at theta against central differences:
 * |g - fd| <= 1e-5 max(|g|, |fd|), with an absolute floor for components
 * that are ~0 (1e-7 of the gradient's largest). */
static void check_gradient(gplvm_obj *o, double *th)
{
    int np = gplvm_obj_nparams(o);
    double *g = malloc(sizeof *g * (size_t)np), *g2 = malloc(sizeof *g2 * (size_t)np), f, fp, fm;
    assert_non_null(g);
    assert_non_null(g2);
    mr_err err = {0};
    assert_int_equal(gplvm_obj_eval(o, th, &f, g, &err), 0);
    double gmax = 0.0;
    for (int i = 0; i < np; i++)
        gmax = fmax(gmax, fabs(g[i]));
    double worst = 0.0;
    for (int i = 0; i < np; i++) {
        double t = th[i], h = 1e-5 * fmax(1.0, fabs(t));
        th[i] = t + h;
        assert_int_equal(gplvm_obj_eval(o, th, &fp, g2, &err), 0);
        th[i] = t - h;
        assert_int_equal(gplvm_obj_eval(o, th, &fm, g2, &err), 0);
        th[i] = t;
        double fd = (fp - fm) / (2 * h), den = fmax(fmax(fabs(g[i]), fabs(fd)), 1e-7 * gmax);
        double rel = fabs(g[i] - fd) / den;
        if (rel > worst)
            worst = rel;
        if (rel > 1e-5)
            fail_msg("parameter %d of %d: analytic %.10g, finite difference %.10g (rel %.2g)", i,
                     np, g[i], fd, rel);
    }
    print_message("gradient: %d parameters, worst relative error %.2g\n", np, worst);
    free(g);
    free(g2);
}

/* 30 poses of 07_01 (every 10th frame), 12 features (the root's rotation
 * and the next nine), in tens of degrees, centred. */
static double *small_poses(int *n, int *d)
{
    int nfull, dd;
    double *X = walk("07_01", 10, &nfull, &dd);
    *n = nfull > 30 ? 30 : nfull;
    *d = 12;
    double *Y = malloc(sizeof *Y * (size_t)*n * *d);
    assert_non_null(Y);
    for (int j = 0; j < *d; j++)
        for (int i = 0; i < *n; i++)
            Y[i + (size_t)j * *n] = X[i + (size_t)j * nfull] / 10.0;
    free(X);
    center_cols(Y, *n, *d);
    return Y;
}

static void grad_case(int q, int m)
{
    int n, d;
    double *Y = small_poses(&n, &d);
    gplvm_obj *o = NULL;
    mr_err err = {0};
    assert_int_equal(gplvm_obj_new(Y, n, n, d, q, m, &o, &err), 0);
    assert_int_equal(gplvm_obj_nparams(o), (n + m) * q + q + 2);
    double *th = start_theta(o, n, q, m, 1.0, 0.1);
    check_gradient(o, th);
    free(th);
    gplvm_obj_free(o);
    free(Y);
}

static void test_gradient_exact(void **state)
{
    (void)state;
    grad_case(2, 0);
    grad_case(3, 0);
}

static void test_gradient_sparse(void **state)
{
    (void)state;
    grad_case(2, 8);
    grad_case(3, 12);
}

/* m = n inducing inputs placed at the latent points: Q_nn = K_nn, the trace
 * term vanishes, the bound is the exact likelihood (to the jitter's order),
 * and so is its gradient: by the hyper-parameters, and by the latent points
 * plus that by Z (moving both together is moving the exact model's points). */
static void test_sparse_equals_exact(void **state)
{
    (void)state;
    int n, d, q = 2;
    double *Y = small_poses(&n, &d);
    gplvm_obj *ex = NULL, *sp = NULL;
    mr_err err = {0};
    assert_int_equal(gplvm_obj_new(Y, n, n, d, q, 0, &ex, &err), 0);
    assert_int_equal(gplvm_obj_new(Y, n, n, d, q, n, &sp, &err), 0);
    gplvm_obj_set_jitter(sp, 1e-9);
    double *te = start_theta(ex, n, q, 0, 1.0, 0.1), *ts = start_theta(sp, n, q, n, 1.0, 0.1);
    size_t nq = (size_t)n * q;
    memcpy(ts + nq, te, nq * sizeof *ts); /* Z = X */
    for (int c = 0; c < q; c++) /* short length-scales: K_nn well conditioned */
        te[nq + 1 + c] = log(4.0);
    memcpy(ts + 2 * nq, te + nq, (size_t)(q + 2) * sizeof *ts);
    double *ge = malloc(sizeof *ge * (size_t)gplvm_obj_nparams(ex));
    double *gs = malloc(sizeof *gs * (size_t)gplvm_obj_nparams(sp)), fe, fs;
    assert_non_null(ge);
    assert_non_null(gs);
    assert_int_equal(gplvm_obj_eval(ex, te, &fe, ge, &err), 0);
    assert_int_equal(gplvm_obj_eval(sp, ts, &fs, gs, &err), 0);
    print_message("exact %.10g, sparse with Z = X %.10g\n", fe, fs);
    assert_true(fabs(fe - fs) <= 1e-6 * fabs(fe));
    double gmax = 0.0;
    for (size_t i = 0; i < nq + q + 2; i++)
        gmax = fmax(gmax, fabs(ge[i]));
    double dx = 0.0, dz = 0.0;
    for (size_t i = 0; i < nq; i++) {
        dx = fmax(dx, fabs(ge[i] - gs[i]));
        dz = fmax(dz, fabs(gs[nq + i]));
    }
    print_message("gradient %.3g: latent points differ by %.3g, Z's is %.3g\n", gmax, dx, dz);
    for (size_t i = 0; i < nq; i++)
        assert_true(fabs(ge[i] - (gs[i] + gs[nq + i])) <= 1e-4 * gmax);
    for (int i = 0; i < q + 2; i++)
        assert_true(fabs(ge[nq + i] - gs[2 * nq + i]) <= 1e-4 * gmax);
    free(te);
    free(ts);
    free(ge);
    free(gs);
    gplvm_obj_free(ex);
    gplvm_obj_free(sp);
    free(Y);
}

typedef struct trace {
    int k, calls, rises;
    double last;
} trace;

static void on_iter(void *ud, int k, double f)
{
    trace *t = ud;
    if (t->calls > 0 && f > t->last)
        t->rises++;
    assert_int_equal(k, t->k + 1);
    t->k = k;
    t->calls++;
    t->last = f;
}

/* RMS of A - B (n x d, both ld n). */
static double rms_diff(const double *A, const double *B, int n, int d)
{
    double s = 0.0;
    for (size_t i = 0; i < (size_t)n * d; i++)
        s += (A[i] - B[i]) * (A[i] - B[i]);
    return sqrt(s / ((double)n * d));
}

/* Reconstruction RMS of the poses X (n x d) through PCA at r. */
static double pca_rms(const double *Xtr, int ntr, const double *X, int n, int d, int r)
{
    pca_model *p = NULL;
    mr_err err = {0};
    double *Y = malloc(sizeof *Y * (size_t)n * r), *Xh = malloc(sizeof *Xh * (size_t)n * d);
    assert_non_null(Y);
    assert_non_null(Xh);
    assert_int_equal(pca_fit(Xtr, ntr, ntr, d, r, 0.0, 0, &p, &err), 0);
    assert_int_equal(pca_project(p, X, n, n, Y, n, &err), 0);
    assert_int_equal(pca_reconstruct(p, r, Y, n, n, Xh, n, &err), 0);
    double e = rms_diff(X, Xh, n, d);
    pca_destroy(p);
    free(Y);
    free(Xh);
    return e;
}

/* Reconstruction RMS of X (n x d) through the fitted model: projected, then
 * reconstructed at rr; the projections into Yout when non-NULL. */
static double gplvm_rms(const gplvm_model *m, const double *X, int n, int d, int rr,
                        double *Yout)
{
    int q = gplvm_rank(m);
    mr_err err = {0};
    double *Y = malloc(sizeof *Y * (size_t)n * q), *Xh = malloc(sizeof *Xh * (size_t)n * d);
    assert_non_null(Y);
    assert_non_null(Xh);
    assert_int_equal(gplvm_project(m, X, n, n, Y, n, &err), 0);
    assert_int_equal(gplvm_reconstruct(m, rr, Y, n, n, Xh, n, &err), 0);
    double e = rms_diff(X, Xh, n, d);
    if (Yout)
        memcpy(Yout, Y, sizeof *Y * (size_t)n * q);
    free(Y);
    free(Xh);
    return e;
}

/* Every accepted step of the fit lowers the objective (libLBFGS calls the
 * progress callback once per accepted step), exact and sparse. */
static void test_fit_monotone(void **state)
{
    (void)state;
    int n, d;
    double *X = walk("07_02", 8, &n, &d);
    for (int m = 0; m <= 20; m += 20) {
        trace t = {0};
        gplvm_model *md = NULL;
        mr_err err = {0};
        gplvm_desc gd = { .q = 2, .inducing = m, .iterations = 60, .on_iter = on_iter, .ud = &t };
        assert_int_equal(gplvm_fit(&gd, X, n, n, d, &md, &err), 0);
        gplvm_stats st;
        gplvm_get_stats(md, &st);
        print_message("m %d: %d poses, %d iterations (%d evaluations), L %.6g -> %.6g, status %d\n",
                      m, n, st.iterations, st.evaluations, st.objective0, st.objective, st.status);
        assert_true(t.calls >= 10);
        assert_int_equal(t.calls, st.iterations);
        assert_int_equal(t.rises, 0);
        assert_true(st.objective < st.objective0);
        assert_true(fabs(t.last - st.objective) <= 1e-12 * fabs(st.objective));
        assert_int_equal(st.inducing, m);
        gplvm_destroy(md);
    }
    free(X);
}

/* 120 points on an open curve in 10-D, an arc and its harmonics,
 * y_{2h-2}(t) = 0.45^(h-1) sin(h th), y_{2h-1} = 0.45^(h-1) cos(h th),
 * th = 1.3 t, t in [-1, 1], h = 1..5, with noise 0.01: q = 1 recovers t (the
 * latent coordinate is monotone in t: Spearman's rank correlation |rho| >
 * 0.99) and reconstructs the points with an error far below PCA's at q = 1. */
static void test_curve(void **state)
{
    (void)state;
    int n = 120, d = 10;
    double *X = malloc(sizeof *X * (size_t)n * d), *noise = randn_points(n, d, 11);
    assert_non_null(X);
    assert_non_null(noise);
    for (int i = 0; i < n; i++) {
        double t = -1.0 + 2.0 * i / (n - 1);
        for (int j = 0; j < d; j++) {
            int h = j / 2 + 1;
            double a = pow(0.45, h - 1), th = 1.3 * t * h;
            X[i + (size_t)j * n] = a * (j % 2 ? cos(th) : sin(th)) + 0.01 * noise[i + (size_t)j * n];
        }
    }
    for (int m = 0; m <= 30; m += 30) {
        gplvm_model *md = NULL;
        mr_err err = {0};
        assert_int_equal(gplvm_fit(&(gplvm_desc){ .q = 1, .inducing = m }, X, n, n, d, &md, &err), 0);
        double *Y = malloc(sizeof *Y * (size_t)n);
        assert_non_null(Y);
        double eg = gplvm_rms(md, X, n, d, 1, NULL), ep = pca_rms(X, n, X, n, d, 1);
        assert_int_equal(gplvm_latent(md, Y, n, &err), 0);
        /* ranks of the latent points against i (t's ranks) */
        double num = 0.0;
        for (int i = 0; i < n; i++) {
            int r = 0;
            for (int k = 0; k < n; k++)
                r += Y[k] < Y[i];
            num += (double)(r - i) * (r - i);
        }
        double rho = 1.0 - 6.0 * num / ((double)n * ((double)n * n - 1));
        print_message("m %d: rms %.4f (PCA q = 1: %.4f), Spearman %.5f\n", m, eg, ep, rho);
        assert_true(fabs(rho) > 0.99);
        assert_true(eg < 0.2 * ep);
        free(Y);
        gplvm_destroy(md);
    }
    free(X);
    free(noise);
}

/* Walks 07_02 .. 07_06 at 30 fps (every 4th frame of 120) train, 07_01 is
 * held out. */
static double *train_walks(int *n, int *d)
{
    const char *names[] = { "07_02", "07_03", "07_04", "07_05", "07_06" };
    double *parts[5];
    int ns[5], tot = 0;
    for (int k = 0; k < 5; k++) {
        parts[k] = walk(names[k], 4, &ns[k], d);
        tot += ns[k];
    }
    double *X = malloc(sizeof *X * (size_t)tot * *d);
    assert_non_null(X);
    for (int k = 0, o = 0; k < 5; o += ns[k], k++) {
        for (int j = 0; j < *d; j++)
            memcpy(X + o + (size_t)j * tot, parts[k] + (size_t)j * ns[k], sizeof *X * ns[k]);
        free(parts[k]);
    }
    *n = tot;
    return X;
}

/* The mean pose's RMS on X (n x d): how far the poses are from the training
 * mean Xtr's. */
static double mean_rms(const double *Xtr, int ntr, const double *X, int n, int d)
{
    double s = 0.0;
    for (int j = 0; j < d; j++) {
        double mu = 0.0;
        for (int i = 0; i < ntr; i++)
            mu += Xtr[i + (size_t)j * ntr] / ntr;
        for (int i = 0; i < n; i++)
            s += (X[i + (size_t)j * n] - mu) * (X[i + (size_t)j * n] - mu);
    }
    return sqrt(s / ((double)n * d));
}

/* A held-out walk through a q = 2 GP-LVM fitted on five others (sparse, 50
 * inducing inputs, 100 iterations: the ~430 training poses take well under a
 * second). Its angle RMS must beat PCA's at q = 2 by 20 %: the walk cycle is
 * a closed loop whose two PCA coordinates leave the limbs' bends out, while
 * the GP's mean follows the loop (on these walks the error is ~60 % of
 * PCA's); and it must be under half the mean pose's. */
static void test_walk(void **state)
{
    (void)state;
    int n, d, nt, dt;
    double *X = train_walks(&n, &d), *T = walk("07_01", 4, &nt, &dt);
    assert_int_equal(d, dt);
    gplvm_model *md = NULL;
    mr_err err = {0};
    assert_int_equal(gplvm_fit(&(gplvm_desc){ .q = 2, .inducing = 50, .iterations = 100 }, X, n,
                               n, d, &md, &err), 0);
    double eg = gplvm_rms(md, T, nt, d, 2, NULL), ep = pca_rms(X, n, T, nt, d, 2),
           em = mean_rms(X, n, T, nt, d);
    gplvm_stats st;
    gplvm_get_stats(md, &st);
    print_message("%d training poses, %d held out: GP-LVM %.3f deg (%d iterations, noise %.3g), "
                  "PCA %.3f, mean pose %.3f\n", n, nt, eg, st.iterations, st.noise_var, ep, em);
    assert_true(eg < 0.8 * ep);
    assert_true(eg < 0.5 * em);
    /* rr = 1 < q: the second coordinate taken as 0, a finite pose still */
    double *Y = malloc(sizeof *Y * (size_t)nt * 2), *Xh = malloc(sizeof *Xh * (size_t)nt * d);
    assert_non_null(Y);
    assert_non_null(Xh);
    assert_int_equal(gplvm_project(md, T, nt, nt, Y, nt, &err), 0);
    assert_int_equal(gplvm_reconstruct(md, 1, Y, nt, nt, Xh, nt, &err), 0);
    for (size_t i = 0; i < (size_t)nt * d; i++)
        assert_true(isfinite(Xh[i]));
    free(Y);
    free(Xh);
    gplvm_destroy(md);
    free(X);
    free(T);
}

/* A q = 20 GP-LVM on the same walks must not collapse to the mean pose.
 * With unit lengthscales and unit-variance PCA latent points the typical
 * squared latent distance is 2q, so at q = 20 every kernel value between
 * two poses started near exp(-20): the optimiser then drove the model to
 * the GP's prior mean (07_01 reconstructed as the mean training pose, 18.15
 * cm). gplvm.c starts the ARD weights at 10 / q above q = 10. The held-out
 * error must stay under half the mean pose's and not be worse than q = 10's
 * by more than 10 %. */
static void test_high_q(void **state)
{
    (void)state;
    int n, d, nt, dt;
    double *X = train_walks(&n, &d), *T = walk("07_01", 4, &nt, &dt);
    assert_int_equal(d, dt);
    double e[2];
    const int qs[2] = { 10, 20 };
    for (int k = 0; k < 2; k++) {
        gplvm_model *md = NULL;
        mr_err err = {0};
        assert_int_equal(gplvm_fit(&(gplvm_desc){ .q = qs[k], .inducing = 50, .iterations = 100 },
                                   X, n, n, d, &md, &err), 0);
        e[k] = gplvm_rms(md, T, nt, d, qs[k], NULL);
        gplvm_destroy(md);
    }
    double em = mean_rms(X, n, T, nt, d);
    print_message("held out 07_01: q = 10 %.3f deg, q = 20 %.3f, mean pose %.3f\n", e[0], e[1], em);
    assert_true(e[1] < 0.5 * em);
    assert_true(e[1] < 1.1 * e[0]);
    free(X);
    free(T);
}

/* A training pose projects near its own fitted latent point: the search
 * starts there (its nearest training pose is itself) and the predictive
 * density peaks close by. Exact and sparse, the sparse one also with the
 * predictive variance in the projection; within 5 % of the latent points'
 * spread for nine poses in ten. */
static void test_project_training(void **state)
{
    (void)state;
    int n, d;
    double *X = train_walks(&n, &d);
    for (int k = 0; k < 3; k++) {
        int m = k ? 60 : 0;
        gplvm_model *md = NULL;
        mr_err err = {0};
        assert_int_equal(gplvm_fit(&(gplvm_desc){ .q = 2, .inducing = m, .iterations = 60,
                                                  .project_variance = k == 2 },
                                   X, n, n, d, &md, &err), 0);
        double *L = malloc(sizeof *L * (size_t)n * 2), *Y = malloc(sizeof *Y * (size_t)n * 2);
        assert_non_null(L);
        assert_non_null(Y);
        assert_int_equal(gplvm_latent(md, L, n, &err), 0);
        assert_int_equal(gplvm_project(md, X, n, n, Y, n, &err), 0);
        double spread = 0.0;
        for (size_t i = 0; i < (size_t)n * 2; i++)
            spread += L[i] * L[i];
        spread = sqrt(spread / n);
        int near = 0;
        for (int i = 0; i < n; i++)
            near += hypot(Y[i] - L[i], Y[i + n] - L[i + n]) < 0.05 * spread;
        print_message("m %d%s: %d of %d training poses project within 5 %% of the spread %.3f\n",
                      m, k == 2 ? " (predictive variance)" : "", near, n, spread);
        assert_true(near >= 0.9 * n);
        free(L);
        free(Y);
        gplvm_destroy(md);
    }
    free(X);
}

typedef struct proj_job {
    const gplvm_model *md;
    const double *T;
    int nt, d;
    double *Y;
    int ret;
} proj_job;

static void *proj_thread(void *arg)
{
    proj_job *j = arg;
    mr_err err = {0};
    j->ret = gplvm_project(j->md, j->T, j->nt, j->nt, j->Y, j->nt, &err);
    return NULL;
}

/* One fitted model projected from two threads at once gives each the
 * serial result, bit for bit (no shared scratch). */
static void test_project_threads(void **state)
{
    (void)state;
    int n, d, nt, dt;
    double *X = train_walks(&n, &d), *T = walk("07_01", 4, &nt, &dt);
    gplvm_model *md = NULL;
    mr_err err = {0};
    assert_int_equal(gplvm_fit(&(gplvm_desc){ .q = 3, .inducing = 40, .iterations = 30 }, X, n,
                               n, d, &md, &err), 0);
    double *Ys = malloc(sizeof *Ys * (size_t)nt * 3);
    assert_non_null(Ys);
    assert_int_equal(gplvm_project(md, T, nt, nt, Ys, nt, &err), 0);
    proj_job j[2];
    pthread_t th[2];
    for (int k = 0; k < 2; k++) {
        j[k] = (proj_job){ .md = md, .T = T, .nt = nt, .d = d, .ret = -1 };
        assert_non_null(j[k].Y = malloc(sizeof *Ys * (size_t)nt * 3));
        assert_int_equal(pthread_create(&th[k], NULL, proj_thread, &j[k]), 0);
    }
    for (int k = 0; k < 2; k++) {
        assert_int_equal(pthread_join(th[k], NULL), 0);
        assert_int_equal(j[k].ret, 0);
        assert_memory_equal(j[k].Y, Ys, sizeof *Ys * (size_t)nt * 3);
        free(j[k].Y);
    }
    free(Ys);
    gplvm_destroy(md);
    free(X);
    free(T);
}

/* Poses with one component only (a line in 5-D): a q = 3 fit still works
 * (the PCA scores past the first are rounding noise, scaled to unit
 * variance like the rest) and reconstructs the line. */
static void test_fewer_components(void **state)
{
    (void)state;
    int n = 40, d = 5;
    double *X = malloc(sizeof *X * (size_t)n * d), *Y = malloc(sizeof *Y * (size_t)n * 3);
    double *Xh = malloc(sizeof *Xh * (size_t)n * d);
    assert_non_null(X);
    assert_non_null(Y);
    assert_non_null(Xh);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < d; j++)
            X[i + (size_t)j * n] = (j + 1) * (i - n / 2) / 10.0;
    gplvm_model *md = NULL;
    mr_err err = {0};
    assert_int_equal(gplvm_fit(&(gplvm_desc){ .q = 3, .inducing = 0, .iterations = 30 }, X, n,
                               n, d, &md, &err), 0);
    assert_int_equal(gplvm_latent(md, Y, n, &err), 0);
    for (size_t i = 0; i < (size_t)n * 3; i++)
        assert_true(isfinite(Y[i]));
    assert_int_equal(gplvm_reconstruct(md, 3, Y, n, n, Xh, n, &err), 0);
    print_message("a line through a q = 3 model: rms %.4g (spread %.3g)\n", rms_diff(X, Xh, n, d),
                  mean_rms(X, n, X, n, d));
    assert_true(rms_diff(X, Xh, n, d) < 0.1 * mean_rms(X, n, X, n, d));
    gplvm_destroy(md);
    free(X);
    free(Y);
    free(Xh);
}

/* Bad arguments: MR_EARG, out-parameters untouched or NULL. */
static void test_errors(void **state)
{
    (void)state;
    int n = 20, d = 4;
    double *X = random_poses(n, d, 3), Y[40], Xh[80], f, g[64];
    assert_non_null(X);
    gplvm_model *md = (gplvm_model *)X; /* must come back NULL */
    mr_err err = {0};
    assert_int_equal(gplvm_fit(NULL, X, n, n, d, &md, &err), MR_EARG);
    assert_null(md);
    gplvm_desc bad[] = { { .q = 0 }, { .q = 5 }, { .q = 2, .inducing = -1 },
                         { .q = 2, .iterations = -1 } };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        assert_int_equal(gplvm_fit(&bad[i], X, n, n, d, &md, &err), MR_EARG);
    assert_int_equal(gplvm_fit(&(gplvm_desc){ .q = 2 }, X, n - 1, n, d, &md, &err), MR_EARG);
    assert_int_equal(gplvm_fit(&(gplvm_desc){ .q = 2 }, X, 2, 2, d, &md, &err), MR_EARG); /* q >= n */
    assert_int_equal(gplvm_fit(&(gplvm_desc){ .q = 2 }, NULL, n, n, d, &md, &err), MR_EARG);
    assert_int_equal(gplvm_fit(&(gplvm_desc){ .q = 2, .iterations = 5 }, X, n, n, d, &md, &err), 0);
    assert_int_equal(gplvm_project(NULL, X, n, n, Y, n, &err), MR_EARG);
    assert_int_equal(gplvm_project(md, X, n - 1, n, Y, n, &err), MR_EARG);
    assert_int_equal(gplvm_project(md, X, n, n, NULL, n, &err), MR_EARG);
    assert_int_equal(gplvm_reconstruct(md, 0, Y, n, n, Xh, n, &err), MR_EARG);
    assert_int_equal(gplvm_reconstruct(md, 3, Y, n, n, Xh, n, &err), MR_EARG);
    assert_int_equal(gplvm_reconstruct(md, 2, Y, n, n, Xh, n - 1, &err), MR_EARG);
    assert_int_equal(gplvm_latent(md, Y, n - 1, &err), MR_EARG);
    assert_int_equal(gplvm_rank(NULL), 0);
    assert_int_equal(gplvm_dim(md), d);
    gplvm_destroy(md);
    gplvm_destroy(NULL);
    gplvm_obj *o = (gplvm_obj *)X;
    assert_int_equal(gplvm_obj_new(X, n, n, d, 0, 0, &o, &err), MR_EARG);
    assert_null(o);
    assert_int_equal(gplvm_obj_new(X, n, n, d, 2, -1, &o, &err), MR_EARG);
    assert_int_equal(gplvm_obj_new(X, n, n, d, 2, 0, &o, &err), 0);
    assert_int_equal(gplvm_obj_eval(o, NULL, &f, g, &err), MR_EARG);
    assert_int_equal(gplvm_obj_nparams(NULL), 0);
    gplvm_obj_free(o);
    gplvm_obj_free(NULL);
    free(X);
}

/* Through the reducer interface: not nested, rank r, its stats. */
static void test_reducer(void **state)
{
    (void)state;
    int n, d;
    double *X = train_walks(&n, &d);
    assert_int_equal(reducer_method_nested(REDUCER_GPLVM), 0);
    assert_int_equal(reducer_method_nested(REDUCER_KPCA), 1);
    assert_string_equal(reducer_method_name(REDUCER_GPLVM), "gplvm");
    reducer *rd = NULL;
    mr_err err = {0};
    reducer_desc rdd = { .method = REDUCER_GPLVM, .r = 3, .inducing = 40, .iterations = 30 };
    assert_int_equal(reducer_fit(&rdd, X, n, n, d, &rd, &err), 0);
    assert_int_equal(reducer_rank(rd), 3);
    reducer_stats st;
    reducer_get_stats(rd, &st);
    assert_int_equal(st.inducing, 40);
    assert_true(st.iterations >= 1 && st.iterations <= 30);
    assert_true(isfinite(st.objective) && st.total_fit_s > 0);
    assert_int_equal(reducer_landmarks(&rdd, n), 0);
    double ratio[3] = { 1, 1, 1 };
    assert_int_equal(reducer_explained_variance(rd, ratio, 3), 0);
    reducer_destroy(rd);
    rdd.inducing = REDUCER_GPLVM_EXACT;
    rdd.r = 1;
    rdd.iterations = 3;
    assert_int_equal(reducer_fit(&rdd, X, n, n, d, &rd, &err), 0);
    reducer_get_stats(rd, &st);
    assert_int_equal(st.inducing, 0);
    reducer_destroy(rd);
    free(X);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_gradient_exact),
        cmocka_unit_test(test_gradient_sparse),
        cmocka_unit_test(test_sparse_equals_exact),
        cmocka_unit_test(test_fit_monotone),
        cmocka_unit_test(test_curve),
        cmocka_unit_test(test_walk),
        cmocka_unit_test(test_high_q),
        cmocka_unit_test(test_project_training),
        cmocka_unit_test(test_project_threads),
        cmocka_unit_test(test_fewer_components),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_reducer),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
