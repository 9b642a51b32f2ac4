/* plot: see plot.h. */
#include "render/plot.h"
#include "render/encoder.h"
#include "core/fileio.h"

#include <cairo.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <errno.h>
#include <string.h>

#define FONT "DejaVu Sans"

static const double PALETTE[][3] = {
    { 0.12, 0.47, 0.71 }, { 1.00, 0.50, 0.05 }, { 0.17, 0.63, 0.17 }, { 0.84, 0.15, 0.16 },
    { 0.58, 0.40, 0.74 }, { 0.55, 0.34, 0.29 }, { 0.89, 0.47, 0.76 }, { 0.50, 0.50, 0.50 },
    { 0.74, 0.74, 0.13 }, { 0.09, 0.75, 0.81 },
};
#define NPAL ((int)(sizeof PALETTE / sizeof PALETTE[0]))

/* 1, 2 or 5 times a power of ten, near raw. */
static double nice_step(double raw)
{
    if (!(raw > 0)) return 1;
    double p = pow(10, floor(log10(raw))), m = raw / p;
    return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
}

typedef struct axis {
    double lo, hi;      /* data range shown (log10 units for a log axis) */
    int log;
    double ticks[64];
    int nticks;
} axis;

static void linear_axis(axis *a, double lo, double hi, int target)
{
    if (hi - lo < 1e-12 * fmax(1, fabs(hi))) { lo -= 0.5 * fmax(1, fabs(lo) * 0.1); hi = lo + fmax(1, fabs(lo) * 0.2); }
    double st = nice_step((hi - lo) / target);
    a->lo = floor(lo / st + 1e-9) * st;
    a->hi = ceil(hi / st - 1e-9) * st;
    a->nticks = 0;
    for (double t = a->lo; t <= a->hi + st * 1e-6 && a->nticks < 64; t += st)
        a->ticks[a->nticks++] = fabs(t) < st * 1e-9 ? 0 : t;
}

static void log_axis(axis *a, double lo, double hi)
{
    double l0 = floor(log10(lo) + 1e-9), l1 = ceil(log10(hi) - 1e-9);
    if (l1 <= l0) l1 = l0 + 1;
    a->lo = l0;
    a->hi = l1;
    a->log = 1;
    a->nticks = 0;
    int decades = (int)(l1 - l0);
    for (int k = 0; k <= decades && a->nticks < 60; k++) {
        a->ticks[a->nticks++] = l0 + k;
        if (decades <= 2 && k < decades) {
            a->ticks[a->nticks++] = l0 + k + log10(2);
            a->ticks[a->nticks++] = l0 + k + log10(5);
        }
    }
}

static void tick_label(const axis *a, double t, char *buf, size_t n)
{
    double v = a->log ? pow(10, t) : t;
    snprintf(buf, n, "%g", v);
}

static void text_at(cairo_t *cr, const char *s, double x, double y, double ax, double ay)
{
    cairo_text_extents_t te;
    cairo_text_extents(cr, s, &te);
    cairo_move_to(cr, x - te.x_advance * ax, y + (-te.y_bearing) * (1 - ay));
    cairo_show_text(cr, s);
}

