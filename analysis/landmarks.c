/* landmarks: the landmark poses, random, k-means++ or farthest point; see
 * landmarks.h. */
#include "analysis/landmarks.h"

#include <stdlib.h>
#include <string.h>

#include "core/err.h"

#define LM_SEED 0x9E3779B97F4A7C15ULL

static int cmp_int(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    return (x > y) - (x < y);
}

static unsigned long long xorshift(unsigned long long *s)
{
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    return *s;
}

const char *landmarks_choice_name(int choice)
{
    switch (choice) {
    case LANDMARKS_RANDOM: return "random";
    case LANDMARKS_KMEANSPP: return "kmeans++";
    case LANDMARKS_FARTHEST: return "farthest";
    }
    return NULL;
}

/* m of 0 .. n-1 at random (m < n), unsorted. */
static int random_subset(int n, int m, int *idx)
{
    int *perm = malloc((size_t)n * sizeof *perm);
    if (!perm)
        return MR_ENOMEM;
    for (int i = 0; i < n; i++)
        perm[i] = i;
    unsigned long long s = LM_SEED;
    for (int i = 0; i < m; i++) {
        int j = i + (int)(xorshift(&s) % (unsigned long long)(n - i));
        int t = perm[i];
        perm[i] = perm[j];
        perm[j] = t;
    }
    memcpy(idx, perm, (size_t)m * sizeof *idx);
    free(perm);
    return 0;
}

int landmarks_pick(int n, int m, int *idx)
{
    if (m >= n) {
        for (int i = 0; i < n; i++)
            idx[i] = i;
        return 0;
    }
    int ret = random_subset(n, m, idx);
    if (ret == 0)
        qsort(idx, (size_t)m, sizeof *idx, cmp_int);
    return ret;
}

/* D[i] = min(D[i], |C_i - C_j|^2) over the c candidates (C: c x dim, ld c),
 * j the new landmark; returns the candidate with the largest D (lowest
 * index on ties) and the sum of D in *sum. */
static int update(const double *C, int c, int dim, int j, double *D, double *acc, double *sum)
{
    memset(acc, 0, (size_t)c * sizeof *acc);
    for (int k = 0; k < dim; k++) {
        const double *col = C + (size_t)k * c;
        double v = col[j];
        for (int i = 0; i < c; i++)
            acc[i] += (col[i] - v) * (col[i] - v);
    }
    int far = 0;
    double s = 0.0;
    for (int i = 0; i < c; i++) {
        if (acc[i] < D[i])
            D[i] = acc[i];
        s += D[i];
        if (D[i] > D[far])
            far = i;
    }
    *sum = s;
    return far;
}

/* The first landmark of farthest-point sampling: the candidate farthest from
 * their mean. */
static int farthest_from_mean(const double *C, int c, int dim, double *acc)
{
    memset(acc, 0, (size_t)c * sizeof *acc);
    for (int k = 0; k < dim; k++) {
        const double *col = C + (size_t)k * c;
        double mu = 0.0;
        for (int i = 0; i < c; i++)
            mu += col[i];
        mu /= c;
        for (int i = 0; i < c; i++)
            acc[i] += (col[i] - mu) * (col[i] - mu);
    }
    int far = 0;
    for (int i = 1; i < c; i++)
        if (acc[i] > acc[far])
            far = i;
    return far;
}

/* k-means++'s draw: the candidate where the running sum of D passes u in [0, sum). */
static int draw(const double *D, int c, double sum, unsigned long long *s)
{
    double u = (double)(xorshift(s) >> 11) * (1.0 / 9007199254740992.0) * sum, run = 0.0;
    int last = -1;
    for (int i = 0; i < c; i++) {
        if (D[i] <= 0.0)
            continue;
        run += D[i];
        last = i;
        if (run > u)
            return i;
    }
    return last; /* rounding at the end of the sum */
}

/* Greedy choice of m of the c candidates C (c x dim); sel[0 .. m-1]
 * candidate indices. */
static int greedy(int choice, const double *C, int c, int dim, int m, int *sel)
{
    double *D = malloc((size_t)c * sizeof *D), *acc = malloc((size_t)c * sizeof *acc);
    if (!D || !acc) {
        free(D);
        free(acc);
        return MR_ENOMEM;
    }
    unsigned long long s = LM_SEED;
    for (int i = 0; i < c; i++)
        D[i] = 1e300;
    int j = choice == LANDMARKS_FARTHEST ? farthest_from_mean(C, c, dim, acc)
                                         : (int)(xorshift(&s) % (unsigned long long)c);
    for (int l = 0; l < m; l++) {
        sel[l] = j;
        double sum;
        int far = update(C, c, dim, j, D, acc, &sum);
        D[j] = -1.0; /* chosen: never again */
        if (l + 1 == m)
            break;
        if (D[far] > 0.0) {
            j = choice == LANDMARKS_FARTHEST ? far : draw(D, c, sum, &s);
        } else { /* every other candidate is a copy of a landmark: the first of them */
            j = 0;
            while (D[j] < 0.0)
                j++;
        }
    }
    free(D);
    free(acc);
    return 0;
}

int landmarks_choose(int choice, const double *X, int ldx, int n, int dim, int m, int *idx)
{
    if (choice == LANDMARKS_RANDOM || m >= n)
        return landmarks_pick(n, m, idx);
    if (choice != LANDMARKS_KMEANSPP && choice != LANDMARKS_FARTHEST)
        return MR_EARG;
    int c = (size_t)n <= (size_t)LANDMARKS_CAND_PER_M * m ? n : LANDMARKS_CAND_PER_M * m;
    int *cand = malloc((size_t)c * sizeof *cand), *sel = malloc((size_t)m * sizeof *sel);
    double *C = malloc((size_t)c * dim * sizeof *C);
    int ret = MR_ENOMEM;
    if (!cand || !sel || !C)
        goto done;
    if (c == n) {
        for (int i = 0; i < n; i++)
            cand[i] = i;
    } else if ((ret = random_subset(n, c, cand)) < 0) {
        goto done;
    } else {
        qsort(cand, (size_t)c, sizeof *cand, cmp_int);
    }
    for (int k = 0; k < dim; k++)
        for (int i = 0; i < c; i++)
            C[i + (size_t)k * c] = X[cand[i] + (size_t)k * ldx];
    if ((ret = greedy(choice, C, c, dim, m, sel)) < 0)
        goto done;
    for (int l = 0; l < m; l++)
        idx[l] = cand[sel[l]];
    qsort(idx, (size_t)m, sizeof *idx, cmp_int);
done:
    free(cand);
    free(sel);
    free(C);
    return ret;
}
