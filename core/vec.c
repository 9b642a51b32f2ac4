/* vec: see vec.h. */
#include "core/vec.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int vec_reserve(void *pp, int *cap, int need, size_t size)
{
    if (need <= *cap)
        return 0;
    if (need < 0 || size == 0)
        return -1;
    long long ncap = *cap > 0 ? 2LL * *cap : 8;
    if (ncap < need)
        ncap = need;
    if (ncap > INT32_MAX)
        ncap = need;
    if ((unsigned long long)ncap > SIZE_MAX / size)
        return -1;
    void *old;
    memcpy(&old, pp, sizeof old);
    void *p = realloc(old, (size_t)ncap * size);
    if (!p)
        return -1;
    memcpy(pp, &p, sizeof p);
    *cap = (int)ncap;
    return 0;
}
