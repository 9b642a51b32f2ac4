/* Tests for core/fileio: file reading, atomic writing, mkdir -p, the fast
 * number scanner (against strtod, bit for bit), line splitting. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <dirent.h>
#include <unistd.h>

#include "core/fileio.h"
#include "core/lex.h"
#include "core/path.h"
#include "tests/common/testutil.h"

static void test_read_missing(void **state)
{
    (void)state;
    mr_err err = {0};
    char *buf = (char *)1;
    size_t len = 7;
    int rc = fio_read_file("data/cmu/no-such-file.amc", &buf, &len, &err);
    assert_int_equal(rc, MR_ENOENT);
    assert_null(buf);
    assert_int_equal(len, 0);
    assert_non_null(strstr(err.msg, "data/cmu/no-such-file.amc"));
}

static void test_read_real_file(void **state)
{
    (void)state;
    mr_err err = {0};
    char *buf = NULL;
    size_t len = 0;
    assert_int_equal(fio_read_file("data/cmu/subjects/07/07.asf", &buf, &len, &err), 0);
    assert_int_equal(len, 6922); /* size recorded in data/cmu/README.md */
    assert_int_equal(buf[len], 0);
    assert_memory_equal(buf, "# AST/ASF", 9);
    free(buf);
}

static void test_write_atomic(void **state)
{
    (void)state;
    mr_err err = {0};
    char dir[512], path[600];
    snprintf(dir, sizeof dir, "%s/output/a/b/c", tmpdir());
    assert_int_equal(fio_mkdirs(dir, &err), 0);
    assert_int_equal(fio_mkdirs(dir, &err), 0); /* existing is fine */
    snprintf(path, sizeof path, "%s/x.txt", dir);
    remove(path);
    assert_int_equal(fio_write_atomic(path, "hello\n", 6, &err), 0);
    assert_int_equal(fio_write_atomic(path, "second version\n", 15, &err), 0);
    char *buf = NULL;
    size_t len = 0;
    assert_int_equal(fio_read_file(path, &buf, &len, &err), 0);
    assert_int_equal(len, 15);
    assert_memory_equal(buf, "second version\n", 15);
    free(buf);
    /* no temporary file is left behind */
    DIR *d = opendir(dir);
    assert_non_null(d);
    struct dirent *e;
    int n = 0;
    while ((e = readdir(d)))
        if (e->d_name[0] != '.') {
            assert_string_equal(e->d_name, "x.txt");
            n++;
        }
    closedir(d);
    assert_int_equal(n, 1);
}

static void test_write_atomic_failure_keeps_nothing(void **state)
{
    (void)state;
    mr_err err = {0};
    char path[600];
    /* the directory does not exist: the temp cannot be created */
    snprintf(path, sizeof path, "%s/output/missing-dir/x.txt", tmpdir());
    assert_int_equal(fio_write_atomic(path, "x", 1, &err), MR_EIO);
    assert_int_equal(err.code, MR_EIO);
    struct stat st;
    assert_int_not_equal(stat(path, &st), 0);
    /* a file in the way of mkdir -p */
    char f[600], d[700];
    snprintf(f, sizeof f, "%s/output/plainfile", tmpdir());
    char dd[512];
    snprintf(dd, sizeof dd, "%s/output", tmpdir());
    assert_int_equal(fio_mkdirs(dd, &err), 0);
    assert_int_equal(fio_write_atomic(f, "x", 1, &err), 0);
    snprintf(d, sizeof d, "%s/sub", f);
    assert_int_equal(fio_mkdirs(d, &err), MR_EIO);
}

static void check_scan(const char *s)
{
    double a = 0, b;
    size_t n = strlen(s);
    char *endp;
    b = strtod(s, &endp);
    const char *e = lex_scan_double(s, s + n, &a);
    if (endp == s) {
        assert_null(e);
        return;
    }
    assert_non_null(e);
    assert_int_equal(e - s, endp - s);
    if (isnan(b)) {
        assert_true(isnan(a));
        return;
    }
    if (memcmp(&a, &b, sizeof a) != 0)
        fail_msg("'%s': scan %.17g, strtod %.17g", s, a, b);
}

