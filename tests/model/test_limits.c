/* Input limits of the parsers and of the file reader they share: what a
 * hostile or mistaken input gets instead of hours of work or all memory.
 *
 * - core/fileio: only regular files are read (a character device, a
 *   directory are refused without reading), within a size cap (a sparse
 *   file over it, a /proc file that says size 0 but holds more).
 * - core/strmap, and the name lookups of both skeleton parsers: a BVH of
 *   200 000 joints and an ASF of 50 000 bones, their hierarchy listed
 *   children before parents, parse (a quadratic duplicate check or bone
 *   sort would take minutes; the test asserts on the result only and is
 *   quick because the code is linear). skel_sort_bones gives the order the
 *   old pass-by-pass sort gave, on random trees.
 * - BVH Frame Time outside 1e-4 .. 10 s per frame is an error at its line.
 * - A UTF-8 byte order mark at the start of an ASF, AMC or BVH text is
 *   skipped, and lines are still counted from the first.
 *
 * Links model/ and core/ only. Scratch files: $MR_TEST_TMP/limits/. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/fileio.h"
#include "core/strmap.h"
#include "model/amc.h"
#include "model/asf.h"
#include "model/bvh.h"
#include "model/skel.h"
#include "tests/common/testutil.h"

#define BOM "\xEF\xBB\xBF"

/* A growing text buffer for the generated files. */
typedef struct text {
    char *b;
    size_t n, cap;
} text;

static void put(text *t, const char *fmt, ...)
{
    va_list ap;
    for (;;) {
        va_start(ap, fmt);
        int w = vsnprintf(t->b ? t->b + t->n : NULL, t->b ? t->cap - t->n : 0, fmt, ap);
        va_end(ap);
        assert_true(w >= 0);
        if (t->b && t->n + (size_t)w < t->cap) {
            t->n += (size_t)w;
            return;
        }
        t->cap = t->cap ? 2 * t->cap + (size_t)w : 1 << 16;
        t->b = realloc(t->b, t->cap);
        assert_non_null(t->b);
    }
}

/* ---- core/fileio ---------------------------------------------------------- */

static void test_read_refuses_special_files(void **state)
{
    (void)state;
    char *buf = (char *)1;
    size_t len = 1;
    mr_err err = {0};
    assert_int_equal(fio_read_file("/dev/zero", &buf, &len, &err), MR_ENOENT);
    assert_null(buf);
    assert_int_equal(len, 0);
    assert_string_equal(err.msg,
                        "/dev/zero: error: cannot read: it is a character device, not a file");
    assert_int_equal(fio_read_input("/dev/null", "the configuration", FIO_MAX_CONFIG, &buf, &len,
                                    &err), MR_ENOENT);
    assert_string_equal(err.msg, "/dev/null: error: cannot read the configuration: it is a "
                                 "character device, not a file");
    assert_int_equal(fio_read_file("data", &buf, &len, &err), MR_ENOENT);
    assert_string_equal(err.msg, "data: error: cannot read: it is a directory, not a file");
}

static void test_read_size_cap(void **state)
{
    (void)state;
    char dir[600], path[700];
    assert_non_null(scratch_dir("limits", dir, sizeof dir));
    snprintf(path, sizeof path, "%s/big.amc", dir);
    /* sparse: no disk blocks behind it */
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    assert_true(fd >= 0);
    assert_int_equal(ftruncate(fd, (off_t)FIO_MAX_INPUT + 1), 0);
    close(fd);
    char *buf = NULL;
    size_t len = 0;
    mr_err err = {0};
    assert_int_equal(fio_read_file(path, &buf, &len, &err), MR_ERANGE);
    assert_null(buf);
    assert_non_null(strstr(err.msg, "big.amc: error: cannot read: it is 1073741825 bytes "
                                    "(1024.0 MiB), over the 1 GiB limit"));
    /* exactly at a cap is fine */
    fd = open(path, O_WRONLY | O_TRUNC);
    assert_true(fd >= 0);
    assert_int_equal(write(fd, "0123456789", 10), 10);
    close(fd);
    assert_int_equal(fio_read_input(path, NULL, 10, &buf, &len, &err), 0);
    assert_int_equal(len, 10);
    assert_string_equal(buf, "0123456789");
    free(buf);
    assert_int_equal(fio_read_input(path, NULL, 9, &buf, &len, &err), MR_ERANGE);
    assert_non_null(strstr(err.msg, "it is 10 bytes, over the 9 bytes limit"));
    /* a file whose size says 0 is capped by what it holds */
    assert_int_equal(fio_read_input("/proc/self/status", NULL, 16, &buf, &len, &err), MR_ERANGE);
    assert_null(buf);
    assert_non_null(strstr(err.msg, "cannot read: it holds more than the 16 bytes limit"));
    assert_int_equal(fio_read_file("/proc/self/status", &buf, &len, &err), 0);
    assert_true(len > 16);
    free(buf);
    remove_tree(dir);
}

