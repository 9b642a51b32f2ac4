/* layout: see layout.h. */
#include "render/layout.h"

#include <math.h>
#include <string.h>

/* Title band height as a fraction of the frame height, and the font sizes. */
#define TITLE_FRAC 0.058
#define TITLE_FONT_FRAC 0.031
#define LABEL_FONT_FRAC 0.025

void layout_auto_grid(int n, double aspect, int *rows, int *cols)
{
    double best = 1e30;
    int br = 1, bc = n > 0 ? n : 1;
    double area_aspect = aspect / (1 - TITLE_FRAC);
    for (int c = 1; c <= n; c++) {
        int r = (n + c - 1) / c;
        if ((r - 1) * c >= n) continue;   /* a whole empty row */
        double cell = area_aspect * r / c;
        double score = fabs(log(cell)) + 0.5 * (r * c - n);
        if (score < best - 1e-12) { best = score; br = r; bc = c; }
    }
    *rows = br;
    *cols = bc;
}

int layout_compute(const layout_desc *d, layout *L, mr_err *err)
{
    if (!d || !L)
        return mr_err_set(err, MR_EARG, NULL, 0, "layout_compute: NULL argument");
    if (d->npanels < 1 || d->npanels > LAYOUT_MAX_PANELS)
        return mr_err_set(err, MR_ERANGE, NULL, 0, "%d panels requested; a video holds 1 to %d",
                          d->npanels, LAYOUT_MAX_PANELS);
    if (d->width < 16 || d->height < 16)
        return mr_err_set(err, MR_ERANGE, NULL, 0, "frame %dx%d is too small (16x16 at least)",
                          d->width, d->height);
    memset(L, 0, sizeof *L);
    L->width = d->width;
    L->height = d->height;
    L->npanels = d->npanels;
    if (d->rows > 0 || d->cols > 0) {
        int r = d->rows, c = d->cols;
        if (r <= 0) r = (d->npanels + c - 1) / c;
        if (c <= 0) c = (d->npanels + r - 1) / r;
        if (r * c < d->npanels)
            return mr_err_set(err, MR_ERANGE, NULL, 0, "a %d x %d grid cannot hold %d panels",
                              r, c, d->npanels);
        L->rows = r;
        L->cols = c;
    } else {
        layout_auto_grid(d->npanels, (double)d->width / d->height, &L->rows, &L->cols);
    }
    double h = d->height;
    L->title_font_px = fmax(12.0, TITLE_FONT_FRAC * h);
    L->label_font_px = fmax(11.0, LABEL_FONT_FRAC * h);   /* 11 px: legible at 640x360 */
    int th = (int)lround(fmax(L->title_font_px * 1.7, TITLE_FRAC * h));
    L->title = (layout_rect){ 0, 0, d->width, th };
    int gutter = d->height >= 540 ? 2 : 1;
    int area_y = th, area_h = d->height - th;
    if (area_h < L->rows * 8 || d->width < L->cols * 8)
        return mr_err_set(err, MR_ERANGE, NULL, 0, "frame %dx%d is too small for a %d x %d grid",
                          d->width, d->height, L->rows, L->cols);
    int nl = d->label_lines > 1 ? d->label_lines : 1;
    int lh = (int)lround(L->label_font_px * (1.6 + 1.3 * (nl - 1)));
    for (int i = 0; i < d->npanels; i++) {
        int r = i / L->cols, c = i % L->cols;
        int x0 = (int)((long)d->width * c / L->cols), x1 = (int)((long)d->width * (c + 1) / L->cols);
        int y0 = area_y + (int)((long)area_h * r / L->rows);
        int y1 = area_y + (int)((long)area_h * (r + 1) / L->rows);
        layout_rect p = { x0 + (c > 0 ? gutter : 0), y0 + gutter, 0, 0 };
        p.w = x1 - p.x;
        p.h = y1 - p.y;
        L->panel[i] = p;
        int bh = lh < p.h / 3 ? lh : p.h / 3;
        L->label[i] = (layout_rect){ p.x, p.y, p.w, bh };
        int sh = (int)lround(fmax(10.0, 0.09 * p.h));
        if (sh > p.h / 5) sh = p.h / 5;
        L->strip[i] = (layout_rect){ p.x, p.y + p.h - sh, p.w, sh };
    }
    return 0;
}
