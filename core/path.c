/* path: path names built and taken apart. */
#include "core/path.h"

#include <stdlib.h>
#include <string.h>

char *path_stem(const char *path)
{
    if (!path)
        return strdup("");
    const char *b = strrchr(path, '/');
    b = b ? b + 1 : path;
    const char *dot = strrchr(b, '.');
    size_t n = dot && dot != b ? (size_t)(dot - b) : strlen(b);
    char *s = malloc(n + 1);
    if (!s)
        return NULL;
    memcpy(s, b, n);
    s[n] = 0;
    return s;
}


char *path_join(const char *dir, const char *name)
{
    size_t a = strlen(dir), b = strlen(name);
    char *p = malloc(a + b + 2);
    if (!p)
        return NULL;
    memcpy(p, dir, a);
    p[a] = '/';
    memcpy(p + a + 1, name, b + 1);
    return p;
}

char *path_join_norm(const char *base, const char *rel)
{
    size_t nb = (base && *base && rel[0] != '/') ? strlen(base) : 0;
    size_t nr = strlen(rel);
    char *buf = malloc(nb + 1 + nr + 1);
    if (!buf)
        return NULL;
    if (nb) {
        memcpy(buf, base, nb);
        buf[nb] = '/';
        memcpy(buf + nb + 1, rel, nr + 1);
    } else {
        memcpy(buf, rel, nr + 1);
    }
    int absolute = buf[0] == '/';
    /* split into segments in place */
    size_t n = strlen(buf);
    char **seg = malloc((n / 2 + 2) * sizeof *seg);
    char *out = malloc(n + 2);
    if (!seg || !out) {
        free(seg);
        free(out);
        free(buf);
        return NULL;
    }
    int ns = 0;
    char *save = NULL;
    for (char *t = strtok_r(buf, "/", &save); t; t = strtok_r(NULL, "/", &save)) {
        if (!strcmp(t, "."))
            continue;
        if (!strcmp(t, "..") && ns > 0 && strcmp(seg[ns - 1], "..")) {
            ns--;
            continue;
        }
        if (!strcmp(t, "..") && absolute && ns == 0)
            continue; /* "/.." is "/" */
        seg[ns++] = t;
    }
    size_t o = 0;
    if (absolute)
        out[o++] = '/';
    for (int i = 0; i < ns; i++) {
        size_t l = strlen(seg[i]);
        if (i)
            out[o++] = '/';
        memcpy(out + o, seg[i], l);
        o += l;
    }
    if (o == 0)
        out[o++] = '.';
    out[o] = 0;
    free(seg);
    free(buf);
    return out;
}
