/* la: SVD, QR, SPD solve, distances, random numbers, selection. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/la.h"

static void test_orth(void **state)
{
    (void)state;
    /* Orthonormal columns spanning the input's; a repeated column shows in
     * rmin. */
    int n = 50, b = 4;
    double Q[200], G[16], tau[4], rmin = -1;
    unsigned long long seed = 11;
    la_randn(&seed, Q, (size_t)n * b);
    assert_int_equal(la_orth(n, b, Q, n, tau, &rmin, NULL), 0);
    assert_true(rmin > 0.01 && rmin <= 1.0);
    la_gemm('T', 'N', b, b, n, 1.0, Q, n, Q, n, 0.0, G, b);
    for (int j = 0; j < b; j++)
        for (int i = 0; i < b; i++)
            assert_true(fabs(G[i + j * b] - (i == j)) < 1e-13);
    la_randn(&seed, Q, (size_t)n * b);
    memcpy(Q + 3 * n, Q + 1 * n, (size_t)n * sizeof *Q);
    assert_int_equal(la_orth(n, b, Q, n, tau, &rmin, NULL), 0);
    assert_true(rmin < 1e-12);
    assert_int_equal(la_orth(n, b, Q, n, tau, NULL, NULL), 0);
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
        cmocka_unit_test(test_orth),
        cmocka_unit_test(test_svd_known),
        cmocka_unit_test(test_solve_spd_and_dist),
        cmocka_unit_test(test_randn_deterministic),
        cmocka_unit_test(test_select),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
