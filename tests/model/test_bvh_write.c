/* Tests for model/bvh_write: the real cgspeed files 131_01.bvh and
 * 131_03.bvh parsed, written and parsed back: the same hierarchy (the
 * written HIERARCHY block is the input's token for token, numbers compared
 * as numbers within the stated precision), channel order, frame count and
 * rate, every value within 5e-8 relative, the same joint positions; the
 * second write is byte-identical to the first; the written numbers are the
 * file's own units whatever scale it was read at. A small layout is written
 * back as its own text, a 5000-joint chain without recursion. Plus the
 * refusals: an ASF skeleton, a non-finite value, no frames. */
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
#include "core/fileio.h"
#include "tests/common/testutil.h"

#define TOL(x) (5e-8 * fabs(x) + 1e-12) /* BVH_DIGITS 8 */

static int within(double a, double b)
{
    return fabs(a - b) <= TOL(a);
}

/* Compares the HIERARCHY blocks (up to MOTION) of two BVH texts token by
 * token; tokens that are both numbers compare as numbers within TOL. */
static void same_hierarchy(const char *a, const char *b)
{
    int n = 0;
    for (;;) {
        char ta[128], tb[128];
        int la = 0, lb = 0;
        assert_int_equal(sscanf(a, "%127s%n", ta, &la), 1);
        assert_int_equal(sscanf(b, "%127s%n", tb, &lb), 1);
        a += la;
        b += lb;
        char *ea, *eb;
        double va = strtod(ta, &ea), vb = strtod(tb, &eb);
        if (!*ea && !*eb && ea != ta && eb != tb) {
            if (!within(va, vb))
                fail_msg("token %d: %s != %s", n, ta, tb);
        } else if (strcmp(ta, tb)) {
            fail_msg("token %d: '%s' != '%s'", n, ta, tb);
        }
        n++;
        if (!strcmp(ta, "MOTION"))
            break;
    }
    assert_true(n > 100);
}

/* m written gives exactly the n bytes of b. */
static void writes_bytes(const mr_motion *m, const char *b, size_t n)
{
    char *b2 = NULL;
    size_t n2 = 0;
    mr_err err = {0};
    assert_int_equal(bvh_format(m, &b2, &n2, &err), 0);
    assert_int_equal(n2, n);
    assert_memory_equal(b, b2, n);
    free(b2);
}

