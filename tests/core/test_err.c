/* Tests for core/err: message format, table lookups, exit statuses. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <string.h>

#include "core/err.h"

static void test_location_format(void **state)
{
    (void)state;
    mr_err err = {0};
    int rc = mr_err_set(&err, MR_ECOUNT, "07_03.amc", 1187,
                        "bone '%s' has %d values, its dof line declares %d", "lfemur", 2, 3);
    assert_int_equal(rc, MR_ECOUNT);
    assert_int_equal(err.code, MR_ECOUNT);
    assert_int_equal(err.line, 1187);
    assert_string_equal(err.file, "07_03.amc");
    assert_string_equal(err.msg,
        "07_03.amc:1187: error: bone 'lfemur' has 2 values, its dof line declares 3");
}

static void test_no_location(void **state)
{
    (void)state;
    mr_err err = {0};
    mr_err_set(&err, MR_ENOMEM, NULL, 0, "out of memory for %d poses", 7);
    assert_string_equal(err.msg, "error: out of memory for 7 poses");
    mr_err_set(&err, MR_ENOENT, "x.asf", 0, "cannot open");
    assert_string_equal(err.msg, "x.asf: error: cannot open");
    /* NULL err is allowed and still returns the code */
    assert_int_equal(mr_err_set(NULL, MR_EIO, "f", 1, "x"), MR_EIO);
}

static void test_long_message_truncates(void **state)
{
    (void)state;
    mr_err err = {0};
    char big[4000];
    memset(big, 'a', sizeof big - 1);
    big[sizeof big - 1] = 0;
    mr_err_set(&err, MR_ESYNTAX, big, 3, "%s", big);
    assert_true(strlen(err.msg) < sizeof err.msg);
    assert_true(strlen(err.file) < sizeof err.file);
}

static void test_tables(void **state)
{
    (void)state;
    assert_string_equal(mr_strerror(MR_EFRAME), "frame numbers do not run without gaps");
    assert_string_equal(mr_strerror(12345), "unknown error");
    assert_string_equal(mr_err_name(MR_EUNKBONE), "MR_EUNKBONE");
    assert_int_equal(mr_err_exit_status(MR_OK), 0);
    assert_int_equal(mr_err_exit_status(MR_ECONFIG), 2);
    assert_int_equal(mr_err_exit_status(MR_ESYNTAX), 2);
    assert_int_equal(mr_err_exit_status(MR_EAV), 1);
    assert_int_equal(mr_err_exit_status(MR_ENOMEM), 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_location_format),
        cmocka_unit_test(test_no_location),
        cmocka_unit_test(test_long_message_truncates),
        cmocka_unit_test(test_tables),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
