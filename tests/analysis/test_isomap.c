/* isomap: circle and Swiss roll parameters recovered (Spearman > 0.99),
 * out-of-sample maps training poses to their own embedding, a disconnected
 * graph is reported with its component count and the k that connects it,
 * pre-images of training embeddings. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/isomap.h"
#include "analysis/knn.h"
#include "analysis/la.h"
#include "analysis/reducer.h"
#include "tests/analysis/helpers.h"

typedef struct rank_item {
    double v;
    int i;
} rank_item;

static int cmp_item(const void *a, const void *b)
{
    const rank_item *x = a, *y = b;
    return (x->v > y->v) - (x->v < y->v);
}

static void ranks(const double *v, int n, double *rk)
{
    rank_item *it = malloc((size_t)n * sizeof *it);
    for (int i = 0; i < n; i++)
        it[i] = (rank_item){v[i], i};
    qsort(it, (size_t)n, sizeof *it, cmp_item);
    for (int i = 0; i < n; i++)
        rk[it[i].i] = i;
    free(it);
}

static double spearman(const double *a, const double *b, int n)
{
    double *ra = malloc((size_t)n * sizeof *ra), *rb = malloc((size_t)n * sizeof *rb);
    ranks(a, n, ra);
    ranks(b, n, rb);
    double d2 = 0;
    for (int i = 0; i < n; i++)
        d2 += (ra[i] - rb[i]) * (ra[i] - rb[i]);
    free(ra);
    free(rb);
    return 1.0 - 6.0 * d2 / ((double)n * ((double)n * n - 1.0));
}

static double uniform(unsigned long long *s)
{
    double g[2];
    la_randn(s, g, 2);
    return 0.5 * (1.0 + erf(g[0] / sqrt(2.0))); /* normal -> uniform (0, 1) */
}

static void test_circle(void **state)
{
    (void)state;
    int n = 200, d = 3;
    double *X = malloc((size_t)n * d * sizeof *X), th[200];
    unsigned long long s = 17;
    for (int i = 0; i < n; i++) {
        /* jittered even sampling: a random gap wider than the 6-NN reach
         * would cut the loop, and Isomap would (rightly) unroll an arc */
        th[i] = 2 * M_PI * (i + 0.8 * uniform(&s)) / n;
        double x = 5 * cos(th[i]), y = 5 * sin(th[i]);
        /* a tilted plane in 3-D */
        X[i] = x;
        X[i + n] = 0.6 * y;
        X[i + 2 * n] = 0.8 * y;
    }
    reducer *rd = NULL;
    mr_err err = {0};
    assert_int_equal(reducer_fit(&(reducer_desc){.method = REDUCER_ISOMAP, .r = 2, .neighbors = 6},
                                 X, n, n, d, &rd, &err), 0);
    assert_int_equal(reducer_rank(rd), 2);
    double Y[200 * 2];
    assert_int_equal(reducer_project(rd, X, n, n, Y, n, &err), 0);
    /* Angle in the embedding = theta up to rotation and reflection. */
    double best = -1;
    for (int sg = -1; sg <= 1; sg += 2) {
        double phi[200], cs = 0, sn = 0;
        for (int i = 0; i < n; i++) {
            phi[i] = sg * atan2(Y[i + n], Y[i]);
            cs += cos(phi[i] - th[i]);
            sn += sin(phi[i] - th[i]);
        }
        double off = atan2(sn, cs);
        double unwrapped[200];
        for (int i = 0; i < n; i++) {
            double dd = remainder(phi[i] - off - th[i], 2 * M_PI);
            unwrapped[i] = th[i] + dd;
        }
        double rho = spearman(unwrapped, th, n), md = 0;
        for (int i = 0; i < n; i++)
            if (fabs(unwrapped[i] - th[i]) > md)
                md = fabs(unwrapped[i] - th[i]);
        if (rho > 0.9)
            assert_true(md < 0.1); /* the right orientation: every angle close */
        if (rho > best)
            best = rho;
    }
    print_message("circle: Spearman %.5f\n", best);
    assert_true(best > 0.99);
    /* cos and sin carry equal shares of the positive MDS spectrum, and the
     * shares of a subset of it sum to less than one. */
    double ratio[3];
    assert_int_equal(reducer_explained_variance(rd, ratio, 3), 2);
    print_message("circle: explained %.4f %.4f\n", ratio[0], ratio[1]);
    assert_true(fabs(ratio[0] - ratio[1]) < 0.01);
    assert_true(ratio[0] + ratio[1] < 1.0 && ratio[1] > 0.3);
    assert_true(ratio[2] == 0.0);
    reducer_destroy(rd);
    free(X);
}

