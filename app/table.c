/* table: rows written as CSV and JSON from one column list. See table.h. */
#include "app/table.h"

#include <string.h>

#include <cjson/cJSON.h>

void table_csv_header(sbuf *b, const table_col *cols, int n)
{
    for (int i = 0; i < n; i++)
        sbuf_printf(b, "%s%s", i ? "," : "", cols[i].name);
    sbuf_printf(b, "\n");
}

/* s as a quoted CSV field: quotes doubled. */
static void csv_quoted(sbuf *b, const char *s)
{
    sbuf_printf(b, "\"");
    for (const char *q; (q = strchr(s, '"')); s = q + 1)
        sbuf_printf(b, "%.*s\"\"", (int)(q - s), s);
    sbuf_printf(b, "%s\"", s);
}

void table_csv_row(sbuf *b, const table_col *cols, const table_cell *v, int n)
{
    for (int i = 0; i < n; i++) {
        if (i)
            sbuf_printf(b, ",");
        if (v[i].has == TABLE_EMPTY)
            continue;
        switch (cols[i].kind) {
        case TABLE_STR:  sbuf_printf(b, "%s", v[i].s); break;
        case TABLE_QSTR: csv_quoted(b, v[i].s); break;
        case TABLE_INT:  sbuf_printf(b, "%d", (int)v[i].v); break;
        case TABLE_NUM:  sbuf_printf(b, cols[i].fmt, v[i].v); break;
        }
    }
    sbuf_printf(b, "\n");
}

cJSON *table_json_row(const table_col *cols, const table_cell *v, int n)
{
    cJSON *o = cJSON_CreateObject();
    for (int i = 0; o && i < n; i++) {
        if (cols[i].csv_only || v[i].has != TABLE_BOTH)
            continue;
        if (cols[i].kind == TABLE_STR || cols[i].kind == TABLE_QSTR)
            cJSON_AddStringToObject(o, cols[i].name, v[i].s);
        else
            cJSON_AddNumberToObject(o, cols[i].name, v[i].v);
    }
    return o;
}
