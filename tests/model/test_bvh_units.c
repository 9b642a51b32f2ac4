/* Tests for model/bvh's units: the unit table, bvh_load_ex's scale, and
 * bvh_rest_height on the real cgspeed file 131_01.bvh against an
 * independent sum of its OFFSETs (read by a brace-counting reader here),
 * in any scale and whichever axis the figure stands along. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model/bvh.h"
#include "core/fileio.h"

#define BVH131 "data/cmu/bvh/131_01.bvh"

/* The rest pose's extent along each axis, straight from the text: every
 * OFFSET added to its parent's position, a stack by braces. Reads the
 * hierarchy only (stops at MOTION). */
static void offsets_extent(const char *text, double ext[3])
{
    double stack[256][3] = {{0}}, lo[3] = {0}, hi[3] = {0}, cur[3] = {0};
    int depth = 0, first = 1;
    const char *p = text;
    char tok[64];
    int n;
    while (sscanf(p, "%63s%n", tok, &n) == 1 && strcmp(tok, "MOTION")) {
        p += n;
        if (!strcmp(tok, "{")) {
            assert_true(depth < 255);
            memcpy(stack[++depth], cur, sizeof cur);
        } else if (!strcmp(tok, "}")) {
            memcpy(cur, stack[--depth], sizeof cur);
        } else if (!strcmp(tok, "OFFSET")) {
            double o[3];
            assert_int_equal(sscanf(p, "%lf %lf %lf%n", &o[0], &o[1], &o[2], &n), 3);
            p += n;
            for (int a = 0; a < 3; a++) {
                cur[a] = stack[depth - 1][a] + o[a];
                stack[depth][a] = cur[a];
                lo[a] = first || cur[a] < lo[a] ? cur[a] : lo[a];
                hi[a] = first || cur[a] > hi[a] ? cur[a] : hi[a];
            }
            first = 0;
        }
    }
    for (int a = 0; a < 3; a++)
        ext[a] = hi[a] - lo[a];
}

static void test_unit_table(void **state)
{
    (void)state;
    assert_true(fabs(bvh_unit_cm(BVH_UNIT_CGSPEED) - 2.54 / 0.45) < 1e-15);
    assert_true(bvh_unit_cm(BVH_UNIT_CM) == 1.0);
    assert_true(bvh_unit_cm(BVH_UNIT_MM) == 0.1);
    assert_true(bvh_unit_cm(BVH_UNIT_M) == 100.0);
    assert_true(bvh_unit_cm(BVH_UNIT_INCH) == 2.54);
    assert_true(bvh_unit_cm(BVH_NUNITS) == 0);
    assert_true(bvh_unit_cm((bvh_unit)-1) == 0);
    assert_string_equal(bvh_unit_name(BVH_UNIT_CGSPEED), "cgspeed");
    assert_string_equal(bvh_unit_name(BVH_UNIT_INCH), "inch");
    assert_string_equal(bvh_unit_name(BVH_NUNITS), "?");
}

/* The height is the largest extent of the OFFSET sums, in file units,
 * whatever scale the file was read at; 137.0 cm in cgspeed units. */
static void test_rest_height_131(void **state)
{
    (void)state;
    char *text = NULL;
    size_t len = 0;
    mr_err err = {0};
    assert_int_equal(fio_read_file(BVH131, &text, &len, &err), 0);
    double ext[3];
    offsets_extent(text, ext);
    double want = fmax(ext[0], fmax(ext[1], ext[2]));
    assert_true(ext[1] == want); /* the figure stands along Y */

    static const double scales[] = {0, 1.0, 0.1, 100.0};
    for (int i = 0; i < 4; i++) {
        mr_skel *s = NULL;
        mr_motion m = {0};
        assert_int_equal(bvh_load_ex(BVH131, scales[i], &s, &m, &err), 0);
        assert_true(fabs(s->cm_per_unit - (scales[i] ? scales[i] : 2.54 / 0.45)) < 1e-15);
        double h = -1;
        assert_int_equal(bvh_rest_height(s, &h), 0);
        assert_true(fabs(h - want) < 1e-9 * want);
        if (!scales[i]) /* a 137 cm figure (subject 131) */
            assert_true(fabs(h * bvh_unit_cm(BVH_UNIT_CGSPEED) - 137.0) < 0.05);
        motion_free(&m);
        skel_destroy(s);
    }
    free(text);
}

/* A figure standing along Z (Y and Z of every OFFSET swapped) measures the
 * same; the root's own OFFSET does not shift the extent. */
static void test_rest_height_axis(void **state)
{
    (void)state;
    static const char *const bvh[2] = {
        "HIERARCHY\nROOT Hips\n{\n OFFSET 5 7 9\n CHANNELS 3 Xposition Yposition Zposition\n"
        " JOINT Leg\n {\n  OFFSET 1 -20 2\n  CHANNELS 1 Xrotation\n"
        "  End Site\n  {\n   OFFSET 0 -3 0\n  }\n }\n"
        " JOINT Head\n {\n  OFFSET 0 8 1\n  CHANNELS 1 Xrotation\n"
        "  End Site\n  {\n   OFFSET 0 2 0\n  }\n }\n}\n"
        "MOTION\nFrames: 1\nFrame Time: 0.01\n0 0 0 0 0\n",
        "HIERARCHY\nROOT Hips\n{\n OFFSET 5 9 7\n CHANNELS 3 Xposition Yposition Zposition\n"
        " JOINT Leg\n {\n  OFFSET 1 2 -20\n  CHANNELS 1 Xrotation\n"
        "  End Site\n  {\n   OFFSET 0 0 -3\n  }\n }\n"
        " JOINT Head\n {\n  OFFSET 0 1 8\n  CHANNELS 1 Xrotation\n"
        "  End Site\n  {\n   OFFSET 0 0 2\n  }\n }\n}\n"
        "MOTION\nFrames: 1\nFrame Time: 0.01\n0 0 0 0 0\n",
    };
    for (int i = 0; i < 2; i++) {
        mr_skel *s = NULL;
        mr_motion m = {0};
        mr_err err = {0};
        assert_int_equal(bvh_parse_ex(bvh[i], strlen(bvh[i]), "x.bvh", 1.0, &s, &m, &err), 0);
        double h = -1, ext[3];
        assert_int_equal(bvh_rest_height(s, &h), 0);
        assert_true(fabs(h - 33.0) < 1e-12); /* head end 10 above, foot end 23 below */
        offsets_extent(bvh[i], ext);
        assert_true(fabs(ext[1 + i] - 33.0) < 1e-12);
        motion_free(&m);
        skel_destroy(s);
    }
}

static void test_rest_height_args(void **state)
{
    (void)state;
    double h = 5;
    assert_int_equal(bvh_rest_height(NULL, &h), MR_EARG);
    assert_true(h == 0);
    mr_skel s = {0};
    assert_int_equal(bvh_rest_height(&s, &h), MR_EARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_unit_table),
        cmocka_unit_test(test_rest_height_131),
        cmocka_unit_test(test_rest_height_axis),
        cmocka_unit_test(test_rest_height_args),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