static void round_trip(const char *path, int nframes)
{
    char *text = NULL, *b1 = NULL;
    size_t len = 0, n1 = 0;
    mr_err err = {0};
    assert_int_equal(fio_read_file(path, &text, &len, &err), 0);
    mr_skel *s = NULL, *s2 = NULL, *s3 = NULL;
    mr_motion m = {0}, m2 = {0}, m3 = {0};
    assert_int_equal(bvh_parse(text, len, path, &s, &m, &err), 0);
    assert_int_equal(m.nframes, nframes);
    assert_int_equal(bvh_format(&m, &b1, &n1, &err), 0);
    assert_int_equal(strlen(b1), n1);
    assert_null(strchr(b1, '\r'));
    assert_true(n1 > 0 && b1[n1 - 1] == '\n');
    assert_int_equal(strncmp(b1, "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition "
                                 "Yposition Zposition Zrotation Yrotation Xrotation\n", 96), 0);
    char hdr[80];
    snprintf(hdr, sizeof hdr, "\nMOTION\nFrames: %d\nFrame Time: 0.0083333333\n", nframes);
    assert_non_null(strstr(b1, hdr));
    same_hierarchy(text, b1);

    assert_int_equal(bvh_parse(b1, n1, "w.bvh", &s2, &m2, &err), 0);
    assert_int_equal(s2->nbones, s->nbones);
    assert_int_equal(s2->ndof, s->ndof);
    for (int i = 0; i < s->nbones; i++) {
        const mr_bone *x = &s->bones[i], *y = &s2->bones[i];
        assert_string_equal(x->name, y->name);
        assert_int_equal(x->parent, y->parent);
        assert_int_equal(x->ndof, y->ndof);
        assert_int_equal(x->dof_offset, y->dof_offset);
        assert_memory_equal(x->dof, y->dof, sizeof x->dof[0] * (size_t)x->ndof);
        for (int a = 0; a < 3; a++)
            assert_true(within(x->dir[a] * x->length, y->dir[a] * y->length));
    }
    assert_int_equal(m2.nframes, m.nframes);
    assert_true(m2.fps == m.fps && m.fps == 120);
    for (size_t i = 0; i < (size_t)m.nframes * s->ndof; i++)
        if (!within(m.data[i], m2.data[i]))
            fail_msg("value %zu: %.17g != %.17g", i, m.data[i], m2.data[i]);
    double *pa = motion_fk(&m, NULL), *pb = motion_fk(&m2, NULL);
    assert_non_null(pa);
    assert_non_null(pb);
    for (size_t i = 0; i < (size_t)m.nframes * s->nbones * 3; i++)
        assert_true(fabs(pa[i] - pb[i]) < 1e-4); /* cm */
    free(pa);
    free(pb);

    /* written again: identical bytes */
    writes_bytes(&m2, b1, n1);

    /* the file's own units: read at another scale, the same text */
    assert_int_equal(bvh_parse_ex(text, len, path, 1.0, &s3, &m3, &err), 0);
    writes_bytes(&m3, b1, n1);
    motion_free(&m3);
    skel_destroy(s3);

    free(b1);
    free(text);
    motion_free(&m);
    motion_free(&m2);
    skel_destroy(s);
    skel_destroy(s2);
}

static void test_round_trip_131_01(void **state)
{
    (void)state;
    round_trip("data/cmu/bvh/131_01.bvh", 994);
}

static void test_round_trip_131_03(void **state)
{
    (void)state;
    round_trip("data/cmu/bvh/131_03.bvh", 1102);
}

/* A small file with an inner joint without channels, two children and a
 * non-cgspeed channel order: written as read; save writes the same bytes
 * to a file. */
static void test_small_layout(void **state)
{
    (void)state;
    static const char in[] =
        "HIERARCHY\nROOT r\n{\n\tOFFSET 1 2 3\n"
        "\tCHANNELS 4 Yrotation Xposition Zposition Yposition\n"
        "\tJOINT a\n\t{\n\t\tOFFSET 0 -10 0.5\n\t\tCHANNELS 0\n"
        "\t\tJOINT b\n\t\t{\n\t\t\tOFFSET 0 -1e-05 0\n\t\t\tCHANNELS 2 Xrotation Zrotation\n"
        "\t\t\tEnd Site\n\t\t\t{\n\t\t\t\tOFFSET 0 -2 0\n\t\t\t}\n\t\t}\n"
        "\t\tJOINT c_End\n\t\t{\n\t\t\tOFFSET 3 0 0\n\t\t\tCHANNELS 1 Zrotation\n\t\t}\n\t}\n}\n"
        "MOTION\nFrames: 2\nFrame Time: 0.025\n"
        "10 1 2 3 -45 0.5 7\n-179.5 -1 -2 -3 1234.5678 -0.001 0\n";
    mr_skel *s = NULL;
    mr_motion m = {0};
    mr_err err = {0};
    assert_int_equal(bvh_parse(in, sizeof in - 1, "s.bvh", &s, &m, &err), 0);
    char *b = NULL;
    size_t n = 0;
    assert_int_equal(bvh_format(&m, &b, &n, &err), 0);
    assert_string_equal(b, in);
    char dir[600], path[700];
    assert_non_null(scratch_dir("bvh_write", dir, sizeof dir));
    snprintf(path, sizeof path, "%s/s.bvh", dir);
    assert_int_equal(bvh_save(path, &m, &err), 0);
    char *back = NULL;
    size_t blen = 0;
    assert_int_equal(fio_read_file(path, &back, &blen, &err), 0);
    assert_int_equal(blen, n);
    assert_memory_equal(back, b, n);
    free(back);

    /* a non-finite value names its frame and joint */
    m.data[1 * s->ndof + 5] = NAN;
    free(b);
    assert_int_equal(bvh_format(&m, &b, &n, &err), MR_ENONFINITE);
    assert_null(b);
    assert_non_null(strstr(err.msg, "frame 2 joint 'b' value 2 is not finite"));
    m.nframes = 0;
    assert_int_equal(bvh_format(&m, &b, &n, &err), MR_EEMPTY);
    m.nframes = 2;
    motion_free(&m);
    skel_destroy(s);
}

