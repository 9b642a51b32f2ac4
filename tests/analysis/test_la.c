/* la: the eigen-solver against LAPACK dsyevr, SVD, SPD solve, distances. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/la.h"

/* Symmetric n x n matrix Q diag(lam) Q^T with a random orthogonal Q. */
static double *planted(int n, const double *lam, unsigned long long seed)
{
    double *G = malloc((size_t)n * n * sizeof *G);
    double *s = malloc((size_t)n * sizeof *s);
    double *U = malloc((size_t)n * n * sizeof *U);
    double *VT = malloc((size_t)n * n * sizeof *VT);
    double *A = calloc((size_t)n * n, sizeof *A);
    assert_non_null(A);
    la_randn(&seed, G, (size_t)n * n);
    assert_int_equal(la_svd_thin(n, n, G, n, s, U, n, VT, n, NULL), 0);
    /* A = U diag(lam) U^T */
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++)
            G[i + (size_t)j * n] = U[i + (size_t)j * n] * lam[j];
    la_gemm('N', 'T', n, n, n, 1.0, G, n, U, n, 0.0, A, n);
    free(G);
    free(s);
    free(U);
    free(VT);
    return A;
}

static void compare_with_dsyevr(int n, const double *A, int k, double tol_val)
{
    double *w = malloc((size_t)k * sizeof *w), *wr = malloc((size_t)k * sizeof *wr);
    double *V = malloc((size_t)n * k * sizeof *V), *Vr = malloc((size_t)n * k * sizeof *Vr);
    la_eig_info info;
    mr_err err = {0};
    assert_int_equal(la_eig_top(n, A, n, k, &(la_eig_opts){.tol = 1e-11}, w, V, n, &info, &err), 0);
    assert_int_equal(info.fell_back, 0); /* compare the iteration, not dsyevr with itself */
    assert_true(info.max_resid <= 1e-11);
    assert_int_equal(la_eig_top_dsyevr(n, A, n, k, wr, Vr, n, &err), 0);
    for (int j = 0; j < k; j++) {
        assert_true(fabs(w[j] - wr[j]) <= tol_val * fabs(wr[0]));
        if (j > 0)
            assert_true(w[j] <= w[j - 1]);
        /* Compare directions when the eigenvalue is well separated. */
        double gap = fabs(wr[j] - (j + 1 < k ? wr[j + 1] : wr[j] * 0.5));
        if (j > 0 && fabs(wr[j - 1] - wr[j]) < gap)
            gap = fabs(wr[j - 1] - wr[j]);
        if (gap > 1e-3 * fabs(wr[0])) {
            double dot = 0.0, nn = 0.0;
            for (int i = 0; i < n; i++) {
                dot += V[i + (size_t)j * n] * Vr[i + (size_t)j * n];
                nn += V[i + (size_t)j * n] * V[i + (size_t)j * n];
            }
            assert_true(fabs(nn - 1.0) < 1e-10);
            assert_true(fabs(fabs(dot) - 1.0) < 1e-8);
        }
    }
    free(w);
    free(wr);
    free(V);
    free(Vr);
}

static void test_eig_planted_decay(void **state)
{
    (void)state;
    int n = 500;
    double *lam = malloc((size_t)n * sizeof *lam);
    for (int i = 0; i < n; i++)
        lam[i] = 100.0 * exp(-0.15 * i);
    double *A = planted(n, lam, 7);
    double w[12];
    double *V = malloc((size_t)n * 12 * sizeof *V);
    la_eig_info info;
    assert_int_equal(la_eig_top(n, A, n, 12, NULL, w, V, n, &info, NULL), 0);
    assert_int_equal(info.fell_back, 0); /* the subspace iteration itself answered */
    for (int j = 0; j < 12; j++)
        assert_true(fabs(w[j] - lam[j]) < 1e-9 * lam[0]);
    compare_with_dsyevr(n, A, 12, 1e-9);
    free(V);
    free(A);
    free(lam);
}

static void test_eig_random_spd(void **state)
{
    (void)state;
    /* Wishart-like random SPD matrices G G^T / m + small ridge, as a kernel
     * would look: several sizes and k. */
    int sizes[] = {300, 800};
    int ks[] = {5, 20};
    for (int t = 0; t < 2; t++) {
        int n = sizes[t], m = 40;
        unsigned long long seed = 1234 + (unsigned long long)t;
        double *G = malloc((size_t)n * m * sizeof *G);
        double *A = malloc((size_t)n * n * sizeof *A);
        la_randn(&seed, G, (size_t)n * m);
        for (int j = 0; j < m; j++) /* decaying column scales */
            for (int i = 0; i < n; i++)
                G[i + (size_t)j * n] *= exp(-0.1 * j);
        la_syrk_upper('N', n, m, 1.0, G, n, 0.0, A, n);
        for (int i = 0; i < n; i++)
            A[i + (size_t)i * n] += 1e-3;
        la_mirror_upper(n, A, n);
        compare_with_dsyevr(n, A, ks[t], 1e-9);
        free(G);
        free(A);
    }
}

