/* plot: see plot.h. */
#include "render/plot.h"
#include "core/fileio.h"

#include <cairo.h>
#include <cairo-svg.h>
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

/* A linear axis over [lo, hi] with 5 % of the span as margin at each end
 * (so no point sits on the frame), ticks only inside. */
static void padded_axis(axis *a, double lo, double hi, int target)
{
    linear_axis(a, lo, hi, target);
    double span = hi - lo;
    if (!(span > 0)) return;   /* one value: linear_axis's range already has room */
    double st = a->nticks > 1 ? a->ticks[1] - a->ticks[0] : 1;
    a->lo = lo - 0.05 * span;
    a->hi = hi + 0.05 * span;
    a->nticks = 0;
    for (double t = ceil(a->lo / st - 1e-9) * st; t <= a->hi + st * 1e-9 && a->nticks < 64; t += st)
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

/* The plot area in pixels (y down) with the axes mapped into it. */
typedef struct chart {
    axis ax, ay;
    int W, H;
    double fs;                   /* base font size, px */
    double px0, px1, py0, py1;   /* the plot area */
    double lx, ly, lw, lh;       /* the legend's box */
    double ew, eh;               /* one legend entry's width and height */
    int lcols, nentries;         /* legend columns, entries */
} chart;

static double map_x(const chart *c, double v)
{
    return c->px0 + (v - c->ax.lo) / (c->ax.hi - c->ax.lo) * (c->px1 - c->px0);
}

/* A tick's position on the y axis (log10 units for a log axis). */
static double tick_y(const chart *c, double t)
{
    return c->py1 - (t - c->ay.lo) / (c->ay.hi - c->ay.lo) * (c->py1 - c->py0);
}

static double map_y(const chart *c, double v)
{
    return tick_y(c, c->ay.log ? log10(v) : v);
}

/* Whether point i of a series is drawn. */
static int drawn(const plot_desc *d, const plot_series *ps, int i)
{
    return isfinite(ps->x[i]) && isfinite(ps->y[i]) && !(d->log_y && !(ps->y[i] > 0));
}

/* The range of the drawn points and their error bars: r = xlo, xhi, ylo,
 * yhi; returns the number of points drawn, or MR_EARG for a series
 * without values. */
static int data_range(const plot_desc *d, double r[4], mr_err *err)
{
    int npts = 0;
    r[0] = r[2] = INFINITY;
    r[1] = r[3] = -INFINITY;
    for (int s = 0; s < d->nseries; s++) {
        const plot_series *ps = &d->series[s];
        if (ps->n > 0 && (!ps->x || !ps->y))
            return mr_err_set(err, MR_EARG, d->path, 0, "plot series %d has no x or y values", s + 1);
        for (int i = 0; i < ps->n; i++) {
            if (!drawn(d, ps, i)) continue;
            double x = ps->x[i], y = ps->y[i];
            r[0] = fmin(r[0], x); r[1] = fmax(r[1], x);
            r[2] = fmin(r[2], y); r[3] = fmax(r[3], y);
            for (int k = 0; k < 2; k++) {
                const double *e = k ? ps->band : ps->yerr;
                if (!e || !isfinite(e[i]) || !(e[i] > 0)) continue;
                r[3] = fmax(r[3], y + e[i]);
                if (!d->log_y || y - e[i] > 0) r[2] = fmin(r[2], y - e[i]);
            }
            npts++;
        }
    }
    return npts;
}

static const char *entry_name(const plot_desc *d, int e, char *buf, size_t n);

/* The legend's entries (every series without no_legend, then the keys),
 * its entry size and its box: to the right of the axes when it takes at
 * most a third of the width, else below them in as many columns as fit. */
static void legend_layout(cairo_t *cr, const plot_desc *d, chart *c, double *mr, double *mb)
{
    double fs = c->fs, tw = 0;
    char nm[32];
    cairo_set_font_size(cr, fs * 0.9);
    c->nentries = 0;
    for (int e = 0; e < d->nseries + d->nkeys; e++) {
        if (e < d->nseries && d->series[e].no_legend) continue;
        cairo_text_extents_t te;
        cairo_text_extents(cr, entry_name(d, e, nm, sizeof nm), &te);
        tw = fmax(tw, te.x_advance);
        c->nentries++;
    }
    c->ew = tw + 3.4 * fs;
    c->eh = fs * 1.4;
    if (c->ew + 1.2 * fs <= c->W / 3.0) {
        c->lcols = 1;
        c->lw = c->ew;
        c->lh = c->eh * c->nentries + 0.6 * fs;
        *mr = c->lw + 1.6 * fs;
    } else {
        c->lcols = (int)fmax(1, floor((c->W - 2 * fs) / c->ew));
        int rows = (c->nentries + c->lcols - 1) / c->lcols;
        c->lw = c->ew * (c->nentries < c->lcols ? c->nentries : c->lcols);
        c->lh = c->eh * rows + 0.6 * fs;
        *mb = c->lh + 0.2 * fs;
    }
}

/* Ticks on both axes, the margins around the plot area and the legend. */
static void chart_layout(cairo_t *cr, const plot_desc *d, const double r[4], int W, int H, chart *c)
{
    *c = (chart){ .W = W, .H = H };
    padded_axis(&c->ax, r[0], r[1], 8);
    if (d->log_y) log_axis(&c->ay, r[2], r[3]);
    else linear_axis(&c->ay, r[2] >= 0 && r[2] < 0.5 * r[3] ? 0 : r[2], r[3], 6);
    double fs = c->fs = fmax(11, H / 600.0 * 14);
    double ml = 5.5 * fs, mr = 1.6 * fs, mt = (d->title ? 3.2 : 1.6) * fs, mb = 4.0 * fs;
    double lmr = 0, lmb = 0;
    legend_layout(cr, d, c, &lmr, &lmb);
    c->px0 = ml;
    c->px1 = W - mr - lmr;
    c->py0 = mt;
    c->py1 = H - mb - lmb;
    if (lmr > 0) {   /* right of the axes, level with their top */
        c->lx = c->px1 + 1.0 * fs;
        c->ly = c->py0;
    } else {         /* below the x label, centred */
        c->lx = (W - c->lw) / 2;
        c->ly = c->py1 + 3.8 * fs;
    }
}

/* Grid, ticks with their numbers, the frame, the axis labels and the title. */
static void draw_axes(cairo_t *cr, const chart *c, const plot_desc *d)
{
    double fs = c->fs, px0 = c->px0, px1 = c->px1, py0 = c->py0, py1 = c->py1;
    char buf[64];
    cairo_set_line_width(cr, 1);
    cairo_set_font_size(cr, fs * 0.9);
    for (int i = 0; i < c->ax.nticks; i++) {
        double x = floor(map_x(c, c->ax.ticks[i])) + 0.5;
        cairo_set_source_rgb(cr, 0.90, 0.90, 0.92);
        cairo_move_to(cr, x, py0); cairo_line_to(cr, x, py1); cairo_stroke(cr);
        cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
        cairo_move_to(cr, x, py1); cairo_line_to(cr, x, py1 + 0.4 * fs); cairo_stroke(cr);
        tick_label(&c->ax, c->ax.ticks[i], buf, sizeof buf);
        text_at(cr, buf, x, py1 + 0.6 * fs, 0.5, 0);
    }
    for (int i = 0; i < c->ay.nticks; i++) {
        double y = floor(tick_y(c, c->ay.ticks[i])) + 0.5;
        cairo_set_source_rgb(cr, 0.90, 0.90, 0.92);
        cairo_move_to(cr, px0, y); cairo_line_to(cr, px1, y); cairo_stroke(cr);
        cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
        cairo_move_to(cr, px0 - 0.4 * fs, y); cairo_line_to(cr, px0, y); cairo_stroke(cr);
        tick_label(&c->ay, c->ay.ticks[i], buf, sizeof buf);
        cairo_text_extents_t te;
        cairo_text_extents(cr, buf, &te);
        cairo_move_to(cr, px0 - 0.6 * fs - te.x_advance, y + te.height / 2);
        cairo_show_text(cr, buf);
    }
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    cairo_rectangle(cr, floor(px0) + 0.5, floor(py0) + 0.5, floor(px1 - px0), floor(py1 - py0));
    cairo_stroke(cr);

    cairo_set_font_size(cr, fs);
    if (d->xlabel) text_at(cr, d->xlabel, (px0 + px1) / 2, py1 + 2.4 * fs, 0.5, 0);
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
        text_at(cr, d->title, c->W / 2.0, 0.9 * fs, 0.5, 0);
        cairo_select_font_face(cr, FONT, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    }
}

/* Palette entry colour - 1 (colour > 0), else entry s. */
static void set_colour(cairo_t *cr, int colour, int s, double alpha)
{
    const double *c = PALETTE[(colour > 0 ? colour - 1 : s) % NPAL];
    cairo_set_source_rgba(cr, c[0], c[1], c[2], alpha);
}

static void set_series_colour(cairo_t *cr, const plot_desc *d, int s)
{
    set_colour(cr, d->series[s].colour, s, 1);
}

static void set_dash(cairo_t *cr, int dash, double fs)
{
    double pat[4] = { 0.6 * fs, 0.35 * fs, 0.12 * fs, 0.35 * fs };
    if (dash == 1) { pat[0] = 0.6 * fs; cairo_set_dash(cr, pat, 2, 0); }
    else if (dash == 2) { pat[0] = 0.12 * fs; pat[1] = 0.3 * fs; cairo_set_dash(cr, pat, 2, 0); }
    else if (dash == 3) cairo_set_dash(cr, pat, 4, 0);
    else cairo_set_dash(cr, NULL, 0, 0);
}

/* Series s's band y ± band as a translucent polygon over its drawn points. */
static void draw_band(cairo_t *cr, const chart *c, const plot_desc *d, int s)
{
    const plot_series *ps = &d->series[s];
    int first = 1;
    for (int i = 0; i < ps->n; i++) {
        if (!drawn(d, ps, i)) continue;
        double e = isfinite(ps->band[i]) ? ps->band[i] : 0, hi = ps->y[i] + e;
        if (first) cairo_move_to(cr, map_x(c, ps->x[i]), map_y(c, hi));
        else cairo_line_to(cr, map_x(c, ps->x[i]), map_y(c, hi));
        first = 0;
    }
    for (int i = ps->n - 1; i >= 0 && !first; i--) {
        if (!drawn(d, ps, i)) continue;
        double e = isfinite(ps->band[i]) ? ps->band[i] : 0, lo = ps->y[i] - e;
        if (d->log_y && !(lo > 0)) lo = ps->y[i];
        cairo_line_to(cr, map_x(c, ps->x[i]), map_y(c, lo));
    }
    cairo_close_path(cr);
    set_colour(cr, ps->colour, s, 0.18);
    cairo_fill(cr);
}

/* Error bars of series s: y ± yerr with short caps. */
static void draw_error_bars(cairo_t *cr, const chart *c, const plot_desc *d, int s)
{
    const plot_series *ps = &d->series[s];
    set_series_colour(cr, d, s);
    for (int i = 0; i < ps->n; i++) {
        double x = ps->x[i], y = ps->y[i], e = ps->yerr[i];
        if (!isfinite(x) || !isfinite(y) || !isfinite(e) || !(e > 0)) continue;
        double lo = y - e, hi = y + e;
        if (d->log_y && !(lo > 0)) lo = y;
        double X = map_x(c, x), cap = c->fs * 0.35;
        cairo_move_to(cr, X, map_y(c, lo)); cairo_line_to(cr, X, map_y(c, hi));
        cairo_move_to(cr, X - cap, map_y(c, lo)); cairo_line_to(cr, X + cap, map_y(c, lo));
        cairo_move_to(cr, X - cap, map_y(c, hi)); cairo_line_to(cr, X + cap, map_y(c, hi));
    }
    cairo_stroke(cr);
}

/* Every series: its line (broken at points not drawn) and error bars,
 * clipped to the plot area, then its circle markers, unclipped so a point
 * on the frame stays whole. */
static void draw_series(cairo_t *cr, const chart *c, const plot_desc *d)
{
    cairo_save(cr);
    cairo_rectangle(cr, c->px0, c->py0, c->px1 - c->px0, c->py1 - c->py0);
    cairo_clip(cr);
    for (int s = 0; s < d->nseries; s++)
        if (d->series[s].band) draw_band(cr, c, d, s);
    cairo_set_line_width(cr, fmax(1.5, c->fs / 7));
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    for (int s = 0; s < d->nseries; s++) {
        const plot_series *ps = &d->series[s];
        set_series_colour(cr, d, s);
        set_dash(cr, ps->dash, c->fs);
        int pen = 0;
        for (int i = 0; i < ps->n; i++) {
            if (!drawn(d, ps, i)) { pen = 0; continue; }
            if (pen) cairo_line_to(cr, map_x(c, ps->x[i]), map_y(c, ps->y[i]));
            else cairo_move_to(cr, map_x(c, ps->x[i]), map_y(c, ps->y[i]));
            pen = 1;
        }
        cairo_stroke(cr);
    }
    set_dash(cr, 0, c->fs);
    cairo_set_line_width(cr, fmax(1.0, c->fs / 10));
    for (int s = 0; s < d->nseries; s++)
        if (d->series[s].yerr) draw_error_bars(cr, c, d, s);
    cairo_restore(cr);
    for (int s = 0; s < d->nseries; s++) {
        const plot_series *ps = &d->series[s];
        set_series_colour(cr, d, s);
        for (int i = 0; i < ps->n; i++) {
            if (!drawn(d, ps, i)) continue;
            cairo_new_sub_path(cr);
            cairo_arc(cr, map_x(c, ps->x[i]), map_y(c, ps->y[i]), c->fs * 0.28, 0, 2 * M_PI);
        }
        cairo_fill(cr);
    }
}

/* Legend entry e (series e, or key e - nseries): its name, or "series N". */
static const char *entry_name(const plot_desc *d, int e, char *buf, size_t n)
{
    const char *name = e < d->nseries ? d->series[e].name : d->keys[e - d->nseries].name;
    if (name) return name;
    snprintf(buf, n, e < d->nseries ? "series %d" : "key %d", e < d->nseries ? e + 1 : e - d->nseries + 1);
    return buf;
}

/* The legend in its box (chart_layout): a line (and a marker, for a
 * series) in each entry's colour and dash before its name. */
static void draw_legend(cairo_t *cr, const chart *c, const plot_desc *d)
{
    double fs = c->fs, bx = c->lx, by = c->ly;
    char nm[32];
    cairo_set_font_size(cr, fs * 0.9);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_rectangle(cr, bx, by, c->lw, c->lh);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.6, 0.6, 0.6);
    cairo_set_line_width(cr, 1);
    cairo_stroke(cr);
    for (int e = 0, k = 0; e < d->nseries + d->nkeys; e++) {
        int ser = e < d->nseries;
        if (ser && d->series[e].no_legend) continue;
        const char *name = entry_name(d, e, nm, sizeof nm);
        double x = bx + c->ew * (k % c->lcols), y = by + 0.3 * fs + c->eh * (k / c->lcols + 0.5);
        k++;
        if (ser) set_series_colour(cr, d, e);
        else if (d->keys[e - d->nseries].colour > 0) set_colour(cr, d->keys[e - d->nseries].colour, 0, 1);
        else cairo_set_source_rgb(cr, 0.35, 0.35, 0.35);
        set_dash(cr, ser ? d->series[e].dash : d->keys[e - d->nseries].dash, fs);
        cairo_set_line_width(cr, fmax(1.5, fs / 7));
        cairo_move_to(cr, x + 0.5 * fs, y); cairo_line_to(cr, x + 2.1 * fs, y); cairo_stroke(cr);
        set_dash(cr, 0, fs);
        if (ser) {
            cairo_arc(cr, x + 1.3 * fs, y, fs * 0.28, 0, 2 * M_PI);
            cairo_fill(cr);
        }
        cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
        cairo_text_extents_t te;
        cairo_text_extents(cr, name, &te);
        cairo_move_to(cr, x + 2.6 * fs, y + te.height / 2 - (te.height + te.y_bearing));
        cairo_show_text(cr, name);
    }
}

