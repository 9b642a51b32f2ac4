/* floor: the checkered ground on the CPU. See floor.h. */
#include "render/floor.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#if defined(__SSE2__) && !defined(FLOOR_SCALAR)
#include <emmintrin.h>
#endif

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

struct floor_table {
    int w, h;
    double tx, tz;       /* the target (x, z) the table was made for, cm */
    float bgk[3];        /* background B, G, R in 0..255, + 0.5 for rounding */
    /* per pixel (row-major, rows bottom-up), for a target at (tx, tz): the
     * ground hit in tiles (u0, v0), half the filter footprint in tiles
     * (hu, hv), and the darkening a + b * (checker term) times 255 that
     * turns the background into fogged tile colour (0 where the ray misses
     * the floor or the fog has swallowed it) */
    float *u0, *v0, *hu, *hv, *a, *b;
    unsigned char *hit;  /* per pixel: 1 where the ray meets the floor */
};

void floor_table_destroy(floor_table *t)
{
    if (!t)
        return;
    free(t->u0);
    free(t->hit);
    free(t);
}

int floor_table_create(const cam_view *v, int w, int h, double floor_y, const float bg[3],
                       floor_table **out)
{
    if (w < 1 || h < 1)
        return -1;
    floor_table *t = calloc(1, sizeof *t);
    size_t np = (size_t)w * (size_t)h, nc = (size_t)w + 1;
    double *hbuf = malloc(sizeof(double) * 4 * nc);
    unsigned char *obuf = malloc(2 * nc);
    if (t) {
        t->u0 = malloc(sizeof(float) * 6 * np);
        t->hit = calloc(np, 1);
    }
    if (!t || !t->u0 || !t->hit || !hbuf || !obuf) {
        floor_table_destroy(t);
        free(hbuf);
        free(obuf);
        return -1;
    }
    t->w = w;
    t->h = h;
    t->tx = v->target[0];
    t->tz = v->target[2];
    t->v0 = t->u0 + np;
    t->hu = t->v0 + np;
    t->hv = t->hu + np;
    t->a = t->hv + np;
    t->b = t->a + np;
    for (int k = 0; k < 3; k++) {
        /* the background byte exactly as before, + 0.5 so that truncating
         * bgk - darkening rounds */
        double b8 = (double)bg[2 - k] * 255.0 + 0.5;
        b8 = b8 < 0 ? 0 : b8 > 255 ? 255 : b8;
        t->bgk[k] = (float)(int)b8 + 0.5f;
    }
    for (size_t i = 0; i < np; i++) {
        t->u0[i] = t->v0[i] = t->a[i] = t->b[i] = 0;
        t->hu[i] = t->hv[i] = 1;
    }
    double pv[16], inv[16];
    mul4(v->proj, v->view, pv);
    if (inv4(pv, inv) < 0) {   /* no floor: all background */
        free(hbuf);
        free(obuf);
        *out = t;
        return 0;
    }
    double *hxa[2] = { hbuf, hbuf + nc }, *hza[2] = { hbuf + 2 * nc, hbuf + 3 * nc };
    unsigned char *oka[2] = { obuf, obuf + nc };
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
        size_t i = (size_t)r * (size_t)w;
        for (int c = 0; c < w; c++, i++) {
            if (!ok[c])
                continue;
            /* footprint: to the right neighbour and the pixel above (the
             * one below where the row above is past the horizon) */
            double ax = ok[c + 1] ? fabs(hx[c + 1] - hx[c]) : 4 * tile;
            double az = ok[c + 1] ? fabs(hz[c + 1] - hz[c]) : 4 * tile;
            double bx = uok[c] ? fabs(ux[c] - hx[c]) : 4 * tile;
            double bz = uok[c] ? fabs(uz[c] - hz[c]) : 4 * tile;
            double wx = (ax + bx) / tile, wz = (az + bz) / tile;
            wx = wx < 1e-4 ? 1e-4 : wx > 4 ? 4 : wx; /* past a few tiles it is flat */
            wz = wz < 1e-4 ? 1e-4 : wz > 4 ? 4 : wz;
            double ze = fabs(V[2] * hx[c] + V[6] * floor_y + V[10] * hz[c] + V[14]);
            double f = (fog1 - ze) / (fog1 - fog0);
            f = f < 0 ? 0 : f > 1 ? 1 : f;
            /* The tiles are bg - 0.21 (even) and bg - 0.12 (odd), mixed by
             * the odd tiles' coverage 0.5 - 0.5 S (S: the product of the
             * two box-filtered square waves) and faded into bg by the fog
             * factor f: bg - f (0.165 + 0.045 S). */
            t->hit[i] = 1;
            t->u0[i] = (float)((hx[c] - t->tx) / tile);
            t->v0[i] = (float)((hz[c] - t->tz) / tile);
            t->hu[i] = (float)(0.5 * wx);
            t->hv[i] = (float)(0.5 * wz);
            t->a[i] = (float)(255.0 * 0.165 * f);
            t->b[i] = (float)(255.0 * 0.045 * f / (0.25 * wx * wz));
        }
        cur = up;
    }
    free(hbuf);
    free(obuf);
    *out = t;
    return 0;
}

