/* Tests for model/skel: FK conventions on hand-made skeletons with answers
 * worked out by hand, the zero pose of every vendored ASF against its
 * direction x length chain, and constant bone lengths over every frame of
 * every vendored motion (16 AMC + 2 BVH); the helpers the parsers build
 * skeletons with. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model/amc.h"
#include "model/asf.h"
#include "model/bvh.h"
#include "model/skel.h"
#include "tests/model/helpers.h"

static mr_skel *parse_asf_text(const char *t)
{
    mr_err err = {0};
    mr_skel *s = NULL;
    if (asf_parse(t, strlen(t), "hand.asf", &s, &err) < 0)
        fail_msg("%s", err.msg);
    return s;
}

static void assert_vec(const double *p, double x, double y, double z, double tol)
{
    if (fabs(p[0] - x) > tol || fabs(p[1] - y) > tol || fabs(p[2] - z) > tol)
        fail_msg("got (%.12g %.12g %.12g), want (%.12g %.12g %.12g)", p[0], p[1], p[2], x, y, z);
}

/* units length 2.54 -> one unit is one centimetre, so answers read in cm */
#define HDR ":units\n length 2.54\n angle deg\n:root\n order TX TY TZ RX RY RZ\n axis XYZ\n" \
            " position 0 0 0\n orientation 0 0 0\n"

static void test_chain_rz(void **state)
{
    (void)state;
    mr_skel *s = parse_asf_text(HDR
        ":bonedata\n begin\n name a\n direction 1 0 0\n length 1\n axis 0 0 0 XYZ\n dof rz\n end\n"
        " begin\n name b\n direction 1 0 0\n length 1\n axis 0 0 0 XYZ\n dof rz\n end\n"
        ":hierarchy\n begin\n root a\n a b\n end\n");
    assert_true(fabs(s->cm_per_unit - 1) < 1e-15);
    assert_int_equal(s->ndof, 8);
    double fr[8] = {0}, pos[9];
    assert_int_equal(skel_fk(s, fr, pos), 0);
    assert_vec(pos + 3, 1, 0, 0, 1e-12);
    assert_vec(pos + 6, 2, 0, 0, 1e-12);
    fr[6] = 90; /* a rz */
    skel_fk(s, fr, pos);
    assert_vec(pos + 3, 0, 1, 0, 1e-12);
    assert_vec(pos + 6, 0, 2, 0, 1e-12);
    fr[7] = 90; /* b rz, on top of a's */
    skel_fk(s, fr, pos);
    assert_vec(pos + 6, -1, 1, 0, 1e-12);
    /* root translation and rotation */
    double fr2[8] = {1, 2, 3, 0, 0, 90, 0, 0};
    skel_fk(s, fr2, pos);
    assert_vec(pos, 1, 2, 3, 1e-12);
    assert_vec(pos + 3, 1, 3, 3, 1e-12);
    assert_vec(pos + 6, 1, 4, 3, 1e-12);
    assert_int_equal(skel_fk(NULL, fr, pos), MR_EARG);
    skel_destroy(s);
}

static void test_axis_conjugation(void **state)
{
    (void)state;
    /* C = Rz(90): the bone's local x axis is the world y axis, so rx = 90
     * turns the bone about world y: (1,0,0) -> (0,0,-1). */
    mr_skel *s = parse_asf_text(HDR
        ":bonedata\n begin\n name a\n direction 1 0 0\n length 2\n axis 0 0 90 XYZ\n dof rx\n end\n"
        ":hierarchy\n begin\n root a\n end\n");
    double fr[7] = {0, 0, 0, 0, 0, 0, 90}, pos[6], rot[18];
    skel_fk_rot(s, fr, pos, rot);
    assert_vec(pos + 3, 0, 0, -2, 1e-12);
    /* W = Ry(90) */
    assert_true(fabs(rot[9 + 2] - 1) < 1e-12 && fabs(rot[9 + 6] + 1) < 1e-12);
    /* zero angles: C cancels, the bone lies along its direction */
    fr[6] = 0;
    skel_fk(s, fr, pos);
    assert_vec(pos + 3, 2, 0, 0, 1e-12);
    skel_destroy(s);
}

