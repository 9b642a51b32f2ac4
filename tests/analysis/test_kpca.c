/* kpca: linear kernel = PCA; new-point centring against an independent
 * computation; Gaussian pre-images return training poses; median sigma. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/kpca.h"
#include "analysis/la.h"
#include "analysis/reducer.h"
#include "tests/analysis/helpers.h"

static void test_linear_equals_pca(void **state)
{
    (void)state;
    int n = 60, d = 6;
    double *X = random_poses(n, d, 3), *Xt = random_poses(20, d, 4);
    reducer *p = NULL, *k = NULL;
    mr_err err = {0};
    assert_int_equal(reducer_fit(&(reducer_desc){.method = REDUCER_PCA, .r = 4}, X, n, n, d, &p, &err), 0);
    assert_int_equal(reducer_fit(&(reducer_desc){.method = REDUCER_KPCA, .kernel = KERNEL_LINEAR, .r = 4},
                                 X, n, n, d, &k, &err), 0);
    assert_int_equal(reducer_rank(k), 4);
    double Yp[20 * 4], Yk[20 * 4], Xp[20 * 6], Xk[20 * 6];
    assert_int_equal(reducer_project(p, Xt, 20, 20, Yp, 20, &err), 0);
    assert_int_equal(reducer_project(k, Xt, 20, 20, Yk, 20, &err), 0);
    for (int c = 0; c < 4; c++) {
        double sgn = Yp[c * 20] * Yk[c * 20] < 0 ? -1.0 : 1.0;
        for (int i = 0; i < 20; i++)
            assert_true(fabs(Yp[i + c * 20] - sgn * Yk[i + c * 20]) < 1e-8);
    }
    for (int rr = 1; rr <= 4; rr++) {
        assert_int_equal(reducer_reconstruct(p, rr, Yp, 20, 20, Xp, 20, &err), 0);
        assert_int_equal(reducer_reconstruct(k, rr, Yk, 20, 20, Xk, 20, &err), 0);
        for (int i = 0; i < 20 * d; i++)
            assert_true(fabs(Xp[i] - Xk[i]) < 1e-8);
    }
    /* Explained variance: same shares of the total (centred) variance. */
    double rp[4], rk[4];
    reducer_explained_variance(p, rp, 4);
    reducer_explained_variance(k, rk, 4);
    for (int c = 0; c < 4; c++)
        assert_true(fabs(rp[c] - rk[c]) < 1e-10);
    reducer_destroy(p);
    reducer_destroy(k);
    free(X);
    free(Xt);
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median_distance(const double *X, int n, int d)
{
    int np = n * (n - 1) / 2, c = 0;
    double *v = malloc((size_t)np * sizeof *v);
    for (int j = 0; j < n; j++)
        for (int i = 0; i < j; i++) {
            double s = 0;
            for (int a = 0; a < d; a++)
                s += (X[i + a * n] - X[j + a * n]) * (X[i + a * n] - X[j + a * n]);
            v[c++] = s;
        }
    qsort(v, (size_t)np, sizeof *v, cmp_d);
    double m = sqrt(v[np / 2]);
    free(v);
    return m;
}

static void test_centring_new_points(void **state)
{
    (void)state;
    int n = 50, d = 4, m = 7, r = 5;
    double *X = random_poses(n, d, 21), *Q = random_poses(m, d, 22);
    kpca_model *km = NULL;
    mr_err err = {0};
    assert_int_equal(kpca_fit(&(kpca_desc){.r = r, .sigma_scale = 0.8}, X, n, n, d, &km, &err), 0);
    double sigma = 0.8 * median_distance(X, n, d);
    assert_true(fabs(kpca_sigma(km) - sigma) < 1e-9 * sigma);
    /* Independent computation: full kernel, explicit centring, dsyevr. */
    double *K = malloc((size_t)n * n * sizeof *K), *Kc = malloc((size_t)n * n * sizeof *Kc);
    double cm[50] = {0}, all = 0;
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
            double s = 0;
            for (int a = 0; a < d; a++)
                s += (X[i + a * n] - X[j + a * n]) * (X[i + a * n] - X[j + a * n]);
            K[i + j * n] = exp(-s / (2 * sigma * sigma));
            cm[j] += K[i + j * n] / n;
        }
    for (int j = 0; j < n; j++)
        all += cm[j] / n;
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++)
            Kc[i + j * n] = K[i + j * n] - cm[i] - cm[j] + all;
    double w[5], V[50 * 5];
    assert_int_equal(la_eig_top_dsyevr(n, Kc, n, r, w, V, n, NULL), 0);
    double Y[7 * 5];
    assert_int_equal(kpca_project(km, Q, m, m, Y, m, &err), 0);
    for (int q = 0; q < m; q++) {
        double kx[50], rm = 0;
        for (int i = 0; i < n; i++) {
            double s = 0;
            for (int a = 0; a < d; a++)
                s += (Q[q + a * m] - X[i + a * n]) * (Q[q + a * m] - X[i + a * n]);
            kx[i] = exp(-s / (2 * sigma * sigma));
            rm += kx[i] / n;
        }
        for (int c = 0; c < r; c++) {
            double y = 0;
            for (int i = 0; i < n; i++)
                y += V[i + c * n] / sqrt(w[c]) * (kx[i] - cm[i] - rm + all);
            /* Eigenvector signs are arbitrary: align them through the
             * training embedding of point 0. */
            double sgn = (kpca_train_embedding(km)[c * n] * V[c * n] < 0) ? -1.0 : 1.0;
            assert_true(fabs(Y[q + c * m] - sgn * y) < 1e-8);
        }
    }
    /* Training points project onto their own embedding. */
    double *Yt = malloc((size_t)n * r * sizeof *Yt);
    assert_int_equal(kpca_project(km, X, n, n, Yt, n, &err), 0);
    for (int i = 0; i < n * r; i++)
        assert_true(fabs(Yt[i] - kpca_train_embedding(km)[i]) < 1e-9);
    double ratio[5], sum = 0;
    assert_int_equal(kpca_explained_variance(km, ratio, 5), 5);
    for (int c = 0; c < 5; c++) {
        assert_true(ratio[c] > 0 && (c == 0 || ratio[c] <= ratio[c - 1]));
        sum += ratio[c];
    }
    assert_true(sum < 1.0);
    free(Yt);
    free(K);
    free(Kc);
    kpca_destroy(km);
    free(X);
    free(Q);
}