/* |fract(p / 2) - 1/2|: the integral of the unit square wave of period 2
 * (+1 on even tiles, -1 on odd) is 1 - 2 trif(p), so the wave averaged over
 * [p - hw, p + hw] is (trif(p - hw) - trif(p + hw)) / hw. p stays within a
 * few hundred tiles (floor_table_draw keeps it small). */
static inline float trif(float p)
{
    float h = 0.5f * p;
    float fl = (float)(int)h;
    fl -= fl > h ? 1.0f : 0.0f;
    return fabsf(h - fl - 0.5f);
}

#if defined(__SSE2__) && !defined(FLOOR_SCALAR)
/* trif() of four values. */
static inline __m128 tri4(__m128 p)
{
    const __m128 half = _mm_set1_ps(0.5f), one = _mm_set1_ps(1.0f);
    const __m128 absm = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
    __m128 h = _mm_mul_ps(half, p);
    __m128 fl = _mm_cvtepi32_ps(_mm_cvttps_epi32(h));
    fl = _mm_sub_ps(fl, _mm_and_ps(_mm_cmpgt_ps(fl, h), one));
    return _mm_and_ps(absm, _mm_sub_ps(_mm_sub_ps(h, fl), half));
}
#endif

static inline uint8_t to8f(float v)
{
    return (uint8_t)(v < 0 ? 0 : v > 255 ? 255 : (int)v);
}

void floor_table_draw(const floor_table *t, double tx, double tz, uint8_t *bgra, size_t stride)
{
    /* The table holds hits relative to its target; the checker has a
     * period of two tiles, so the target's own position enters modulo two
     * tiles and the float sums stay small however far it has walked. */
    double ou = tx / FLOOR_TILE_CM, ov = tz / FLOOR_TILE_CM;
    ou -= 2.0 * floor(0.5 * ou);
    ov -= 2.0 * floor(0.5 * ov);
    float fu = (float)ou, fv = (float)ov;
    float b0 = t->bgk[0], b1 = t->bgk[1], b2 = t->bgk[2];
    for (int r = 0; r < t->h; r++) {
        size_t i0 = (size_t)r * (size_t)t->w;
        const float *u0 = t->u0 + i0, *v0 = t->v0 + i0, *hu = t->hu + i0, *hv = t->hv + i0;
        const float *a = t->a + i0, *b = t->b + i0;
        uint8_t *px = bgra + (size_t)r * stride;
        int c = 0;
#if defined(__SSE2__) && !defined(FLOOR_SCALAR)
        /* The loop below, four pixels at a time (the same float operations
         * in the same order, so the same bytes). */
        const __m128 zero = _mm_setzero_ps(), top = _mm_set1_ps(255.0f);
        const __m128 vfu = _mm_set1_ps(fu), vfv = _mm_set1_ps(fv);
        const __m128 vb0 = _mm_set1_ps(b0), vb1 = _mm_set1_ps(b1), vb2 = _mm_set1_ps(b2);
        const __m128i alpha = _mm_set1_epi32((int)0xff000000u);
        for (; c + 4 <= t->w; c += 4) {
            __m128 u = _mm_add_ps(_mm_loadu_ps(u0 + c), vfu), v = _mm_add_ps(_mm_loadu_ps(v0 + c), vfv);
            __m128 hu4 = _mm_loadu_ps(hu + c), hv4 = _mm_loadu_ps(hv + c);
            __m128 su = _mm_sub_ps(tri4(_mm_sub_ps(u, hu4)), tri4(_mm_add_ps(u, hu4)));
            __m128 sv = _mm_sub_ps(tri4(_mm_sub_ps(v, hv4)), tri4(_mm_add_ps(v, hv4)));
            __m128 dk = _mm_add_ps(_mm_loadu_ps(a + c), _mm_mul_ps(_mm_loadu_ps(b + c), _mm_mul_ps(su, sv)));
            __m128i cb = _mm_cvttps_epi32(_mm_min_ps(top, _mm_max_ps(zero, _mm_sub_ps(vb0, dk))));
            __m128i cg = _mm_cvttps_epi32(_mm_min_ps(top, _mm_max_ps(zero, _mm_sub_ps(vb1, dk))));
            __m128i cr = _mm_cvttps_epi32(_mm_min_ps(top, _mm_max_ps(zero, _mm_sub_ps(vb2, dk))));
            __m128i q = _mm_or_si128(_mm_or_si128(cb, _mm_slli_epi32(cg, 8)),
                                     _mm_or_si128(_mm_slli_epi32(cr, 16), alpha));
            _mm_storeu_si128((__m128i *)(void *)(px + 4 * c), q);
        }
#endif
        for (; c < t->w; c++) {
            float u = u0[c] + fu, v = v0[c] + fv;
            float s = (trif(u - hu[c]) - trif(u + hu[c])) * (trif(v - hv[c]) - trif(v + hv[c]));
            float d = a[c] + b[c] * s;
            px[4 * c + 0] = to8f(b0 - d);
            px[4 * c + 1] = to8f(b1 - d);
            px[4 * c + 2] = to8f(b2 - d);
            px[4 * c + 3] = 255;
        }
    }
}

