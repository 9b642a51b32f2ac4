/* The landmark choices (analysis/landmarks.h): random, k-means++ seeding and
 * farthest-point sampling.
 * - each is deterministic: the same poses give the same landmarks (real
 *   poses: the 316 frames of the vendored walk 07_01), sorted, distinct;
 * - farthest point picks the extremes of a toy set (the two ends of a line,
 *   the four corners of a square with points inside);
 * - k-means++ spreads out: one landmark in each of four far-apart tight
 *   clusters, where the first four poses drawn at random are not;
 * - m >= n gives every pose; an unknown choice is MR_EARG.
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

#include "analysis/landmarks.h"
#include "core/err.h"

/* The DOF values of every frame of data/cmu/subjects/07/07_01.amc, root
 * translation left out: *X column-major n x d. */
static void walk_poses(double **X, int *n, int *d)
{
    FILE *f = fopen("data/cmu/subjects/07/07_01.amc", "r");
    assert_non_null(f);
    char line[1024];
    int cap = 1024, nv = 0, rows = -1, dd = 0;
    double *R = malloc((size_t)cap * 64 * sizeof *R);
    assert_non_null(R);
    while (fgets(line, sizeof line, f)) {
        if (isdigit((unsigned char)line[0])) {
            if (rows >= 0)
                dd = nv;
            rows++;
            nv = 0;
            assert_true(rows < cap);
            continue;
        }
        if (rows < 0 || !isalpha((unsigned char)line[0]))
            continue;
        int root = strncmp(line, "root ", 5) == 0, skip = root ? 3 : 0;
        char *p = strchr(line, ' ');
        while (p) {
            char *end;
            double v = strtod(p, &end);
            if (end == p)
                break;
            if (skip > 0)
                skip--;
            else
                R[(size_t)rows * 64 + nv++] = v;
            p = end;
        }
    }
    fclose(f);
    *n = rows + 1;
    *d = dd ? dd : nv;
    *X = malloc((size_t)*n * *d * sizeof **X);
    assert_non_null(*X);
    for (int i = 0; i < *n; i++)
        for (int j = 0; j < *d; j++)
            (*X)[i + (size_t)j * *n] = R[(size_t)i * 64 + j];
    free(R);
}

static void check_sorted_distinct(const int *idx, int m, int n)
{
    for (int l = 0; l < m; l++) {
        assert_true(idx[l] >= 0 && idx[l] < n);
        if (l)
            assert_true(idx[l] > idx[l - 1]);
    }
}

static void test_deterministic_on_walk(void **state)
{
    (void)state;
    double *X;
    int n, d;
    walk_poses(&X, &n, &d);
    assert_int_equal(n, 316);
    assert_int_equal(d, 59);
    const int ms[] = { 10, 50, 300 }; /* 10: 160 candidates of the 316 */
    for (int c = LANDMARKS_RANDOM; c <= LANDMARKS_FARTHEST; c++)
        for (int t = 0; t < 3; t++) {
            int a[300], b[300];
            assert_int_equal(landmarks_choose(c, X, n, n, d, ms[t], a), 0);
            assert_int_equal(landmarks_choose(c, X, n, n, d, ms[t], b), 0);
            assert_memory_equal(a, b, (size_t)ms[t] * sizeof *a);
            check_sorted_distinct(a, ms[t], n);
        }
    /* random is the old draw, kept byte for byte */
    int a[50], b[50];
    assert_int_equal(landmarks_choose(LANDMARKS_RANDOM, X, n, n, d, 50, a), 0);
    assert_int_equal(landmarks_pick(n, 50, b), 0);
    assert_memory_equal(a, b, sizeof a);
    /* the three choices differ */
    int k[50], f[50];
    assert_int_equal(landmarks_choose(LANDMARKS_KMEANSPP, X, n, n, d, 50, k), 0);
    assert_int_equal(landmarks_choose(LANDMARKS_FARTHEST, X, n, n, d, 50, f), 0);
    assert_true(memcmp(a, k, sizeof a) != 0 && memcmp(a, f, sizeof a) != 0 &&
                memcmp(k, f, sizeof k) != 0);
    free(X);
}

/* The farthest of the walk's poses from their mean is a landmark. */
static void test_farthest_takes_the_outlier(void **state)
{
    (void)state;
    double *X;
    int n, d;
    walk_poses(&X, &n, &d);
    double far = -1.0;
    int arg = -1;
    for (int i = 0; i < n; i++) {
        double s = 0.0;
        for (int j = 0; j < d; j++) {
            double mu = 0.0;
            for (int t = 0; t < n; t++)
                mu += X[t + (size_t)j * n];
            mu /= n;
            s += (X[i + (size_t)j * n] - mu) * (X[i + (size_t)j * n] - mu);
        }
        if (s > far) {
            far = s;
            arg = i;
        }
    }
    int idx[5];
    assert_int_equal(landmarks_choose(LANDMARKS_FARTHEST, X, n, n, d, 5, idx), 0);
    int found = 0;
    for (int l = 0; l < 5; l++)
        found |= idx[l] == arg;
    assert_true(found);
    free(X);
}