int plot_png(const plot_desc *d, mr_err *err)
{
    int ret = 0;
    cairo_surface_t *sf = NULL;
    cairo_t *cr = NULL;
    char *tmp = NULL;
    if (!d || !d->path || !d->path[0] || !d->series || d->nseries < 1)
        return mr_err_set(err, MR_EARG, NULL, 0, "plot_png: no path or no series");
    int W = d->width ? d->width : 960, H = d->height ? d->height : 600;
    if (W < 200 || H < 150 || W > 8192 || H > 8192)
        return mr_err_set(err, MR_ERANGE, d->path, 0, "plot size %dx%d out of range (200x150 to 8192x8192)", W, H);
    double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
    int npts = 0;
    for (int s = 0; s < d->nseries; s++) {
        const plot_series *ps = &d->series[s];
        if (ps->n > 0 && (!ps->x || !ps->y))
            return mr_err_set(err, MR_EARG, d->path, 0, "plot series %d has no x or y values", s + 1);
        for (int i = 0; i < ps->n; i++) {
            double x = ps->x[i], y = ps->y[i];
            if (!isfinite(x) || !isfinite(y) || (d->log_y && !(y > 0))) continue;
            xlo = fmin(xlo, x); xhi = fmax(xhi, x);
            ylo = fmin(ylo, y); yhi = fmax(yhi, y);
            if (ps->yerr && isfinite(ps->yerr[i]) && ps->yerr[i] > 0) {
                yhi = fmax(yhi, y + ps->yerr[i]);
                if (!d->log_y || y - ps->yerr[i] > 0) ylo = fmin(ylo, y - ps->yerr[i]);
            }
            npts++;
        }
    }
    if (!npts)
        return mr_err_set(err, MR_ERANGE, d->path, 0, "plot has no finite point to draw%s",
                          d->log_y ? " (a log axis needs y > 0)" : "");
    axis ax = {0}, ay = {0};
    linear_axis(&ax, xlo, xhi, 8);
    if (d->log_y) log_axis(&ay, ylo, yhi);
    else linear_axis(&ay, ylo >= 0 && ylo < 0.5 * yhi ? 0 : ylo, yhi, 6);

    double fs = fmax(11, H / 600.0 * 14);     /* base font size, px */
    double ml = 5.5 * fs, mr = 1.6 * fs, mt = (d->title ? 3.2 : 1.6) * fs, mb = 4.0 * fs;
    double px0 = ml, px1 = W - mr, py0 = mt, py1 = H - mb;   /* plot area, y down */
#define MAPX(v) (px0 + ((v) - ax.lo) / (ax.hi - ax.lo) * (px1 - px0))
#define MAPY(v) (py1 - (((ay.log ? log10(v) : (v)) - ay.lo) / (ay.hi - ay.lo)) * (py1 - py0))
#define TICKY(t) (py1 - ((t) - ay.lo) / (ay.hi - ay.lo) * (py1 - py0))

    sf = cairo_image_surface_create(CAIRO_FORMAT_RGB24, W, H);
    cr = cairo_create(sf);
    cairo_select_font_face(cr, FONT, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);

    /* Grid and ticks. */
    char buf[64];
    cairo_set_line_width(cr, 1);
    cairo_set_font_size(cr, fs * 0.9);
    for (int i = 0; i < ax.nticks; i++) {
        double x = floor(MAPX(ax.ticks[i])) + 0.5;
        cairo_set_source_rgb(cr, 0.90, 0.90, 0.92);
        cairo_move_to(cr, x, py0); cairo_line_to(cr, x, py1); cairo_stroke(cr);
        cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
        cairo_move_to(cr, x, py1); cairo_line_to(cr, x, py1 + 0.4 * fs); cairo_stroke(cr);
        tick_label(&ax, ax.ticks[i], buf, sizeof buf);
        text_at(cr, buf, x, py1 + 0.6 * fs, 0.5, 0);
    }
    for (int i = 0; i < ay.nticks; i++) {
        double y = floor(TICKY(ay.ticks[i])) + 0.5;
        cairo_set_source_rgb(cr, 0.90, 0.90, 0.92);
        cairo_move_to(cr, px0, y); cairo_line_to(cr, px1, y); cairo_stroke(cr);
        cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
        cairo_move_to(cr, px0 - 0.4 * fs, y); cairo_line_to(cr, px0, y); cairo_stroke(cr);
        tick_label(&ay, ay.ticks[i], buf, sizeof buf);
        cairo_text_extents_t te;
        cairo_text_extents(cr, buf, &te);
        cairo_move_to(cr, px0 - 0.6 * fs - te.x_advance, y + te.height / 2);
        cairo_show_text(cr, buf);
    }
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    cairo_rectangle(cr, floor(px0) + 0.5, floor(py0) + 0.5, floor(px1 - px0), floor(py1 - py0));
    cairo_stroke(cr);

    /* Axis labels and title. */
    cairo_set_font_size(cr, fs);
    if (d->xlabel) text_at(cr, d->xlabel, (px0 + px1) / 2, H - 1.6 * fs, 0.5, 0);
    if (d->ylabel) {
        cairo_save(cr);
        cairo_translate(cr, 1.2 * fs, (py0 + py1) / 2);
        cairo_rotate(cr, -M_PI / 2);
        text_at(cr, d->ylabel, 0, 0, 0.5, 0);
        cairo_restore(cr);
    }
    if (d->title) {
        cairo_select_font_face(cr, FONT, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
        cairo_set_font_size(cr, fs * 1.25);
        text_at(cr, d->title, W / 2.0, 0.9 * fs, 0.5, 0);
        cairo_select_font_face(cr, FONT, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    }

    /* Series: lines with circle markers, clipped to the plot area. */
    cairo_save(cr);
    cairo_rectangle(cr, px0, py0, px1 - px0, py1 - py0);
    cairo_clip(cr);
    cairo_set_line_width(cr, fmax(1.5, fs / 7));
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    for (int s = 0; s < d->nseries; s++) {
        const plot_series *ps = &d->series[s];
        const double *c = PALETTE[s % NPAL];
        cairo_set_source_rgb(cr, c[0], c[1], c[2]);
        int pen = 0;
        for (int i = 0; i < ps->n; i++) {
            double x = ps->x[i], y = ps->y[i];
            if (!isfinite(x) || !isfinite(y) || (d->log_y && !(y > 0))) { pen = 0; continue; }
            if (pen) cairo_line_to(cr, MAPX(x), MAPY(y));
            else cairo_move_to(cr, MAPX(x), MAPY(y));
            pen = 1;
        }
        cairo_stroke(cr);
    }
    /* Error bars: y ± yerr with short caps, in the series colour. */
    cairo_set_line_width(cr, fmax(1.0, fs / 10));
    for (int s = 0; s < d->nseries; s++) {
        const plot_series *ps = &d->series[s];
        if (!ps->yerr) continue;
        const double *c = PALETTE[s % NPAL];
        cairo_set_source_rgb(cr, c[0], c[1], c[2]);
        for (int i = 0; i < ps->n; i++) {
            double x = ps->x[i], y = ps->y[i], e = ps->yerr[i];
            if (!isfinite(x) || !isfinite(y) || !isfinite(e) || !(e > 0)) continue;
            double lo = y - e, hi = y + e;
            if (d->log_y && !(lo > 0)) lo = y;
            double X = MAPX(x), cap = fs * 0.35;
            cairo_move_to(cr, X, MAPY(lo)); cairo_line_to(cr, X, MAPY(hi));
            cairo_move_to(cr, X - cap, MAPY(lo)); cairo_line_to(cr, X + cap, MAPY(lo));
            cairo_move_to(cr, X - cap, MAPY(hi)); cairo_line_to(cr, X + cap, MAPY(hi));
        }
        cairo_stroke(cr);
    }
    cairo_restore(cr);   /* markers unclipped: a point on the frame stays whole */
    for (int s = 0; s < d->nseries; s++) {
        const plot_series *ps = &d->series[s];
        const double *c = PALETTE[s % NPAL];
        cairo_set_source_rgb(cr, c[0], c[1], c[2]);
        for (int i = 0; i < ps->n; i++) {
            double x = ps->x[i], y = ps->y[i];
            if (!isfinite(x) || !isfinite(y) || (d->log_y && !(y > 0))) continue;
            cairo_new_sub_path(cr);
            cairo_arc(cr, MAPX(x), MAPY(y), fs * 0.28, 0, 2 * M_PI);
        }
        cairo_fill(cr);
    }

    /* Legend, top right inside the plot area. */
    cairo_set_font_size(cr, fs * 0.9);
    double lw = 0;
    for (int s = 0; s < d->nseries; s++) {
        char nm[32];
        const char *name = d->series[s].name;
        if (!name) { snprintf(nm, sizeof nm, "series %d", s + 1); name = nm; }
        cairo_text_extents_t te;
        cairo_text_extents(cr, name, &te);
        lw = fmax(lw, te.x_advance);
    }
    double lh = fs * 1.4, bw = lw + 3.2 * fs, bh = lh * d->nseries + 0.6 * fs;
    double bx = px1 - bw - 0.6 * fs, by = py0 + 0.6 * fs;
    cairo_set_source_rgba(cr, 1, 1, 1, 0.88);
    cairo_rectangle(cr, bx, by, bw, bh);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.6, 0.6, 0.6);
    cairo_set_line_width(cr, 1);
    cairo_stroke(cr);
    for (int s = 0; s < d->nseries; s++) {
        char nm[32];
        const char *name = d->series[s].name;
        if (!name) { snprintf(nm, sizeof nm, "series %d", s + 1); name = nm; }
        const double *c = PALETTE[s % NPAL];
        double y = by + 0.3 * fs + lh * (s + 0.5);
        cairo_set_source_rgb(cr, c[0], c[1], c[2]);
        cairo_set_line_width(cr, fmax(1.5, fs / 7));
        cairo_move_to(cr, bx + 0.5 * fs, y); cairo_line_to(cr, bx + 2.1 * fs, y); cairo_stroke(cr);
        cairo_arc(cr, bx + 1.3 * fs, y, fs * 0.28, 0, 2 * M_PI);
        cairo_fill(cr);
        cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
        cairo_text_extents_t te;
        cairo_text_extents(cr, name, &te);
        cairo_move_to(cr, bx + 2.6 * fs, y + te.height / 2 - (te.height + te.y_bearing));
        cairo_show_text(cr, name);
    }
#undef MAPX
#undef MAPY
#undef TICKY
    cairo_surface_flush(sf);
    if (cairo_status(cr) != CAIRO_STATUS_SUCCESS) {
        ret = mr_err_set(err, MR_EFONT, d->path, 0, "cairo: %s", cairo_status_to_string(cairo_status(cr)));
        goto fail;
    }
    size_t tn = strlen(d->path) + 64;
    tmp = malloc(tn);
    if (!tmp) { ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "plot: out of memory"); goto fail; }
    if (fio_temp_name(d->path, tmp, tn) < 0) { ret = mr_err_set(err, MR_EARG, d->path, 0, "cannot form a temporary name"); goto fail; }
    cairo_status_t st = cairo_surface_write_to_png(sf, tmp);
    if (st != CAIRO_STATUS_SUCCESS) {
        remove(tmp);
        ret = mr_err_set(err, MR_EIO, d->path, 0, "cannot write the plot: %s", cairo_status_to_string(st));
        goto fail;
    }
    if (rename(tmp, d->path) != 0) {
        int e = errno;
        remove(tmp);
        ret = mr_err_set(err, MR_EIO, d->path, 0, "cannot rename the plot into place: %s", strerror(e));
        goto fail;
    }
fail:
    if (cr) cairo_destroy(cr);
    if (sf) cairo_surface_destroy(sf);
    free(tmp);
    return ret;
}