int floor_draw(const cam_view *v, int w, int h, double floor_y, const float bg[3],
               uint8_t *bgra, size_t stride)
{
    if (w < 1 || h < 1)
        return 0;
    floor_table *t;
    if (floor_table_create(v, w, h, floor_y, bg, &t) < 0)
        return -1;
    floor_table_draw(t, v->target[0], v->target[2], bgra, stride);
    floor_table_destroy(t);
    return 0;
}

void floor_composite_over(uint8_t *dst, const uint8_t *fig, size_t n)
{
    for (size_t i = 0; i < n; i++, dst += 4, fig += 4) {
        unsigned a = fig[3];
        if (a == 0)
            continue;
        unsigned ia = 255 - a;
        for (int k = 0; k < 3; k++) {
            unsigned v = fig[k] + (ia * dst[k] + 127) / 255;
            dst[k] = (uint8_t)(v > 255 ? 255 : v);
        }
        dst[3] = 255;
    }
}

void floor_table_blob(const floor_table *t, double tx, double tz, const floor_blob *bl,
                      const int box[4], int ox, int oy, uint8_t *img, size_t stride)
{
    const float tile = (float)FLOOR_TILE_CM;
    float bx = (float)(bl->x - tx), bz = (float)(bl->z - tz);   /* relative to the target */
    float r = (float)bl->r, r2 = r * r, ir = 1.0f / r, al = (float)bl->alpha;
    float dk[3] = { bl->bgr[0], bl->bgr[1], bl->bgr[2] };
    for (int y = box[1]; y < box[3]; y++) {
        int ty = y + oy;
        if (ty < 0 || ty >= t->h) continue;
        for (int x = box[0]; x < box[2]; x++) {
            int tx_ = x + ox;
            if (tx_ < 0 || tx_ >= t->w) continue;
            size_t i = (size_t)ty * (size_t)t->w + (size_t)tx_;
            if (!t->hit[i]) continue;
            float dx = t->u0[i] * tile - bx, dz = t->v0[i] * tile - bz, d2 = dx * dx + dz * dz;
            if (d2 >= r2) continue;
            float a = al * (1.0f - sqrtf(d2) * ir);
            uint8_t *p = img + (size_t)y * stride + 4 * (size_t)x;
            for (int k = 0; k < 3; k++)
                p[k] = (uint8_t)(p[k] + a * (dk[k] - p[k]) + 0.5f);
        }
    }
}
