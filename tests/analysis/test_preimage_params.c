/* The study's shortcuts give the same answers as the plain calls:
 * reducer_reconstruct_pre with other pre-image parameters equals a reducer
 * fitted with those parameters, and the batched fixed point equals the
 * one-query fixed point. Random poses with known seeds. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/la.h"
#include "analysis/preimage.h"
#include "analysis/reducer.h"
#include "tests/analysis/helpers.h"

/* Fit with (k1, ridge1), reconstruct with (k2, ridge2): the same bits as a
 * fit with (k2, ridge2), for every pre-image of kernel PCA and Isomap. */
static void test_reconstruct_pre_equals_refit(void **state)
{
    (void)state;
    int n = 90, d = 5, m = 12, r = 4;
    double *X = random_poses(n, d, 7), *Q = random_poses(m, d, 8);
    struct { reducer_method me; preimage_method pm; } cases[] = {
        { REDUCER_KPCA, PREIMAGE_KWOK_TSANG }, { REDUCER_KPCA, PREIMAGE_FIXED_POINT },
        { REDUCER_KPCA, PREIMAGE_LEARNED }, { REDUCER_ISOMAP, PREIMAGE_BARYCENTRIC },
        { REDUCER_ISOMAP, PREIMAGE_LEARNED },
    };
    for (size_t c = 0; c < sizeof cases / sizeof *cases; c++) {
        reducer *a = NULL, *b = NULL;
        reducer_desc da = { .method = cases[c].me, .r = r, .preimage = cases[c].pm,
                            .preimage_k = 6, .ridge = 1e-3, .neighbors = 8 };
        reducer_desc db = da;
        db.preimage_k = 12;
        db.ridge = 3e-2;
        assert_int_equal(reducer_fit(&da, X, n, n, d, &a, NULL), 0);
        assert_int_equal(reducer_fit(&db, X, n, n, d, &b, NULL), 0);
        double Y[12 * 4], Ya[12 * 5], Yb[12 * 5], Yc[12 * 5];
        assert_int_equal(reducer_project(a, Q, m, m, Y, m, NULL), 0);
        assert_int_equal(reducer_reconstruct_pre(a, 12, 3e-2, 3, Y, m, m, Ya, m, NULL), 0);
        assert_int_equal(reducer_reconstruct(b, 3, Y, m, m, Yb, m, NULL), 0);
        assert_int_equal(reducer_reconstruct(a, 3, Y, m, m, Yc, m, NULL), 0);
        double diff_ab = 0, diff_ac = 0;
        for (int i = 0; i < m * d; i++) {
            diff_ab = fmax(diff_ab, fabs(Ya[i] - Yb[i]));
            diff_ac = fmax(diff_ac, fabs(Ya[i] - Yc[i]));
        }
        assert_true(diff_ab == 0.0);
        /* and the parameters did matter */
        assert_true(diff_ac > 1e-9);
        reducer_destroy(a);
        reducer_destroy(b);
    }
    free(X);
    free(Q);
}

/* The batched fixed point agrees with one call per query. */
static void test_fixed_point_batch(void **state)
{
    (void)state;
    int n = 70, d = 4, m = 9;
    double *X = random_poses(n, d, 11), *Z0 = random_poses(m, d, 12);
    double *G = malloc(sizeof *G * (size_t)m * n);
    unsigned long long seed = 5;
    la_randn(&seed, G, (size_t)m * n);
    for (int i = 0; i < m * n; i++)
        G[i] = fabs(G[i]) / n;
    double *Zb = malloc(sizeof *Zb * (size_t)m * d);
    memcpy(Zb, Z0, sizeof *Zb * (size_t)m * d);
    int it = preimage_fixed_point_batch(X, n, n, d, G, m, m, 8.0, 200, 1e-10, Zb, m, NULL);
    assert_true(it > 1);
    for (int q = 0; q < m; q++) {
        double g[70], z[4];
        for (int i = 0; i < n; i++)
            g[i] = G[q + (size_t)i * m];
        for (int c = 0; c < d; c++)
            z[c] = Z0[q + (size_t)c * m];
        assert_true(preimage_fixed_point(X, n, n, d, g, 8.0, 200, 1e-10, z, NULL) >= 1);
        for (int c = 0; c < d; c++)
            assert_float_equal(Zb[q + (size_t)c * m], z[c], 1e-6 * (1 + fabs(z[c])));
    }
    free(X);
    free(Z0);
    free(G);
    free(Zb);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_reconstruct_pre_equals_refit),
        cmocka_unit_test(test_fixed_point_batch),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