/* ---- core/strmap ---------------------------------------------------------- */

static void test_strmap(void **state)
{
    (void)state;
    strmap m = {0};
    assert_int_equal(strmap_get(&m, "a", 1), -1);
    assert_int_equal(strmap_get(NULL, "a", 1), -1);
    char key[32];
    for (int i = 0; i < 100000; i++) {
        int n = snprintf(key, sizeof key, "joint%d", i);
        assert_int_equal(strmap_put(&m, key, (size_t)n, i), 0);
    }
    assert_int_equal((int)m.n, 100000);
    for (int i = 0; i < 100000; i += 997) {
        int n = snprintf(key, sizeof key, "joint%d", i);
        assert_int_equal(strmap_get(&m, key, (size_t)n), i);
    }
    assert_int_equal(strmap_get(&m, "joint", 5), -1);
    assert_int_equal(strmap_get(&m, "joint12", 6), 1); /* a prefix is its own key */
    /* replace, forget, and keys with any byte (also the empty key) */
    assert_int_equal(strmap_put(&m, "joint7", 6, 42), 0);
    assert_int_equal(strmap_get(&m, "joint7", 6), 42);
    assert_int_equal(strmap_put(&m, "joint7", 6, -1), 0);
    assert_int_equal(strmap_get(&m, "joint7", 6), -1);
    assert_int_equal(strmap_put(&m, "a\0b", 3, 5), 0);
    assert_int_equal(strmap_get(&m, "a\0b", 3), 5);
    assert_int_equal(strmap_get(&m, "a", 1), -1);
    assert_int_equal(strmap_put(&m, "", 0, 9), 0);
    assert_int_equal(strmap_get(&m, "", 0), 9);
    assert_int_equal(strmap_put(NULL, "a", 1, 0), MR_EARG);
    strmap_free(&m);
    assert_int_equal((int)m.cap, 0);
    strmap_free(&m); /* twice is fine */
    strmap_free(NULL);
}

/* ---- many joints and bones ------------------------------------------------ */

#define BVH_JOINTS 200000

static void test_bvh_200k_joints(void **state)
{
    (void)state;
    /* a root with 200 000 joints: every fourth opens a chain of four */
    text t = {0};
    put(&t, "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n");
    int open = 0;
    for (int i = 0; i < BVH_JOINTS; i++) {
        put(&t, "JOINT j%d\n{\nOFFSET 1 0 0\n", i);
        open++;
        if (i % 4 == 3) {
            put(&t, "End Site\n{\nOFFSET 0 1 0\n}\n");
            for (; open > 0; open--)
                put(&t, "}\n");
        }
    }
    put(&t, "}\nMOTION\nFrames: 1\nFrame Time: 0.0083333\n1 2 3\n");
    mr_skel *s = NULL;
    mr_motion m = {0};
    mr_err err = {0};
    if (bvh_parse(t.b, t.n, "many.bvh", &s, &m, &err) != 0)
        fail_msg("%s", err.msg);
    assert_int_equal(s->nbones, 1 + BVH_JOINTS + BVH_JOINTS / 4);
    assert_int_equal(s->ndof, 3);
    int last = skel_find_bone(s, "j199999");
    assert_true(last > 0);
    assert_string_equal(s->bones[s->bones[last].parent].name, "j199998");
    assert_string_equal(s->bones[last + 1].name, "j199999_End");
    assert_true(m.fps == 120);
    motion_free(&m);
    skel_destroy(s);

    /* the same name twice, far apart: found, at the second one's line */
    t.n = 0;
    put(&t, "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 0\n");
    for (int i = 0; i < BVH_JOINTS; i++)
        put(&t, "JOINT j%d\n{\nOFFSET 1 0 0\n}\n", i == BVH_JOINTS - 1 ? 0 : i);
    put(&t, "}\nMOTION\nFrames: 1\nFrame Time: 0.01\n\n");
    assert_int_equal(bvh_parse(t.b, t.n, "dup.bvh", &s, &m, &err), MR_EDUPBONE);
    assert_null(s);
    char want[128];
    snprintf(want, sizeof want, "dup.bvh:%d: error: joint 'j0' appears twice",
             6 + 4 * (BVH_JOINTS - 1)); /* the 5 header lines, then 4 lines a joint */
    assert_string_equal(err.msg, want);
    free(t.b);
}