static void test_eig_indefinite_and_small(void **state)
{
    (void)state;
    /* Largest algebraic eigenvalues with negative ones present (as in MDS). */
    int n = 400;
    double *lam = malloc((size_t)n * sizeof *lam);
    for (int i = 0; i < n; i++)
        lam[i] = (i % 3 == 2 ? -0.3 : 1.0) * 50.0 * exp(-0.05 * i);
    double *A = planted(n, lam, 99);
    compare_with_dsyevr(n, A, 8, 1e-9);
    free(A);
    /* Small n: dsyevr answers directly. */
    int m = 12;
    for (int i = 0; i < m; i++)
        lam[i] = m - i;
    A = planted(m, lam, 5);
    double w[3], V[36];
    la_eig_info info;
    assert_int_equal(la_eig_top(m, A, m, 3, NULL, w, V, m, &info, NULL), 0);
    assert_int_equal(info.fell_back, 1);
    for (int j = 0; j < 3; j++)
        assert_true(fabs(w[j] - (m - j)) < 1e-12 * m);
    free(A);
    free(lam);
}

static void test_eig_fallback(void **state)
{
    (void)state;
    /* A flat spectrum and a budget of two block products: the iteration
     * cannot converge, dsyevr answers, and the answer is still right. */
    int n = 400;
    double *lam = malloc((size_t)n * sizeof *lam);
    for (int i = 0; i < n; i++)
        lam[i] = 10.0 - 0.001 * i;
    double *A = planted(n, lam, 31);
    double w[5];
    double *V = malloc((size_t)n * 5 * sizeof *V);
    la_eig_info info;
    assert_int_equal(la_eig_top(n, A, n, 5, &(la_eig_opts){.max_iter = 2}, w, V, n, &info, NULL), 0);
    assert_int_equal(info.fell_back, 1);
    for (int j = 0; j < 5; j++)
        assert_true(fabs(w[j] - lam[j]) < 1e-10);
    free(V);
    free(A);
    free(lam);
}

static void test_eigvals_all(void **state)
{
    (void)state;
    int n = 60;
    double lam[60], w[60];
    for (int i = 0; i < n; i++)
        lam[i] = (i % 2 ? -1.0 : 1.0) * (i + 1); /* indefinite, known */
    double *A = planted(n, lam, 8);
    assert_int_equal(la_eigvals_sym(n, A, n, w, NULL), 0);
    /* ascending: -60, -58, ..., -2, 1, 3, ..., 59 */
    for (int i = 0; i < n; i++) {
        double want = i < 30 ? -(60.0 - 2.0 * i) : 2.0 * (i - 30) + 1.0;
        assert_true(fabs(w[i] - want) < 1e-11 * 60);
    }
    free(A);
}

static void test_eig_bad_args(void **state)
{
    (void)state;
    double A[4] = {1, 0, 0, 1}, w[2], V[4];
    mr_err err = {0};
    assert_int_equal(la_eig_top(2, A, 2, 3, NULL, w, V, 2, NULL, &err), MR_EARG);
    assert_int_equal(err.code, MR_EARG);
    assert_non_null(strstr(err.msg, "la_eig_top"));
}

static void test_svd_known(void **state)
{
    (void)state;
    /* A = diag(3, 2) padded to 4 x 2 with rows permuted: singular values 3, 2. */
    double A[8] = {0, 3, 0, 0, /* col 0 */ 0, 0, 0, -2 /* col 1 */};
    double s[2], U[8], VT[4];
    assert_int_equal(la_svd_thin(4, 2, A, 4, s, U, 4, VT, 2, NULL), 0);
    assert_true(fabs(s[0] - 3.0) < 1e-14);
    assert_true(fabs(s[1] - 2.0) < 1e-14);
    assert_true(fabs(fabs(U[1]) - 1.0) < 1e-14);
    assert_true(fabs(fabs(U[4 + 3]) - 1.0) < 1e-14);
}

/* la_svd_right gives la_svd_thin's singular values and, up to sign, its
 * right vectors, on a tall matrix (and on a wide one). */
