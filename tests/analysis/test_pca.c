/* pca: known answers (planted structure, exact reconstruction, uncentred
 * formula, variance fraction) and error paths. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/la.h"
#include "analysis/pca.h"
#include "analysis/reducer.h"

/* Orthonormal columns (m x k) from a random matrix; centred first if asked. */
static void orthonormal(int m, int k, int centre, unsigned long long seed, double *Q)
{
    double *G = malloc((size_t)m * k * sizeof *G), s[16], VT[256];
    la_randn(&seed, G, (size_t)m * k);
    if (centre)
        for (int j = 0; j < k; j++) {
            double mu = 0;
            for (int i = 0; i < m; i++)
                mu += G[i + j * m] / m;
            for (int i = 0; i < m; i++)
                G[i + j * m] -= mu;
        }
    assert_int_equal(la_svd_thin(m, k, G, m, s, Q, m, VT, k, NULL), 0);
    free(G);
}

enum { N = 50, D = 8, R = 3 };
static const double S[R] = {10.0, 5.0, 1.0};
static const double MU[D] = {1, -2, 3, 0.5, 7, -1, 0, 2};

/* X = 1 mu^T + Ut diag(S) Vt^T with centred orthonormal Ut (N x R) and
 * orthonormal Vt (D x R). */
static void planted(double *X, double *Vt)
{
    double Ut[N * R];
    orthonormal(N, R, 1, 11, Ut);
    orthonormal(D, R, 0, 12, Vt);
    for (int j = 0; j < D; j++)
        for (int i = 0; i < N; i++) {
            double v = MU[j];
            for (int k = 0; k < R; k++)
                v += Ut[i + k * N] * S[k] * Vt[j + k * D];
            X[i + j * N] = v;
        }
}

static void test_planted_structure(void **state)
{
    (void)state;
    double X[N * D], Vt[D * R];
    planted(X, Vt);
    pca_model *m = NULL;
    mr_err err = {0};
    assert_int_equal(pca_fit(X, N, N, D, R, 0, 0, &m, &err), 0);
    assert_int_equal(pca_rank(m), R);
    for (int j = 0; j < D; j++)
        assert_true(fabs(pca_mean(m)[j] - MU[j]) < 1e-12);
    /* Basis = planted directions up to sign: |V^T Vt| = I. */
    const double *V = pca_basis(m);
    for (int a = 0; a < R; a++)
        for (int b = 0; b < R; b++) {
            double dot = 0;
            for (int j = 0; j < D; j++)
                dot += V[j + a * D] * Vt[j + b * D];
            assert_true(fabs(fabs(dot) - (a == b)) < 1e-10);
        }
    double ratio[5];
    assert_int_equal(pca_explained_variance(m, ratio, 5), R);
    double tot = S[0] * S[0] + S[1] * S[1] + S[2] * S[2];
    for (int k = 0; k < R; k++)
        assert_true(fabs(ratio[k] - S[k] * S[k] / tot) < 1e-12);
    assert_true(ratio[3] == 0.0 && ratio[4] == 0.0);
    /* Rank-3 data: 3 components reproduce every pose. */
    double Y[N * R], Xh[N * D];
    assert_int_equal(pca_project(m, X, N, N, Y, N, &err), 0);
    assert_int_equal(pca_reconstruct(m, R, Y, N, N, Xh, N, &err), 0);
    for (int i = 0; i < N * D; i++)
        assert_true(fabs(Xh[i] - X[i]) < 1e-9);
    /* Component scores have the planted variances: sum y_k^2 = S_k^2. */
    for (int k = 0; k < R; k++) {
        double s2 = 0;
        for (int i = 0; i < N; i++)
            s2 += Y[i + k * N] * Y[i + k * N];
        assert_true(fabs(s2 - S[k] * S[k]) < 1e-9);
    }
    /* Two components: error is exactly the third component's energy. */
    assert_int_equal(pca_reconstruct(m, 2, Y, N, N, Xh, N, &err), 0);
    double e2 = 0;
    for (int i = 0; i < N * D; i++)
        e2 += (Xh[i] - X[i]) * (Xh[i] - X[i]);
    assert_true(fabs(e2 - S[2] * S[2]) < 1e-9);
    pca_destroy(m);
}

