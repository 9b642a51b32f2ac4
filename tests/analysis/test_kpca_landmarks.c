/* Landmark (Nystroem) kernel PCA (analysis/kpca_nys.h) against exact kernel
 * PCA, on poses of the vendored CMU walks (subject 07: the DOF values of the
 * AMC files, degrees, root translation left out, every 4th frame):
 * - landmarks = every pose reproduces the exact fit: sigma, eigenvalues,
 *   training embedding and projections of held-out poses (up to the sign of
 *   each component), and every pre-image's reconstructions, to 1e-8;
 * - fewer landmarks reconstruct held-out poses nearly as well as the exact
 *   fit (a bound measured on these walks, with margin);
 * - the linear kernel with landmarks is still PCA, its pre-image exact;
 * - auto picks exact up to REDUCER_AUTO_EXACT_MAX poses, and landmark fits
 *   need no n x n memory (reducer_exact_bytes).
 * Runs from the repository root. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/kpca.h"
#include "analysis/la.h"
#include "analysis/reducer.h"

/* The poses of AMC files `names` (subject 07), every `stride`-th frame: the
 * DOF values of each frame in file order without the root's first three
 * (its translation). Appends to *X (column-major once complete: see
 * to_columns), rows counted in *n, columns in *d. */
typedef struct poses {
    double *v; /* row-major while reading */
    int n, d, cap;
} poses;

static void read_amc(const char *name, int stride, poses *P)
{
    char path[256], line[1024];
    snprintf(path, sizeof path, "data/cmu/subjects/07/%s.amc", name);
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    double row[256];
    int nv = -1, frame = 0;
    for (;;) {
        char *got = fgets(line, sizeof line, f);
        int is_frame = got && isdigit((unsigned char)line[0]);
        if ((is_frame || !got) && nv > 0) { /* the previous frame is complete */
            if ((frame - 1) % stride == 0) {
                if (P->d == 0)
                    P->d = nv;
                assert_int_equal(nv, P->d);
                if (P->n == P->cap) {
                    P->cap = P->cap ? 2 * P->cap : 256;
                    P->v = realloc(P->v, (size_t)P->cap * P->d * sizeof *P->v);
                    assert_non_null(P->v);
                }
                memcpy(P->v + (size_t)P->n * P->d, row, (size_t)nv * sizeof *row);
                P->n++;
            }
        }
        if (!got)
            break;
        if (is_frame) {
            frame = atoi(line);
            nv = 0;
            continue;
        }
        if (nv < 0 || line[0] == '#' || line[0] == ':')
            continue;
        char *s = line;
        while (*s && !isspace((unsigned char)*s))
            s++;
        int root = !strncmp(line, "root ", 5), j = 0;
        for (char *e; ; s = e, j++) {
            double x = strtod(s, &e);
            if (e == s)
                break;
            if (!(root && j < 3)) {
                assert_true(nv < 256);
                row[nv++] = x;
            }
        }
    }
    fclose(f);
}

/* P's rows as an n x d column-major matrix; P is emptied. */
static double *to_columns(poses *P)
{
    double *X = malloc((size_t)P->n * P->d * sizeof *X);
    assert_non_null(X);
    for (int i = 0; i < P->n; i++)
        for (int j = 0; j < P->d; j++)
            X[i + (size_t)j * P->n] = P->v[(size_t)i * P->d + j];
    free(P->v);
    P->v = NULL;
    return X;
}

static double *load(const char *const *names, int count, int stride, int *n, int *d)
{
    poses P = {0};
    for (int i = 0; i < count; i++)
        read_amc(names[i], stride, &P);
    *n = P.n;
    *d = P.d;
    return to_columns(&P);
}

static const char *const train_walks[] = { "07_02", "07_03" };
static const char *const test_walks[] = { "07_01" };

/* max |A - s B| over an n x c pair, s = +-1 per column (the sign of the
 * column's largest entry of A against B's). */
static double max_diff_signed(const double *A, const double *B, int n, int c)
{
    double worst = 0.0;
    for (int k = 0; k < c; k++) {
        const double *a = A + (size_t)k * n, *b = B + (size_t)k * n;
        int im = 0;
        for (int i = 1; i < n; i++)
            if (fabs(a[i]) > fabs(a[im]))
                im = i;
        double s = a[im] * b[im] < 0 ? -1.0 : 1.0;
        for (int i = 0; i < n; i++)
            worst = fmax(worst, fabs(a[i] - s * b[i]));
    }
    return worst;
}

/* max |A - B| over n entries; B NULL: max |A|. */
static double max_diff(const double *A, const double *B, size_t n)
{
    double m = 0.0;
    for (size_t i = 0; i < n; i++)
        m = fmax(m, fabs(A[i] - (B ? B[i] : 0.0)));
    return m;
}