static void test_svd_right(void **state)
{
    (void)state;
    for (int shape = 0; shape < 2; shape++) {
        int m = shape ? 7 : 300, n = shape ? 19 : 12, p = m < n ? m : n;
        double *A = malloc(sizeof *A * (size_t)m * n), *B = malloc(sizeof *B * (size_t)m * n);
        double *U = malloc(sizeof *U * (size_t)m * p), *V1 = malloc(sizeof *V1 * (size_t)p * n);
        double *V2 = malloc(sizeof *V2 * (size_t)p * n), s1[20], s2[20];
        unsigned r = 12345;
        for (int i = 0; i < m * n; i++) {
            r = r * 1103515245u + 12345u;
            A[i] = B[i] = (double)(r >> 8) / (1 << 24) - 0.5 + (i % m == i / m ? 2.0 : 0.0);
        }
        assert_int_equal(la_svd_thin(m, n, A, m, s1, U, m, V1, p, NULL), 0);
        assert_int_equal(la_svd_right(m, n, B, m, s2, V2, p, NULL), 0);
        for (int k = 0; k < p; k++) {
            assert_true(fabs(s1[k] - s2[k]) < 1e-12 * s1[0]);
            double dot = 0;
            for (int j = 0; j < n; j++) dot += V1[k + (size_t)j * p] * V2[k + (size_t)j * p];
            assert_true(fabs(fabs(dot) - 1.0) < 1e-10);
        }
        free(A);
        free(B);
        free(U);
        free(V1);
        free(V2);
    }
    mr_err err = {0};
    double a[4] = {1, 2, 3, 4}, s[2], vt[4];
    assert_int_equal(la_svd_right(2, 2, a, 1, s, vt, 2, &err), MR_EARG);
    assert_non_null(strstr(err.msg, "la_svd_right"));
}

static void test_solve_spd_and_dist(void **state)
{
    (void)state;
    double A[4] = {4, 1, 1, 3}, B[2] = {1, 2};
    assert_int_equal(la_solve_spd(2, 1, A, 2, B, 2, NULL), 0);
    /* [4 1; 1 3] x = [1; 2] -> x = [1/11, 7/11] */
    assert_true(fabs(B[0] - 1.0 / 11.0) < 1e-15);
    assert_true(fabs(B[1] - 7.0 / 11.0) < 1e-15);
    double N[4] = {1, 2, 2, 1}; /* eigenvalues 3, -1 */
    double b2[2] = {1, 1};
    mr_err err = {0};
    assert_int_equal(la_solve_spd(2, 1, N, 2, b2, 2, &err), MR_ENUMERIC);
    assert_non_null(strstr(err.msg, "not positive definite"));

    /* rows (0,0), (3,4) vs rows (0,0), (1,1), (3,4) */
    double P[4] = {0, 3, 0, 4}, R[6] = {0, 1, 3, 0, 1, 4}, D[6];
    assert_int_equal(la_sqdist(P, 2, 2, R, 3, 3, 2, NULL, NULL, D, 2, NULL), 0);
    double want[6] = {0, 25, 2, 13, 25, 0};
    for (int i = 0; i < 6; i++)
        assert_true(fabs(D[i] - want[i]) < 1e-12);
}

static void test_randn_deterministic(void **state)
{
    (void)state;
    unsigned long long s1 = 42, s2 = 42;
    double a[1001], b[1001];
    la_randn(&s1, a, 1001);
    la_randn(&s2, b, 1001);
    assert_memory_equal(a, b, sizeof a);
    double mean = 0, var = 0;
    for (int i = 0; i < 1001; i++)
        mean += a[i] / 1001;
    for (int i = 0; i < 1001; i++)
        var += (a[i] - mean) * (a[i] - mean) / 1000;
    assert_true(fabs(mean) < 0.15);
    assert_true(fabs(var - 1.0) < 0.15);
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void test_select(void **state)
{
    (void)state;
    unsigned long long seed = 3;
    for (int n = 1; n < 200; n += 7) {
        double v[200], s[200];
        la_randn(&seed, v, (size_t)n);
        for (int i = 0; i < n; i += 3)
            v[i] = floor(v[i]); /* ties */
        memcpy(s, v, sizeof v);
        qsort(s, (size_t)n, sizeof *s, cmp_d);
        for (int k = 0; k < n; k += 5) {
            double c[200];
            memcpy(c, v, sizeof v);
            assert_true(la_select(c, (size_t)n, (size_t)k) == s[k]);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_svd_right),
        cmocka_unit_test(test_eig_planted_decay),
        cmocka_unit_test(test_eig_random_spd),
        cmocka_unit_test(test_eig_indefinite_and_small),
        cmocka_unit_test(test_eig_fallback),
        cmocka_unit_test(test_eigvals_all),
        cmocka_unit_test(test_eig_bad_args),
        cmocka_unit_test(test_svd_known),
        cmocka_unit_test(test_solve_spd_and_dist),
        cmocka_unit_test(test_randn_deterministic),
        cmocka_unit_test(test_select),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
