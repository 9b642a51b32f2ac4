/* preimage: the method names, and the building blocks on answers known in advance. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "analysis/la.h"
#include "analysis/preimage.h"
#include "tests/analysis/helpers.h"

static void test_names(void **state)
{
    (void)state;
    assert_string_equal(preimage_method_name(PREIMAGE_KWOK_TSANG), "kwok_tsang");
    assert_string_equal(preimage_method_name(PREIMAGE_FIXED_POINT), "fixed_point");
    assert_string_equal(preimage_method_name(PREIMAGE_LEARNED), "learned");
    assert_string_equal(preimage_method_name(PREIMAGE_BARYCENTRIC), "barycentric");
    assert_string_equal(preimage_method_name(PREIMAGE_DEFAULT), "default");
    assert_string_equal(preimage_method_name((preimage_method)42), "?");
}

static void test_local_linear_exact_distances(void **state)
{
    (void)state;
    /* 6 neighbours spanning 3-D; the target lies in their affine span; with
     * exact squared distances the solve returns it. */
    int n = 6, d = 3;
    double X[18];
    randn_fill(X, 18, 3);
    double x0[3] = {0.3, -0.2, 0.5}, d2[6], x[3];
    int nb[6] = {0, 1, 2, 3, 4, 5};
    for (int j = 0; j < n; j++) {
        d2[j] = 0;
        for (int c = 0; c < d; c++)
            d2[j] += (X[j + c * n] - x0[c]) * (X[j + c * n] - x0[c]);
    }
    assert_int_equal(preimage_local_linear(X, n, d, nb, d2, n, x, NULL), 0);
    for (int c = 0; c < d; c++)
        assert_true(fabs(x[c] - x0[c]) < 1e-12);
    /* Neighbours on a line in 2-D: the target's component along the line is
     * recovered, the orthogonal part (not in the span) is dropped. */
    double L[6] = {0, 1, 2, /* y */ 0, 0, 0};
    double t[2] = {1.5, 0.7}, e2[3], y[2];
    int nb3[3] = {0, 1, 2};
    for (int j = 0; j < 3; j++)
        e2[j] = (L[j] - t[0]) * (L[j] - t[0]) + (L[j + 3] - t[1]) * (L[j + 3] - t[1]);
    assert_int_equal(preimage_local_linear(L, 3, 2, nb3, e2, 3, y, NULL), 0);
    assert_true(fabs(y[0] - 1.5) < 1e-12);
    assert_true(fabs(y[1]) < 1e-12);
}

static void test_fixed_point(void **state)
{
    (void)state;
    /* Two poses, weights on the first only: the fixed point is that pose. */
    double X[4] = {0, 10, 0, 0}; /* (0,0), (10,0) */
    double g[2] = {1, 0}, z[2] = {1, 1};
    int it = preimage_fixed_point(X, 2, 2, 2, g, 2.0, 100, 1e-10, z, NULL);
    assert_true(it >= 1);
    assert_true(fabs(z[0]) < 1e-12 && fabs(z[1]) < 1e-12);
    /* Symmetric weights: the midpoint is a fixed point. */
    double g2[2] = {0.5, 0.5}, z2[2] = {5, 0};
    it = preimage_fixed_point(X, 2, 2, 2, g2, 20.0, 100, 1e-12, z2, NULL);
    assert_true(fabs(z2[0] - 5) < 1e-12 && fabs(z2[1]) < 1e-12);
    /* Weights that cancel: the denominator vanishes, z keeps its start. */
    double g3[2] = {1, -1}, z3[2] = {5, 0};
    it = preimage_fixed_point(X, 2, 2, 2, g3, 1.0, 100, 1e-6, z3, NULL);
    assert_int_equal(it, 0);
    assert_true(z3[0] == 5 && z3[1] == 0);
}

static void test_barycentric_midpoint(void **state)
{
    (void)state;
    /* Embeddings (1-D) 0 and 2 with poses (0,0) and (4,8); a query at 1 with
     * k = 2 gets weights 1/2, 1/2. */
    double Y[2] = {0, 2}, X[4] = {0, 4, 0, 8}, q[1] = {1}, xh[2];
    assert_int_equal(preimage_barycentric(Y, 2, 2, 1, X, 2, 2, q, 1, 1, 2, 1e-3, xh, 1, NULL), 0);
    assert_true(fabs(xh[0] - 2) < 1e-12 && fabs(xh[1] - 4) < 1e-12);
}

static void test_learned_interpolates(void **state)
{
    (void)state;
    /* Well-separated embeddings, tiny ridge: training poses come back. */
    int n = 8, rr = 2, d = 3;
    double Y[16], X[24], Xh[24];
    unsigned long long s = 12;
    la_randn(&s, Y, 16);
    la_randn(&s, X, 24);
    assert_int_equal(preimage_learned(Y, n, n, rr, X, n, d, Y, n, n, 1e-12, Xh, n, NULL), 0);
    for (int i = 0; i < 24; i++)
        assert_true(fabs(Xh[i] - X[i]) < 1e-6);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_names),
        cmocka_unit_test(test_local_linear_exact_distances),
        cmocka_unit_test(test_fixed_point),
        cmocka_unit_test(test_barycentric_midpoint),
        cmocka_unit_test(test_learned_interpolates),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
