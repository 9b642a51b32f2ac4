/* camera: projection, framing, and the smoothed root track. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "render/camera.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static void test_target_projects_to_centre(void **state)
{
    (void)state;
    double t[3] = { 120, 90, -40 }, x, y;
    cam_view v;
    cam_look(t, 37, 15, 400, 40, 16.0 / 9, &v);
    assert_int_equal(cam_project(&v, t, 640, 360, &x, &y), 0);
    assert_true(fabs(x - 320) < 1e-6);
    assert_true(fabs(y - 180) < 1e-6);
    double up[3] = { t[0], t[1] + 50, t[2] };
    assert_int_equal(cam_project(&v, up, 640, 360, &x, &y), 0);
    assert_true(y < 180 - 10);   /* up is up on screen (y grows downwards) */
}

static void test_azimuth_convention(void **state)
{
    (void)state;
    double t[3] = { 0, 100, 0 }, x, y;
    cam_view v;
    /* Azimuth 90: the camera sits on +X looking towards -X; +Z is on its left. */
    cam_look(t, 90, 0, 300, 40, 1, &v);
    assert_true(fabs(v.eye[0] - 300) < 1e-9 && fabs(v.eye[2]) < 1e-9);
    double pz[3] = { 0, 100, 50 };
    assert_int_equal(cam_project(&v, pz, 100, 100, &x, &y), 0);
    assert_true(x < 50);
    /* Azimuth 0: on +Z; +X is on the right. */
    cam_look(t, 0, 0, 300, 40, 1, &v);
    assert_true(fabs(v.eye[2] - 300) < 1e-9);
    double px[3] = { 50, 100, 0 };
    assert_int_equal(cam_project(&v, px, 100, 100, &x, &y), 0);
    assert_true(x > 50);
    /* Behind the camera. */
    double behind[3] = { 0, 100, 600 };
    assert_int_equal(cam_project(&v, behind, 100, 100, &x, &y), -1);
}

static void test_fit_distance_frames_sphere(void **state)
{
    (void)state;
    double t[3] = { 0, 0, 0 }, R = 100, x, y;
    for (int i = 0; i < 2; i++) {
        double aspect = i ? 0.6 : 16.0 / 9;
        double d = cam_fit_distance(R, 40, aspect, 1.0);
        cam_view v;
        cam_look(t, 0, 0, d, 40, aspect, &v);
        double W = 360 * aspect, H = 360;
        /* The sphere's silhouette touches the tighter edge: points on the
         * sphere at the tangent stay inside the viewport. */
        for (int k = 0; k < 360; k += 10) {
            double a = k * M_PI / 180;
            double p[3] = { R * cos(a), R * sin(a), 0 };
            assert_int_equal(cam_project(&v, p, W, H, &x, &y), 0);
            assert_true(x >= -1e-6 && x <= W + 1e-6);
            assert_true(y >= -1e-6 && y <= H + 1e-6);
        }
        /* and not with much room to spare: at 0.8 of the distance a point
         * leaves the view. */
        cam_look(t, 0, 0, 0.8 * d, 40, aspect, &v);
        int out = 0;
        for (int k = 0; k < 360; k += 10) {
            double a = k * M_PI / 180;
            double p[3] = { R * cos(a), R * sin(a), 0 };
            cam_project(&v, p, W, H, &x, &y);
            out += x < 0 || x > W || y < 0 || y > H;
        }
        assert_true(out > 0);
    }
}

static void test_shift(void **state)
{
    (void)state;
    double t[3] = { 5, 6, 7 }, x, y;
    cam_view v;
    cam_look(t, 10, 20, 250, 45, 1.5, &v);
    cam_shift(&v, 0.1, -0.2);
    assert_int_equal(cam_project(&v, t, 300, 200, &x, &y), 0);
    assert_true(fabs(x - 150 * 1.1) < 1e-6);
    assert_true(fabs(y - 100 * 1.2) < 1e-6);   /* dy < 0 moves the picture down */
}

/* A root walking along +X at 100 cm/s and swaying ±8 cm sideways once per
 * second: the ±1 s centred average removes the sway and keeps the walk. */
