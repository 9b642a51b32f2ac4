/* Tests for model/asf: every vendored skeleton, every field of a real bone,
 * CRLF, radians, unusual dof/limit layouts, bone reordering, and errors with
 * their codes and lines. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model/asf.h"
#include "core/fileio.h"

static void test_every_vendored_skeleton(void **state)
{
    (void)state;
    static const char *const files[] = {
        "data/cmu/subjects/07/07.asf", "data/cmu/subjects/09/09.asf",
        "data/cmu/subjects/131/131.asf", "data/cmu/subjects/135/135.asf",
        "data/cmu/subjects/02/02.asf",
    };
    for (size_t i = 0; i < 5; i++) {
        mr_err err = {0};
        mr_skel *s = NULL;
        if (asf_load(files[i], &s, &err) < 0)
            fail_msg("%s", err.msg);
        assert_int_equal(s->nbones, 31);
        assert_int_equal(s->ndof, 62);
        assert_int_equal(s->bvh, 0);
        assert_string_equal(s->bones[0].name, "root");
        assert_int_equal(s->bones[0].ndof, 6);
        static const mr_dof root_order[6] = {MR_TX, MR_TY, MR_TZ, MR_RX, MR_RY, MR_RZ};
        assert_memory_equal(s->bones[0].dof, root_order, sizeof root_order);
        int with_dof = 0, rot = 0;
        for (int b = 0; b < s->nbones; b++) {
            if (b > 0)
                assert_true(s->bones[b].parent >= 0 && s->bones[b].parent < b);
            if (b > 0 && s->bones[b].ndof)
                with_dof++;
            for (int k = 0; k < s->bones[b].ndof; k++)
                rot += b > 0 && skel_dof_is_rotation(s->bones[b].dof[k]);
            /* direction is a unit vector */
            if (b > 0) {
                const double *d = s->bones[b].dir;
                assert_true(fabs(sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) - 1) < 1e-5);
            }
        }
        assert_int_equal(with_dof, 28);
        assert_int_equal(rot, 56);
        assert_int_equal(s->bones[skel_find_bone(s, "lhipjoint")].ndof, 0);
        assert_int_equal(s->bones[skel_find_bone(s, "rhipjoint")].ndof, 0);
        assert_true(fabs(s->cm_per_unit - 2.54 / 0.45) < 1e-12);
        skel_destroy(s);
    }
}

static void test_fields_of_07(void **state)
{
    (void)state;
    mr_err err = {0};
    mr_skel *s = NULL;
    assert_int_equal(asf_load("data/cmu/subjects/07/07.asf", &s, &err), 0);
    assert_string_equal(s->name, "07");
    assert_string_equal(s->version, "1.10");
    assert_string_equal(s->asf_name, "VICON");
    assert_true(s->mass == 1.0);
    assert_true(s->length_unit == 0.45);
    assert_int_equal(s->file_radians, 0);
    assert_non_null(s->documentation);
    assert_non_null(strstr(s->documentation, "BodyBuilder"));
    int b = skel_find_bone(s, "lfemur");
    assert_true(b > 0);
    const mr_bone *lf = &s->bones[b];
    assert_int_equal(lf->id, 2);
    assert_string_equal(s->bones[lf->parent].name, "lhipjoint");
    assert_int_equal(lf->ndof, 3);
    assert_int_equal(lf->dof[0], MR_RX);
    assert_int_equal(lf->dof[1], MR_RY);
    assert_int_equal(lf->dof[2], MR_RZ);
    assert_true(lf->axis[0] == 0 && lf->axis[1] == 0 && lf->axis[2] == 20);
    assert_int_equal(lf->axis_order[0], 0);
    assert_int_equal(lf->axis_order[2], 2);
    assert_int_equal(lf->nlimits, 3);
    assert_true(lf->limits[0][0] == -160 && lf->limits[0][1] == 20);
    assert_true(lf->limits[2][0] == -60 && lf->limits[2][1] == 70);
    /* C = Rz(20): row-major */
    double c = cos(20 * M_PI / 180), sn = sin(20 * M_PI / 180);
    assert_true(fabs(lf->C[0] - c) < 1e-15 && fabs(lf->C[1] + sn) < 1e-15);
    assert_true(fabs(lf->C[3] - sn) < 1e-15 && fabs(lf->C[8] - 1) < 1e-15);
    assert_true(fabs(lf->Cinv[1] - sn) < 1e-15);
    /* frame layout = :bonedata order (root 0..5, lfemur 6..8, ..., ltoes
     * 12, ..., lowerback 20..22), not the AMC line order (root, lowerback, ...) */
    assert_int_equal(s->bones[skel_find_bone(s, "lfemur")].dof_offset, 6);
    assert_int_equal(skel_dof_index(s, skel_find_bone(s, "ltoes"), MR_RX), 12);
    assert_int_equal(s->bones[skel_find_bone(s, "lowerback")].dof_offset, 20);
    assert_int_equal(skel_dof_index(s, skel_find_bone(s, "rthumb"), MR_RZ), 61);
    assert_int_equal(skel_dof_index(s, b, MR_TX), -1);
    skel_destroy(s);
}