static void test_full_rank_exact(void **state)
{
    (void)state;
    int n = 40, d = 7;
    double X[40 * 7], Y[40 * 7], Xh[40 * 7];
    unsigned long long seed = 5;
    la_randn(&seed, X, sizeof X / sizeof *X);
    for (int i = 0; i < n * d; i++)
        X[i] = 30.0 * X[i] + 100.0; /* angles-like magnitudes */
    reducer *r = NULL;
    mr_err err = {0};
    assert_int_equal(reducer_fit(&(reducer_desc){.method = REDUCER_PCA, .r = d}, X, n, n, d, &r, &err), 0);
    assert_int_equal(reducer_rank(r), d);
    assert_int_equal(reducer_project(r, X, n, n, Y, n, &err), 0);
    assert_int_equal(reducer_reconstruct(r, d, Y, n, n, Xh, n, &err), 0);
    for (int i = 0; i < n * d; i++)
        assert_true(fabs(Xh[i] - X[i]) < 1e-9);
    reducer_destroy(r);
}

static void test_uncentered_formula(void **state)
{
    (void)state;
    int n = 30, d = 5, rr = 2;
    double X[30 * 5], A[30 * 5], s[5], U[30 * 5], VT[25], Y[30 * 5], Xh[30 * 5];
    unsigned long long seed = 77;
    la_randn(&seed, X, sizeof X / sizeof *X);
    for (int i = 0; i < n * d; i++)
        X[i] += 3.0; /* a large mean: centred and uncentred bases differ */
    memcpy(A, X, sizeof X);
    assert_int_equal(la_svd_thin(n, d, A, n, s, U, n, VT, d, NULL), 0);
    pca_model *m = NULL;
    assert_int_equal(pca_fit(X, n, n, d, rr, 0, 1, &m, NULL), 0);
    for (int j = 0; j < d; j++)
        assert_true(pca_mean(m)[j] == 0.0);
    assert_int_equal(pca_project(m, X, n, n, Y, n, NULL), 0);
    assert_int_equal(pca_reconstruct(m, rr, Y, n, n, Xh, n, NULL), 0);
    /* p^ = V V^T p with V the top right singular vectors of X itself. */
    for (int i = 0; i < n; i++)
        for (int j = 0; j < d; j++) {
            double want = 0;
            for (int k = 0; k < rr; k++) {
                double yk = 0;
                for (int c = 0; c < d; c++)
                    yk += VT[k + c * d] * X[i + c * n];
                want += VT[k + j * d] * yk;
            }
            assert_true(fabs(Xh[i + j * n] - want) < 1e-10);
        }
    /* And it differs from the centred reconstruction. */
    pca_model *mc = NULL;
    double Yc[30 * 5], Xc[30 * 5];
    assert_int_equal(pca_fit(X, n, n, d, rr, 0, 0, &mc, NULL), 0);
    pca_project(mc, X, n, n, Yc, n, NULL);
    pca_reconstruct(mc, rr, Yc, n, n, Xc, n, NULL);
    double diff = 0;
    for (int i = 0; i < n * d; i++)
        diff += fabs(Xc[i] - Xh[i]);
    assert_true(diff > 1e-3);
    pca_destroy(m);
    pca_destroy(mc);
}

static void test_var_fraction(void **state)
{
    (void)state;
    double X[N * D], Vt[D * R];
    planted(X, Vt);
    pca_model *m = NULL;
    /* ratios 100/126, 25/126, 1/126 */
    assert_int_equal(pca_fit(X, N, N, D, 0, 0.9, 0, &m, NULL), 0);
    assert_int_equal(pca_rank(m), 2);
    pca_destroy(m);
    assert_int_equal(pca_fit(X, N, N, D, 0, 0.7, 0, &m, NULL), 0);
    assert_int_equal(pca_rank(m), 1);
    pca_destroy(m);
    assert_int_equal(pca_fit(X, N, N, D, 0, 0, 0, &m, NULL), 0);
    assert_int_equal(pca_rank(m), D);
    pca_destroy(m);
}

static void test_errors(void **state)
{
    (void)state;
    double X[N * D], Vt[D * R], Y[N * D], Xh[N * D];
    planted(X, Vt);
    pca_model *m = (pca_model *)&m;
    mr_err err = {0};
    assert_int_equal(pca_fit(X, N - 1, N, D, 2, 0, 0, &m, &err), MR_EARG);
    assert_null(m);
    assert_non_null(strstr(err.msg, "ldx"));
    assert_int_equal(pca_fit(X, N, N, D, 0, 1.5, 0, &m, &err), MR_EARG);
    assert_non_null(strstr(err.msg, "var_fraction"));
    assert_int_equal(pca_fit(X, N, N, D, 2, 0, 0, &m, &err), 0);
    pca_project(m, X, N, N, Y, N, NULL);
    assert_int_equal(pca_reconstruct(m, 3, Y, N, N, Xh, N, &err), MR_EARG);
    assert_non_null(strstr(err.msg, "rank 2"));
    pca_destroy(m);
    pca_destroy(NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_planted_structure),
        cmocka_unit_test(test_full_rank_exact),
        cmocka_unit_test(test_uncentered_formula),
        cmocka_unit_test(test_var_fraction),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
