/* sbuf: a text buffer that grows as it is printed into, for the drivers'
 * CSV and JSON tables (see app/table.h), written out in one go under a
 * temporary name.
 *
 *     sbuf b = {0};
 *     sbuf_printf(&b, "method,dim\n");
 *     sbuf_printf(&b, "%s,%d\n", id, dim);
 *     ret = sbuf_write(&b, dir, "errors.csv", &err);
 *     sbuf_free(&b);
 *
 * Running out of memory while printing only marks the buffer (b.oom);
 * sbuf_write then fails with MR_ENOMEM, so a run of prints needs no checks.
 */
#ifndef MR_SBUF_H
#define MR_SBUF_H

#include "core/err.h"

struct cJSON;

typedef struct sbuf {
    char *s;   /* the text, NUL-terminated once anything was printed; owned */
    int len;   /* bytes of text */
    int cap;   /* bytes allocated */
    int oom;   /* 1: a print ran out of memory; the text is incomplete */
} sbuf;

/* Appends the printf-formatted text. */
void sbuf_printf(sbuf *b, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* Appends the JSON document of root, indented, and a newline (NULL root, or
 * cJSON out of memory: marks the buffer out of memory). */
void sbuf_json(sbuf *b, const struct cJSON *root);

/* Writes the text to dir/name atomically (fio_write_atomic). Returns 0,
 * MR_ENOMEM (b->oom) or MR_EIO. */
int sbuf_write(const sbuf *b, const char *dir, const char *name, mr_err *err);

/* Writes b[i] to dir/names[i] for i = 0 .. n - 1 in order (sbuf_write),
 * stopping at the first failure, and frees all n buffers. */
int sbuf_write_all(sbuf *b, const char *const *names, int n, const char *dir, mr_err *err);

/* Frees the text and zeroes *b. */
void sbuf_free(sbuf *b);

#endif
