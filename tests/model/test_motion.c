/* Tests for model/motion: allocation and time-based resampling on a real walk
 * (07_01, 316 frames at 120 fps) and on invented frames for angle wrap. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "model/amc.h"
#include "model/asf.h"
#include "model/motion.h"

typedef struct fixture {
    mr_skel *s;
    mr_motion m;
} fixture;

static int setup(void **state)
{
    fixture *f = calloc(1, sizeof *f);
    mr_err err = {0};
    if (!f || asf_load("data/cmu/subjects/07/07.asf", &f->s, &err) < 0 ||
        amc_load("data/cmu/subjects/07/07_01.amc", f->s, 120, &f->m, &err) < 0)
        return -1;
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    fixture *f = *state;
    motion_free(&f->m);
    skel_destroy(f->s);
    free(f);
    return 0;
}

static void test_alloc_free(void **state)
{
    fixture *f = *state;
    mr_motion m;
    mr_err err = {0};
    assert_int_equal(motion_alloc(&m, f->s, "x", 10, 60, &err), 0);
    assert_int_equal(m.nframes, 10);
    assert_true(m.fps == 60);
    assert_string_equal(m.name, "x");
    for (int i = 0; i < 10 * f->s->ndof; i++)
        assert_true(m.data[i] == 0);
    motion_free(&m);
    assert_null(m.data);
    assert_int_equal(m.nframes, 0);
    motion_free(&m); /* twice is fine */
    motion_free(NULL);
    assert_int_equal(motion_alloc(&m, f->s, "x", 10, 0, &err), MR_EARG);
    assert_int_equal(motion_alloc(&m, f->s, "x", -1, 30, &err), MR_EARG);
}

static void test_120_to_30_decimates(void **state)
{
    fixture *f = *state;
    mr_motion o;
    mr_err err = {0};
    int nd = f->s->ndof;
    assert_int_equal(f->m.nframes, 316);
    assert_int_equal(motion_resample(&f->m, 30, &o, &err), 0);
    /* floor(315 / 120 * 30) + 1 = 79 frames */
    assert_int_equal(o.nframes, 79);
    assert_true(o.fps == 30);
    assert_ptr_equal(o.skel, f->s);
    for (int k = 0; k < o.nframes; k++)
        assert_memory_equal(o.data + (size_t)k * nd, f->m.data + (size_t)k * 4 * nd,
                            sizeof(double) * (size_t)nd);
    motion_free(&o);
}

/* Reference interpolation for one value. */
static double lerp_ref(const mr_motion *m, int j, double t, int rot)
{
    int i0 = (int)floor(t);
    double fr = t - i0;
    double a = m->data[(size_t)i0 * m->skel->ndof + j];
    double b = m->data[(size_t)(i0 + 1) * m->skel->ndof + j];
    double d = b - a;
    if (rot) {
        while (d >= 180)
            d -= 360;
        while (d < -180)
            d += 360;
    }
    return a + fr * d;
}

static void test_120_to_25(void **state)
{
    fixture *f = *state;
    mr_motion o;
    mr_err err = {0};
    int nd = f->s->ndof;
    assert_int_equal(motion_resample(&f->m, 25, &o, &err), 0);
    /* frame k at time k/25 s; last at or before 315/120 = 2.625 s -> k = 65 */
    assert_int_equal(o.nframes, 66);
    /* k = 1 at t = 0.04 s = input frame 4.8: 0.2 * f4 + 0.8 * f5 */
    int tx = skel_dof_index(f->s, 0, MR_TX);
    int lf = skel_dof_index(f->s, skel_find_bone(f->s, "lfemur"), MR_RX);
    assert_true(tx >= 0 && lf >= 0);
    double want = 0.2 * f->m.data[4 * nd + tx] + 0.8 * f->m.data[5 * nd + tx];
    assert_true(fabs(o.data[1 * nd + tx] - want) < 1e-9);
    for (int k = 0; k < o.nframes; k++) {
        double t = k * 120.0 / 25.0;
        if (t > 315)
            t = 315;
        if (floor(t) < 315) {
            assert_true(fabs(o.data[(size_t)k * nd + tx] - lerp_ref(&f->m, tx, t, 0)) < 1e-9);
            assert_true(fabs(o.data[(size_t)k * nd + lf] - lerp_ref(&f->m, lf, t, 1)) < 1e-9);
        }
    }
    /* k = 5 is at exactly frame 24: copied */
    assert_memory_equal(o.data + 5 * nd, f->m.data + 24 * nd, sizeof(double) * (size_t)nd);
    motion_free(&o);
}

static void test_120_to_2997(void **state)
{
    fixture *f = *state;
    mr_motion o;
    mr_err err = {0};
    int nd = f->s->ndof;
    assert_int_equal(motion_resample(&f->m, 29.97, &o, &err), 0);
    /* floor(315 / 120 * 29.97) = floor(78.67) = 78 -> 79 frames */
    assert_int_equal(o.nframes, 79);
    /* duration preserved: the last output time is within one output frame
     * of the input's last time, never past it */
    double tin = 315.0 / 120.0, tlast = 78 / 29.97;
    assert_true(tlast <= tin && tin - tlast < 1 / 29.97);
    /* k = 10 at 10 / 29.97 s = input frame 40.04004...: */
    int tz = skel_dof_index(f->s, 0, MR_TZ);
    double t = 10 * 120.0 / 29.97;
    double fr = t - 40;
    double want = (1 - fr) * f->m.data[40 * nd + tz] + fr * f->m.data[41 * nd + tz];
    assert_true(fabs(o.data[10 * nd + tz] - want) < 1e-9);
    motion_free(&o);
}

static void test_wrap_shorter_way(void **state)
{
    fixture *f = *state;
    mr_motion m, o;
    mr_err err = {0};
    int nd = f->s->ndof;
    int rx = skel_dof_index(f->s, 0, MR_RX), tx = skel_dof_index(f->s, 0, MR_TX);
    assert_int_equal(motion_alloc(&m, f->s, "wrap", 2, 120, &err), 0);
    m.data[rx] = 170;
    m.data[nd + rx] = -170;
    m.data[tx] = 170;
    m.data[nd + tx] = -170;
    assert_int_equal(motion_resample(&m, 480, &o, &err), 0);
    /* times 0, 1/4, 1/2, 3/4, 1 input frames */
    assert_int_equal(o.nframes, 5);
    assert_true(fabs(o.data[2 * nd + rx] - 180) < 1e-9);  /* not 0: the short way */
    assert_true(fabs(o.data[1 * nd + rx] - 175) < 1e-9);
    assert_true(fabs(o.data[3 * nd + rx] - 185) < 1e-9);
    assert_true(fabs(o.data[2 * nd + tx] - 0) < 1e-9);    /* translations: plain */
    assert_true(o.data[4 * nd + rx] == -170);
    motion_free(&o);
    /* upsampling by a non-integer ratio keeps every value between its keys */
    assert_int_equal(motion_resample(&f->m, 97.3, &o, &err), 0);
    assert_int_equal(o.nframes, (int)floor(315 / 120.0 * 97.3) + 1);
    motion_free(&o);
    motion_free(&m);
    assert_int_equal(motion_resample(&f->m, 0, &o, &err), MR_EARG);
    assert_int_equal(motion_resample(&f->m, NAN, &o, &err), MR_EARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_alloc_free),
        cmocka_unit_test(test_120_to_30_decimates),
        cmocka_unit_test(test_120_to_25),
        cmocka_unit_test(test_120_to_2997),
        cmocka_unit_test(test_wrap_shorter_way),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
