/* Kwok-Tsang's neighbour search through the kd-tree (analysis/preimage.h,
 * preimage_kwok_tsang_gauss_search): the feature-space distance |y|^2 +
 * kcdiag_i - 2 y . y_i is the Euclidean distance from (y, 0) to (y_i,
 * sqrt(kcdiag_i - |y_i|^2)), so the tree finds the neighbours brute force
 * finds and the pre-images agree. The embedding: PCA of synthetic poses
 * (tests/analysis/helpers.h), scaled so feature distances stay below 2 (a
 * Gaussian kernel's), kcdiag the squared norm over all components (rr of
 * them searched). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/knn.h"
#include "analysis/pca.h"
#include "analysis/preimage.h"
#include "helpers.h"

enum { N = 3000, Q = 400, D = 12, R = 8 };

static void test_tree_matches_brute_force(void **state)
{
    (void)state;
    double *X = random_poses(N, D, 7), *Xq = random_poses(Q, D, 8);
    double *Ytr = malloc((size_t)N * R * sizeof *Ytr), *Y = malloc((size_t)Q * R * sizeof *Y);
    double *kc = malloc((size_t)N * sizeof *kc);
    double *A = malloc((size_t)Q * D * sizeof *A), *B = malloc((size_t)Q * D * sizeof *B);
    assert_true(X && Xq && Ytr && Y && kc && A && B);
    pca_model *pm = NULL;
    assert_int_equal(pca_fit(X, N, N, D, R, 0.0, 0, &pm, NULL), 0);
    assert_int_equal(pca_project(pm, X, N, N, Ytr, N, NULL), 0);
    assert_int_equal(pca_project(pm, Xq, Q, Q, Y, Q, NULL), 0);
    double big = 0.0;
    for (int i = 0; i < N; i++) {
        kc[i] = 0.0;
        for (int c = 0; c < R; c++)
            kc[i] += Ytr[i + (size_t)c * N] * Ytr[i + (size_t)c * N];
        big = fmax(big, kc[i]);
    }
    double f = 1.0 / (2.0 * sqrt(big)); /* every |y_i| <= 1/2: distances below 1 */
    for (size_t i = 0; i < (size_t)N * R; i++)
        Ytr[i] *= f;
    for (size_t i = 0; i < (size_t)Q * R; i++)
        Y[i] *= f;
    for (int i = 0; i < N; i++)
        kc[i] *= f * f;
    for (int rr = 3; rr <= R; rr += R - 3) { /* the residual coordinate non-zero, then zero */
        assert_int_equal(preimage_kwok_tsang_gauss_search(KNN_EXACT, X, N, N, D, Ytr, N, kc, 3.0,
                                                          10, rr, Y, Q, Q, A, Q, NULL), 0);
        assert_int_equal(preimage_kwok_tsang_gauss_search(KNN_TREE, X, N, N, D, Ytr, N, kc, 3.0,
                                                          10, rr, Y, Q, Q, B, Q, NULL), 0);
        double worst = 0.0, scale = 0.0;
        for (size_t i = 0; i < (size_t)Q * D; i++) {
            worst = fmax(worst, fabs(A[i] - B[i]));
            scale = fmax(scale, fabs(A[i]));
        }
        assert_true(scale > 1.0);
        assert_true(worst <= 1e-8 * scale);
        /* the automatic choice below 10,000 poses is brute force, bit for bit */
        assert_int_equal(preimage_kwok_tsang_gauss(X, N, N, D, Ytr, N, kc, 3.0, 10, rr, Y, Q, Q,
                                                   B, Q, NULL), 0);
        assert_memory_equal(A, B, (size_t)Q * D * sizeof *A);
    }
    pca_destroy(pm);
    free(X);
    free(Xq);
    free(Ytr);
    free(Y);
    free(kc);
    free(A);
    free(B);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tree_matches_brute_force),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