static void test_dof_order_and_translation(void **state)
{
    (void)state;
    /* dof "rx rz": rx applied first, M = Rz * Rx; "rz rx": M = Rx * Rz. */
    mr_skel *s = parse_asf_text(HDR
        ":bonedata\n begin\n name a\n direction 0 1 0\n length 1\n axis 0 0 0 XYZ\n dof rx rz\n end\n"
        " begin\n name b\n direction 0 1 0\n length 1\n axis 0 0 0 XYZ\n dof rz rx\n end\n"
        " begin\n name c\n direction 0 1 0\n length 1\n axis 0 0 0 XYZ\n dof tx l\n end\n"
        ":hierarchy\n begin\n root a b c\n end\n");
    assert_int_equal(s->ndof, 12);
    double fr[12] = {0}, pos[12];
    fr[6] = 90, fr[7] = 90;  /* a: rx 90 then rz 90 */
    fr[8] = 90, fr[9] = 90;  /* b: rz 90 then rx 90 */
    fr[10] = 5, fr[11] = 1;  /* c: moved 5 along x, 1 unit longer */
    skel_fk(s, fr, pos);
    /* a: Rx(90) (0,1,0) = (0,0,1); Rz(90) (0,0,1) = (0,0,1) */
    assert_vec(pos + 3, 0, 0, 1, 1e-12);
    /* b: Rz(90) (0,1,0) = (-1,0,0); Rx(90) (-1,0,0) = (-1,0,0) */
    assert_vec(pos + 6, -1, 0, 0, 1e-12);
    assert_vec(pos + 9, 5, 2, 0, 1e-12);
    skel_destroy(s);

    double R[9];
    int xyz[3] = {0, 1, 2};
    double ang[3] = {90, 0, 90};
    skel_euler(ang, xyz, R); /* Rz(90) Rx(90): x first */
    /* Rz(90) Rx(90) (0,1,0) = Rz(90) (0,0,1) = (0,0,1) */
    /* column 1 = R (0,1,0) = (0,0,1); column 2 = R (0,0,1) = Rz (0,-1,0) = (1,0,0) */
    assert_true(fabs(R[1]) < 1e-12 && fabs(R[4]) < 1e-12 && fabs(R[7] - 1) < 1e-12);
    assert_true(fabs(R[2] - 1) < 1e-12 && fabs(R[5]) < 1e-12 && fabs(R[8]) < 1e-12);
    assert_true(fabs(R[1 * 3 + 0] - 1) < 1e-12); /* x -> y */
}

static void test_bvh_convention(void **state)
{
    (void)state;
    /* Joint rotations turn the children's offsets; channels Z X Y give
     * M = Rz Rx Ry. */
    const char *t =
        "HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition "
        "Zrotation Yrotation Xrotation\n JOINT a\n {\n  OFFSET 0 1 0\n  CHANNELS 3 Zrotation "
        "Xrotation Yrotation\n  End Site\n  {\n   OFFSET 0 2 0\n  }\n }\n}\n"
        "MOTION\nFrames: 1\nFrame Time: 0.5\n10 0 0 90 0 0 0 90 0\n";
    mr_err err = {0};
    mr_skel *s = NULL;
    mr_motion m;
    assert_int_equal(bvh_parse_ex(t, strlen(t), "t.bvh", 1.0, &s, &m, &err), 0);
    assert_int_equal(s->nbones, 3);
    assert_string_equal(s->bones[2].name, "a_End");
    assert_true(m.fps == 2);
    double pos[9];
    skel_fk(s, m.data, pos);
    assert_vec(pos, 10, 0, 0, 1e-12);
    /* root Rz(90): a's offset (0,1,0) -> (-1,0,0) */
    assert_vec(pos + 3, 9, 0, 0, 1e-12);
    /* a: Rz(90) * Rx(90): end offset (0,2,0) -> Rx: (0,0,2) -> Rz: (0,0,2); then root Rz */
    assert_vec(pos + 6, 9, 0, 2, 1e-12);
    motion_free(&m);
    skel_destroy(s);
}

static const char *const asf_files[] = {
    "data/cmu/subjects/07/07.asf", "data/cmu/subjects/09/09.asf", "data/cmu/subjects/131/131.asf",
    "data/cmu/subjects/135/135.asf", "data/cmu/subjects/02/02.asf",
};