static void test_swiss_roll(void **state)
{
    (void)state;
    int n = 1000, d = 3;
    double *X = malloc((size_t)n * d * sizeof *X), *t = malloc((size_t)n * sizeof *t);
    unsigned long long s = 23;
    for (int i = 0; i < n; i++) {
        t[i] = 1.5 * M_PI * (1 + 2 * uniform(&s));
        double h = 6 * uniform(&s);
        X[i] = t[i] * cos(t[i]);
        X[i + n] = h;
        X[i + 2 * n] = t[i] * sin(t[i]);
    }
    iso_model *m = NULL;
    mr_err err = {0};
    assert_int_equal(iso_fit(&(iso_desc){.r = 2, .neighbors = 8}, X, n, n, d, &m, &err), 0);
    const double *Y = iso_train_embedding(m);
    double rho = fabs(spearman(Y, t, n));
    print_message("swiss roll: |Spearman| of the leading coordinate vs t: %.5f\n", rho);
    assert_true(rho > 0.99);
    /* The Euclidean leading coordinate (PCA) does not unroll it. */
    reducer *p = NULL;
    double *Yp = malloc((size_t)n * sizeof *Yp);
    assert_int_equal(reducer_fit(&(reducer_desc){.method = REDUCER_PCA, .r = 1}, X, n, n, d, &p, NULL), 0);
    reducer_project(p, X, n, n, Yp, n, NULL);
    assert_true(fabs(spearman(Yp, t, n)) < 0.9);
    reducer_destroy(p);
    free(Yp);
    iso_destroy(m);
    free(X);
    free(t);
}

static void test_out_of_sample_training_points(void **state)
{
    (void)state;
    int n = 300, d = 5, r = 4;
    double *X = randn_points(n, d, 5);
    iso_model *m = NULL;
    mr_err err = {0};
    /* A tight eigen tolerance: this checks the out-of-sample formula, not the
     * solver's default accuracy. */
    assert_int_equal(iso_fit(&(iso_desc){.r = r, .neighbors = 10, .eig_tol = 1e-12}, X, n, n, d, &m, &err), 0);
    assert_int_equal(iso_rank(m), r);
    double *Y = malloc((size_t)n * r * sizeof *Y);
    assert_int_equal(iso_project(m, X, n, n, Y, n, &err), 0);
    const double *Yt = iso_train_embedding(m);
    double scale = 0, worst = 0;
    for (int i = 0; i < n * r; i++) {
        if (fabs(Yt[i]) > scale)
            scale = fabs(Yt[i]);
        if (fabs(Y[i] - Yt[i]) > worst)
            worst = fabs(Y[i] - Yt[i]);
    }
    print_message("out-of-sample: worst |y - y_train| = %.3g (scale %.3g)\n", worst, scale);
    assert_true(worst < 1e-8);
    /* A new pose lands near its nearest training pose's embedding. */
    double q[5], yq[4];
    for (int j = 0; j < d; j++)
        q[j] = X[7 + j * n] + 1e-4;
    assert_int_equal(iso_project(m, q, 1, 1, yq, 1, &err), 0);
    for (int c = 0; c < r; c++)
        assert_true(fabs(yq[c] - Yt[7 + c * n]) < 1e-2 * scale);
    /* Geodesics are symmetric and satisfy D >= Euclidean distance. */
    const double *D = iso_geodesics(m);
    for (int i = 0; i < n; i += 13)
        for (int j = 0; j < n; j += 11) {
            double e = 0;
            for (int c = 0; c < d; c++)
                e += (X[i + c * n] - X[j + c * n]) * (X[i + c * n] - X[j + c * n]);
            assert_true(fabs(D[i + j * n] - D[j + i * n]) < 1e-12 * (1 + D[i + j * n]));
            assert_true(D[i + j * n] >= sqrt(e) * (1 - 1e-12));
        }
    free(Y);
    iso_destroy(m);
    free(X);
}

