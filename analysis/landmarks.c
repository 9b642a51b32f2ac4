/* landmarks: the seeded random choice of landmark poses; see landmarks.h. */
#include "analysis/landmarks.h"

#include <stdlib.h>
#include <string.h>

#include "core/err.h"

static int cmp_int(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    return (x > y) - (x < y);
}

int landmarks_pick(int n, int m, int *idx)
{
    if (m >= n) {
        for (int i = 0; i < n; i++)
            idx[i] = i;
        return 0;
    }
    int *perm = malloc((size_t)n * sizeof *perm);
    if (!perm)
        return MR_ENOMEM;
    for (int i = 0; i < n; i++)
        perm[i] = i;
    unsigned long long s = 0x9E3779B97F4A7C15ULL;
    for (int i = 0; i < m; i++) {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        int j = i + (int)(s % (unsigned long long)(n - i));
        int t = perm[i];
        perm[i] = perm[j];
        perm[j] = t;
    }
    memcpy(idx, perm, (size_t)m * sizeof *idx);
    free(perm);
    qsort(idx, (size_t)m, sizeof *idx, cmp_int);
    return 0;
}

