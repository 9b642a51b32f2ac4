/* Test helpers for the analysis wing (header-only, static): synthetic
 * point sets from a known seed, the same values on every run, so a test
 * knows its data in advance. Matrices are n x d, column-major with leading
 * dimension n, like the data the reductions take. */
#ifndef MR_TESTS_ANALYSIS_HELPERS_H
#define MR_TESTS_ANALYSIS_HELPERS_H

#include <math.h>
#include <stdlib.h>

#include "analysis/la.h"

/* out[0 .. n) of independent standard normal values drawn from seed
 * (la_randn's stream). */
static inline void randn_fill(double *out, size_t n, unsigned long long seed)
{
    la_randn(&seed, out, n);
}

/* n x d standard normal points drawn from seed; caller frees. NULL when
 * out of memory. */
static inline double *randn_points(int n, int d, unsigned long long seed)
{
    double *X = malloc((size_t)n * d * sizeof *X);
    if (X)
        randn_fill(X, (size_t)n * d, seed);
    return X;
}

/* n x d poses like a motion's: randn_points with coordinate j scaled by
 * 10 exp(-0.4 j) (a decaying spread) and shifted by j. Caller frees; NULL
 * when out of memory. */
static inline double *random_poses(int n, int d, unsigned long long seed)
{
    double *X = randn_points(n, d, seed);
    if (!X)
        return NULL;
    for (int j = 0; j < d; j++)
        for (int i = 0; i < n; i++)
            X[i + j * n] = X[i + j * n] * 10.0 * exp(-0.4 * j) + j;
    return X;
}

#endif
