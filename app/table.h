/* table: one description of a table's columns for both of its files: a CSV
 * line per row under a header of the column names, and a JSON object per
 * row keyed by the same names. An empty cell is an empty CSV field and no
 * JSON key.
 *
 *     static const table_col cols[] = {
 *         TABLE_STR_COL("method"), TABLE_INT_COL("dim"), TABLE_NUM_COL("pos_rms_cm", "%.6f"),
 *     };
 *     table_cell v[] = { table_s(id), table_n(dim), table_n(rms) };
 *     table_csv_header(&csv, cols, 3);        // method,dim,pos_rms_cm
 *     table_csv_row(&csv, cols, v, 3);        // pca,5,1.234568
 *     cJSON_AddItemToArray(rows, table_json_row(cols, v, 3));
 */
#ifndef MR_TABLE_H
#define MR_TABLE_H

#include <stddef.h>

#include "app/sbuf.h"

struct cJSON;

typedef enum table_kind {
    TABLE_STR,   /* text, as it is in CSV */
    TABLE_QSTR,  /* text, quoted in CSV (labels hold commas) */
    TABLE_INT,   /* an integer: %d in CSV */
    TABLE_NUM    /* a number: the column's format in CSV */
} table_kind;

typedef struct table_col {
    const char *name;  /* the CSV header field and the JSON key */
    table_kind kind;
    const char *fmt;   /* TABLE_NUM: the printf format of its CSV field ("%.6f") */
    int csv_only;      /* 1: CSV only, no JSON key */
} table_col;

/* Column initialisers. */
#define TABLE_STR_COL(name) { (name), TABLE_STR, NULL, 0 }
#define TABLE_QSTR_COL(name) { (name), TABLE_QSTR, NULL, 0 }
#define TABLE_INT_COL(name) { (name), TABLE_INT, NULL, 0 }
#define TABLE_NUM_COL(name, fmt) { (name), TABLE_NUM, (fmt), 0 }

typedef struct table_cell {
    int has;        /* TABLE_EMPTY, TABLE_BOTH, or TABLE_IN_CSV (in CSV, no JSON key) */
    const char *s;  /* TABLE_STR, TABLE_QSTR */
    double v;       /* TABLE_INT, TABLE_NUM */
} table_cell;

enum { TABLE_EMPTY = 0, TABLE_BOTH = 1, TABLE_IN_CSV = 2 };

static inline table_cell table_s(const char *s) { return (table_cell){ TABLE_BOTH, s, 0 }; }
static inline table_cell table_n(double v) { return (table_cell){ TABLE_BOTH, NULL, v }; }
/* v when on, else an empty cell. */
static inline table_cell table_n_if(int on, double v)
{
    return (table_cell){ on ? TABLE_BOTH : TABLE_EMPTY, NULL, v };
}

/* The column names, comma-separated, and a newline. */
void table_csv_header(sbuf *b, const table_col *cols, int n);

/* One CSV line of the n cells. */
void table_csv_row(sbuf *b, const table_col *cols, const table_cell *v, int n);

/* A new JSON object of the cells (NULL when cJSON is out of memory; adding
 * NULL to an array is a no-op). */
struct cJSON *table_json_row(const table_col *cols, const table_cell *v, int n);

#endif
