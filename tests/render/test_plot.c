/* plot: the PNG is written atomically, decodes at the expected size, and
 * shows the series' colours inside the plot area. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "render/plot.h"
#include "render/encoder.h"
#include "tests/render/helpers.h"
#include "core/fileio.h"

#include <cairo.h>

static const double R[] = { 1, 2, 3, 5, 8, 12, 20 };
static const double E1[] = { 9.1, 6.3, 4.2, 2.3, 1.4, 0.9, 0.5 };
static const double E2[] = { 8.0, 5.1, 3.9, 2.9, 2.2, 1.9, 1.7 };

/* Counts pixels near colour (r, g, b) in the central 80 % of the image. */
static int count_colour(cairo_surface_t *s, int r, int g, int b, int *nonwhite)
{
    int W = cairo_image_surface_get_width(s), H = cairo_image_surface_get_height(s);
    int st = cairo_image_surface_get_stride(s);
    const uint8_t *d = cairo_image_surface_get_data(s);
    int n = 0;
    *nonwhite = 0;
    for (int y = H / 10; y < H * 9 / 10; y++)
        for (int x = W / 10; x < W * 9 / 10; x++) {
            const uint8_t *p = d + (size_t)y * st + 4 * (size_t)x;   /* B,G,R,A */
            if (abs(p[2] - r) < 20 && abs(p[1] - g) < 20 && abs(p[0] - b) < 20) n++;
            if (p[0] < 235 || p[1] < 235 || p[2] < 235) (*nonwhite)++;
        }
    return n;
}

static void test_plot_written(void **state)
{
    (void)state;
    char path[512], tmp[600];
    snprintf(path, sizeof path, "%s/plot.png", tmpdir());
    remove(path);
    plot_series s[2] = { { .name = "PCA", .x = R, .y = E1, .n = 7 },
                         { .name = "kernel PCA", .x = R, .y = E2, .n = 7 } };
    mr_err err = {0};
    assert_int_equal(plot_png(&(plot_desc){ .path = path, .title = "held-out error",
                                            .xlabel = "components r", .ylabel = "position RMS (cm)",
                                            .series = s, .nseries = 2 }, &err), 0);
    fio_temp_name(path, tmp, sizeof tmp);
    assert_false(file_exists(tmp));
    cairo_surface_t *img = cairo_image_surface_create_from_png(path);
    assert_int_equal(cairo_surface_status(img), CAIRO_STATUS_SUCCESS);
    assert_int_equal(cairo_image_surface_get_width(img), 960);
    assert_int_equal(cairo_image_surface_get_height(img), 600);
    int nonwhite;
    int blue = count_colour(img, 31, 120, 181, &nonwhite);     /* first series */
    int orange = count_colour(img, 255, 127, 14, &nonwhite);   /* second series */
    assert_true(blue > 300);
    assert_true(orange > 300);
    assert_true(nonwhite > 3000);
    cairo_surface_destroy(img);
}

static void test_plot_log_and_size(void **state)
{
    (void)state;
    char path[512];
    snprintf(path, sizeof path, "%s/plot_log.png", tmpdir());
    double y[] = { 9.1, 0, -1, 2.3, NAN, 0.9, 0.5 };   /* non-positive and NaN skipped */
    plot_series s = { .name = NULL, .x = R, .y = y, .n = 7 };
    mr_err err = {0};
    assert_int_equal(plot_png(&(plot_desc){ .path = path, .series = &s, .nseries = 1, .log_y = 1,
                                            .width = 640, .height = 400 }, &err), 0);
    cairo_surface_t *img = cairo_image_surface_create_from_png(path);
    assert_int_equal(cairo_surface_status(img), CAIRO_STATUS_SUCCESS);
    assert_int_equal(cairo_image_surface_get_width(img), 640);
    assert_int_equal(cairo_image_surface_get_height(img), 400);
    int nonwhite;
    assert_true(count_colour(img, 31, 120, 181, &nonwhite) > 100);
    cairo_surface_destroy(img);
}

static void test_plot_errors(void **state)
{
    (void)state;
    char path[512];
    mr_err err = {0};
    double y[] = { 0, -1 };
    plot_series s = { .name = "x", .x = R, .y = y, .n = 2 };
    snprintf(path, sizeof path, "%s/plot_bad.png", tmpdir());
    remove(path);
    assert_int_equal(plot_png(NULL, &err), MR_EARG);
    assert_int_equal(plot_png(&(plot_desc){ .path = path, .series = &s, .nseries = 1, .log_y = 1 }, &err), MR_ERANGE);
    assert_non_null(strstr(err.msg, "no finite point"));
    assert_int_equal(plot_png(&(plot_desc){ .path = path, .series = &s, .nseries = 1, .width = 50 }, &err), MR_ERANGE);
    assert_false(file_exists(path));
    snprintf(path, sizeof path, "%s/no-such-dir/plot.png", tmpdir());
    assert_int_equal(plot_png(&(plot_desc){ .path = path, .series = &s, .nseries = 1 }, &err), MR_EIO);
    assert_false(file_exists(path));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_plot_written),
        cmocka_unit_test(test_plot_log_and_size),
        cmocka_unit_test(test_plot_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
