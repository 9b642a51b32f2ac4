/* plot: a line chart (error against dimension) as a PNG, and optionally
 * the same figure as SVG, through cairo.
 *
 *     double r[] = {1, 2, 5, 10}, e[] = {9.1, 6.3, 2.3, 1.1};
 *     plot_series s = { .name = "PCA", .x = r, .y = e, .n = 4 };
 *     mr_err err = {0};
 *     plot_png(&(plot_desc){ .path = "out/err.png", .title = "07 walks",
 *                  .xlabel = "components r", .ylabel = "position RMS (cm)",
 *                  .series = &s, .nseries = 1 }, &err);
 *
 * Axes with "nice" tick numbers and a margin at both ends of x, one line
 * with markers per series (a colour and a dash pattern each; optionally a
 * translucent band such as ±1 std), a legend outside the axes (to their
 * right, or below them when it is too wide to leave the axes room) so it
 * never covers data, and a title. Ownership: only reads the desc; nothing is retained. The PNG is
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
    const double *band;        /* NULL, or n half-widths: a translucent band y ± band[i] (e.g. ±1 std) */
    int colour;                /* palette entry + 1; 0 → the series' index */
    int dash;                  /* 0 solid, 1 dashed, 2 dotted, 3 dash-dot */
    int no_legend;             /* 1: no legend entry of its own (a plot_key names it) */
} plot_series;

/* An extra legend entry after the series': a line in a palette colour
 * (colour = entry + 1; 0 → grey) and dash pattern, e.g. "07_01" dashed. */
typedef struct plot_key { const char *name; int colour, dash; } plot_key;

typedef struct plot_desc {
    const char *path;      /* PNG, written atomically */
    const char *title, *xlabel, *ylabel;   /* NULL → none; put units in the labels */
    const plot_series *series; int nseries;  /* 1 or more */
    int width, height;     /* pixels; 0 → 960 × 600 */
    int log_y;             /* 1 → logarithmic y axis */
    const char *svg_path;  /* non-NULL: the same figure also as SVG there, written atomically */
    const plot_key *keys; int nkeys;   /* extra legend entries, may be 0 */
} plot_desc;

/* Where plot_png puts things, pixels from the top-left: the axes' frame,
 * the bounding box of every drawn point with its marker, error bar and
 * band, and the legend's box. */
typedef struct plot_box { double x0, y0, x1, y1; } plot_box;
typedef struct plot_geometry { plot_box axes, data, legend; } plot_geometry;

/* The layout plot_png draws d with. Returns 0, or plot_png's errors for
 * the desc (MR_EARG, MR_ERANGE, MR_EFONT). */
int plot_layout(const plot_desc *d, plot_geometry *g, mr_err *err);

/* Draws and writes the plot (and its SVG). Returns 0, or a negative MR_E* code with err
 * filled: MR_EARG for a NULL desc/path/series, MR_ERANGE for a size out of
 * range or no finite point at all, MR_EFONT for cairo failures, MR_EIO when
 * the file cannot be written. */
int plot_png(const plot_desc *d, mr_err *err);

#endif
