/* text: see text.h. */
#include "render/text.h"

#include <cairo.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>

#define FONT "DejaVu Sans"

const float text_band_rgb[3] = { 0.05f, 0.06f, 0.09f };
const float text_band_alpha = 0.62f;
const float text_title_rgb[3] = { 0.11f, 0.12f, 0.16f };

struct text_overlay {
    int width, height;
    cairo_surface_t *labels;     /* frame-sized ARGB32, top-down */
    int *x0, *x1;                /* per overlay row: columns holding label pixels, x0 >= x1 → none */
    layout_rect title;
    double title_px;
    char *title_text;
    cairo_surface_t *band;       /* title band, ARGB32 */
    cairo_t *band_cr;
};

static char *dupstr(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}

/* Shows text left-aligned at x in the band [y, y+h), vertically centred,
 * shrinking the font (down to 60 %) and then clipping to fit max_w. */
static void fit_text(cairo_t *cr, const char *s, double px, double x, double y, double h, double max_w)
{
    cairo_text_extents_t te;
    cairo_set_font_size(cr, px);
    cairo_text_extents(cr, s, &te);
    if (te.x_advance > max_w && te.x_advance > 0) {
        double k = max_w / te.x_advance;
        if (k < 0.6) k = 0.6;
        cairo_set_font_size(cr, px * k);
    }
    cairo_font_extents_t fe;
    cairo_font_extents(cr, &fe);
    double base = y + h / 2 + (fe.ascent - fe.descent) / 2;
    cairo_save(cr);
    cairo_rectangle(cr, x, y, max_w, h);
    cairo_clip(cr);
    cairo_move_to(cr, x, base);
    cairo_show_text(cr, s);
    cairo_restore(cr);
}

static void set_font(cairo_t *cr, int bold)
{
    cairo_select_font_face(cr, FONT, CAIRO_FONT_SLANT_NORMAL,
                           bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_font_options_t *fo = cairo_font_options_create();
    cairo_font_options_set_antialias(fo, CAIRO_ANTIALIAS_GRAY);
    cairo_font_options_set_hint_style(fo, CAIRO_HINT_STYLE_SLIGHT);
    cairo_set_font_options(cr, fo);
    cairo_font_options_destroy(fo);
}

int text_overlay_create(const layout *L, const char *title, const char *const *labels,
                        text_overlay **out, mr_err *err)
{
    int ret = 0;
    cairo_t *cr = NULL;
    text_overlay *o = calloc(1, sizeof *o);
    if (!o) return mr_err_set(err, MR_ENOMEM, NULL, 0, "text overlay: out of memory");
    o->width = L->width;
    o->height = L->height;
    o->title = L->title;
    o->title_px = L->title_font_px;
    o->title_text = dupstr(title ? title : "");
    o->x0 = malloc(sizeof(int) * (size_t)L->height);
    o->x1 = malloc(sizeof(int) * (size_t)L->height);
    if (!o->title_text || !o->x0 || !o->x1) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "text overlay: out of memory");
        goto fail;
    }
    o->labels = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, L->width, L->height);
    o->band = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, L->width, L->title.h > 0 ? L->title.h : 1);
    if (cairo_surface_status(o->labels) != CAIRO_STATUS_SUCCESS ||
        cairo_surface_status(o->band) != CAIRO_STATUS_SUCCESS) {
        ret = mr_err_set(err, MR_EFONT, NULL, 0, "cairo: cannot create a %dx%d image",
                         L->width, L->height);
        goto fail;
    }
    o->band_cr = cairo_create(o->band);
    set_font(o->band_cr, 1);

    for (int y = 0; y < L->height; y++) { o->x0[y] = 1; o->x1[y] = 0; }
    cr = cairo_create(o->labels);
    set_font(cr, 0);
    for (int i = 0; labels && i < L->npanels; i++) {
        if (!labels[i] || !labels[i][0]) continue;
        layout_rect b = L->label[i];
        cairo_set_source_rgba(cr, text_band_rgb[0], text_band_rgb[1], text_band_rgb[2], text_band_alpha);
        cairo_rectangle(cr, b.x, b.y, b.w, b.h);
        cairo_fill(cr);
        cairo_set_source_rgb(cr, 1, 1, 1);
        double pad = L->label_font_px * 0.5;
        /* one line per '\n'-separated part, each in its share of the band */
        int nl = 1;
        for (const char *q = labels[i]; *q; q++) nl += *q == '\n';
        const char *line = labels[i];
        for (int l = 0; l < nl; l++) {
            const char *end = strchr(line, '\n');
            size_t len = end ? (size_t)(end - line) : strlen(line);
            char buf[256];
            snprintf(buf, sizeof buf, "%.*s", (int)len, line);
            fit_text(cr, buf, L->label_font_px, b.x + pad, b.y + (double)b.h * l / nl, (double)b.h / nl,
                     b.w - 2 * pad);
            line = end ? end + 1 : line + len;
        }
        for (int y = b.y; y < b.y + b.h && y < L->height; y++) {
            if (o->x0[y] >= o->x1[y]) { o->x0[y] = b.x; o->x1[y] = b.x + b.w; }
            else {
                if (b.x < o->x0[y]) o->x0[y] = b.x;
                if (b.x + b.w > o->x1[y]) o->x1[y] = b.x + b.w;
            }
        }
    }
    cairo_surface_flush(o->labels);
    if (cairo_status(cr) != CAIRO_STATUS_SUCCESS || cairo_status(o->band_cr) != CAIRO_STATUS_SUCCESS) {
        ret = mr_err_set(err, MR_EFONT, NULL, 0, "cairo: %s",
                         cairo_status_to_string(cairo_status(cr)));
        goto fail;
    }
    cairo_destroy(cr);
    *out = o;
    return 0;
