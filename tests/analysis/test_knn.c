/* knn: the k smallest of a strided row, neighbours on hand-placed points,
 * exact distances, components and the smallest connecting k. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "analysis/knn.h"

/* Points on a line: 0, 1, 3, 6, 10 (one column). */
static const double LINE[5] = {0, 1, 3, 6, 10};

static void test_select(void **state)
{
    (void)state;
    /* Every other entry of v (stride 2): 5, 1, 4, 1, 9, 2; index 4 (9)
     * skipped; the tie at 1 keeps the lower index first. */
    double v[12] = {5, -1, 1, -1, 4, -1, 1, -1, 9, -1, 2, -1}, val[3];
    int idx[3];
    knn_select(v, 2, 6, 3, 4, idx, val);
    assert_int_equal(idx[0], 1);
    assert_int_equal(idx[1], 3);
    assert_int_equal(idx[2], 5);
    assert_true(val[0] == 1 && val[1] == 1 && val[2] == 2);
    knn_select(v, 2, 6, 2, 1, idx, val);
    assert_int_equal(idx[0], 3);
    assert_int_equal(idx[1], 5);
}

static void test_graph_line(void **state)
{
    (void)state;
    int idx[10];
    double dist[10];
    assert_int_equal(knn_graph(LINE, 5, 5, 1, 2, idx, dist, NULL), 0);
    /* nearest two of each, self excluded */
    int want[10] = {1, 2, /* 0: 1 (1), 3 (2) */ 0, 2, /* 1: 0 (1), 3 (2) */ 1, 0, /* 3: 1 (2), 0 (3) */
                    2, 4, /* 6: 3 (3), 10 (4) */ 3, 2 /* 10: 6 (4), 3 (7) */};
    double wantd[10] = {1, 3, 1, 2, 2, 3, 3, 4, 4, 7}; /* 3: tie 0 / 6 at 3, lower index first */
    for (int i = 0; i < 10; i++) {
        assert_int_equal(idx[i], want[i]);
        assert_true(dist[i] == wantd[i]);
    }
    assert_int_equal(knn_components(5, 2, idx, NULL, NULL), 1);
}

static void test_query_includes_self_exactly(void **state)
{
    (void)state;
    /* Large offsets: the Gram trick alone would leave rounding noise, the
     * recomputed distance of a pose to itself is exactly 0. */
    double X[6] = {1000.1, 1000.2, 1003.7, -2000.3, -2000.1, -1999.2}; /* 3 poses x 2 */
    int idx[2];
    double dist[2];
    double q[2] = {1000.2, -2000.1};
    assert_int_equal(knn_query(X, 3, 3, 2, q, 1, 1, 2, idx, dist, NULL), 0);
    assert_int_equal(idx[0], 1);
    assert_true(dist[0] == 0.0);
    assert_int_equal(idx[1], 0);
    assert_true(fabs(dist[1] - sqrt(0.01 + 0.04)) < 1e-12);
}

static void test_components_and_min_k(void **state)
{
    (void)state;
    /* Two pairs far apart plus a singleton: {0, 1}, {2, 3}, {4}. */
    double X[5] = {0, 1, 100, 101, 300};
    int idx[5], labels[5];
    assert_int_equal(knn_graph(X, 5, 5, 1, 1, idx, NULL, NULL), 0);
    assert_int_equal(knn_components(5, 1, idx, labels, NULL), 2); /* 4's nearest is 3 */
    assert_int_equal(labels[0], labels[1]);
    assert_int_equal(labels[2], labels[3]);
    assert_int_equal(labels[3], labels[4]);
    assert_true(labels[0] != labels[2]);
    int kmin = 0;
    assert_int_equal(knn_min_connecting_k(X, 5, 5, 1, &kmin, NULL), 0);
    /* k = 2: the second neighbour of pose 1 is pose 2 (99 away), which joins the two groups */
    assert_int_equal(kmin, 2);
}

static void test_bad_args(void **state)
{
    (void)state;
    int idx[5];
    mr_err err = {0};
    assert_int_equal(knn_graph(LINE, 5, 5, 1, 5, idx, NULL, &err), MR_EARG);
    assert_non_null(strstr(err.msg, "k <= n - 1"));
    assert_int_equal(knn_query(LINE, 5, 5, 1, LINE, 5, 5, 6, idx, NULL, &err), MR_EARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_select),
        cmocka_unit_test(test_graph_line),
        cmocka_unit_test(test_query_includes_self_exactly),
        cmocka_unit_test(test_components_and_min_k),
        cmocka_unit_test(test_bad_args),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
