/* knn with an index (analysis/knn.h) against brute force, on real poses:
 * every vendored CMU motion (data/cmu/subjects/, 19 AMC files, 10,237 frames
 * at 120 fps) as d = 60 Euler features (every DOF but root TX and TZ):
 * - the exact kd-tree (KNN_TREE) gives brute force's neighbour distances bit
 *   for bit, in the graph and for held-out queries, and the same neighbours
 *   except among exact ties;
 * - the approximate forest (KNN_FOREST) finds at least 75 % of the true 10
 *   neighbours (measured 88-91 % on CMU poses: bench/bench_knn.c);
 * - KNN_AUTO switches at KNN_INDEX_MIN_N rows and KNN_INDEX_MIN_Q queries:
 *   below, byte for byte the brute-force result; at 10,237 rows, the tree's;
 * - knn_min_connecting_k (O(n k) memory) gives the answer of the old
 *   all-pairs version, kept here as the reference.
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

#include "analysis/knn.h"
#include "core/fileio.h"

#define DIM 60
#define K 10

static const char *const MOTIONS[] = {
    "02/02_01", "02/02_02", "07/07_01", "07/07_02", "07/07_03", "07/07_04", "07/07_05",
    "07/07_06", "07/07_07", "07/07_08", "07/07_09", "07/07_10", "07/07_11", "08/08_01",
    "08/08_08", "09/09_06", "10/10_04", "131/131_04", "135/135_06",
};
#define NMOTIONS (int)(sizeof MOTIONS / sizeof MOTIONS[0])

typedef struct rows {
    double *v; /* row-major, n x DIM */
    int n, cap;
} rows;

/* The values of one AMC frame: after each bone name its numbers, in file
 * order; the root's first and third (TX, TZ) left out. Returns the count. */
static int frame_values(char **pp, const char *end, double *out)
{
    char *p = *pp;
    int nv = 0;
    while (p < end && !isdigit((unsigned char)*p)) { /* one "bone v v v" line */
        char *eol = memchr(p, '\n', (size_t)(end - p));
        if (!eol)
            eol = (char *)end;
        int root = strncmp(p, "root ", 5) == 0, j = 0;
        char *s = p;
        while (s < eol && !isspace((unsigned char)*s))
            s++;
        for (char *e;; s = e, j++) {
            double x = strtod(s, &e);
            if (e == s || e > eol)
                break;
            if (!(root && (j == 0 || j == 2)) && nv < DIM + 1)
                out[nv++] = x;
        }
        p = eol + (eol < end);
    }
    *pp = p;
    return nv;
}

static void add_file(rows *R, const char *name)
{
    char path[128], *buf = NULL;
    size_t len = 0;
    snprintf(path, sizeof path, "data/cmu/subjects/%s.amc", name);
    assert_int_equal(fio_read_file(path, &buf, &len, NULL), 0);
    char *p = strstr(buf, ":DEGREES");
    assert_non_null(p);
    const char *end = buf + len;
    while (p < end) {
        char *eol = memchr(p, '\n', (size_t)(end - p));
        p = eol ? eol + 1 : (char *)end;
        if (p >= end || !isdigit((unsigned char)*p))
            continue;
        p = memchr(p, '\n', (size_t)(end - p)); /* the frame number's line */
        if (!p)
            break;
        p++;
        if (R->n == R->cap) {
            R->cap = R->cap ? 2 * R->cap : 4096;
            R->v = realloc(R->v, (size_t)R->cap * DIM * sizeof *R->v);
            assert_non_null(R->v);
        }
        assert_int_equal(frame_values(&p, end, R->v + (size_t)R->n * DIM), DIM);
        R->n++;
        p--; /* back onto the newline before the next frame number */
    }
    free(buf);
}

/* Column-major n x DIM of rows first .. first + n - 1. */
static double *columns(const rows *R, int first, int n)
{
    double *X = malloc((size_t)n * DIM * sizeof *X);
    assert_non_null(X);
    for (int i = 0; i < n; i++)
        for (int c = 0; c < DIM; c++)
            X[i + (size_t)c * n] = R->v[(size_t)(first + i) * DIM + c];
    return X;
}

static rows ALL; /* every vendored motion, loaded once */

static int setup(void **state)
{
    (void)state;
    for (int i = 0; i < NMOTIONS; i++)
        add_file(&ALL, MOTIONS[i]);
    return ALL.n == 10237 ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    free(ALL.v);
    return 0;
}

/* Same distances bit for bit at every rank; the same neighbour wherever the
 * distance is not tied with another in the list. */
static void assert_same_neighbours(const int *ia, const double *da, const int *ib,
                                   const double *db, int m, int k)
{
    for (int q = 0; q < m; q++)
        for (int j = 0; j < k; j++) {
            size_t at = (size_t)q * k + j;
            assert_true(da[at] == db[at]);
            int tied = (j > 0 && da[at - 1] == da[at]) || (j < k - 1 && da[at + 1] == da[at]);
            if (!tied && ia[at] != ib[at])
                fail_msg("query %d rank %d: %d against %d (distance %.17g)", q, j, ia[at], ib[at],
                         da[at]);
        }
}