static void test_track_removes_sway(void **state)
{
    (void)state;
    int n = 480, nj = 2;
    double *j = calloc((size_t)n * nj * 3, sizeof *j);
    for (int f = 0; f < n; f++) {
        double t = f / 120.0;
        j[(f * nj) * 3 + 0] = 100 * t;
        j[(f * nj) * 3 + 1] = 95 + 3 * sin(4 * M_PI * t);
        j[(f * nj) * 3 + 2] = 8 * sin(2 * M_PI * t);
    }
    cam_track tr = {0};
    mr_err err = {0};
    assert_int_equal(cam_track_compute(&(cam_track_desc){ .joints = j, .nframes = n, .njoints = nj,
                                           .root = 0, .src_fps = 120 }, &tr, &err), 0);
    assert_int_equal(tr.n, n);
    assert_true(fabs(tr.y - 95) < 0.1);   /* mean height, constant: no bob */
    for (int f = 120; f < n - 120; f++) {
        assert_true(fabs(tr.z[f]) < 0.1);
        assert_true(fabs(tr.x[f] - 100 * f / 120.0) < 0.01);
    }
    /* No lag at the ends: the window narrows symmetrically there. */
    assert_true(fabs(tr.x[0]) < 1e-9);
    assert_true(fabs(tr.x[n - 1] - 100 * (n - 1) / 120.0) < 1e-9);
    assert_true(fabs(tr.x[30] - 100 * 30 / 120.0) < 1e-9);
    double tg[3];
    cam_track_at(&tr, 200.5, tg);
    assert_true(fabs(tg[0] - (tr.x[200] + tr.x[201]) / 2) < 1e-9);
    assert_true(fabs(tg[1] - tr.y) < 1e-12);
    cam_track_at(&tr, -5, tg);
    assert_true(fabs(tg[0] - tr.x[0]) < 1e-12);
    cam_track_free(&tr);

    assert_int_equal(cam_track_compute(&(cam_track_desc){ .joints = j, .nframes = n, .njoints = nj,
                                           .root = 0, .src_fps = 120, .fixed = 1,
                                           .height = 80, .floor_y = 10 }, &tr, &err), 0);
    for (int f = 0; f < n; f++) {
        assert_true(fabs(tr.x[f] - tr.x[0]) < 1e-12);
        assert_true(fabs(tr.z[f] - tr.z[0]) < 1e-12);
    }
    assert_true(fabs(tr.x[0] - 100 * (n - 1) / 240.0) < 1e-6);   /* the mean root */
    assert_true(fabs(tr.y - 90) < 1e-12);
    cam_track_free(&tr);
    cam_track_free(&tr);   /* twice is fine */
    free(j);
}

static void test_track_errors(void **state)
{
    (void)state;
    cam_track tr = {0};
    mr_err err = {0};
    double j[6] = {0};
    assert_int_equal(cam_track_compute(NULL, &tr, &err), MR_EARG);
    assert_int_equal(cam_track_compute(&(cam_track_desc){ .joints = j, .nframes = 1, .njoints = 2,
                                           .root = 2, .src_fps = 120 }, &tr, &err), MR_EARG);
    assert_int_equal(err.code, MR_EARG);
    assert_int_equal(cam_track_compute(&(cam_track_desc){ .joints = j, .nframes = 1, .njoints = 2,
                                           .root = 0, .src_fps = 0 }, &tr, &err), MR_EARG);
    /* One frame works. */
    assert_int_equal(cam_track_compute(&(cam_track_desc){ .joints = j, .nframes = 1, .njoints = 2,
                                           .root = 0, .src_fps = 120 }, &tr, &err), 0);
    double tg[3];
    cam_track_at(&tr, 3, tg);
    assert_true(tg[0] == 0 && tg[2] == 0);
    cam_track_free(&tr);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_target_projects_to_centre),
        cmocka_unit_test(test_azimuth_convention),
        cmocka_unit_test(test_fit_distance_frames_sphere),
        cmocka_unit_test(test_shift),
        cmocka_unit_test(test_track_removes_sway),
        cmocka_unit_test(test_track_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
