/* metrics: hand-computed values. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>

#include "analysis/metrics.h"
#include "core/angle.h"

static void test_rms(void **state)
{
    (void)state;
    double a[4] = {1, 2, 3, 4}, b[4] = {1, 0, 3, 8};
    /* diffs 0, 2, 0, -4 -> sqrt((4 + 16) / 4) = sqrt(5) */
    assert_true(fabs(metrics_rms(a, b, 4) - sqrt(5.0)) < 1e-15);
    assert_true(metrics_rms(a, a, 4) == 0.0);
    assert_true(metrics_rms(NULL, NULL, 0) == 0.0);
}

static void test_angle_wrap(void **state)
{
    (void)state;
    double a[1] = {179}, b[1] = {-179};
    assert_true(fabs(metrics_angle_rms_deg(a, b, 1) - 2.0) < 1e-12);
    assert_true(fabs(angle_wrap_deg(358.0) - (-2.0)) < 1e-12);
    assert_true(fabs(angle_wrap_deg(-180.0) - 180.0) < 1e-12); /* (-180, 180] */
    assert_true(fabs(angle_wrap_deg(180.0) - 180.0) < 1e-12);
    assert_true(fabs(angle_wrap_deg(725.0) - 5.0) < 1e-12);
    assert_true(fabs(angle_wrap_deg(-190.0) - 170.0) < 1e-12);
    double c[3] = {10, 170, -90}, d[3] = {-10, -170, 270};
    /* wrapped diffs 20, -20 (340), 0 (-360) -> sqrt(800 / 3) */
    assert_true(fabs(metrics_angle_rms_deg(c, d, 3) - sqrt(800.0 / 3.0)) < 1e-12);
}

static void test_positions(void **state)
{
    (void)state;
    /* 2 frames x 2 joints: errors |(3,4,0)| = 5, 0, |(0,0,1)| = 1, |(1,2,2)| = 3 */
    double P[12] = {3, 4, 0, 1, 1, 1, 0, 0, 1, 1, 2, 2};
    double Q[12] = {0, 0, 0, 1, 1, 1, 0, 0, 0, 0, 0, 0};
    double rms = -1, mean = -1;
    metrics_positions(P, Q, 2, 2, &rms, &mean);
    assert_true(fabs(rms - sqrt((25.0 + 0 + 1 + 9) / 4.0)) < 1e-15);
    assert_true(fabs(mean - (5.0 + 0 + 1 + 3) / 4.0) < 1e-15);
    metrics_positions(P, Q, 0, 2, &rms, NULL);
    assert_true(rms == 0.0);
    /* joint 0 of each frame left out: errors 0 and 3 */
    metrics_positions_from(P, Q, 2, 2, 1, &rms, &mean);
    assert_true(fabs(rms - sqrt((0 + 9.0) / 2.0)) < 1e-15);
    assert_true(fabs(mean - 3.0 / 2.0) < 1e-15);
    metrics_positions_from(P, Q, 2, 2, 2, &rms, &mean);   /* no joint left */
    assert_true(rms == 0.0 && mean == 0.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rms),
        cmocka_unit_test(test_angle_wrap),
        cmocka_unit_test(test_positions),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