/* Writes the surface under a temporary name and renames it into place. */
static int write_png(cairo_surface_t *sf, const char *path, mr_err *err)
{
    int ret = 0;
    size_t tn = strlen(path) + 64;
    char *tmp = malloc(tn);
    if (!tmp) return mr_err_set(err, MR_ENOMEM, NULL, 0, "plot: out of memory");
    if (fio_temp_name(path, tmp, tn) < 0) {
        ret = mr_err_set(err, MR_EARG, path, 0, "cannot form a temporary name");
        goto fail;
    }
    cairo_status_t st = cairo_surface_write_to_png(sf, tmp);
    if (st != CAIRO_STATUS_SUCCESS) {
        remove(tmp);
        ret = mr_err_set(err, MR_EIO, path, 0, "cannot write the plot: %s", cairo_status_to_string(st));
        goto fail;
    }
    if (rename(tmp, path) != 0) {
        int e = errno;
        remove(tmp);
        ret = mr_err_set(err, MR_EIO, path, 0, "cannot rename the plot into place: %s", strerror(e));
    }
fail:
    free(tmp);
    return ret;
}

/* The checks of d, its data range and its chart, measured with cr. */
static int prepare(cairo_t *cr, const plot_desc *d, chart *c, mr_err *err)
{
    if (!d || !d->path || !d->path[0] || !d->series || d->nseries < 1 || (d->nkeys > 0 && !d->keys))
        return mr_err_set(err, MR_EARG, NULL, 0, "plot_png: no path or no series");
    int W = d->width ? d->width : 960, H = d->height ? d->height : 600;
    if (W < 200 || H < 150 || W > 8192 || H > 8192)
        return mr_err_set(err, MR_ERANGE, d->path, 0, "plot size %dx%d out of range (200x150 to 8192x8192)", W, H);
    double r[4];
    int npts = data_range(d, r, err);
    if (npts < 0) return npts;
    if (!npts)
        return mr_err_set(err, MR_ERANGE, d->path, 0, "plot has no finite point to draw%s",
                          d->log_y ? " (a log axis needs y > 0)" : "");
    cairo_select_font_face(cr, FONT, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    chart_layout(cr, d, r, W, H, c);
    return 0;
}

/* The whole figure on cr. */
static void draw_all(cairo_t *cr, const chart *c, const plot_desc *d)
{
    cairo_select_font_face(cr, FONT, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    draw_axes(cr, c, d);
    draw_series(cr, c, d);
    draw_legend(cr, c, d);
}

int plot_layout(const plot_desc *d, plot_geometry *g, mr_err *err)
{
    cairo_surface_t *sf = cairo_image_surface_create(CAIRO_FORMAT_RGB24, 8, 8);
    cairo_t *cr = cairo_create(sf);
    chart c;
    int ret = prepare(cr, d, &c, err);
    if (ret == 0) {
        g->axes = (plot_box){ c.px0, c.py0, c.px1, c.py1 };
        g->legend = (plot_box){ c.lx, c.ly, c.lx + c.lw, c.ly + c.lh };
        plot_box b = { INFINITY, INFINITY, -INFINITY, -INFINITY };
        double mk = c.fs * 0.28;   /* the markers' radius */
        for (int s = 0; s < d->nseries; s++) {
            const plot_series *ps = &d->series[s];
            for (int i = 0; i < ps->n; i++) {
                if (!drawn(d, ps, i)) continue;
                double e = 0;
                if (ps->yerr && isfinite(ps->yerr[i])) e = fmax(e, ps->yerr[i]);
                if (ps->band && isfinite(ps->band[i])) e = fmax(e, ps->band[i]);
                double X = map_x(&c, ps->x[i]), Y0 = map_y(&c, ps->y[i] + e);
                double lo = ps->y[i] - e, Y1 = map_y(&c, d->log_y && !(lo > 0) ? ps->y[i] : lo);
                b.x0 = fmin(b.x0, X - mk); b.x1 = fmax(b.x1, X + mk);
                b.y0 = fmin(b.y0, fmin(Y0, Y1) - mk); b.y1 = fmax(b.y1, fmax(Y0, Y1) + mk);
            }
        }
        g->data = b;
    }
    cairo_destroy(cr);
    cairo_surface_destroy(sf);
    return ret;
}

/* The SVG of the figure at path, under a temporary name renamed into place. */
static int write_svg(const chart *c, const plot_desc *d, const char *path, mr_err *err)
{
    size_t tn = strlen(path) + 64;
    char *tmp = malloc(tn);
    if (!tmp) return mr_err_set(err, MR_ENOMEM, NULL, 0, "plot: out of memory");
    if (fio_temp_name(path, tmp, tn) < 0) {
        free(tmp);
        return mr_err_set(err, MR_EARG, path, 0, "cannot form a temporary name");
    }
    cairo_surface_t *sf = cairo_svg_surface_create(tmp, c->W, c->H);
    cairo_t *cr = cairo_create(sf);
    draw_all(cr, c, d);
    cairo_status_t st = cairo_status(cr);
    cairo_destroy(cr);
    cairo_surface_finish(sf);
    if (st == CAIRO_STATUS_SUCCESS) st = cairo_surface_status(sf);
    cairo_surface_destroy(sf);
    int ret = 0;
    if (st != CAIRO_STATUS_SUCCESS) {
        remove(tmp);
        ret = mr_err_set(err, MR_EIO, path, 0, "cannot write the plot: %s", cairo_status_to_string(st));
    } else if (rename(tmp, path) != 0) {
        int e = errno;
        remove(tmp);
        ret = mr_err_set(err, MR_EIO, path, 0, "cannot rename the plot into place: %s", strerror(e));
    }
    free(tmp);
    return ret;
}

int plot_png(const plot_desc *d, mr_err *err)
{
    cairo_surface_t *m = cairo_image_surface_create(CAIRO_FORMAT_RGB24, 8, 8);
    cairo_t *mc = cairo_create(m);
    chart c;
    int ret = prepare(mc, d, &c, err);
    cairo_destroy(mc);
    cairo_surface_destroy(m);
    if (ret < 0) return ret;
    cairo_surface_t *sf = cairo_image_surface_create(CAIRO_FORMAT_RGB24, c.W, c.H);
    cairo_t *cr = cairo_create(sf);
    draw_all(cr, &c, d);
    cairo_surface_flush(sf);
    if (cairo_status(cr) != CAIRO_STATUS_SUCCESS)
        ret = mr_err_set(err, MR_EFONT, d->path, 0, "cairo: %s", cairo_status_to_string(cairo_status(cr)));
    else
        ret = write_png(sf, d->path, err);
    cairo_destroy(cr);
    cairo_surface_destroy(sf);
    if (ret == 0 && d->svg_path)
        ret = write_svg(&c, d, d->svg_path, err);
    return ret;
}