static void test_disconnected(void **state)
{
    (void)state;
    /* Three clusters of 20 poses, far apart on a line: each point's 19 nearest
     * others are in its own cluster, so k = 20 is the first that connects. */
    int n = 60, d = 2;
    double X[120];
    randn_fill(X, 120, 9);
    for (int i = 0; i < n; i++)
        X[i] += 100.0 * (i / 20);
    reducer *rd = (reducer *)&rd;
    mr_err err = {0};
    assert_int_equal(reducer_fit(&(reducer_desc){.method = REDUCER_ISOMAP, .r = 2, .neighbors = 5},
                                 X, n, n, d, &rd, &err), MR_EGRAPH);
    assert_null(rd);
    assert_int_equal(err.code, MR_EGRAPH);
    assert_non_null(strstr(err.msg, "3 connected components"));
    assert_non_null(strstr(err.msg, "neighbors = 20"));
    /* And k = 20 does connect it. */
    assert_int_equal(reducer_fit(&(reducer_desc){.method = REDUCER_ISOMAP, .r = 2, .neighbors = 20},
                                 X, n, n, d, &rd, &err), 0);
    reducer_destroy(rd);
    /* Too many neighbours for the data. */
    assert_int_equal(reducer_fit(&(reducer_desc){.method = REDUCER_ISOMAP, .neighbors = 60},
                                 X, n, n, d, &rd, &err), MR_EARG);
    assert_non_null(strstr(err.msg, "60 neighbours"));
}

static void test_preimages(void **state)
{
    (void)state;
    /* Poses on a flat 2-D sheet in 4-D: geodesics are close to Euclidean
     * distances, the embedding is close to an isometric image of the sheet,
     * so barycentric weights that rebuild y rebuild the pose too. */
    int n = 400, d = 4, r = 2;
    double *X = malloc((size_t)n * d * sizeof *X);
    unsigned long long s = 41;
    for (int i = 0; i < n; i++) {
        double u = 10 * uniform(&s), v = 10 * uniform(&s);
        X[i] = 0.5 * u + 0.5 * v;
        X[i + n] = 0.5 * u - 0.5 * v;
        X[i + 2 * n] = 0.5 * u + 0.5 * v + 3;
        X[i + 3 * n] = -0.5 * u + 0.5 * v;
    }
    /* Held-out poses inside the sheet. */
    int m = 20;
    double Q[20 * 4];
    for (int i = 0; i < m; i++) {
        double u = 2 + 6 * uniform(&s), v = 2 + 6 * uniform(&s);
        Q[i] = 0.5 * u + 0.5 * v;
        Q[i + m] = 0.5 * u - 0.5 * v;
        Q[i + 2 * m] = 0.5 * u + 0.5 * v + 3;
        Q[i + 3 * m] = -0.5 * u + 0.5 * v;
    }
    preimage_method pms[2] = {PREIMAGE_BARYCENTRIC, PREIMAGE_LEARNED};
    for (int t = 0; t < 2; t++) {
        reducer *rd = NULL;
        mr_err err = {0};
        assert_int_equal(reducer_fit(&(reducer_desc){.method = REDUCER_ISOMAP, .r = r, .preimage = pms[t],
                                                     .ridge = t == 1 ? 1e-10 : 0},
                                     X, n, n, d, &rd, &err), 0);
        double Y[20 * 2], Xh[20 * 4];
        assert_int_equal(reducer_project(rd, Q, m, m, Y, m, &err), 0);
        assert_int_equal(reducer_reconstruct(rd, r, Y, m, m, Xh, m, &err), 0);
        double worst = 0;
        for (int i = 0; i < m * d; i++)
            if (fabs(Xh[i] - Q[i]) > worst)
                worst = fabs(Xh[i] - Q[i]);
        print_message("isomap %s: worst |x^ - x| on held-out sheet poses = %.3g (sheet size 10)\n",
                      preimage_method_name(pms[t]), worst);
        assert_true(worst < 0.25);
        reducer_destroy(rd);
    }
    reducer *rd = NULL;
    mr_err err = {0};
    assert_int_equal(reducer_fit(&(reducer_desc){.method = REDUCER_ISOMAP, .preimage = PREIMAGE_KWOK_TSANG},
                                 X, n, n, d, &rd, &err), MR_EARG);
    assert_non_null(strstr(err.msg, "kwok_tsang"));
    free(X);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_circle),
        cmocka_unit_test(test_swiss_roll),
        cmocka_unit_test(test_out_of_sample_training_points),
        cmocka_unit_test(test_disconnected),
        cmocka_unit_test(test_preimages),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