static void test_farthest_line_ends(void **state)
{
    (void)state;
    enum { N = 31 }; /* <= LANDMARKS_CAND_PER_M * 2: every pose is a candidate */
    double X[2 * N];
    for (int i = 0; i < N; i++) { /* x = a permutation of 0 .. 30, y = 0 */
        X[i] = (double)((i * 7) % N);
        X[N + i] = 0.0;
    }
    int lo = -1, hi = -1;
    for (int i = 0; i < N; i++) {
        if (X[i] == 0.0)
            lo = i;
        if (X[i] == 30.0)
            hi = i;
    }
    int idx[3];
    assert_int_equal(landmarks_choose(LANDMARKS_FARTHEST, X, N, N, 2, 2, idx), 0);
    assert_int_equal(idx[0], lo < hi ? lo : hi);
    assert_int_equal(idx[1], lo < hi ? hi : lo);
    /* a third: the middle of the line (x = 15) */
    assert_int_equal(landmarks_choose(LANDMARKS_FARTHEST, X, N, N, 2, 3, idx), 0);
    int mid = 0;
    for (int l = 0; l < 3; l++)
        mid |= X[idx[l]] == 15.0;
    assert_true(mid);
}

static void test_farthest_square_corners(void **state)
{
    (void)state;
    enum { G = 7, N = G * G }; /* <= LANDMARKS_CAND_PER_M * 4 */
    double X[2 * N];
    for (int i = 0; i < N; i++) { /* a 7 x 7 grid over [0, 6]^2 */
        X[i] = i % G;
        X[N + i] = i / G;
    }
    int idx[4];
    assert_int_equal(landmarks_choose(LANDMARKS_FARTHEST, X, N, N, 2, 4, idx), 0);
    const int corners[4] = { 0, G - 1, N - G, N - 1 };
    assert_memory_equal(idx, corners, sizeof corners);
}

/* Four clusters of 16 poses each (64 = LANDMARKS_CAND_PER_M * 4: all
 * candidates), within 0.01 of a corner of a square of side 100: k-means++
 * puts one landmark in each. */
static void test_kmeanspp_spreads(void **state)
{
    (void)state;
    enum { P = 16, N = 4 * P };
    double X[2 * N];
    unsigned s = 12345;
    for (int i = 0; i < N; i++) {
        int c = i % 4; /* interleaved, so index ranges say nothing */
        s = s * 1103515245u + 12345u;
        double jx = (double)(s >> 16 & 0x7fff) / 32768.0 * 0.01;
        s = s * 1103515245u + 12345u;
        double jy = (double)(s >> 16 & 0x7fff) / 32768.0 * 0.01;
        X[i] = 100.0 * (c & 1) + jx;
        X[N + i] = 100.0 * (c >> 1) + jy;
    }
    int idx[4], seen[4] = { 0 };
    assert_int_equal(landmarks_choose(LANDMARKS_KMEANSPP, X, N, N, 2, 4, idx), 0);
    for (int l = 0; l < 4; l++)
        seen[idx[l] % 4]++;
    for (int c = 0; c < 4; c++)
        assert_int_equal(seen[c], 1);
    /* random's first four of this set share a cluster (so the check above
     * is not what any choice gives) */
    int r[4], rs[4] = { 0 }, dup = 0;
    assert_int_equal(landmarks_choose(LANDMARKS_RANDOM, X, N, N, 2, 4, r), 0);
    for (int l = 0; l < 4; l++)
        dup |= ++rs[r[l] % 4] > 1;
    assert_true(dup);
}

/* Copies of the same pose: the greedy choices still return m distinct indices. */
static void test_duplicates(void **state)
{
    (void)state;
    enum { N = 20 };
    double X[N];
    for (int i = 0; i < N; i++)
        X[i] = i < 15 ? 1.0 : 2.0; /* two distinct values */
    for (int c = LANDMARKS_KMEANSPP; c <= LANDMARKS_FARTHEST; c++) {
        int idx[6];
        assert_int_equal(landmarks_choose(c, X, N, N, 1, 6, idx), 0);
        check_sorted_distinct(idx, 6, N);
        int hi = 0;
        for (int l = 0; l < 6; l++)
            hi |= X[idx[l]] == 2.0;
        assert_true(hi); /* both values are represented */
    }
}

static void test_all_and_bad(void **state)
{
    (void)state;
    double X[10] = { 0, 1, 2, 3, 4, 5, 6, 7, 8, 9 };
    for (int c = LANDMARKS_RANDOM; c <= LANDMARKS_FARTHEST; c++) {
        int idx[10];
        assert_int_equal(landmarks_choose(c, X, 10, 10, 1, 12, idx), 0);
        for (int i = 0; i < 10; i++)
            assert_int_equal(idx[i], i);
    }
    int idx[3];
    assert_int_equal(landmarks_choose(7, X, 10, 10, 1, 3, idx), MR_EARG);
    assert_string_equal(landmarks_choice_name(LANDMARKS_KMEANSPP), "kmeans++");
    assert_string_equal(landmarks_choice_name(LANDMARKS_FARTHEST), "farthest");
    assert_null(landmarks_choice_name(9));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_deterministic_on_walk),
        cmocka_unit_test(test_farthest_takes_the_outlier),
        cmocka_unit_test(test_farthest_line_ends),
        cmocka_unit_test(test_farthest_square_corners),
        cmocka_unit_test(test_kmeanspp_spreads),
        cmocka_unit_test(test_duplicates),
        cmocka_unit_test(test_all_and_bad),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
