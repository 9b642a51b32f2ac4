/* csvread: CSV text split into fields. See csvread.h. */
#include "app/csvread.h"

#include <stdlib.h>
#include <string.h>

#include "core/err.h"
#include "core/vec.h"

/* One line from *p (up to end), its fields appended to *row; *p moves
 * past the line's end. 0 or MR_ENOMEM. */
static int parse_line(const char **p, const char *end, csvread_row *row)
{
    const char *s = *p;
    int cap = 0;
    for (;;) {
        char *f = malloc((size_t)(end - s) + 1);
        size_t n = 0;
        if (!f || vec_reserve(&row->f, &cap, row->n + 1, sizeof *row->f) < 0) {
            free(f);
            return MR_ENOMEM;
        }
        if (s < end && *s == '"') {
            for (s++; s < end; s++) {
                if (*s == '"' && s + 1 < end && s[1] == '"')
                    f[n++] = *s++;
                else if (*s == '"') {
                    s++;
                    break;
                } else
                    f[n++] = *s;
            }
        }
        while (s < end && *s != ',' && *s != '\n' && *s != '\r')
            f[n++] = *s++;
        f[n] = 0;
        row->f[row->n++] = f;
        if (s < end && *s == ',') {
            s++;
            continue;
        }
        while (s < end && (*s == '\r' || *s == '\n'))
            s++;
        *p = s;
        return 0;
    }
}

static void row_free(csvread_row *r)
{
    for (int i = 0; i < r->n; i++)
        free(r->f[i]);
    free(r->f);
    *r = (csvread_row){0};
}

int csvread_parse(const char *text, size_t len, csvread *t)
{
    memset(t, 0, sizeof *t);
    const char *p = text, *end = text + len;
    while (p < end && (*p == '\n' || *p == '\r'))
        p++;
    if (p < end && parse_line(&p, end, &t->head) < 0)
        goto fail;
    while (p < end) {
        if (vec_reserve(&t->rows, &t->cap, t->nrows + 1, sizeof *t->rows) < 0)
            goto fail;
        t->rows[t->nrows] = (csvread_row){0};
        int ret = parse_line(&p, end, &t->rows[t->nrows]);
        t->nrows++;
        if (ret < 0)
            goto fail;
    }
    return 0;
fail:
    csvread_free(t);
    return MR_ENOMEM;
}

int csvread_col(const csvread *t, const char *name)
{
    for (int i = 0; i < t->head.n; i++)
        if (!strcmp(t->head.f[i], name))
            return i;
    return -1;
}

const char *csvread_cell(const csvread *t, int r, int col)
{
    if (r < 0 || r >= t->nrows || col < 0 || col >= t->rows[r].n)
        return "";
    return t->rows[r].f[col];
}

void csvread_free(csvread *t)
{
    row_free(&t->head);
    for (int i = 0; i < t->nrows; i++)
        row_free(&t->rows[i]);
    free(t->rows);
    memset(t, 0, sizeof *t);
}