static void test_tree_graph_is_exact(void **state)
{
    (void)state;
    int n = 4000; /* subject 07's walks and more, every pose against the rest */
    double *X = columns(&ALL, 641, n), *de = malloc((size_t)n * K * sizeof *de);
    double *dt = malloc((size_t)n * K * sizeof *dt);
    int *ie = malloc((size_t)n * K * sizeof *ie), *it = malloc((size_t)n * K * sizeof *it);
    assert_true(de && dt && ie && it);
    assert_int_equal(knn_graph_desc(&(knn_desc){.mode = KNN_EXACT}, X, n, n, DIM, K, ie, de, NULL), 0);
    assert_int_equal(knn_graph_desc(&(knn_desc){.mode = KNN_TREE}, X, n, n, DIM, K, it, dt, NULL), 0);
    assert_same_neighbours(ie, de, it, dt, n, K);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < K; j++)
            assert_int_not_equal(it[(size_t)i * K + j], i); /* never itself */
    free(X);
    free(de);
    free(dt);
    free(ie);
    free(it);
}

static void test_tree_query_is_exact(void **state)
{
    (void)state;
    /* 07_01 (rows 641 .. 956) held out, queried against the 9,921 others. */
    int m = 316, n = ALL.n - m;
    double *Q = columns(&ALL, 641, m), *X = malloc((size_t)n * DIM * sizeof *X);
    double *A = columns(&ALL, 0, 641), *B = columns(&ALL, 957, n - 641);
    assert_non_null(X);
    for (int c = 0; c < DIM; c++) {
        memcpy(X + (size_t)c * n, A + (size_t)c * 641, 641 * sizeof *X);
        memcpy(X + (size_t)c * n + 641, B + (size_t)c * (n - 641), (size_t)(n - 641) * sizeof *X);
    }
    int ie[316 * K], it[316 * K];
    double de[316 * K], dt[316 * K];
    assert_int_equal(knn_query_desc(&(knn_desc){.mode = KNN_EXACT}, X, n, n, DIM, Q, m, m, K, ie,
                                    de, NULL), 0);
    assert_int_equal(knn_query_desc(&(knn_desc){.mode = KNN_TREE}, X, n, n, DIM, Q, m, m, K, it,
                                    dt, NULL), 0);
    assert_same_neighbours(ie, de, it, dt, m, K);
    assert_true(de[0] > 0.0); /* held out: no pose of 07_01 is among the others */
    free(Q);
    free(X);
    free(A);
    free(B);
}

static void test_forest_recall(void **state)
{
    (void)state;
    int n = 4000;
    double *X = columns(&ALL, 641, n);
    int *ie = malloc((size_t)n * K * sizeof *ie), *iff = malloc((size_t)n * K * sizeof *iff);
    assert_true(ie && iff);
    assert_int_equal(knn_graph_desc(&(knn_desc){.mode = KNN_EXACT}, X, n, n, DIM, K, ie, NULL, NULL), 0);
    assert_int_equal(knn_graph_desc(&(knn_desc){.mode = KNN_FOREST}, X, n, n, DIM, K, iff, NULL, NULL), 0);
    long hit = 0;
    for (int i = 0; i < n; i++)
        for (int a = 0; a < K; a++)
            for (int b = 0; b < K; b++)
                hit += iff[(size_t)i * K + a] == ie[(size_t)i * K + b];
    double recall = (double)hit / ((double)n * K);
    assert_true(recall >= 0.75);
    assert_true(recall < 1.0); /* approximate indeed: a bound, not exactness */
    free(X);
    free(ie);
    free(iff);
}

