/* strmap: string -> int, open addressing (see strmap.h). */
#include "core/strmap.h"

#include <stdlib.h>
#include <string.h>

#include "core/err.h"

static uint64_t fnv1a(const char *s, size_t n)
{
    uint64_t h = 14695981039346656037u;
    for (size_t i = 0; i < n; i++)
        h = (h ^ (unsigned char)s[i]) * 1099511628211u;
    return h;
}

/* The slot holding key, or the empty slot where it would go. cap > 0. */
static strmap_slot *probe(strmap_slot *slot, size_t cap, const char *key, size_t len, uint64_t h)
{
    size_t i = (size_t)h & (cap - 1);
    while (slot[i].key && !(slot[i].hash == h && slot[i].len == len &&
                            (len == 0 || memcmp(slot[i].key, key, len) == 0)))
        i = (i + 1) & (cap - 1);
    return &slot[i];
}

int strmap_get(const strmap *m, const char *key, size_t len)
{
    if (!m || !m->cap)
        return -1;
    const strmap_slot *s = probe(m->slot, m->cap, key, len, fnv1a(key, len));
    return s->key ? s->val : -1;
}

/* Doubles the table (16 slots at first), rehashing every key. */
static int grow(strmap *m)
{
    size_t ncap = m->cap ? 2 * m->cap : 16;
    if (ncap > SIZE_MAX / sizeof(strmap_slot))
        return MR_ENOMEM;
    strmap_slot *ns = calloc(ncap, sizeof *ns);
    if (!ns)
        return MR_ENOMEM;
    for (size_t i = 0; i < m->cap; i++)
        if (m->slot[i].key)
            *probe(ns, ncap, m->slot[i].key, m->slot[i].len, m->slot[i].hash) = m->slot[i];
    free(m->slot);
    m->slot = ns;
    m->cap = ncap;
    return 0;
}

int strmap_put(strmap *m, const char *key, size_t len, int val)
{
    if (!m || (!key && len))
        return MR_EARG;
    if (2 * (m->n + 1) > m->cap && grow(m) < 0)
        return MR_ENOMEM;
    uint64_t h = fnv1a(key, len);
    strmap_slot *s = probe(m->slot, m->cap, key, len, h);
    if (!s->key) {
        char *k = malloc(len + 1);
        if (!k)
            return MR_ENOMEM;
        if (len)
            memcpy(k, key, len);
        k[len] = 0;
        *s = (strmap_slot){ .key = k, .len = len, .hash = h };
        m->n++;
    }
    s->val = val;
    return 0;
}

void strmap_free(strmap *m)
{
    if (!m)
        return;
    for (size_t i = 0; i < m->cap; i++)
        free(m->slot[i].key);
    free(m->slot);
    *m = (strmap){0};
}