static void test_zero_pose_is_direction_chain(void **state)
{
    (void)state;
    for (size_t f = 0; f < 5; f++) {
        mr_err err = {0};
        mr_skel *s = NULL;
        assert_int_equal(asf_load(asf_files[f], &s, &err), 0);
        double *z = calloc((size_t)s->ndof, sizeof(double));
        double *pos = malloc(sizeof(double) * 3 * (size_t)s->nbones);
        double *want = malloc(sizeof(double) * 3 * (size_t)s->nbones);
        assert_int_equal(skel_fk(s, z, pos), 0);
        want[0] = want[1] = want[2] = 0;
        for (int b = 1; b < s->nbones; b++)
            for (int a = 0; a < 3; a++)
                want[3 * b + a] = want[3 * s->bones[b].parent + a] + s->bones[b].dir[a] * s->bones[b].length;
        for (int b = 0; b < s->nbones; b++)
            assert_vec(pos + 3 * b, want[3 * b] * 2.54 / 0.45, want[3 * b + 1] * 2.54 / 0.45,
                       want[3 * b + 2] * 2.54 / 0.45, 1e-9);
        /* a plausible human: head above feet by 1.3 .. 2 m */
        int head = skel_find_bone(s, "head"), toe = skel_find_bone(s, "ltoes");
        double h = pos[3 * head + 1] - pos[3 * toe + 1];
        assert_true(h > 130 && h < 200);
        free(z);
        free(pos);
        free(want);
        skel_destroy(s);
    }
}

/* Every bone keeps its length in every frame. */
static void check_lengths(const mr_skel *s, const mr_motion *m, const char *what)
{
    double *pos = malloc(sizeof(double) * 3 * (size_t)s->nbones);
    double worst = 0;
    for (int f = 0; f < m->nframes; f++) {
        assert_int_equal(skel_fk(s, m->data + (size_t)f * s->ndof, pos), 0);
        for (int b = 1; b < s->nbones; b++) {
            const double *p = pos + 3 * b, *q = pos + 3 * s->bones[b].parent;
            double d = sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                            (p[2] - q[2]) * (p[2] - q[2]));
            /* the file's directions are unit only to ~1e-6: compare with
             * |direction x length|, which rotations preserve exactly */
            const double *u = s->bones[b].dir;
            double ref = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) * s->bones[b].length *
                         s->cm_per_unit;
            double e = fabs(d - ref);
            if (e > worst)
                worst = e;
        }
    }
    if (worst > 1e-9)
        fail_msg("%s: a bone length changes by %g cm", what, worst);
    free(pos);
}

static void test_bone_lengths_constant(void **state)
{
    (void)state;
    int frames = 0;
    for (int i = 0; i < CMU_SAMPLE_N; i++) {
        mr_skel *s;
        mr_motion mo;
        cmu_load(cmu_sample[i].asf, cmu_sample[i].amc, 120, &s, &mo);
        check_lengths(s, &mo, cmu_sample[i].amc);
        frames += mo.nframes;
        motion_free(&mo);
        skel_destroy(s);
    }
    assert_int_equal(frames, 316 + 329 + 415 + 449 + 517 + 417 + 379 + 362 + 306 + 301 + 315 +
                                 141 + 1086 + 3261 + 343 + 298);
    static const char *const bvhs[] = {"data/cmu/bvh/131_01.bvh", "data/cmu/bvh/131_03.bvh"};
    for (int i = 0; i < 2; i++) {
        mr_err err = {0};
        mr_skel *s = NULL;
        mr_motion mo;
        assert_int_equal(bvh_load(bvhs[i], &s, &mo, &err), 0);
        check_lengths(s, &mo, bvhs[i]);
        motion_free(&mo);
        skel_destroy(s);
    }
}

/* Physical check of the Acclaim FK on real walks: the lowest foot point of
 * each frame stays within a few centimetres of one floor height over the
 * whole trial (measured: -6.3 .. 9.7 cm for 07_05). A wrong unit, a missing
 * C conjugation or a misplaced root would spread it by tens of cm. */
static void test_walk_feet_on_floor(void **state)
{
    (void)state;
    static const char *const walks[][2] = {
        {"07/07.asf", "07/07_01.amc"}, {"07/07.asf", "07/07_05.amc"}, {"07/07.asf", "07/07_09.amc"},
        {"02/02.asf", "02/02_01.amc"}, {"02/02.asf", "02/02_02.amc"},
    };
    for (size_t i = 0; i < sizeof walks / sizeof walks[0]; i++) {
        mr_skel *s;
        mr_motion mo;
        cmu_load(walks[i][0], walks[i][1], 120, &s, &mo);
        int feet[4] = {skel_find_bone(s, "lfoot"), skel_find_bone(s, "rfoot"),
                       skel_find_bone(s, "ltoes"), skel_find_bone(s, "rtoes")};
        double *pos = malloc(sizeof(double) * 3 * (size_t)s->nbones), lo = 1e9, hi = -1e9;
        for (int f = 0; f < mo.nframes; f++) {
            skel_fk(s, mo.data + (size_t)f * s->ndof, pos);
            double y = 1e9;
            for (int k = 0; k < 4; k++)
                y = fmin(y, pos[3 * feet[k] + 1]);
            lo = fmin(lo, y);
            hi = fmax(hi, y);
        }
        if (hi - lo > 20 || fabs(lo) > 15)
            fail_msg("%s: lowest foot point ranges %.1f .. %.1f cm", walks[i][1], lo, hi);
        free(pos);
        motion_free(&mo);
        skel_destroy(s);
    }
}

