/* plot: a line chart (error against dimension) as a PNG, through cairo.
 *
 *     double r[] = {1, 2, 5, 10}, e[] = {9.1, 6.3, 2.3, 1.1};
 *     plot_series s = { .name = "PCA", .x = r, .y = e, .n = 4 };
 *     mr_err err = {0};
 *     plot_png(&(plot_desc){ .path = "out/err.png", .title = "07 walks",
 *                  .xlabel = "components r", .ylabel = "position RMS (cm)",
 *                  .series = &s, .nseries = 1 }, &err);
 *
 * Axes with "nice" tick numbers, one line with markers per series, a legend
 * and a title. Ownership: only reads the desc; nothing is retained. The PNG is
 * written under a temporary name in the same folder and renamed when
 * complete; on failure no file appears under the final name.
 */
#ifndef MR_RENDER_PLOT_H
#define MR_RENDER_PLOT_H

#include "core/err.h"

typedef struct plot_series {
    const char *name;          /* legend entry (UTF-8); NULL → "series N" */
    const double *x, *y;       /* n points; non-finite points (and y ≤ 0 with log_y) are skipped */
    const double *yerr;        /* NULL, or n half-lengths: a vertical error bar y ± yerr[i]
                                  at each point (0 or non-finite: no bar) */
    int n;
} plot_series;

typedef struct plot_desc {
    const char *path;      /* PNG, written atomically */
    const char *title, *xlabel, *ylabel;   /* NULL → none; put units in the labels */
    const plot_series *series; int nseries;  /* 1 or more */
    int width, height;     /* pixels; 0 → 960 × 600 */
    int log_y;             /* 1 → logarithmic y axis */
} plot_desc;

/* Draws and writes the plot. Returns 0, or a negative MR_E* code with err
 * filled: MR_EARG for a NULL desc/path/series, MR_ERANGE for a size out of
 * range or no finite point at all, MR_EFONT for cairo failures, MR_EIO when
 * the file cannot be written. */
int plot_png(const plot_desc *d, mr_err *err);

#endif
