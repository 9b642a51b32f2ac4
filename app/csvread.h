/* csvread: a CSV text (as app/table.h writes it: a header line, then rows;
 * fields may be quoted, "" inside quotes is one quote) split into fields,
 * for reading an earlier run's errors.csv back (app/regress.h) and for the
 * report's table (app/report.h).
 *
 *     csvread t = {0};
 *     if (csvread_parse(text, len, &t) < 0) ...   // MR_ENOMEM
 *     int col = csvread_col(&t, "pos_rms_cm");      // -1: no such column
 *     const char *v = csvread_cell(&t, row, col);  // "" past a short row
 *     csvread_free(&t);
 *
 * Row 0 is the header; t.nrows counts the data rows. Empty lines are
 * skipped. Nothing here prints.
 */
#ifndef MR_CSVREAD_H
#define MR_CSVREAD_H

#include <stddef.h>

typedef struct csvread_row {
    char **f;  /* the fields, NUL-terminated, owned */
    int n;
} csvread_row;

typedef struct csvread {
    csvread_row head;   /* the header's field names */
    csvread_row *rows;  /* nrows data rows */
    int nrows, cap;
} csvread;

/* Splits text (len bytes) into *t (zeroed first). 0 or MR_ENOMEM (*t freed). */
int csvread_parse(const char *text, size_t len, csvread *t);

/* The index of the header field name, or -1. */
int csvread_col(const csvread *t, const char *name);

/* Data row r's field col, "" when the row is shorter or col < 0. */
const char *csvread_cell(const csvread *t, int r, int col);

/* Frees everything and zeroes *t; a zeroed csvread is fine. */
void csvread_free(csvread *t);

#endif