static void test_threshold(void **state)
{
    (void)state;
    assert_int_equal(knn_uses_index(NULL, KNN_INDEX_MIN_N - 1, 50000), 0);
    assert_int_equal(knn_uses_index(NULL, KNN_INDEX_MIN_N, KNN_INDEX_MIN_Q - 1), 0);
    assert_int_equal(knn_uses_index(NULL, KNN_INDEX_MIN_N, KNN_INDEX_MIN_Q), 1);
    assert_int_equal(knn_uses_index(&(knn_desc){.mode = KNN_EXACT}, 1 << 30, 1 << 30), 0);
    assert_int_equal(knn_uses_index(&(knn_desc){.mode = KNN_TREE}, 2, 1), 1);
    assert_int_equal(knn_uses_index(&(knn_desc){.mode = KNN_FOREST}, 2, 1), 1);

    /* Poses in groups of 20 identical ones, 10 neighbours each: every
     * choice of 10 twins is right, brute force keeps the lowest indices and
     * the tree others, so the result shows which search ran. Just below the
     * threshold knn_graph is brute force, byte for byte, and from it on the
     * tree. */
    for (int n = KNN_INDEX_MIN_N - 1; n <= KNN_INDEX_MIN_N; n++) {
        double *X = malloc((size_t)n * 2 * sizeof *X), *da = malloc((size_t)n * K * sizeof *da);
        double *db = malloc((size_t)n * K * sizeof *db), *dc = malloc((size_t)n * K * sizeof *dc);
        int *ia = malloc((size_t)n * K * sizeof *ia), *ib = malloc((size_t)n * K * sizeof *ib);
        int *ic = malloc((size_t)n * K * sizeof *ic);
        assert_true(X && da && db && dc && ia && ib && ic);
        for (int i = 0; i < n; i++) {
            X[i] = i / 20;
            X[i + n] = -3.0 * (i / 20);
        }
        assert_int_equal(knn_graph(X, n, n, 2, K, ia, da, NULL), 0);
        assert_int_equal(knn_graph_desc(&(knn_desc){.mode = KNN_EXACT}, X, n, n, 2, K, ib, db, NULL), 0);
        assert_int_equal(knn_graph_desc(&(knn_desc){.mode = KNN_TREE}, X, n, n, 2, K, ic, dc, NULL), 0);
        assert_memory_equal(db, dc, (size_t)n * K * sizeof *db); /* all zeros: twins */
        assert_true(memcmp(ib, ic, (size_t)n * K * sizeof *ib) != 0); /* different twins */
        int *want = n < KNN_INDEX_MIN_N ? ib : ic;
        assert_memory_equal(ia, want, (size_t)n * K * sizeof *ia);
        assert_memory_equal(da, db, (size_t)n * K * sizeof *da);
        free(X);
        free(da);
        free(db);
        free(dc);
        free(ia);
        free(ib);
        free(ic);
    }
}

/* The old knn_min_connecting_k: every point's full neighbour order by
 * exact distance (ties: lower index), j-th neighbours added until one
 * component is left. n^2 ints. */
static int old_min_k(const double *X, int n, int dim)
{
    int *ord = malloc((size_t)n * n * sizeof *ord), *par = malloc((size_t)n * sizeof *par);
    double *d = malloc((size_t)n * sizeof *d);
    assert_true(ord && par && d);
    for (int i = 0; i < n; i++) {
        int c = 0;
        for (int j = 0; j < n; j++) {
            d[j] = knn_dist(X, n, i, X, n, j, dim);
            if (j == i)
                continue;
            int p = c++; /* insertion by (distance, index) */
            while (p > 0 && d[ord[(size_t)i * n + p - 1]] > d[j]) {
                ord[(size_t)i * n + p] = ord[(size_t)i * n + p - 1];
                p--;
            }
            ord[(size_t)i * n + p] = j;
        }
    }
    int comps = n, kmin = n - 1;
    for (int i = 0; i < n; i++)
        par[i] = i;
    for (int j = 0; j < n - 1 && comps > 1; j++) {
        for (int i = 0; i < n; i++) {
            int a = i, b = ord[(size_t)i * n + j];
            while (par[a] != a)
                a = par[a];
            while (par[b] != b)
                b = par[b];
            if (a != b) {
                par[a > b ? a : b] = a < b ? a : b;
                comps--;
            }
        }
        if (comps == 1)
            kmin = j + 1;
    }
    free(ord);
    free(par);
    free(d);
    return kmin;
}

static void test_min_connecting_k(void **state)
{
    (void)state;
    /* Real poses of several motions (strided: each motion a chain, the
     * motions far apart), and the same with clusters pulled further apart,
     * so that k runs past the first kmax = 16. */
    for (int sc = 0; sc < 3; sc++) {
        int n = 400;
        double *X = malloc((size_t)n * DIM * sizeof *X);
        assert_non_null(X);
        for (int i = 0; i < n; i++) {
            int r = (int)((long)i * ALL.n / n), cl = i % (sc + 2);
            for (int c = 0; c < DIM; c++)
                X[i + (size_t)c * n] = ALL.v[(size_t)r * DIM + c] + (sc ? 1e4 * cl * (c == 0) : 0);
        }
        int want = old_min_k(X, n, DIM), got = -1;
        assert_int_equal(knn_min_connecting_k(X, n, n, DIM, &got, NULL), 0);
        assert_int_equal(got, want);
        if (sc > 0)
            assert_true(want > 16); /* the list was grown past its first size */
        free(X);
    }
    /* Two far clusters of 20 points: only k = 20 (every other point) joins. */
    double Y[40];
    for (int i = 0; i < 40; i++)
        Y[i] = (i < 20 ? 0 : 1e6) + i;
    int got = -1;
    assert_int_equal(knn_min_connecting_k(Y, 40, 40, 1, &got, NULL), 0);
    assert_int_equal(got, old_min_k(Y, 40, 1));
    assert_int_equal(got, 20);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tree_graph_is_exact),
        cmocka_unit_test(test_tree_query_is_exact),
        cmocka_unit_test(test_forest_recall),
        cmocka_unit_test(test_threshold),
        cmocka_unit_test(test_min_connecting_k),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