static void test_lookup_helpers(void **state)
{
    (void)state;
    mr_err err = {0};
    mr_skel *s = NULL;
    assert_int_equal(asf_load("data/cmu/subjects/07/07.asf", &s, &err), 0);
    assert_int_equal(skel_find_bone(s, "root"), 0);
    assert_int_equal(skel_find_bone(s, "nope"), -1);
    assert_int_equal(skel_find_bone(NULL, "root"), -1);
    assert_int_equal(skel_dof_index(s, 0, MR_TY), 1);
    assert_int_equal(skel_dof_index(s, 999, MR_TY), -1);
    assert_string_equal(skel_dof_name(MR_L), "l");
    assert_true(skel_dof_is_rotation(MR_RZ));
    assert_false(skel_dof_is_rotation(MR_TX));
    skel_destroy(s);
    skel_destroy(NULL);
}

/* The parsers' helpers: DOF and axis-order words, a growable bone array
 * with name lookup, and the parents-first sort. */
static void test_parser_helpers(void **state)
{
    (void)state;
    const char *w = "RZ", *l = "l", *t = "tw";
    assert_int_equal(skel_dof_parse(w, w + 2), MR_RZ);
    assert_int_equal(skel_dof_parse(l, l + 1), MR_L);
    assert_int_equal(skel_dof_parse(t, t + 2), -1);
    int o[3];
    const char *zyx = "zYx", *xxy = "XXY", *xy = "XY";
    assert_int_equal(skel_order_parse(zyx, zyx + 3, o), 0);
    assert_true(o[0] == 2 && o[1] == 1 && o[2] == 0);
    assert_int_equal(skel_order_parse(xxy, xxy + 3, o), -1);
    assert_int_equal(skel_order_parse(xy, xy + 2, o), -1);

    /* root, then c (parent b), b (parent a), a (parent root): sorted to
     * root, a, b, c with the parents renumbered */
    mr_bone *bones = NULL;
    int n = 0, cap = 0;
    const char *names[] = {"root", "c", "b", "a"};
    const int parent[] = {-1, 2, 3, 0};
    for (int i = 0; i < 4; i++) {
        assert_int_equal(skel_bone_push(&bones, &n, &cap), i);
        assert_int_equal(bones[i].parent, -1);
        assert_true(bones[i].axis_order[0] == 0 && bones[i].axis_order[2] == 2);
        assert_int_equal(bones[i].ndof, 0);
        bones[i].name = strdup(names[i]);
        bones[i].parent = parent[i];
    }
    assert_true(cap >= 4);
    assert_int_equal(skel_bone_lookup(bones, n, "b", 1), 2);
    assert_int_equal(skel_bone_lookup(bones, n, "bx", 1), 2);
    assert_int_equal(skel_bone_lookup(bones, n, "ro", 2), -1);
    int bad = -1;
    assert_int_equal(skel_sort_bones(bones, n, &bad), 0);
    const char *sorted[] = {"root", "a", "b", "c"};
    for (int i = 0; i < 4; i++) {
        assert_string_equal(bones[i].name, sorted[i]);
        assert_int_equal(bones[i].parent, i - 1);
    }
    /* a and b each other's parent: a cycle, reported by its first bone */
    bones[1].parent = 2;
    assert_int_equal(skel_sort_bones(bones, n, &bad), MR_ESKEL);
    assert_int_equal(bad, 1);
    assert_string_equal(bones[1].name, "a"); /* unchanged */
    for (int i = 0; i < n; i++)
        free(bones[i].name);
    free(bones);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_chain_rz),
        cmocka_unit_test(test_axis_conjugation),
        cmocka_unit_test(test_dof_order_and_translation),
        cmocka_unit_test(test_bvh_convention),
        cmocka_unit_test(test_zero_pose_is_direction_chain),
        cmocka_unit_test(test_bone_lengths_constant),
        cmocka_unit_test(test_walk_feet_on_floor),
        cmocka_unit_test(test_lookup_helpers),
        cmocka_unit_test(test_parser_helpers),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
