/* vec: growable arrays, the one place where capacity doubles.
 *
 *     row *rows = NULL; int n = 0, cap = 0;
 *     if (vec_reserve(&rows, &cap, n + 1, sizeof *rows) < 0) return MR_ENOMEM;
 *     rows[n++] = r;
 *
 * The array is a plain pointer with a count and a capacity kept by the
 * caller, so structs keep their typed fields; free it with free().
 */
#ifndef MR_VEC_H
#define MR_VEC_H

#include <stddef.h>

/* Makes room for at least `need` elements of `size` bytes in *(void **)pp,
 * whose capacity is *cap (0 for a NULL array): when need > *cap the array
 * grows to max(need, 2 * *cap, 8) elements by realloc. Elements beyond the
 * old capacity are not initialised. Returns 0, or -1 when out of memory or
 * the size overflows, with *pp and *cap unchanged. */
int vec_reserve(void *pp, int *cap, int need, size_t size);

#endif