static void test_scan_fixed_cases(void **state)
{
    (void)state;
    static const char *const cases[] = {
        "0", "-0", "+0", "1", "-1", "8.87208", "-2.43511e-015", "7.62852e-016", "3.86727e-027",
        "1.53584e-011", ".5", "5.", "-.0083333", "1e308", "1e309", "-1e-320", "4.9e-324",
        "2.2250738585072011e-308", "123456789012345678901234567890", "0.1", "0.3",
        "9007199254740993", "1e22", "1e23", "1.7976931348623157e308", "12abc", "1e", "1e+",
        "-e5", ".", "-", "+.e1", "0000000000000000000000012.5", "0.000000000000000000000000001",
        "inf", "-Infinity", "nan", "NaN", "infx", "1.5e-5x", "00", "1E5", "1e-5",
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
        check_scan(cases[i]);
}

static void test_scan_random_vs_strtod(void **state)
{
    (void)state;
    srand(12345);
    char s[80];
    for (int it = 0; it < 300000; it++) {
        int k = 0;
        if (rand() % 3 == 0)
            s[k++] = rand() % 2 ? '-' : '+';
        int nd = 1 + rand() % 22, dot = rand() % (nd + 2);
        for (int i = 0; i < nd; i++) {
            if (i == dot)
                s[k++] = '.';
            s[k++] = (char)('0' + rand() % 10);
        }
        if (rand() % 2) {
            s[k++] = rand() % 2 ? 'e' : 'E';
            if (rand() % 2)
                s[k++] = rand() % 2 ? '-' : '+';
            k += snprintf(s + k, sizeof s - (size_t)k, "%d", rand() % (rand() % 4 ? 30 : 340));
        }
        s[k] = 0;
        check_scan(s);
    }
    /* values printed by %.6g / %.17g round trip */
    for (int it = 0; it < 100000; it++) {
        double v = ((double)rand() / RAND_MAX - 0.5) * pow(10, rand() % 40 - 20);
        snprintf(s, sizeof s, it % 2 ? "%.6g" : "%.17g", v);
        check_scan(s);
    }
}

/* Every number in every vendored AMC file, bit for bit against strtod. */
static void test_scan_real_values(void **state)
{
    (void)state;
    static const char *const files[] = {
        "data/cmu/subjects/07/07_01.amc", "data/cmu/subjects/07/07_05.amc",
        "data/cmu/subjects/131/131_04.amc", "data/cmu/subjects/135/135_06.amc",
        "data/cmu/subjects/02/02_01.amc", "data/cmu/bvh/131_03.bvh",
    };
    long count = 0;
    for (size_t f = 0; f < sizeof files / sizeof files[0]; f++) {
        mr_err err = {0};
        char *buf = NULL;
        size_t len = 0;
        assert_int_equal(fio_read_file(files[f], &buf, &len, &err), 0);
        char *p = buf, *end = buf + len;
        while (p < end) {
            while (p < end && (*p == ' ' || *p == '\n' || *p == '\r' || *p == '\t'))
                p++;
            char *q = p;
            while (q < end && !(*q == ' ' || *q == '\n' || *q == '\r' || *q == '\t'))
                q++;
            if (q > p && ((*p >= '0' && *p <= '9') || *p == '-' || *p == '.')) {
                char save = *q;
                *q = 0;
                char *endp;
                double a = 0, b = strtod(p, &endp);
                const char *e = lex_scan_double(p, q, &a);
                *q = save;
                if (endp == q) { /* a whole number token (not header text) */
                    assert_ptr_equal(e, q);
                    assert_memory_equal(&a, &b, sizeof a);
                    count++;
                }
            }
            p = q;
        }
        free(buf);
    }
    assert_true(count > 400000); /* ~62 values x 5,523 frames + 96 x 1,102 */
}

static void test_scan_respects_len(void **state)
{
    (void)state;
    double v = 0;
    const char *s = "12345";
    const char *e = lex_scan_double(s, s + 3, &v);
    assert_ptr_equal(e, s + 3);
    assert_true(v == 123.0);
    e = lex_scan_double(s, s, &v);
    assert_null(e);
    const char *x = "1.5e7";
    e = lex_scan_double(x, x + 4, &v); /* "1.5e": exponent not taken */
    assert_ptr_equal(e, x + 3);
    assert_true(v == 1.5);
}

static void test_format_double(void **state)
{
    (void)state;
    char b[64];
    lex_format_double(b, sizeof b, -0.0, 6);
    assert_string_equal(b, "0");
    lex_format_double(b, sizeof b, -1e-9, 3);
    assert_string_equal(b, "-1e-09");
    lex_format_double(b, sizeof b, 8.872081234, 6);
    assert_string_equal(b, "8.87208");
    lex_format_double(b, sizeof b, -0.00000001, 1);
    assert_string_equal(b, "-1e-08");
}

static void test_lines(void **state)
{
    (void)state;
    const char *t = "a\r\nbb\ncc\r\rd";
    const char *p = t, *end = t + strlen(t), *ls, *le;
    const char *want[] = {"a", "bb", "cc", "", "d"};
    int n = 0;
    while (lex_next_line(&p, end, &ls, &le)) {
        assert_true(n < 5);
        assert_int_equal(le - ls, strlen(want[n]));
        assert_memory_equal(ls, want[n], (size_t)(le - ls));
        n++;
    }
    assert_int_equal(n, 5);
    size_t off = 0;
    assert_true(lex_is_text("abc\t\r\n\xc3\xa9", 8, &off));
    assert_false(lex_is_text("ab\0c", 4, &off));
    assert_int_equal(off, 2);
    char *s = path_stem("data/cmu/subjects/07/07_01.amc");
    assert_string_equal(s, "07_01");
    free(s);
    s = path_stem("noext");
    assert_string_equal(s, "noext");
    free(s);
}

static void test_temp_name(void **state)
{
    (void)state;
    char buf[128], want[128];
    assert_int_equal(fio_temp_name("out/a/b.mp4", buf, sizeof buf), 0);
    snprintf(want, sizeof want, "out/a/.b.mp4.tmp-%ld", (long)getpid());
    assert_string_equal(buf, want);
    assert_int_equal(fio_temp_name("b.mp4", buf, sizeof buf), 0);
    snprintf(want, sizeof want, ".b.mp4.tmp-%ld", (long)getpid());
    assert_string_equal(buf, want);
    assert_int_equal(fio_temp_name("out/a/b.mp4", buf, 8), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_temp_name),
        cmocka_unit_test(test_read_missing),
        cmocka_unit_test(test_read_real_file),
        cmocka_unit_test(test_write_atomic),
        cmocka_unit_test(test_write_atomic_failure_keeps_nothing),
        cmocka_unit_test(test_scan_fixed_cases),
        cmocka_unit_test(test_scan_random_vs_strtod),
        cmocka_unit_test(test_scan_real_values),
        cmocka_unit_test(test_scan_respects_len),
        cmocka_unit_test(test_format_double),
        cmocka_unit_test(test_lines),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