#define ASF_BONES 50000

/* An ASF of n bones b0..b<n-1> in a chain listed backwards: b<n-1> hangs
 * from the root, b<i> from b<i+1>, so every bone comes before its parent in
 * :bonedata (one pass of the old sort placed one bone). dup >= 0 names the
 * last bone b<dup> too. */
static void asf_chain(text *t, int n, int dup)
{
    t->n = 0;
    put(t, ":version 1.10\n:name chain\n:units\n  mass 1.0\n  length 1\n  angle deg\n"
           ":root\n  order TX TY TZ RX RY RZ\n  axis XYZ\n  position 0 0 0\n"
           "  orientation 0 0 0\n:bonedata\n");
    for (int i = 0; i < n; i++)
        put(t, "  begin\n     id %d\n     name b%d\n     direction 0 1 0\n     length 1\n"
               "     axis 0 0 0 XYZ\n     dof rx\n  end\n",
            i + 1, i == n - 1 && dup >= 0 ? dup : i);
    put(t, ":hierarchy\n  begin\n    root b%d\n", n - 1);
    for (int i = n - 1; i > 0; i--)
        put(t, "    b%d b%d\n", i, i - 1);
    put(t, "  end\n");
}

static void test_asf_50k_bones(void **state)
{
    (void)state;
    text t = {0};
    asf_chain(&t, ASF_BONES, -1);
    mr_skel *s = NULL;
    mr_err err = {0};
    if (asf_parse(t.b, t.n, "chain.asf", &s, &err) != 0)
        fail_msg("%s", err.msg);
    assert_int_equal(s->nbones, ASF_BONES + 1);
    assert_int_equal(s->ndof, 6 + ASF_BONES);
    /* sorted parents first: the chain from the root down */
    char want[32];
    for (int i = 1; i <= ASF_BONES; i += 4999) {
        snprintf(want, sizeof want, "b%d", ASF_BONES - i);
        assert_string_equal(s->bones[i].name, want);
        assert_int_equal(s->bones[i].parent, i - 1);
    }
    skel_destroy(s);

    /* a duplicate name, at the line of its second definition */
    asf_chain(&t, ASF_BONES, 0);
    assert_int_equal(asf_parse(t.b, t.n, "dup.asf", &s, &err), MR_EDUPBONE);
    snprintf(want, sizeof want, "dup.asf:%d:", 13 + 8 * (ASF_BONES - 1) + 2);
    assert_non_null(strstr(err.msg, want));
    assert_non_null(strstr(err.msg, "bone 'b0' defined twice"));
    free(t.b);
}

/* The bone order as the former skel_sort_bones made it, pass after pass:
 * order[] gets the input indices; returns 0, or the first bone left over. */
static int passes_reference(const mr_bone *bones, int n, int *order)
{
    int *placed = calloc((size_t)n, sizeof(int)), k = 1;
    placed[0] = 1;
    order[0] = 0;
    while (k < n) {
        int before = k;
        for (int i = 1; i < n; i++)
            if (!placed[i] && placed[bones[i].parent]) {
                placed[i] = 1;
                order[k++] = i;
            }
        if (k == before) {
            int bad = 1;
            while (placed[bad])
                bad++;
            free(placed);
            return bad;
        }
    }
    free(placed);
    return 0;
}

static void test_sort_bones_as_before(void **state)
{
    (void)state;
    srand(14);
    for (int trial = 0; trial < 300; trial++) {
        int n = 2 + rand() % 40;
        mr_bone *b = calloc((size_t)n, sizeof *b);
        int *order = malloc(sizeof(int) * (size_t)n), *parent = malloc(sizeof(int) * (size_t)n);
        b[0].parent = parent[0] = -1;
        for (int i = 1; i < n; i++) {
            /* any bone, so chains run deep or shallow, forwards or back,
             * and some end in a cycle */
            b[i].parent = parent[i] = rand() % n;
            b[i].id = i; /* the input index, to follow the bone */
        }
        int bad = -1, want_bad = passes_reference(b, n, order);
        int ret = skel_sort_bones(b, n, &bad);
        if (want_bad) {
            assert_int_equal(ret, MR_ESKEL);
            assert_int_equal(bad, want_bad);
            for (int i = 0; i < n; i++)
                assert_int_equal(b[i].id, i); /* unchanged */
        } else {
            assert_int_equal(ret, 0);
            for (int i = 0; i < n; i++) {
                assert_int_equal(b[i].id, order[i]);
                if (i > 0) { /* the parent renumbered: still the same bone */
                    assert_true(b[i].parent >= 0 && b[i].parent < i);
                    assert_int_equal(b[b[i].parent].id, parent[b[i].id]);
                }
            }
        }
        free(b);
        free(order);
        free(parent);
    }
}

