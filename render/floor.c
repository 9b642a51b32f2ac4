/* floor: the checkered ground on the CPU. See floor.h. */
#include "render/floor.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Column-major 4x4 product r = a * b. */
static void mul4(const double a[16], const double b[16], double r[16])
{
    for (int c = 0; c < 4; c++)
        for (int i = 0; i < 4; i++) {
            double s = 0;
            for (int k = 0; k < 4; k++)
                s += a[k * 4 + i] * b[c * 4 + k];
            r[c * 4 + i] = s;
        }
}

/* Inverse of a 4x4 matrix by Gauss-Jordan elimination with partial
 * pivoting; returns 0, or -1 when it is singular. */
static int inv4(const double m[16], double out[16])
{
    double a[4][8];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            a[i][j] = m[j * 4 + i];
            a[i][j + 4] = i == j;
        }
    for (int c = 0; c < 4; c++) {
        int p = c;
        for (int i = c + 1; i < 4; i++)
            if (fabs(a[i][c]) > fabs(a[p][c]))
                p = i;
        if (fabs(a[p][c]) < 1e-300)
            return -1;
        if (p != c)
            for (int j = 0; j < 8; j++) {
                double t = a[c][j];
                a[c][j] = a[p][j];
                a[p][j] = t;
            }
        double d = a[c][c];
        for (int j = 0; j < 8; j++)
            a[c][j] /= d;
        for (int i = 0; i < 4; i++)
            if (i != c) {
                double f = a[i][c];
                for (int j = 0; j < 8; j++)
                    a[i][j] -= f * a[c][j];
            }
    }
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            out[j * 4 + i] = a[i][j + 4];
    return 0;
}

/* |fract(p / 2) - 1/2|: the integral of the unit square wave of period 2 is
 * 1 - 2 tri(p). */
static inline double tri(double p)
{
    double h = 0.5 * p;
    /* floor() without a libm call (no SSE4.1 in the baseline ISA); the
     * floor is within a few km of the origin, far inside long long */
    double fl = (double)(long long)h;
    fl -= fl > h;
    return fabs(h - fl - 0.5);
}

/* The square wave (+1 on even tiles, -1 on odd) averaged over a box of
 * width w (tile units) centred on p. */
static inline double square_box(double p, double w)
{
    return 2.0 * (tri(p - 0.5 * w) - tri(p + 0.5 * w)) / w;
}

static inline uint8_t to8(double v)
{
    v = v * 255.0 + 0.5;
    return (uint8_t)(v < 0 ? 0 : v > 255 ? 255 : v);
}

/* World (x, z) where the rays of one pixel row (centres at column 0 .. w,
 * NDC row ny) meet the plane y = fy; ok[c] = 0 where the ray misses it (at
 * or above the horizon, behind the near or past the far plane). */
static void row_hits(const double inv[16], int w, double ny, double fy, double *hx, double *hz,
                     unsigned char *ok)
{
    double N[4], F[4], dN[4];
    double x0 = 0.5 / w * 2.0 - 1.0, dx = 2.0 / w;
    for (int k = 0; k < 4; k++) {
        double base = inv[k] * x0 + inv[4 + k] * ny;
        N[k] = base + inv[12 + k] - inv[8 + k];
        F[k] = base + inv[12 + k] + inv[8 + k];
        dN[k] = inv[k] * dx;
    }
    for (int c = 0; c <= w; c++) {
        ok[c] = 0;
        if (fabs(N[3]) > 1e-300 && fabs(F[3]) > 1e-300) {
            double in = 1.0 / N[3], jf = 1.0 / F[3];
            double n1 = N[1] * in, f1 = F[1] * jf, d = f1 - n1;
            double t = fabs(d) > 1e-12 ? (fy - n1) / d : -1;
            if (t >= 0 && t <= 1) {
                double n0 = N[0] * in, n2 = N[2] * in;
                hx[c] = n0 + t * (F[0] * jf - n0);
                hz[c] = n2 + t * (F[2] * jf - n2);
                ok[c] = 1;
            }
        }
        for (int k = 0; k < 4; k++) {
            N[k] += dN[k];
            F[k] += dN[k];
        }
    }
}

