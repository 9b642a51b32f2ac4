/* video_style: see video_style.h. */
#include "render/video_style.h"

#include <math.h>
#include <stddef.h>

#include "render/video_desc.h"

const float video_role_rgb[2][3] = {
    { 0.30f, 0.42f, 0.72f },   /* original: slate blue */
    { 0.95f, 0.53f, 0.13f },   /* reconstruction: orange */
};
const float video_ghost_rgb[3] = { 0.08f, 0.22f, 0.85f };   /* saturated blue */

static const float ERR_RGB[3] = { 0.85f, 0.05f, 0.05f };
static const float STRIP_BG[3] = { 0.08f, 0.09f, 0.11f };
#define STRIP_BG_ALPHA 0.70f

void video_shade(const float base[3], int side, float out[3])
{
    for (int k = 0; k < 3; k++) {
        float v = base[k];
        if (side < 0)        /* left: halfway to white */
            v = v + 0.5f * (1.0f - v);
        else if (side > 0)   /* right: darker, the red channel kept most */
            v = v * (k == 0 ? 0.72f : 0.50f);
        out[k] = v;
    }
}

void video_joint_colours(const float base[3], const signed char *side, const double *jerr, int nj,
                         float *out)
{
    for (int j = 0; j < nj; j++) {
        float *c = out + 3 * (size_t)j;
        video_shade(base, side ? side[j] : 0, c);
        if (!jerr) continue;
        double t = jerr[j] / VIDEO_JOINT_ERR_FULL_CM;
        t = isfinite(t) ? (t < 0 ? 0 : t > 1 ? 1 : t) : 1;
        for (int k = 0; k < 3; k++) c[k] = (float)(c[k] + t * (ERR_RGB[k] - c[k]));
    }
}

/* The band's inner x range [x0, x1) and rows [y0, y1) (top-down). */
static void strip_inner(const layout_rect *b, int *x0, int *x1, int *y0, int *y1)
{
    int pad = b->h / 4 > 2 ? b->h / 4 : 2;
    *x0 = b->x + pad;
    *x1 = b->x + b->w - pad;
    if (*x1 <= *x0) *x1 = *x0 + 1;
    *y0 = b->y + 2;
    *y1 = b->y + b->h - 2;
    if (*y1 <= *y0) *y1 = *y0 + 1;
}

int video_strip_cursor_x(const layout_rect *band, int n, double s)
{
    int x0, x1, y0, y1;
    strip_inner(band, &x0, &x1, &y0, &y1);
    double t = n > 1 ? s / (n - 1) : 0;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return x0 + (int)lround(t * (x1 - x0 - 2));
}

static inline void blend(uint8_t *p, const uint8_t bgr[3], float a)
{
    for (int k = 0; k < 3; k++) p[k] = (uint8_t)(p[k] + a * (bgr[k] - p[k]) + 0.5f);
}

void video_strip_draw(uint8_t *frame, int W, int H, const layout_rect *band, const double *err, int n,
                      double vmax, double s, const float rgb[3])
{
    int x0, x1, y0, y1;
    strip_inner(band, &x0, &x1, &y0, &y1);
    uint8_t bg[3], fg[3], white[3] = { 255, 255, 255 };
    for (int k = 0; k < 3; k++) {
        bg[k] = (uint8_t)(STRIP_BG[2 - k] * 255 + 0.5f);
        fg[k] = (uint8_t)(rgb[2 - k] * 255 + 0.5f);
    }
    int cx = video_strip_cursor_x(band, n, s);
    for (int x = band->x; x < band->x + band->w && x < W; x++) {
        double v = 0;   /* the largest value of the frames this column covers */
        if (x >= x0 && x < x1 && err && vmax > 0) {
            int fa = (int)floor((double)(x - x0) / (x1 - x0) * n), fb = (int)floor((double)(x + 1 - x0) / (x1 - x0) * n);
            if (fb <= fa) fb = fa + 1;
            for (int f = fa; f < fb && f < n; f++)
                if (isfinite(err[f]) && err[f] > v) v = err[f];
        }
        int top = y1 - (int)lround((v > vmax ? 1 : v / vmax) * (y1 - y0));
        for (int y = band->y; y < band->y + band->h && y < H; y++) {
            uint8_t *p = frame + ((size_t)(H - 1 - y) * W + (size_t)x) * 4;
            if (x == cx || x == cx + 1) { blend(p, white, 1); continue; }
            blend(p, bg, STRIP_BG_ALPHA);
            if (x >= x0 && x < x1 && y >= top && y < y1 && v > 0) blend(p, fg, 0.9f);
        }
    }
}