/* ---- BVH Frame Time -------------------------------------------------------- */

static int parse_bvh_ft(const char *ft, mr_err *err)
{
    char buf[512];
    snprintf(buf, sizeof buf, "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 1 Xposition\n"
                              "End Site\n{\nOFFSET 0 1 0\n}\n}\nMOTION\nFrames: 2\n"
                              "Frame Time: %s\n1\n2\n", ft);
    mr_skel *s = NULL;
    mr_motion m = {0};
    int ret = bvh_parse(buf, strlen(buf), "t.bvh", &s, &m, err);
    motion_free(&m);
    skel_destroy(s);
    return ret;
}

static void test_bvh_frame_time_range(void **state)
{
    (void)state;
    mr_err err = {0};
    const char *bad[] = {"1e300", "0", "-0.01", "0.00009", "10.5"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        assert_int_equal(parse_bvh_ft(bad[i], &err), MR_ERANGE);
        assert_int_equal(err.line, 13);
        assert_non_null(strstr(err.msg, "t.bvh:13: error: Frame Time "));
        assert_non_null(strstr(err.msg, "is outside 0.0001 to 10 s per frame (10000 to 0.1 fps)"));
    }
    assert_string_equal(err.msg, "t.bvh:13: error: Frame Time 10.5 s is outside 0.0001 to 10 s "
                                 "per frame (10000 to 0.1 fps)");
    assert_int_equal(parse_bvh_ft("0.0001", &err), 0);
    assert_int_equal(parse_bvh_ft("10", &err), 0);
}

/* ---- byte order marks ------------------------------------------------------ */

static void test_bom(void **state)
{
    (void)state;
    mr_err err = {0};
    mr_skel *s = NULL, *bs = NULL;
    mr_motion m = {0};
    char *asf = NULL, *amc = NULL;
    size_t alen = 0, mlen = 0;
    assert_int_equal(fio_read_file("data/cmu/subjects/07/07.asf", &asf, &alen, &err), 0);
    assert_int_equal(fio_read_file("data/cmu/subjects/07/07_01.amc", &amc, &mlen, &err), 0);
    text t = {0};
    put(&t, BOM "%s", asf);
    if (asf_parse(t.b, t.n, "bom.asf", &s, &err) != 0)
        fail_msg("%s", err.msg);
    assert_int_equal(s->nbones, 31);
    t.n = 0;
    put(&t, BOM "%s", amc);
    if (amc_parse(t.b, t.n, "bom.amc", s, 120, &m, &err) != 0)
        fail_msg("%s", err.msg);
    assert_true(m.nframes > 100);
    motion_free(&m);
    /* lines counted from the first: a bad line 2 is line 2 */
    const char bvh[] = BOM "HIERARCHY\nROOT Hips {\nOFFSET 0 0 x\n";
    assert_int_equal(bvh_parse(bvh, sizeof bvh - 1, "bom.bvh", &bs, &m, &err), MR_ENUMBER);
    assert_int_equal(err.line, 3);
    const char good[] = BOM "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 1 Xposition\n}\n"
                            "MOTION\nFrames: 1\nFrame Time: 0.01\n5\n";
    if (bvh_parse(good, sizeof good - 1, "bom.bvh", &bs, &m, &err) != 0)
        fail_msg("%s", err.msg);
    assert_true(m.data[0] == 5);
    motion_free(&m);
    skel_destroy(bs);
    const char bad_amc[] = BOM ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 0 0 0 x\n";
    assert_int_equal(amc_parse(bad_amc, sizeof bad_amc - 1, "bom.amc", s, 120, &m, &err), MR_ENUMBER);
    assert_int_equal(err.line, 4);
    /* a BOM and nothing else is an empty file */
    assert_int_equal(asf_parse(BOM, 3, "bom.asf", &bs, &err), MR_EEMPTY);
    skel_destroy(s);
    free(t.b);
    free(asf);
    free(amc);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_read_refuses_special_files),
        cmocka_unit_test(test_read_size_cap),
        cmocka_unit_test(test_strmap),
        cmocka_unit_test(test_bvh_200k_joints),
        cmocka_unit_test(test_asf_50k_bones),
        cmocka_unit_test(test_sort_bones_as_before),
        cmocka_unit_test(test_bvh_frame_time_range),
        cmocka_unit_test(test_bom),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
