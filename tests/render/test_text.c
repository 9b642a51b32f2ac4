/* text: the labels really come from the DejaVu Sans face through FreeType,
 * and the overlay puts bright text on a dark band, title opaque, rows
 * flipped for the bottom-up frame. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "render/text.h"

#include <cairo.h>
#include <cairo-ft.h>
#include <stdlib.h>
#include <string.h>

static void test_font_is_dejavu(void **state)
{
    (void)state;
    cairo_surface_t *s = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, 8, 8);
    cairo_t *cr = cairo_create(s);
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_scaled_font_t *sf = cairo_get_scaled_font(cr);
    assert_int_equal(cairo_scaled_font_get_type(sf), CAIRO_FONT_TYPE_FT);
    FT_Face face = cairo_ft_scaled_font_lock_face(sf);
    assert_non_null(face);
    assert_string_equal(face->family_name, "DejaVu Sans");
    cairo_ft_scaled_font_unlock_face(sf);
    cairo_destroy(cr);
    cairo_surface_destroy(s);
}

static void test_overlay(void **state)
{
    (void)state;
    layout L;
    mr_err err = {0};
    int W = 640, H = 360;
    assert_int_equal(layout_compute(&(layout_desc){ .width = W, .height = H, .npanels = 2 }, &L, &err), 0);
    const char *labels[2] = { "original", NULL };   /* panel 2: no label, no band */
    text_overlay *o = NULL;
    assert_int_equal(text_overlay_create(&L, "07_01 (held out)", labels, &o, &err), 0);
    uint8_t *f = malloc((size_t)W * H * 4);
    memset(f, 200, (size_t)W * H * 4);   /* a light grey "scene" */
    assert_int_equal(text_overlay_apply(o, "t = 1.23 s   frame 148/316", f, &err), 0);
#define PX(x, y) (f + ((size_t)(H - 1 - (y)) * W + (x)) * 4)   /* top-down (x, y) */
    /* Title band: opaque dark with white glyphs. */
    int bright = 0, dark = 0;
    for (int y = 0; y < L.title.h; y++)
        for (int x = 0; x < W; x++) {
            bright += PX(x, y)[1] > 200;
            dark += PX(x, y)[1] < 60;
            assert_int_equal(PX(x, y)[3], 255);
        }
    assert_true(bright > 50);
    assert_true(dark > W * L.title.h / 2);
    /* Time text on the right half, title on the left. */
    int right = 0, left = 0;
    for (int y = 0; y < L.title.h; y++)
        for (int x = 0; x < W / 2; x++) {
            left += PX(x, y)[1] > 200;
            right += PX(x + W / 2, y)[1] > 200;
        }
    assert_true(left > 20 && right > 20);
    /* Label band of panel 1: darkened grey (200 under 62 % dark) with text. */
    layout_rect b = L.label[0];
    bright = dark = 0;
    for (int y = b.y; y < b.y + b.h; y++)
        for (int x = b.x; x < b.x + b.w; x++) {
            bright += PX(x, y)[0] > 220;
            dark += PX(x, y)[0] < 100;
        }
    assert_true(bright > 15);
    assert_true(dark > b.w * b.h / 2);
    /* Panel 2 has no label: untouched. */
    b = L.label[1];
    for (int y = b.y; y < b.y + b.h; y++)
        for (int x = b.x; x < b.x + b.w; x++) assert_int_equal(PX(x, y)[0], 200);
    /* Below the band: untouched scene. */
    assert_int_equal(PX(10, L.label[0].y + L.label[0].h + 2)[0], 200);
#undef PX
    text_overlay_destroy(o);
    text_overlay_destroy(NULL);
    free(f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_font_is_dejavu),
        cmocka_unit_test(test_overlay),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
