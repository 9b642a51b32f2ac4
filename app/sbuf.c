/* sbuf: a growing text buffer for the tables. See sbuf.h. */
#include "app/sbuf.h"

#include <limits.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "core/fileio.h"
#include "core/path.h"
#include "core/vec.h"

/* Room for k more bytes and the NUL; 0, or -1 with b->oom set. */
static int room(sbuf *b, int k)
{
    if (b->oom || k < 0 || k > INT_MAX - 4096 - b->len) {
        b->oom = 1;
        return -1;
    }
    int need = b->len + k + 1;
    if (vec_reserve(&b->s, &b->cap, need < 4096 ? 4096 : need, 1) < 0) {
        b->oom = 1;
        return -1;
    }
    return 0;
}

static void add(sbuf *b, const char *s, size_t n)
{
    if (n > INT_MAX || room(b, (int)n) < 0)
        return;
    memcpy(b->s + b->len, s, n);
    b->len += (int)n;
    b->s[b->len] = 0;
}

void sbuf_printf(sbuf *b, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int k = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    if (room(b, k) < 0)
        return;
    va_start(ap, fmt);
    vsnprintf(b->s + b->len, (size_t)(b->cap - b->len), fmt, ap);
    va_end(ap);
    b->len += k;
}

void sbuf_json(sbuf *b, const struct cJSON *root)
{
    char *js = root ? cJSON_Print(root) : NULL;
    if (!js) {
        b->oom = 1;
        return;
    }
    add(b, js, strlen(js));
    add(b, "\n", 1);
    free(js);
}

int sbuf_write(const sbuf *b, const char *dir, const char *name, mr_err *err)
{
    if (b->oom)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    char *path = path_join(dir, name);
    if (!path)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    int ret = fio_write_atomic(path, b->s ? b->s : "", (size_t)b->len, err);
    free(path);
    return ret;
}

int sbuf_write_all(sbuf *b, const char *const *names, int n, const char *dir, mr_err *err)
{
    int ret = 0;
    for (int i = 0; i < n; i++) {
        if (ret == 0)
            ret = sbuf_write(&b[i], dir, names[i], err);
        sbuf_free(&b[i]);
    }
    return ret;
}

void sbuf_free(sbuf *b)
{
    free(b->s);
    *b = (sbuf){0};
}
