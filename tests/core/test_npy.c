/* Tests for core/npy: the .npy 1.0 layout read back byte by byte: magic,
 * version, the little-endian header length, a total header size that is a
 * multiple of 64, the dict text with its shape (3-D, 1-D "(n,)", 0-D "()",
 * an empty dimension), the space padding and final '\n', and the values as
 * little-endian doubles; npy_save writes the same bytes to a file; bad
 * arguments are refused. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/npy.h"
#include "tests/common/testutil.h"

/* Checks buf (n bytes) is a .npy 1.0 file whose header dict, up to the
 * padding, is dict, followed by the count values of want. */
static void check_npy(const char *buf, size_t n, const char *dict, const double *want,
                      size_t count)
{
    const unsigned char *b = (const unsigned char *)buf;
    assert_true(n >= 10);
    assert_memory_equal(b, "\x93NUMPY", 6);
    assert_int_equal(b[6], 1);
    assert_int_equal(b[7], 0);
    size_t hlen = (size_t)b[8] | (size_t)b[9] << 8;
    assert_int_equal((10 + hlen) % 64, 0);
    assert_int_equal(n, 10 + hlen + 8 * count);
    size_t dl = strlen(dict);
    assert_true(dl < hlen);
    assert_memory_equal(b + 10, dict, dl);
    for (size_t i = 10 + dl; i < 10 + hlen - 1; i++)
        assert_int_equal(b[i], ' ');
    assert_int_equal(b[10 + hlen - 1], '\n');
    for (size_t i = 0; i < count; i++) {
        uint64_t u = 0;
        for (int k = 7; k >= 0; k--)
            u = u << 8 | b[10 + hlen + 8 * i + (size_t)k];
        double v;
        memcpy(&v, &u, 8);
        assert_memory_equal(&v, &want[i], 8);
    }
}

static void test_three_d(void **state)
{
    (void)state;
    double v[2 * 3 * 3];
    for (int i = 0; i < 18; i++)
        v[i] = i * 1.5 - 7 + (i == 5 ? 1e-300 : 0);
    v[17] = -0.0;
    size_t shape[3] = {2, 3, 3};
    char *buf = NULL;
    size_t n = 0;
    mr_err err = {0};
    assert_int_equal(npy_format(v, shape, 3, &buf, &n, &err), 0);
    check_npy(buf, n, "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3, 3), }", v, 18);
    assert_int_equal(n, 128 + 18 * 8); /* the header fills 128 bytes */

    char dir[600], path[700];
    assert_non_null(scratch_dir("npy", dir, sizeof dir));
    snprintf(path, sizeof path, "%s/a.npy", dir);
    assert_int_equal(npy_save(path, v, shape, 3, &err), 0);
    size_t fl = 0;
    char *f = slurp(path, &fl);
    assert_non_null(f);
    assert_int_equal(fl, n);
    assert_memory_equal(f, buf, n);
    free(f);
    free(buf);
}

static void test_other_shapes(void **state)
{
    (void)state;
    const double v[5] = {1, 2, 3, 4, 5};
    char *buf = NULL;
    size_t n = 0;
    mr_err err = {0};
    size_t s1[1] = {5};
    assert_int_equal(npy_format(v, s1, 1, &buf, &n, &err), 0);
    check_npy(buf, n, "{'descr': '<f8', 'fortran_order': False, 'shape': (5,), }", v, 5);
    assert_int_equal(n, 128 + 40); /* 10 + 58 + '\n' is over 64 */
    free(buf);
    assert_int_equal(npy_format(v, NULL, 0, &buf, &n, &err), 0);
    check_npy(buf, n, "{'descr': '<f8', 'fortran_order': False, 'shape': (), }", v, 1);
    free(buf);
    size_t s0[2] = {0, 4};
    assert_int_equal(npy_format(NULL, s0, 2, &buf, &n, &err), 0);
    check_npy(buf, n, "{'descr': '<f8', 'fortran_order': False, 'shape': (0, 4), }", v, 0);
    free(buf);
    /* values without data are refused */
    size_t s9[9] = {1, 1, 1, 1, 1, 1, 1, 1, 5};
    assert_int_equal(npy_format(NULL, s9, 9, &buf, &n, &err), MR_EARG);
    size_t s8[8] = {1, 1, 1, 1, 1, 1, 1, 5};
    assert_int_equal(npy_format(v, s8, 8, &buf, &n, &err), 0);
    check_npy(buf, n, "{'descr': '<f8', 'fortran_order': False, "
                      "'shape': (1, 1, 1, 1, 1, 1, 1, 5), }", v, 5);
    free(buf);
}

static void test_bad_args(void **state)
{
    (void)state;
    const double v[1] = {1};
    size_t s[2] = {SIZE_MAX / 4, 4};
    char *buf = (char *)"x";
    size_t n = 3;
    mr_err err = {0};
    assert_int_equal(npy_format(v, s, 2, &buf, &n, &err), MR_EARG);
    assert_null(buf);
    assert_int_equal(n, 0);
    assert_int_equal(npy_format(v, s, NPY_MAX_DIMS + 1, &buf, &n, &err), MR_EARG);
    assert_int_equal(npy_format(v, s, -1, &buf, &n, &err), MR_EARG);
    assert_int_equal(npy_format(v, NULL, 2, &buf, &n, &err), MR_EARG);
    assert_int_equal(npy_format(v, s, 2, NULL, &n, &err), MR_EARG);
    assert_int_equal(npy_save("/nonexistent-dir/x.npy", v, NULL, 0, &err), MR_EIO);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_three_d),
        cmocka_unit_test(test_other_shapes),
        cmocka_unit_test(test_bad_args),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
