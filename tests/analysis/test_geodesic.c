/* geodesic: all-pairs shortest paths against Floyd-Warshall on the same
 * symmetrised k-NN graph, the same bits whatever the thread count,
 * unreachable nodes at infinity, bad arguments. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/geodesic.h"
#include "analysis/knn.h"
#include "analysis/la.h"
#include "tests/analysis/helpers.h"

/* Floyd-Warshall over the symmetrised graph of the lists idx/dist. */
static double *floyd_warshall(int n, int k, const int *idx, const double *dist)
{
    double *F = malloc((size_t)n * n * sizeof *F);
    for (int i = 0; i < n * n; i++)
        F[i] = INFINITY;
    for (int i = 0; i < n; i++) {
        F[i + i * n] = 0;
        for (int j = 0; j < k; j++) {
            int t = idx[i * k + j];
            F[i + t * n] = F[t + i * n] = dist[i * k + j];
        }
    }
    for (int m = 0; m < n; m++)
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++)
                if (F[i + m * n] + F[m + j * n] < F[i + j * n])
                    F[i + j * n] = F[i + m * n] + F[m + j * n];
    return F;
}

static void test_floyd_warshall_and_threads(void **state)
{
    (void)state;
    /* Dijkstra rows and Bellman-equation rows against Floyd-Warshall; one,
     * three and eight threads give the same bits. */
    int n = 150, d = 3, k = 5;
    double *X = randn_points(n, d, 77);
    int *idx = malloc((size_t)n * k * sizeof *idx);
    double *dist = malloc((size_t)n * k * sizeof *dist);
    assert_int_equal(knn_graph(X, n, n, d, k, idx, dist, NULL), 0);
    assert_int_equal(knn_components(n, k, idx, NULL, NULL), 1);
    double *F = floyd_warshall(n, k, idx, dist);
    double *D1 = malloc((size_t)n * n * sizeof *D1), *D = malloc((size_t)n * n * sizeof *D);
    assert_int_equal(geodesic_all_pairs(n, k, idx, dist, 1, D1, NULL), 0);
    for (int i = 0; i < n * n; i++)
        assert_true(fabs(D1[i] - F[i]) <= 1e-12 * (1 + F[i]));
    int threads[2] = {3, 8};
    for (int t = 0; t < 2; t++) {
        assert_int_equal(geodesic_all_pairs(n, k, idx, dist, threads[t], D, NULL), 0);
        assert_memory_equal(D, D1, (size_t)n * n * sizeof *D);
    }
    free(X);
    free(idx);
    free(dist);
    free(F);
    free(D1);
    free(D);
}

static void test_unreachable(void **state)
{
    (void)state;
    /* Two clusters of 4 points on a line, k = 2: no edge between them. */
    int n = 8, k = 2;
    double X[8] = {0, 1, 2, 3, 100, 101, 102, 103};
    int idx[16];
    double dist[16];
    assert_int_equal(knn_graph(X, n, n, 1, k, idx, dist, NULL), 0);
    double D[64];
    assert_int_equal(geodesic_all_pairs(n, k, idx, dist, 2, D, NULL), 0);
    for (int s = 0; s < n; s++)
        for (int t = 0; t < n; t++) {
            double want = (s < 4) == (t < 4) ? fabs(X[s] - X[t]) : INFINITY;
            assert_true(D[t + s * n] == want);
        }
}

static void test_bad_arguments(void **state)
{
    (void)state;
    int idx[1] = {0};
    double dist[1] = {0}, D[1];
    mr_err err = {0};
    assert_int_equal(geodesic_all_pairs(0, 1, idx, dist, 1, D, &err), MR_EARG);
    assert_non_null(strstr(err.msg, "geodesic_all_pairs"));
    assert_int_equal(geodesic_all_pairs(1, 1, NULL, dist, 1, D, NULL), MR_EARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_floyd_warshall_and_threads),
        cmocka_unit_test(test_unreachable),
        cmocka_unit_test(test_bad_arguments),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
