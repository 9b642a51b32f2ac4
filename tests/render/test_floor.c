/* Tests for render/floor: the CPU floor's tile colours, horizon and fog, and
 * the premultiplied compositing of figures over it. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdlib.h>
#include <string.h>

#include "render/camera.h"
#include "render/floor.h"

static const float BG[3] = { 0.86f, 0.87f, 0.90f };

/* BGRA of a pure colour bg - off, as floor.c makes its tiles. */
static void expect_rgb(const uint8_t *px, double off, int tol)
{
    for (int k = 0; k < 3; k++) {
        int want = (int)(((double)BG[2 - k] - off) * 255 + 0.5);
        if (abs(px[k] - want) > tol)
            fail_msg("channel %d: %d, want %d (offset %.2f)", k, px[k], want, off);
    }
    assert_int_equal(px[3], 255);
}

/* Looking straight down from 2 m, the centre pixel shows the tile under the
 * target: (25, 25) cm lies on tile (0, 0), even, the darker colour; (75, 25)
 * on tile (1, 0), odd, the lighter one. Close up there is no fog. */
static void test_tile_parity_from_above(void **state)
{
    (void)state;
    enum { W = 64, H = 64 };
    uint8_t *img = malloc(W * H * 4);
    cam_view v;
    double t0[3] = { 25, 0, 25 }, t1[3] = { 75, 0, 25 };
    cam_look(t0, 0, 89.5, 200, 20, 1.0, &v);
    assert_int_equal(floor_draw(&v, W, H, 0, BG, img, W * 4), 0);
    expect_rgb(img + ((H / 2) * W + W / 2) * 4, 0.21, 2);
    cam_look(t1, 0, 89.5, 200, 20, 1.0, &v);
    assert_int_equal(floor_draw(&v, W, H, 0, BG, img, W * 4), 0);
    expect_rgb(img + ((H / 2) * W + W / 2) * 4, 0.12, 2);
    free(img);
}

/* A level camera 1 m above the floor: the upper half of the image is sky
 * (exactly the background), the bottom row is floor, and the rows just
 * below the horizon have faded into the background through the fog. */
static void test_horizon_and_fog(void **state)
{
    (void)state;
    enum { W = 80, H = 60 };
    uint8_t *img = malloc(W * H * 4);
    cam_view v;
    double t[3] = { 0, 100, 0 };
    cam_look(t, 0, 0, 300, 40, (double)W / H, &v);
    assert_int_equal(floor_draw(&v, W, H, 0, BG, img, W * 4), 0);
    uint8_t bgc[4] = { (uint8_t)((double)BG[2] * 255 + 0.5), (uint8_t)((double)BG[1] * 255 + 0.5),
                       (uint8_t)((double)BG[0] * 255 + 0.5), 255 };
    /* rows bottom-up: row H-1 is the top */
    for (int r = H / 2 + 1; r < H; r++)
        for (int c = 0; c < W; c++)
            assert_memory_equal(img + (r * W + c) * 4, bgc, 4);
    /* just below the horizon: fogged to within a couple of levels of bg */
    const uint8_t *nh = img + ((H / 2 - 1) * W + W / 2) * 4;
    for (int k = 0; k < 3; k++)
        assert_true(abs(nh[k] - bgc[k]) <= 2);
    /* the bottom row is floor: darker than the background */
    const uint8_t *bot = img + (0 * W + W / 2) * 4;
    assert_true(bot[1] < bgc[1] - 20);
    free(img);
}

/* A table made for one target and slid to another gives the floor drawn
 * afresh for that target (within a level of rounding), with the SIMD and
 * scalar columns alike (a width that is not a multiple of four). */
