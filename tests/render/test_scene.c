/* scene: the figure shader's silhouettes, analytic antialiasing, light and
 * far-to-near drawing, read back from a small target cleared to
 * transparent (so alpha is the coverage the shader wrote). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "render/camera.h"
#include "render/gl.h"
#include "render/scene.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define S 128        /* the target: S x S pixels */
#define FOV 40.0
#define DIST 30.0    /* camera distance, cm */
#define SCALE 170.0  /* figure height: joint spheres 0.026 x 170 = 4.42 cm, bones 3.57 cm */

static const double ORIGIN[3] = { 0, 0, 0 };

/* Draws figure f seen from +Z (azimuth 0, elevation 0) at DIST from the
 * origin into a transparent S x S target; returns the pixels (BGRA, rows
 * bottom-up, caller frees). */
static uint8_t *draw(const scene_figure *f, int no_antialias, cam_view *v)
{
    mr_err err = {0};
    assert_int_equal(gl_begin(&(gl_target){ .width = S, .height = S, .samples = 1 }, &err), 0);
    scene *sc = NULL;
    assert_int_equal(scene_create(&sc, &err), 0);
    cam_look(ORIGIN, 0, 0, DIST, FOV, 1.0, v);
    gl_bind(0);
    gl_clear();
    scene_panel sp = { .view = v, .vp = { 0, 0, S, S }, .layers = SCENE_FIGURES, .fig = *f,
                       .no_antialias = no_antialias };
    assert_int_equal(scene_draw_panel(sc, &sp, &err), 0);
    uint8_t *px = malloc((size_t)S * S * 4);
    assert_non_null(px);
    assert_int_equal(gl_read_bgra(px, &err), 0);
    scene_destroy(sc);
    return px;
}

/* The pixel at column x, row y from the top. */
static const uint8_t *at(const uint8_t *px, int x, int y) { return px + ((size_t)(S - 1 - y) * S + (size_t)x) * 4; }

/* The silhouette radius in pixels of a sphere of radius r cm at distance D
 * on the optical axis: focal * r / sqrt(D^2 - r^2). */
static double disc_px(double r, double D) { return S / (2 * tan(FOV * M_PI / 360)) * r / sqrt(D * D - r * r); }

/* One joint, no bone: a sphere on the optical axis. Its coverage summed
 * over the target is the area of its silhouette, antialiased or not; with
 * antialiasing the outline holds partial coverage, without it none. */
static void test_sphere_area_and_outline(void **state)
{
    (void)state;
    static const int parent[1] = { -1 };
    scene_figure f = { .joints = ORIGIN, .njoints = 1, .parent = parent, .head_joint = -1,
                       .rgba = { 0.3f, 0.4f, 0.7f, 1 }, .scale_cm = SCALE };
    double R = disc_px(0.026 * SCALE, DIST), area = M_PI * R * R;
    for (int aa = 0; aa < 2; aa++) {
        cam_view v;
        uint8_t *px = draw(&f, !aa, &v);
        double sum = 0;
        int partial = 0;
        for (size_t i = 0; i < (size_t)S * S; i++) {
            sum += px[4 * i + 3] / 255.0;
            partial += px[4 * i + 3] > 0 && px[4 * i + 3] < 255;
        }
        /* measured: 0.04 % off with the coverage ramp, 0.3 % off without */
        assert_true(fabs(sum - area) < (aa ? 0.005 : 0.01) * area);
        if (aa)
            assert_true(partial > 2 * M_PI * R * 0.8);   /* most outline pixels are partly covered */
        else
            assert_int_equal(partial, 0);
        assert_int_equal(at(px, S / 2, S / 2)[3], 255);
        assert_int_equal(at(px, 2, 2)[3], 0);
        /* lit from the upper left: brighter there than at the lower right */
        int d = (int)(0.5 * R);
        const uint8_t *ul = at(px, S / 2 - d, S / 2 - d), *lr = at(px, S / 2 + d, S / 2 + d);
        assert_true(ul[0] > lr[0] + 40);
        free(px);
    }
}

/* A bone across the view, perpendicular to the line of sight: at the
 * middle column its coverage adds up to the tube's width, and nothing is
 * drawn beyond its ends' joint spheres. */
static void test_bone_width(void **state)
{
    (void)state;
    static const double J[6] = { -4, 0, 0, 4, 0, 0 };
    static const int parent[2] = { -1, 0 };
    scene_figure f = { .joints = J, .njoints = 2, .parent = parent, .head_joint = -1,
                       .rgba = { 0.9f, 0.5f, 0.1f, 1 }, .scale_cm = SCALE };
    cam_view v;
    uint8_t *px = draw(&f, 0, &v);
    double col = 0;
    for (int y = 0; y < S; y++) col += at(px, S / 2, y)[3] / 255.0;
    /* the silhouette of a tube of radius r at distance D, seen side on, is 2 focal r / sqrt(D^2 - r^2) wide */
    double w = 2 * disc_px(0.021 * SCALE, DIST);
    assert_true(fabs(col - w) < 0.15);   /* measured: 0.02 px off */
    double x, y;
    assert_int_equal(cam_project(&v, J + 3, S, S, &x, &y), 0);
    double Rj = disc_px(0.026 * SCALE, DIST);
    int beyond = (int)ceil(x + Rj + 2);
    assert_true(beyond < S);
    for (int yy = 0; yy < S; yy++) assert_int_equal(at(px, beyond, yy)[3], 0);
    free(px);
}

/* Two spheres, the nearer listed first. The parts are drawn far to near,
 * so where the nearer one's outline crosses the farther one, its partial
 * coverage is laid over the farther sphere (alpha 255), not over the
 * transparent clear, and no seam of background shows there. */
static void test_far_to_near(void **state)
{
    (void)state;
    static const double J[6] = { 0, 0, 0, 5, 0, -12 };
    static const int parent[2] = { -1, -1 };
    scene_figure f = { .joints = J, .njoints = 2, .parent = parent, .head_joint = -1,
                       .rgba = { 0.3f, 0.4f, 0.7f, 1 }, .scale_cm = SCALE };
    cam_view v;
    uint8_t *px = draw(&f, 0, &v);
    double nx, ny, fx, fy;
    assert_int_equal(cam_project(&v, J, S, S, &nx, &ny), 0);
    assert_int_equal(cam_project(&v, J + 3, S, S, &fx, &fy), 0);
    double Rn = disc_px(0.026 * SCALE, DIST), Rf = disc_px(0.026 * SCALE, DIST + 12);
    int outline = 0, seen_far = 0;
    for (int y = 0; y < S; y++)
        for (int x = 0; x < S; x++) {
            double dn = hypot(x + 0.5 - nx, y + 0.5 - ny), df = hypot(x + 0.5 - fx, y + 0.5 - fy);
            if (df > Rf - 2) continue;   /* well inside the farther sphere's disc only */
            if (fabs(dn - Rn) < 0.5) {
                outline++;
                assert_true(at(px, x, y)[3] >= 254);
            }
            seen_far += dn > Rn + 1;
        }
    assert_true(outline >= 8);
    assert_true(seen_far > 50);   /* the farther sphere shows beside the nearer */
    free(px);
}

static int teardown(void **state)
{
    (void)state;
    gl_shutdown();
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sphere_area_and_outline),
        cmocka_unit_test(test_bone_width),
        cmocka_unit_test(test_far_to_near),
    };
    return cmocka_run_group_tests(tests, NULL, teardown);
}