static int same_skel(const mr_skel *a, const mr_skel *b)
{
    if (a->nbones != b->nbones || a->ndof != b->ndof)
        return 0;
    for (int i = 0; i < a->nbones; i++) {
        const mr_bone *x = &a->bones[i], *y = &b->bones[i];
        if (strcmp(x->name, y->name) || x->parent != y->parent || x->ndof != y->ndof ||
            memcmp(x->dof, y->dof, sizeof x->dof) || memcmp(x->dir, y->dir, sizeof x->dir) ||
            x->length != y->length || memcmp(x->axis, y->axis, sizeof x->axis) ||
            x->nlimits != y->nlimits || memcmp(x->C, y->C, sizeof x->C))
            return 0;
    }
    return 1;
}

static void test_crlf_and_mixed(void **state)
{
    (void)state;
    mr_err err = {0};
    char *buf = NULL;
    size_t len = 0;
    mr_skel *a = NULL, *b = NULL, *c = NULL;
    assert_int_equal(fio_read_file("data/cmu/subjects/131/131.asf", &buf, &len, &err), 0);
    assert_int_equal(asf_parse(buf, len, "131.asf", &a, &err), 0);
    char *crlf = malloc(2 * len), *mixed = malloc(2 * len);
    size_t n = 0, m = 0;
    int line = 0;
    for (size_t i = 0; i < len; i++) {
        if (buf[i] == '\n') {
            crlf[n++] = '\r';
            line++;
            if (line % 3 == 0)
                mixed[m++] = '\r'; /* CRLF */
            else if (line % 3 == 1) {
                mixed[m++] = '\r'; /* CR alone */
                continue;
            }
        }
        crlf[n++] = buf[i];
        mixed[m++] = buf[i];
    }
    assert_int_equal(asf_parse(crlf, n, "131.asf", &b, &err), 0);
    assert_int_equal(asf_parse(mixed, m, "131.asf", &c, &err), 0);
    assert_true(same_skel(a, b));
    assert_true(same_skel(a, c));
    skel_destroy(a);
    skel_destroy(b);
    skel_destroy(c);
    free(buf);
    free(crlf);
    free(mixed);
}

static const char synth[] =
    "# a made-up skeleton\n"
    ":version 1.10\n"
    ":name TEST\n"
    ":units\n"
    "  mass 2.0\n"
    "  length 1\n"
    "  angle rad\n"
    ":documentation\n"
    "  line one # not a comment here\n"
    "  line two\n"
    ":root\n"
    "   order RX RY RZ TX TY TZ\n"
    "   axis ZYX\n"
    "   position 1 2 3\n"
    "   orientation 0 0 1.5707963267948966\n"
    ":bonedata\n"
    "  begin\n"
    "     id 2\n"
    "     name child   # comment after a value\n"
    "     direction 0 1 0\n"
    "     length 2\n"
    "     axis 0 0 0 XYZ\n"
    "     dof rz rx tx l\n"
    "     limits (-1.0 1.0) (-inf inf)\n"
    "            (0 2)\n"
    "            ( -3   3 )\n"
    "  end\n"
    "  begin\n"
    "     id 1\n"
    "     name parent\n"
    "     direction 1 0 0\n"
    "     length 3\n"
    "     axis 3.14159265358979323846 0 0 ZXY\n"
    "  end\n"
    ":hierarchy\n"
    "  begin\n"
    "    root parent\n"
    "    parent child\n"
    "  end\n";

static void test_synthetic_layouts(void **state)
{
    (void)state;
    mr_err err = {0};
    mr_skel *s = NULL;
    if (asf_parse(synth, sizeof synth - 1, "dir/test.asf", &s, &err) < 0)
        fail_msg("%s", err.msg);
    assert_string_equal(s->name, "test");
    assert_int_equal(s->file_radians, 1);
    assert_true(s->mass == 2 && s->cm_per_unit == 2.54);
    assert_string_equal(s->documentation, "line one # not a comment here\nline two");
    assert_int_equal(s->nbones, 3);
    /* the child came first in :bonedata but is stored after its parent */
    assert_string_equal(s->bones[1].name, "parent");
    assert_string_equal(s->bones[2].name, "child");
    assert_int_equal(s->bones[2].parent, 1);
    /* radians converted to degrees */
    assert_true(fabs(s->root_orientation[2] - 90) < 1e-12);
    assert_true(fabs(s->bones[0].axis[2] - 90) < 1e-12);
    assert_true(fabs(s->bones[1].axis[0] - 180) < 1e-12);
    assert_int_equal(s->bones[1].axis_order[0], 2);
    assert_int_equal(s->bones[1].axis_order[1], 0);
    assert_int_equal(s->bones[0].axis_order[0], 2);
    const mr_bone *c = &s->bones[2];
    assert_int_equal(c->ndof, 4);
    assert_int_equal(c->dof[0], MR_RZ);
    assert_int_equal(c->dof[1], MR_RX);
    assert_int_equal(c->dof[2], MR_TX);
    assert_int_equal(c->dof[3], MR_L);
    assert_int_equal(c->nlimits, 4);
    assert_true(fabs(c->limits[0][0] + 180 / M_PI) < 1e-9); /* rotation: converted */
    assert_true(isinf(c->limits[1][0]) && c->limits[1][0] < 0 && isinf(c->limits[1][1]));
    assert_true(c->limits[2][0] == 0 && c->limits[2][1] == 2); /* translation: kept */
    assert_true(c->limits[3][0] == -3 && c->limits[3][1] == 3);
    /* the frame: root 6, parent 0, child 4 */
    assert_int_equal(s->ndof, 10);
    assert_int_equal(c->dof_offset, 6);
    assert_true(s->root_position[0] == 1 && s->root_position[2] == 3);
    skel_destroy(s);
}

