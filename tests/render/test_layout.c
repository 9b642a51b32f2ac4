/* layout: grids, rectangles, font sizes. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "render/layout.h"

#include <string.h>

static void test_auto_grid(void **state)
{
    (void)state;
    const int want[13][2] = { {0,0}, {1,1}, {1,2}, {1,3}, {2,2}, {2,3}, {2,3}, {2,4}, {2,4}, {3,3}, {2,5}, {3,4}, {3,4} };
    for (int n = 1; n <= 12; n++) {
        int r, c;
        layout_auto_grid(n, 16.0 / 9, &r, &c);
        assert_true(r * c >= n);
        assert_true((r - 1) * c < n);   /* no empty row */
        if (r != want[n][0] || c != want[n][1])
            fail_msg("%d panels: %d x %d, expected %d x %d", n, r, c, want[n][0], want[n][1]);
    }
}

static int overlap(layout_rect a, layout_rect b)
{
    return a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
}

static void test_rects(void **state)
{
    (void)state;
    const int sizes[3][2] = { {1280, 720}, {640, 360}, {1920, 1080} };
    for (int s = 0; s < 3; s++)
        for (int n = 1; n <= 12; n++) {
            layout L;
            mr_err err = {0};
            int W = sizes[s][0], H = sizes[s][1];
            assert_int_equal(layout_compute(&(layout_desc){ .width = W, .height = H, .npanels = n }, &L, &err), 0);
            assert_int_equal(L.title.y, 0);
            assert_int_equal(L.title.w, W);
            assert_true(L.title.h >= 16);
            for (int i = 0; i < n; i++) {
                layout_rect p = L.panel[i], b = L.label[i];
                assert_true(p.x >= 0 && p.y >= L.title.h && p.x + p.w <= W && p.y + p.h <= H);
                assert_true(p.w > 40 && p.h > 40);
                assert_true(b.x == p.x && b.y == p.y && b.w == p.w && b.h > 8 && b.h <= p.h / 3);
                for (int k = 0; k < i; k++) assert_false(overlap(p, L.panel[k]));
            }
            /* Panels fill the width of their row to within the gutters. */
            assert_true(L.panel[L.cols - 1 < n ? L.cols - 1 : n - 1].x +
                        L.panel[L.cols - 1 < n ? L.cols - 1 : n - 1].w == W);
        }
}

static void test_fonts_scale(void **state)
{
    (void)state;
    layout a, b;
    mr_err err = {0};
    assert_int_equal(layout_compute(&(layout_desc){ .width = 1280, .height = 720, .npanels = 2 }, &a, &err), 0);
    assert_int_equal(layout_compute(&(layout_desc){ .width = 1920, .height = 1080, .npanels = 2 }, &b, &err), 0);
    assert_true(a.title_font_px >= 20 && a.title_font_px <= 26);
    assert_true(b.title_font_px > 1.4 * a.title_font_px);
    assert_true(b.label_font_px > 1.4 * a.label_font_px);
    assert_int_equal(layout_compute(&(layout_desc){ .width = 640, .height = 360, .npanels = 2 }, &a, &err), 0);
    assert_true(a.label_font_px >= 11);   /* legible floor */
    assert_true(a.title_font_px >= 12);
}

static void test_given_grid_and_errors(void **state)
{
    (void)state;
    layout L;
    mr_err err = {0};
    assert_int_equal(layout_compute(&(layout_desc){ .width = 1280, .height = 720, .npanels = 4, .rows = 1 }, &L, &err), 0);
    assert_int_equal(L.rows, 1);
    assert_int_equal(L.cols, 4);
    assert_int_equal(layout_compute(&(layout_desc){ .width = 1280, .height = 720, .npanels = 5, .rows = 2, .cols = 2 }, &L, &err), MR_ERANGE);
    assert_non_null(strstr(err.msg, "2 x 2 grid cannot hold 5 panels"));
    assert_int_equal(layout_compute(&(layout_desc){ .width = 1280, .height = 720, .npanels = 13 }, &L, &err), MR_ERANGE);
    assert_int_equal(layout_compute(&(layout_desc){ .width = 1280, .height = 720, .npanels = 0 }, &L, &err), MR_ERANGE);
    assert_int_equal(layout_compute(NULL, &L, &err), MR_EARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_auto_grid),
        cmocka_unit_test(test_rects),
        cmocka_unit_test(test_fonts_scale),
        cmocka_unit_test(test_given_grid_and_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