fail:
    if (cr) cairo_destroy(cr);
    text_overlay_destroy(o);
    return ret;
}

int text_overlay_apply(text_overlay *o, const char *right_text, uint8_t *frame, mr_err *err)
{
    int W = o->width, H = o->height;
    /* Title band, redrawn, copied opaque. */
    if (o->title.h > 0) {
        cairo_t *cr = o->band_cr;
        cairo_set_source_rgb(cr, text_title_rgb[0], text_title_rgb[1], text_title_rgb[2]);
        cairo_paint(cr);
        double pad = o->title_px * 0.6;
        double right_w = 0;
        if (right_text && right_text[0]) {
            cairo_text_extents_t te;
            cairo_set_font_size(cr, o->title_px * 0.92);
            cairo_text_extents(cr, right_text, &te);
            right_w = te.x_advance;
            cairo_set_source_rgb(cr, 0.86, 0.88, 0.92);
            fit_text(cr, right_text, o->title_px * 0.92, W - pad - right_w, 0, o->title.h, right_w + 1);
        }
        cairo_set_source_rgb(cr, 1, 1, 1);
        double avail = W - 3 * pad - right_w;
        if (o->title_text[0] && avail > 0)
            fit_text(cr, o->title_text, o->title_px, pad, 0, o->title.h, avail);
        cairo_surface_flush(o->band);
        if (cairo_status(cr) != CAIRO_STATUS_SUCCESS)
            return mr_err_set(err, MR_EFONT, NULL, 0, "cairo: %s",
                              cairo_status_to_string(cairo_status(cr)));
        const uint8_t *src = cairo_image_surface_get_data(o->band);
        int ss = cairo_image_surface_get_stride(o->band);
        for (int y = 0; y < o->title.h && o->title.y + y < H; y++) {
            uint8_t *d = frame + (size_t)(H - 1 - (o->title.y + y)) * (size_t)W * 4;
            const uint8_t *s = src + (size_t)y * (size_t)ss;
            memcpy(d, s, (size_t)W * 4);
            for (int x = 0; x < W; x++) d[4 * x + 3] = 255;
        }
    }
    /* Labels: premultiplied "over". Cairo's ARGB32 is B,G,R,A in memory on
     * little-endian machines, the same order as the frame. */
    const uint8_t *lab = cairo_image_surface_get_data(o->labels);
    int ls = cairo_image_surface_get_stride(o->labels);
    for (int y = 0; y < H; y++) {
        if (o->x0[y] >= o->x1[y]) continue;
        const uint8_t *s = lab + (size_t)y * (size_t)ls;
        uint8_t *d = frame + (size_t)(H - 1 - y) * (size_t)W * 4;
        for (int x = o->x0[y]; x < o->x1[y]; x++) {
            const uint8_t *sp = s + 4 * x;
            unsigned a = sp[3];
            if (!a) continue;
            uint8_t *dp = d + 4 * x;
            unsigned ia = 255 - a;
            for (int k = 0; k < 3; k++)
                dp[k] = (uint8_t)(sp[k] + (dp[k] * ia + 127) / 255);
            dp[3] = 255;
        }
    }
    return 0;
}

void text_overlay_destroy(text_overlay *o)
{
    if (!o) return;
    if (o->band_cr) cairo_destroy(o->band_cr);
    if (o->band) cairo_surface_destroy(o->band);
    if (o->labels) cairo_surface_destroy(o->labels);
    free(o->x0);
    free(o->x1);
    free(o->title_text);
    free(o);
}

const char *text_cairo_version(void)
{
    return cairo_version_string();
}
