/* study: on the real subject-07 walks, reconstruction error of the held-out
 * walk falls as the number of components grows, for PCA, Gaussian kernel PCA
 * (sigma = median distance; Kwok-Tsang, and also fixed-point and learned
 * pre-images) and Isomap (k = 10; barycentric, and also learned).
 *
 * Data: data/cmu/subjects/07/07.asf with 07_01..07_11.amc, resampled from 120
 * to 30 fps; the motion matrix holds every DOF except root TX and TZ (the
 * ground-plane path), frames in rows, degrees. Train on 07_02..07_11,
 * reconstruct 07_01 at r = 2, 5, 10, 20 from one fit at r = 20. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/metrics.h"
#include "analysis/reducer.h"
#include "model/amc.h"
#include "model/asf.h"
#include "model/motion.h"
#include "model/skel.h"

typedef struct study {
    mr_skel *skel;
    int dim;
    int *cols;     /* frame-vector index of each matrix column */
    double *train; /* ntrain x dim */
    int ntrain;
    double *test;  /* ntest x dim */
    int ntest;
} study;

/* Appends the frames of m (rows) to the column-major matrix being built in
 * rows[] (row-major scratch, grown). */
static void append_rows(const mr_motion *m, const int *cols, int dim, double **rows, int *n)
{
    int ndof = m->skel->ndof;
    *rows = realloc(*rows, (size_t)(*n + m->nframes) * dim * sizeof **rows);
    assert_non_null(*rows);
    for (int f = 0; f < m->nframes; f++)
        for (int c = 0; c < dim; c++)
            (*rows)[(size_t)(*n + f) * dim + c] = m->data[(size_t)f * ndof + cols[c]];
    *n += m->nframes;
}

static double *to_colmajor(const double *rows, int n, int dim)
{
    double *X = malloc((size_t)n * dim * sizeof *X);
    assert_non_null(X);
    for (int i = 0; i < n; i++)
        for (int c = 0; c < dim; c++)
            X[i + (size_t)c * n] = rows[(size_t)i * dim + c];
    return X;
}

static int setup(void **state)
{
    study *st = calloc(1, sizeof *st);
    mr_err err = {0};
    if (asf_load("data/cmu/subjects/07/07.asf", &st->skel, &err) < 0) {
        fprintf(stderr, "%s\n", err.msg);
        return -1;
    }
    int root = skel_find_bone(st->skel, "root");
    int tx = skel_dof_index(st->skel, root, MR_TX), tz = skel_dof_index(st->skel, root, MR_TZ);
    if (root < 0 || tx < 0 || tz < 0)
        return -1;
    st->cols = malloc((size_t)st->skel->ndof * sizeof *st->cols);
    for (int c = 0; c < st->skel->ndof; c++)
        if (c != tx && c != tz)
            st->cols[st->dim++] = c;
    double *trows = NULL, *erows = NULL;
    int nt = 0, ne = 0;
    for (int t = 1; t <= 11; t++) {
        char path[64];
        snprintf(path, sizeof path, "data/cmu/subjects/07/07_%02d.amc", t);
        mr_motion m = {0}, m30 = {0};
        if (amc_load(path, st->skel, 120, &m, &err) < 0 || motion_resample(&m, 30, &m30, &err) < 0) {
            fprintf(stderr, "%s\n", err.msg);
            motion_free(&m);
            return -1;
        }
        if (t == 1)
            append_rows(&m30, st->cols, st->dim, &erows, &ne);
        else
            append_rows(&m30, st->cols, st->dim, &trows, &nt);
        motion_free(&m);
        motion_free(&m30);
    }
    st->train = to_colmajor(trows, nt, st->dim);
    st->test = to_colmajor(erows, ne, st->dim);
    st->ntrain = nt;
    st->ntest = ne;
    free(trows);
    free(erows);
    *state = st;
    return 0;
}

static int teardown(void **state)
{
    study *st = *state;
    skel_destroy(st->skel);
    free(st->cols);
    free(st->train);
    free(st->test);
    free(st);
    return 0;
}

static void check_method(study *st, const reducer_desc *d)
{
    const int rs[4] = {2, 5, 10, 20};
    int n = st->ntest, dim = st->dim;
    reducer *rd = NULL;
    mr_err err = {0};
    int rc = reducer_fit(d, st->train, st->ntrain, st->ntrain, dim, &rd, &err);
    if (rc < 0)
        print_message("%s\n", err.msg);
    assert_int_equal(rc, 0);
    assert_int_equal(reducer_rank(rd), 20);
    double *Y = malloc((size_t)n * 20 * sizeof *Y), *Xh = malloc((size_t)n * dim * sizeof *Xh);
    assert_int_equal(reducer_project(rd, st->test, n, n, Y, n, &err), 0);
    double e[4];
    for (int t = 0; t < 4; t++) {
        assert_int_equal(reducer_reconstruct(rd, rs[t], Y, n, n, Xh, n, &err), 0);
        e[t] = metrics_angle_rms_deg(st->test, Xh, (size_t)n * dim);
        assert_true(isfinite(e[t]));
    }
    reducer_stats rs_ = {0};
    reducer_get_stats(rd, &rs_);
    print_message("%-6s %-11s train %d x %d, test 07_01 (%d frames): RMS angle error r=2 %.3f, r=5 %.3f, "
                  "r=10 %.3f, r=20 %.3f deg (fit %.3f s)\n",
                  reducer_method_name(d->method), preimage_method_name(d->preimage), st->ntrain, dim, n, e[0], e[1], e[2], e[3],
                  rs_.total_fit_s);
    /* Falls as r grows: every step non-increasing within 1 %, and r = 20
     * clearly better than r = 2. */
    for (int t = 1; t < 4; t++)
        assert_true(e[t] <= e[t - 1] * 1.01);
    assert_true(e[3] < 0.8 * e[0]);
    free(Y);
    free(Xh);
    reducer_destroy(rd);
}

static void test_pca_error_falls(void **state)
{
    check_method(*state, &(reducer_desc){.method = REDUCER_PCA, .r = 20});
}

static void test_kpca_error_falls(void **state)
{
    check_method(*state, &(reducer_desc){.method = REDUCER_KPCA, .r = 20});
}

static void test_isomap_error_falls(void **state)
{
    check_method(*state, &(reducer_desc){.method = REDUCER_ISOMAP, .r = 20, .neighbors = 10});
}

/* The other pre-images on the same data: the error falls with r too. */
static void test_kpca_fixed_point_error_falls(void **state)
{
    check_method(*state, &(reducer_desc){.method = REDUCER_KPCA, .r = 20, .preimage = PREIMAGE_FIXED_POINT});
}

static void test_kpca_learned_error_falls(void **state)
{
    check_method(*state, &(reducer_desc){.method = REDUCER_KPCA, .r = 20, .preimage = PREIMAGE_LEARNED});
}

static void test_isomap_learned_error_falls(void **state)
{
    check_method(*state, &(reducer_desc){.method = REDUCER_ISOMAP, .r = 20, .neighbors = 10,
                                         .preimage = PREIMAGE_LEARNED});
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pca_error_falls),
        cmocka_unit_test(test_kpca_error_falls),
        cmocka_unit_test(test_isomap_error_falls),
        cmocka_unit_test(test_kpca_fixed_point_error_falls),
        cmocka_unit_test(test_kpca_learned_error_falls),
        cmocka_unit_test(test_isomap_learned_error_falls),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
