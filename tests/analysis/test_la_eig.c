/* la_eig: the block Krylov eigen-solver against LAPACK dsyevr and planted
 * spectra, its fallback, the embedding step; la's all-eigenvalues routine on
 * a planted spectrum too. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/la.h"
#include "analysis/la_eig.h"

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

static void test_eig_embed(void **state)
{
    (void)state;
    /* Two positive, one negligible and some negative eigenvalues: two pairs
     * kept, embedded as sqrt(lambda) v. */
    int n = 200, k = 5;
    double *lam = malloc((size_t)n * sizeof *lam);
    for (int i = 0; i < n; i++)
        lam[i] = i == 0 ? 9.0 : i == 1 ? 4.0 : i == 2 ? 1e-12 : -1.0 - i;
    double *A = planted(n, lam, 21);
    double w[5], *V = malloc((size_t)n * k * sizeof *V), *Y = malloc((size_t)n * k * sizeof *Y);
    assert_int_equal(la_eig_embed(n, A, n, k, 0, w, V, n, Y, n, NULL), 2);
    assert_true(fabs(w[0] - 9.0) < 1e-9 && fabs(w[1] - 4.0) < 1e-9);
    for (int q = 0; q < 2; q++)
        for (int i = 0; i < n; i++)
            assert_true(Y[i + (size_t)q * n] == V[i + (size_t)q * n] * sqrt(w[q]));
    for (int i = 0; i < n; i++)
        lam[i] = -1.0 - i;
    free(A);
    A = planted(n, lam, 22);
    assert_int_equal(la_eig_embed(n, A, n, k, 0, w, V, n, Y, n, NULL), 0);
    free(A);
    free(lam);
    free(V);
    free(Y);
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_eig_planted_decay),
        cmocka_unit_test(test_eig_random_spd),
        cmocka_unit_test(test_eig_indefinite_and_small),
        cmocka_unit_test(test_eig_fallback),
        cmocka_unit_test(test_eigvals_all),
        cmocka_unit_test(test_eig_embed),
        cmocka_unit_test(test_eig_bad_args),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