int floor_draw(const cam_view *v, int w, int h, double floor_y, const float bg[3],
               uint8_t *bgra, size_t stride)
{
    if (w < 1 || h < 1)
        return 0;
    double pv[16], inv[16];
    mul4(v->proj, v->view, pv);
    uint8_t bgc[4] = { to8(bg[2]), to8(bg[1]), to8(bg[0]), 255 };
    if (inv4(pv, inv) < 0) {
        for (int r = 0; r < h; r++)
            for (int c = 0; c < w; c++)
                memcpy(bgra + (size_t)r * stride + 4 * (size_t)c, bgc, 4);
        return 0;
    }
    /* two rows of hits (this one and the one above, for the footprint),
     * w + 1 columns each (the right neighbour) */
    size_t nc = (size_t)w + 1;
    double *hbuf = malloc(sizeof(double) * 4 * nc);
    unsigned char *obuf = malloc(2 * nc);
    if (!hbuf || !obuf) {
        free(hbuf);
        free(obuf);
        return -1;
    }
    double *hxa[2] = { hbuf, hbuf + nc }, *hza[2] = { hbuf + 2 * nc, hbuf + 3 * nc };
    unsigned char *oka[2] = { obuf, obuf + nc };
    /* The same two tile colours and fog as the GL floor had. */
    double c1[3], c0[3], b[3];
    for (int k = 0; k < 3; k++) {
        b[k] = bg[k];
        c1[k] = bg[k] - 0.21; /* even tiles */
        c0[k] = bg[k] - 0.12; /* odd tiles */
    }
    double dist = 0;
    for (int k = 0; k < 3; k++)
        dist += (v->eye[k] - v->target[k]) * (v->eye[k] - v->target[k]);
    dist = sqrt(dist);
    double fog0 = 1.3 * dist, fog1 = 3.4 * dist;
    const double *V = v->view;
    const double tile = FLOOR_TILE_CM;
    int cur = 0;
    row_hits(inv, w, 0.5 / h * 2.0 - 1.0, floor_y, hxa[cur], hza[cur], oka[cur]);
    for (int r = 0; r < h; r++) {
        int up = cur ^ 1;
        row_hits(inv, w, (r + 1.5) / h * 2.0 - 1.0, floor_y, hxa[up], hza[up], oka[up]);
        const double *hx = hxa[cur], *hz = hza[cur], *ux = hxa[up], *uz = hza[up];
        const unsigned char *ok = oka[cur], *uok = oka[up];
        uint8_t *px = bgra + (size_t)r * stride;
        for (int c = 0; c < w; c++, px += 4) {
            if (!ok[c]) {
                memcpy(px, bgc, 4);
                continue;
            }
            /* footprint: to the right neighbour and the pixel above (the
             * one below where the row above is past the horizon) */
            double ax = ok[c + 1] ? fabs(hx[c + 1] - hx[c]) : 4 * tile;
            double az = ok[c + 1] ? fabs(hz[c + 1] - hz[c]) : 4 * tile;
            double bx = uok[c] ? fabs(ux[c] - hx[c]) : 4 * tile;
            double bz = uok[c] ? fabs(uz[c] - hz[c]) : 4 * tile;
            double wx = (ax + bx) / tile, wz = (az + bz) / tile;
            wx = wx < 1e-4 ? 1e-4 : wx > 4 ? 4 : wx; /* past a few tiles it is flat */
            wz = wz < 1e-4 ? 1e-4 : wz > 4 ? 4 : wz;
            double odd = 0.5 - 0.5 * square_box(hx[c] / tile, wx) * square_box(hz[c] / tile, wz);
            double ze = fabs(V[2] * hx[c] + V[6] * floor_y + V[10] * hz[c] + V[14]);
            double f = (fog1 - ze) / (fog1 - fog0);
            f = f < 0 ? 0 : f > 1 ? 1 : f;
            double col[3];
            for (int k = 0; k < 3; k++)
                col[k] = f * (c1[k] + odd * (c0[k] - c1[k])) + (1 - f) * b[k];
            px[0] = to8(col[2]);
            px[1] = to8(col[1]);
            px[2] = to8(col[0]);
            px[3] = 255;
        }
        cur = up;
    }
    free(hbuf);
    free(obuf);
    return 0;
}

void floor_composite(uint8_t *dst, const uint8_t *bg, size_t n)
{
    for (size_t i = 0; i < n; i++, dst += 4, bg += 4) {
        unsigned a = dst[3];
        if (a == 255)
            continue;
        unsigned ia = 255 - a;
        for (int k = 0; k < 3; k++) {
            unsigned v = dst[k] + (ia * bg[k] + 127) / 255;
            dst[k] = (uint8_t)(v > 255 ? 255 : v);
        }
        dst[3] = 255;
    }
}