static void expect_err(const char *text, int code, int line, const char *msg)
{
    mr_err err = {0};
    mr_skel *s = (mr_skel *)1;
    int rc = asf_parse(text, strlen(text), "bad.asf", &s, &err);
    if (rc != code || err.line != line || !strstr(err.msg, msg))
        fail_msg("got %s line %d '%s', want %s line %d '%s'", mr_err_name(rc), err.line, err.msg,
                 mr_err_name(code), line, msg);
    assert_null(s);
}

static void test_errors(void **state)
{
    (void)state;
    expect_err("", MR_EEMPTY, 0, "empty file");
    expect_err(":version 1\n\x01\x02garbage", MR_EBINARY, 2, "binary data");
    expect_err("hello world\n", MR_ESYNTAX, 1, "outside any section");
    expect_err("# only a comment\n", MR_ESYNTAX, 1, "not an ASF file");
    expect_err(":bonedata\n begin\n name a\n length 1x\n end\n", MR_ENUMBER, 4,
               "length: '1x' is not a number");
    expect_err(":bonedata\n begin\n name a\n direction 0 nan 0\n end\n", MR_ENONFINITE, 4,
               "not finite");
    expect_err(":bonedata\n begin\n name a\n direction 0 1\n end\n", MR_ECOUNT, 4,
               "direction needs 3 values, found 2");
    expect_err(":bonedata\n begin\n name a\n end\n begin\n name a\n end\n", MR_EDUPBONE, 6,
               "bone 'a' defined twice");
    expect_err(":bonedata\n begin\n name a\n", MR_ETRUNC, 3, "input ends inside a bone block");
    expect_err(":bonedata\n begin\n name a\n:hierarchy\n", MR_ETRUNC, 4, "missing 'end'");
    expect_err(":bonedata\n begin\n name a\n end\n:hierarchy\n begin\n root b\n end\n",
               MR_EUNKBONE, 7, "unknown bone 'b'");
    expect_err(":bonedata\n begin\n name a\n end\n begin\n name b\n end\n"
               ":hierarchy\n begin\n root a\n end\n",
               MR_ESKEL, 5, "bone 'b' has no parent");
    expect_err(":bonedata\n begin\n name a\n end\n begin\n name b\n end\n"
               ":hierarchy\n begin\n a b\n b a\n end\n",
               MR_ESKEL, 2, "bone 'a' is in a parent cycle");
    expect_err(":bonedata\n begin\n name a\n end\n begin\n name b\n end\n"
               ":hierarchy\n begin\n root a b\n a b\n end\n",
               MR_EDUPBONE, 11, "bone 'b' is given a second parent");
    expect_err(":bonedata\n begin\n name a\n dof rx qq\n end\n", MR_ESYNTAX, 4, "unknown dof 'qq'");
    expect_err(":bonedata\n begin\n name a\n dof rx rx\n end\n", MR_ESYNTAX, 4, "listed twice");
    expect_err(":bonedata\n begin\n name a\n axis 0 0 0 XXZ\n end\n", MR_ESYNTAX, 4,
               "not a permutation");
    expect_err(":units\n length 0\n:root\n", MR_ERANGE, 2, "must be positive");
    expect_err(":units\n angle grad\n", MR_ESYNTAX, 2, "neither deg nor rad");
    /* found by fuzz_asf: an id beyond int used to be converted anyway (UB) */
    expect_err(":bonedata\n begin\n id 3.88889e+27\n name a\n end\n", MR_ERANGE, 3,
               "not an integer id");
    expect_err(":bonedata\n begin\n id 1.5\n name a\n end\n", MR_ERANGE, 3, "not an integer id");
    expect_err(":bonedata\n begin\n name a\n dof rx\n limits (1 2\n end\n", MR_ESYNTAX, 5,
               "expected ')'");
    expect_err(":hierarchy\n begin\n root\n end\n", MR_ESYNTAX, 3, "without children");
    expect_err(":hierarchy\n begin\n root a\n", MR_EUNKBONE, 3, "unknown bone 'a'");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_vendored_skeleton),
        cmocka_unit_test(test_fields_of_07),
        cmocka_unit_test(test_crlf_and_mixed),
        cmocka_unit_test(test_synthetic_layouts),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