/* A chain of 5000 joints: written without recursion, indented at most
 * BVH_MAX_INDENT tabs, and read back as the same chain. */
static void test_deep_chain(void **state)
{
    (void)state;
    enum { N = 5000 };
    size_t cap = (size_t)N * 80 + 200, n = 0;
    char *in = malloc(cap);
    assert_non_null(in);
    n += (size_t)snprintf(in + n, cap - n,
                          "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 1 Zrotation\n");
    for (int i = 1; i < N; i++)
        n += (size_t)snprintf(in + n, cap - n,
                              "JOINT j%d\n{\nOFFSET 0 1 0\nCHANNELS 1 Zrotation\n", i);
    for (int i = 0; i < N; i++)
        n += (size_t)snprintf(in + n, cap - n, "}\n");
    n += (size_t)snprintf(in + n, cap - n, "MOTION\nFrames: 1\nFrame Time: 0.01\n");
    for (int i = 0; i < N; i++)
        n += (size_t)snprintf(in + n, cap - n, i ? " 1" : "1");
    n += (size_t)snprintf(in + n, cap - n, "\n");
    assert_true(n < cap);
    mr_skel *s = NULL, *s2 = NULL;
    mr_motion m = {0}, m2 = {0};
    mr_err err = {0};
    assert_int_equal(bvh_parse(in, n, "deep.bvh", &s, &m, &err), 0);
    char *b = NULL;
    size_t bl = 0;
    assert_int_equal(bvh_format(&m, &b, &bl, &err), 0);
    int run = 0, most = 0;
    for (size_t i = 0; i < bl; i++) {
        run = b[i] == '\t' ? run + 1 : 0;
        most = run > most ? run : most;
    }
    assert_int_equal(most, BVH_MAX_INDENT);
    assert_int_equal(bvh_parse(b, bl, "deep2.bvh", &s2, &m2, &err), 0);
    assert_int_equal(s2->nbones, N);
    assert_int_equal(s2->bones[N - 1].parent, N - 2);
    assert_memory_equal(m.data, m2.data, sizeof(double) * N);
    free(b);
    free(in);
    motion_free(&m);
    motion_free(&m2);
    skel_destroy(s);
    skel_destroy(s2);
}

static void test_refuses_asf(void **state)
{
    (void)state;
    mr_skel *s = NULL;
    mr_motion m = {0};
    mr_err err = {0};
    assert_int_equal(asf_load("data/cmu/subjects/07/07.asf", &s, &err), 0);
    assert_int_equal(amc_load("data/cmu/subjects/07/07_01.amc", s, 120, &m, &err), 0);
    char *b = (char *)"x";
    size_t n = 7;
    assert_int_equal(bvh_format(&m, &b, &n, &err), MR_ESKEL);
    assert_null(b);
    assert_int_equal(n, 0);
    assert_non_null(strstr(err.msg, "not on a BVH skeleton"));
    assert_int_equal(bvh_format(NULL, &b, &n, &err), MR_EARG);
    motion_free(&m);
    skel_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trip_131_01),
        cmocka_unit_test(test_round_trip_131_03),
        cmocka_unit_test(test_small_layout),
        cmocka_unit_test(test_deep_chain),
        cmocka_unit_test(test_refuses_asf),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