static void fit_method(reducer_method method, const double *X, int n, int d, int landmarks,
                       kernel_type kernel, preimage_method pm, reducer **out)
{
    mr_err err = {0};
    reducer_desc rd = { .method = method, .r = 10, .kernel = kernel, .preimage = pm,
                        .eig_tol = 1e-13, .landmarks = landmarks };
    if (reducer_fit(&rd, X, n, n, d, out, &err) != 0)
        fail_msg("fit (landmarks %d): %s", landmarks, err.msg);
}


/* landmarks = n against the exact fit of method, for the pre-image pm. */
static void exact_vs_all_landmarks_of(reducer_method method, preimage_method pm,
                                      kernel_type kernel)
{
    int n, d, nt, dt;
    double *X = load(train_walks, 2, 4, &n, &d);
    double *Xt = load(test_walks, 1, 4, &nt, &dt);
    assert_int_equal(d, dt);
    assert_true(n > 100 && n < 400);
    reducer *ex = NULL, *ny = NULL;
    fit_method(method, X, n, d, 0, kernel, pm, &ex);
    fit_method(method, X, n, d, n, kernel, pm, &ny);
    reducer_stats se, sn;
    reducer_get_stats(ex, &se);
    reducer_get_stats(ny, &sn);
    assert_int_equal(se.landmarks, 0);
    assert_int_equal(sn.landmarks, n);
    assert_true(fabs(se.sigma - sn.sigma) <= 1e-10 * se.sigma);
    assert_int_equal(se.neighbors, sn.neighbors);
    int r = reducer_rank(ex);
    assert_int_equal(reducer_rank(ny), r);
    double ve[10], vn[10];
    assert_int_equal(reducer_explained_variance(ex, ve, r), r);
    assert_int_equal(reducer_explained_variance(ny, vn, r), r);
    for (int k = 0; k < r; k++)
        assert_true(fabs(ve[k] - vn[k]) < 1e-8 * ve[0]);
    mr_err err = {0};
    double *Ye = malloc((size_t)nt * r * sizeof *Ye), *Yn = malloc((size_t)nt * r * sizeof *Yn);
    double *He = malloc((size_t)nt * d * sizeof *He), *Hn = malloc((size_t)nt * d * sizeof *Hn);
    assert_true(Ye && Yn && He && Hn);
    assert_int_equal(reducer_project(ex, Xt, nt, nt, Ye, nt, &err), 0);
    assert_int_equal(reducer_project(ny, Xt, nt, nt, Yn, nt, &err), 0);
    double dy = max_diff_signed(Ye, Yn, nt, r);
    if (dy > 1e-8 * max_diff(Ye, NULL, (size_t)nt * r))
        fail_msg("projections differ by %g (scale %g)", dy, max_diff(Ye, NULL, (size_t)nt * r));
    for (int rr = 2; rr <= r; rr += 4) {
        assert_int_equal(reducer_reconstruct(ex, rr, Ye, nt, nt, He, nt, &err), 0);
        if (reducer_reconstruct(ny, rr, Yn, nt, nt, Hn, nt, &err) != 0)
            fail_msg("reconstruct: %s", err.msg);
        double dx = max_diff(He, Hn, (size_t)nt * d), sc = max_diff(He, NULL, (size_t)nt * d);
        if (dx > 1e-8 * sc)
            fail_msg("%s, rr %d: reconstructions differ by %g (scale %g)",
                     preimage_method_name(pm), rr, dx, sc);
    }
    free(Ye);
    free(Yn);
    free(He);
    free(Hn);
    reducer_destroy(ex);
    reducer_destroy(ny);
    free(X);
    free(Xt);
}

static void exact_vs_all_landmarks(preimage_method pm, kernel_type kernel)
{
    exact_vs_all_landmarks_of(REDUCER_KPCA, pm, kernel);
}

static void test_isomap_all_landmarks_barycentric(void **state)
{
    (void)state;
    exact_vs_all_landmarks_of(REDUCER_ISOMAP, PREIMAGE_BARYCENTRIC, KERNEL_GAUSSIAN);
}

static void test_isomap_all_landmarks_learned(void **state)
{
    (void)state;
    exact_vs_all_landmarks_of(REDUCER_ISOMAP, PREIMAGE_LEARNED, KERNEL_GAUSSIAN);
}

static void test_all_landmarks_kwok_tsang(void **state)
{
    (void)state;
    exact_vs_all_landmarks(PREIMAGE_KWOK_TSANG, KERNEL_GAUSSIAN);
}

static void test_all_landmarks_fixed_point(void **state)
{
    (void)state;
    exact_vs_all_landmarks(PREIMAGE_FIXED_POINT, KERNEL_GAUSSIAN);
}

static void test_all_landmarks_learned(void **state)
{
    (void)state;
    exact_vs_all_landmarks(PREIMAGE_LEARNED, KERNEL_GAUSSIAN);
}