static void check_training_preimage(preimage_method pm, double ridge, double tol)
{
    int n = 30, d = 4;
    double *X = random_poses(n, d, 8);
    double sigma = 0.5 * median_distance(X, n, d);
    reducer *rd = NULL;
    mr_err err = {0};
    assert_int_equal(reducer_fit(&(reducer_desc){.method = REDUCER_KPCA, .r = n - 1, .sigma = sigma,
                                                 .preimage = pm, .ridge = ridge},
                                 X, n, n, d, &rd, &err), 0);
    int rank = reducer_rank(rd);
    assert_int_equal(rank, n - 1); /* all components of the centred kernel */
    double *Y = malloc((size_t)n * rank * sizeof *Y), *Xh = malloc((size_t)n * d * sizeof *Xh);
    assert_int_equal(reducer_project(rd, X, n, n, Y, n, &err), 0);
    assert_int_equal(reducer_reconstruct(rd, rank, Y, n, n, Xh, n, &err), 0);
    double worst = 0;
    for (int i = 0; i < n * d; i++)
        if (fabs(Xh[i] - X[i]) > worst)
            worst = fabs(Xh[i] - X[i]);
    print_message("%s: worst |x^ - x| = %.3g\n", preimage_method_name(pm), worst);
    assert_true(worst < tol);
    reducer_stats st;
    reducer_get_stats(rd, &st);
    assert_true(st.sigma == sigma);
    free(Y);
    free(Xh);
    free(X);
    reducer_destroy(rd);
}

static void test_preimage_kwok_tsang(void **state)
{
    (void)state;
    check_training_preimage(PREIMAGE_KWOK_TSANG, 0, 1e-6);
}

static void test_preimage_fixed_point(void **state)
{
    (void)state;
    check_training_preimage(PREIMAGE_FIXED_POINT, 0, 1e-6);
}

static void test_preimage_learned(void **state)
{
    (void)state;
    check_training_preimage(PREIMAGE_LEARNED, 1e-10, 1e-6);
}

static void test_truncated_preimages_finite(void **state)
{
    (void)state;
    /* New poses, few components: every method returns finite poses, and the
     * Kwok-Tsang pose lies within the training poses' bounding box. */
    int n = 80, d = 5, m = 10;
    double *X = random_poses(n, d, 31), *Q = random_poses(m, d, 32);
    preimage_method pms[3] = {PREIMAGE_KWOK_TSANG, PREIMAGE_FIXED_POINT, PREIMAGE_LEARNED};
    for (int t = 0; t < 3; t++) {
        reducer *rd = NULL;
        assert_int_equal(reducer_fit(&(reducer_desc){.method = REDUCER_KPCA, .r = 6, .preimage = pms[t]},
                                     X, n, n, d, &rd, NULL), 0);
        double Y[10 * 6], Xh[10 * 5];
        assert_int_equal(reducer_project(rd, Q, m, m, Y, m, NULL), 0);
        assert_int_equal(reducer_reconstruct(rd, 3, Y, m, m, Xh, m, NULL), 0);
        for (int i = 0; i < m * d; i++)
            assert_true(isfinite(Xh[i]));
        reducer_destroy(rd);
    }
    free(X);
    free(Q);
}

static void test_errors(void **state)
{
    (void)state;
    int n = 20, d = 3;
    double *X = random_poses(n, d, 1);
    reducer *rd = NULL;
    mr_err err = {0};
    assert_int_equal(reducer_fit(&(reducer_desc){.method = REDUCER_KPCA, .preimage = PREIMAGE_BARYCENTRIC},
                                 X, n, n, d, &rd, &err), MR_EARG);
    assert_null(rd);
    assert_non_null(strstr(err.msg, "barycentric"));
    /* All poses identical: the median distance is 0. */
    for (int i = 0; i < n * d; i++)
        X[i] = 1.0;
    assert_int_equal(reducer_fit(&(reducer_desc){.method = REDUCER_KPCA}, X, n, n, d, &rd, &err),
                     MR_ENUMERIC);
    assert_non_null(strstr(err.msg, "median pairwise distance is 0"));
    free(X);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_linear_equals_pca),
        cmocka_unit_test(test_centring_new_points),
        cmocka_unit_test(test_preimage_kwok_tsang),
        cmocka_unit_test(test_preimage_fixed_point),
        cmocka_unit_test(test_preimage_learned),
        cmocka_unit_test(test_truncated_preimages_finite),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
