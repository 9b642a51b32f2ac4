/* reducer: the dispatch layer (names, defaults, stats, truncation, errors). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/la.h"
#include "analysis/reducer.h"
#include "tests/analysis/helpers.h"

static void test_names(void **state)
{
    (void)state;
    assert_string_equal(reducer_method_name(REDUCER_PCA), "pca");
    assert_string_equal(reducer_method_name(REDUCER_KPCA), "kpca");
    assert_string_equal(reducer_method_name(REDUCER_ISOMAP), "isomap");
    assert_string_equal(reducer_method_name((reducer_method)42), "?");
}

static void test_null_and_bad(void **state)
{
    (void)state;
    assert_int_equal(reducer_rank(NULL), 0);
    reducer_destroy(NULL);
    reducer_stats st = {.build_s = 5};
    reducer_get_stats(NULL, &st);
    assert_true(st.build_s == 0 && st.sigma == 0 && st.neighbors == 0);
    double X[6] = {0};
    reducer *r = (reducer *)&r;
    mr_err err = {0};
    assert_int_equal(reducer_fit(NULL, X, 3, 3, 2, &r, &err), MR_EARG);
    assert_null(r);
    assert_int_equal(reducer_fit(&(reducer_desc){.method = (reducer_method)9}, X, 3, 3, 2, &r, &err), MR_EARG);
    assert_non_null(strstr(err.msg, "unknown method 9"));
    assert_int_equal(reducer_project(NULL, X, 3, 3, X, 3, &err), MR_EARG);
    double ratio[2];
    assert_int_equal(reducer_explained_variance(NULL, ratio, 2), MR_EARG);
}

static void test_defaults_and_truncation(void **state)
{
    (void)state;
    int n = 120, d = 6;
    double *X = randn_points(n, d, 2);
    for (int i = 0; i < n; i++) /* a curve plus noise, so Isomap's graph is connected */
        for (int c = 0; c < d; c++)
            X[i + c * n] = 0.05 * X[i + c * n] + sin(0.05 * i * (c + 1));
    reducer_method ms[3] = {REDUCER_PCA, REDUCER_KPCA, REDUCER_ISOMAP};
    for (int t = 0; t < 3; t++) {
        reducer *r = NULL;
        mr_err err = {0};
        int rc = reducer_fit(&(reducer_desc){.method = ms[t], .r = 5}, X, n, n, d, &r, &err);
        if (rc < 0)
            print_message("%s\n", err.msg);
        assert_int_equal(rc, 0);
        assert_int_equal(reducer_rank(r), 5);
        assert_int_equal(reducer_dim(r), d);
        reducer_stats st;
        reducer_get_stats(r, &st);
        assert_true(st.total_fit_s > 0);
        if (ms[t] == REDUCER_KPCA)
            assert_true(st.sigma > 0);
        if (ms[t] == REDUCER_ISOMAP)
            assert_int_equal(st.neighbors, 10);
        double ratio[7];
        assert_int_equal(reducer_explained_variance(r, ratio, 7), 5);
        for (int c = 1; c < 5; c++)
            assert_true(ratio[c] <= ratio[c - 1] && ratio[c] > 0);
        assert_true(ratio[5] == 0 && ratio[6] == 0);
        /* Truncation: reconstructing from rr columns ignores the rest. */
        double *Y = malloc((size_t)n * 5 * sizeof *Y), *A = malloc((size_t)n * d * sizeof *A),
               *B = malloc((size_t)n * d * sizeof *B);
        assert_int_equal(reducer_project(r, X, n, n, Y, n, &err), 0);
        assert_int_equal(reducer_reconstruct(r, 3, Y, n, n, A, n, &err), 0);
        for (int i = 3 * n; i < 5 * n; i++)
            Y[i] = 1e6;
        assert_int_equal(reducer_reconstruct(r, 3, Y, n, n, B, n, &err), 0);
        assert_memory_equal(A, B, (size_t)n * d * sizeof *A);
        assert_int_equal(reducer_reconstruct(r, 6, Y, n, n, B, n, &err), MR_EARG);
        assert_int_equal(reducer_reconstruct(r, 0, Y, n, n, B, n, &err), MR_EARG);
        free(Y);
        free(A);
        free(B);
        reducer_destroy(r);
    }
    free(X);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_names),
        cmocka_unit_test(test_null_and_bad),
        cmocka_unit_test(test_defaults_and_truncation),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