static void test_all_landmarks_linear(void **state)
{
    (void)state;
    exact_vs_all_landmarks(PREIMAGE_DEFAULT, KERNEL_LINEAR);
}

/* RMS of A - B over all entries. */
static double rms(const double *A, const double *B, size_t n)
{
    double s = 0.0;
    for (size_t i = 0; i < n; i++)
        s += (A[i] - B[i]) * (A[i] - B[i]);
    return sqrt(s / n);
}

/* The held-out walk's DOF RMS (degrees) at 10 components with m landmarks
 * (kernel PCA with Kwok-Tsang, or Isomap with barycentric pre-images). */
static double heldout_rms_of(reducer_method method, const double *X, int n, int d,
                             const double *Xt, int nt, int m)
{
    reducer *rd = NULL;
    mr_err err = {0};
    fit_method(method, X, n, d, m, KERNEL_GAUSSIAN, PREIMAGE_DEFAULT, &rd);
    int r = reducer_rank(rd);
    double *Y = malloc((size_t)nt * r * sizeof *Y), *H = malloc((size_t)nt * d * sizeof *H);
    assert_true(Y && H);
    assert_int_equal(reducer_project(rd, Xt, nt, nt, Y, nt, &err), 0);
    assert_int_equal(reducer_reconstruct(rd, r, Y, nt, nt, H, nt, &err), 0);
    double e = rms(H, Xt, (size_t)nt * d);
    free(Y);
    free(H);
    reducer_destroy(rd);
    return e;
}

/* Ten walks at 30 fps (N = 953), 07_01 held out, kwok_tsang, 10
 * components: measured DOF RMS 2.944 degrees exact, 2.929 with 400
 * landmarks, 2.937 with 200 (2.896 with 100, 2.910 with 50, 3.096 with 25:
 * the landmark kernel is a little smoother). Bound: within 3 % of exact at
 * 400 and 200 landmarks. */
static void test_fewer_landmarks_close_to_exact(void **state)
{
    (void)state;
    static const char *const walks[] = { "07_02", "07_03", "07_04", "07_05", "07_06",
                                         "07_07", "07_08", "07_09", "07_10", "07_11" };
    int n, d, nt, dt;
    double *X = load(walks, 10, 4, &n, &d);
    double *Xt = load(test_walks, 1, 4, &nt, &dt);
    for (int method = REDUCER_KPCA; method <= REDUCER_ISOMAP; method++) {
        double e0 = heldout_rms_of(method, X, n, d, Xt, nt, 0);
        double e400 = heldout_rms_of(method, X, n, d, Xt, nt, 400);
        double e200 = heldout_rms_of(method, X, n, d, Xt, nt, 200);
        print_message("%s, N %d: held-out DOF RMS exact %.4f, 400 landmarks %.4f, 200 landmarks "
                      "%.4f\n", reducer_method_name(method), n, e0, e400, e200);
        assert_true(e0 > 0.5 && e0 < 20.0);
        assert_true(e400 < 1.03 * e0);
        assert_true(e200 < 1.03 * e0);
    }
    free(X);
    free(Xt);
}

static void test_auto_and_memory(void **state)
{
    (void)state;
    reducer_desc d = { .method = REDUCER_KPCA, .landmarks = REDUCER_LANDMARKS_AUTO };
    assert_int_equal(reducer_landmarks(&d, REDUCER_AUTO_EXACT_MAX), 0);
    assert_int_equal(reducer_landmarks(&d, REDUCER_AUTO_EXACT_MAX + 1), REDUCER_AUTO_LANDMARKS);
    assert_true(reducer_exact_bytes(&d, 1000) == 1.5 * 1000 * 1000 * 8);
    assert_true(reducer_exact_bytes(&d, 282579) == 0.0);
    d.landmarks = 500;
    assert_int_equal(reducer_landmarks(&d, 300), 300);
    assert_true(reducer_exact_bytes(&d, 300) == 0.0);
    d.landmarks = 0;
    d.sigma = 10.0;
    assert_true(reducer_exact_bytes(&d, 1000) == 1000.0 * 1000 * 8);
    d.method = REDUCER_ISOMAP;
    assert_true(reducer_exact_bytes(&d, 1000) == 2.0 * 1000 * 1000 * 8);
    d.method = REDUCER_PCA;
    assert_true(reducer_exact_bytes(&d, 1000) == 0.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_all_landmarks_kwok_tsang),
        cmocka_unit_test(test_all_landmarks_fixed_point),
        cmocka_unit_test(test_all_landmarks_learned),
        cmocka_unit_test(test_all_landmarks_linear),
        cmocka_unit_test(test_isomap_all_landmarks_barycentric),
        cmocka_unit_test(test_isomap_all_landmarks_learned),
        cmocka_unit_test(test_fewer_landmarks_close_to_exact),
        cmocka_unit_test(test_auto_and_memory),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
