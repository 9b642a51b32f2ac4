/* strmap: a map from byte strings to ints, for the parsers'
 * name lookups (BVH joints, ASF bones), so that checking a name against
 * every earlier one costs O(1) and a file of n names parses in O(n), not
 * O(n^2). Open addressing with linear probing on a 64-bit FNV-1a hash; the
 * table doubles when half full.
 *
 *     strmap m = {0};                           // a zeroed map is empty
 *     if (strmap_put(&m, "lfemur", 6, 3) < 0)   // MR_ENOMEM
 *         ...
 *     int i = strmap_get(&m, "lfemur", 6);      // 3; -1 when absent
 *     strmap_free(&m);
 *
 * Keys are byte ranges (not NUL-terminated, may hold any byte) and are
 * copied in; the map owns the copies. Nothing here prints or exits.
 */
#ifndef MR_STRMAP_H
#define MR_STRMAP_H

#include <stddef.h>
#include <stdint.h>

typedef struct strmap_slot {
    char *key;      /* owned copy, NULL for an empty slot */
    size_t len;     /* bytes in key */
    uint64_t hash;  /* of the key, kept for growing and for cheap compares */
    int val;
} strmap_slot;

typedef struct strmap {
    strmap_slot *slot; /* cap slots, cap a power of two (or 0 when empty) */
    size_t cap, n;     /* slots and keys */
} strmap;

/* The value of key [key, key + len), or -1 when it is not in the map (or m
 * is NULL). So a key set to -1 reads as absent: that is how a key is
 * forgotten. */
int strmap_get(const strmap *m, const char *key, size_t len);

/* Sets key [key, key + len) to val, replacing the value of a key already
 * there (-1 forgets it, see strmap_get). Returns 0, MR_EARG for a NULL m,
 * or MR_ENOMEM with the key's value unchanged. */
int strmap_put(strmap *m, const char *key, size_t len, int val);

/* Frees the keys and the table and leaves *m empty (zeroed). NULL is a
 * no-op. */
void strmap_free(strmap *m);

#endif