static void test_table_slides(void **state)
{
    (void)state;
    enum { W = 83, H = 47 };
    uint8_t *a = malloc(W * H * 4), *b = malloc(W * H * 4);
    cam_view v;
    double t0[3] = { 40, 80, -30 };
    cam_look(t0, 30, 12, 420, 35, (double)W / H, &v);
    cam_shift(&v, 0, -0.1);
    floor_table *t = NULL;
    assert_int_equal(floor_table_create(&v, W, H, -4, BG, &t), 0);
    for (int k = 0; k < 4; k++) {
        double tk[3] = { 40 + 61.3 * k, 80, -30 - 1234.5 * k };
        cam_look(tk, 30, 12, 420, 35, (double)W / H, &v);
        cam_shift(&v, 0, -0.1);
        assert_int_equal(floor_draw(&v, W, H, -4, BG, a, W * 4), 0);
        floor_table_draw(t, tk[0], tk[2], b, W * 4);
        int lighter = 0;
        for (int i = 0; i < W * H * 4; i++) {
            if (abs(a[i] - b[i]) > 1) fail_msg("frame %d byte %d: %d vs %d", k, i, a[i], b[i]);
            lighter += k && a[i] != b[i];
        }
        assert_true(lighter < W * H);   /* rounding only */
    }
    floor_table_destroy(t);
    floor_table_destroy(NULL);
    free(a);
    free(b);
}

/* Premultiplied over opaque, in place on the floor: transparent keeps the
 * floor, opaque the figure, half coverage mixes them. */
static void test_composite_over(void **state)
{
    (void)state;
    uint8_t fig[12] = { 0, 0, 0, 0,  10, 20, 30, 255,  50, 0, 100, 128 };
    uint8_t flo[12] = { 200, 100, 50, 255,  200, 100, 50, 255,  200, 100, 50, 255 };
    floor_composite_over(flo, fig, 3);
    uint8_t want[12] = { 200, 100, 50, 255,  10, 20, 30, 255,
                         (uint8_t)(50 + (127 * 200 + 127) / 255), (uint8_t)(0 + (127 * 100 + 127) / 255),
                         (uint8_t)(100 + (127 * 50 + 127) / 255), 255 };
    assert_memory_equal(flo, want, 12);
}

/* The same over random pixels of any length up to 37: every byte as the
 * formula says, saturating where colour + floor exceeds 255 (not
 * premultiplied), the floor untouched where coverage is 0 (a quarter of
 * the pixels, and a run of four). */
static void test_composite_over_random(void **state)
{
    (void)state;
    uint32_t x = 12345;
    for (int n = 0; n <= 37; n++) {
        uint8_t fig[37 * 4], flo[37 * 4], want[37 * 4];
        for (int i = 0; i < 4 * n; i++) {
            x = x * 1664525u + 1013904223u;
            fig[i] = (uint8_t)(x >> 24);
            x = x * 1664525u + 1013904223u;
            flo[i] = (uint8_t)(x >> 24);
        }
        for (int p = 0; p < n; p++) {
            x = x * 1664525u + 1013904223u;
            if ((x >> 30) == 0 || (p >= 8 && p < 12)) fig[4 * p + 3] = 0;
        }
        for (int p = 0; p < n; p++) {
            unsigned a = fig[4 * p + 3];
            for (int k = 0; k < 4; k++) want[4 * p + k] = flo[4 * p + k];
            if (a == 0) continue;
            for (int k = 0; k < 3; k++) {
                unsigned v = fig[4 * p + k] + ((255 - a) * flo[4 * p + k] + 127) / 255;
                want[4 * p + k] = (uint8_t)(v > 255 ? 255 : v);
            }
            want[4 * p + 3] = 255;
        }
        floor_composite_over(flo, fig, (size_t)n);
        if (n) assert_memory_equal(flo, want, 4 * (size_t)n);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tile_parity_from_above),
        cmocka_unit_test(test_horizon_and_fog),
        cmocka_unit_test(test_table_slides),
        cmocka_unit_test(test_composite_over),
        cmocka_unit_test(test_composite_over_random),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
