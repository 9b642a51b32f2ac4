/* AMC frame numbering on a real CMU excerpt: data/cmu/subjects/10/10_04.amc
 * was cut from CMU's trial to a walking segment and keeps CMU's frame
 * numbers, 98 to 549. It loads (contiguous numbers are what matters), its
 * first frame number is recorded, its first and last frames hold the file's
 * values; the same file with a gap or a repeat in its numbering is refused
 * with a message that says the numbers must be contiguous, at the line of
 * the number. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model/amc.h"
#include "model/asf.h"
#include "model/motion.h"
#include "model/skel.h"
#include "tests/common/testutil.h"

#define ASF10 "data/cmu/subjects/10/10.asf"
#define AMC1004 "data/cmu/subjects/10/10_04.amc"

static void test_excerpt_loads(void **state)
{
    (void)state;
    mr_skel *s = NULL;
    mr_motion m = {0};
    mr_err err = {0};
    assert_int_equal(asf_load(ASF10, &s, &err), 0);
    if (amc_load(AMC1004, s, 120, &m, &err) < 0)
        fail_msg("%s", err.msg);
    assert_int_equal(m.first_frame, 98);
    assert_int_equal(m.nframes, 549 - 98 + 1);
    /* frame 98's root line: root -1.74407 18.0275 -35.2983 1.39927 -1.09208 -6.45145 */
    int r = skel_find_bone(s, "root");
    assert_int_equal(r, 0);
    static const double root98[6] = { -1.74407, 18.0275, -35.2983, 1.39927, -1.09208, -6.45145 };
    for (int k = 0; k < 6; k++)
        assert_float_equal(m.data[s->bones[0].dof_offset + k], root98[k], 1e-9);
    /* the last frame is numbered 549 and is the motion's last */
    size_t len;
    char *text = slurp(AMC1004, &len);
    assert_non_null(text);
    char *last = strstr(text, "\n549\n");
    assert_non_null(last);
    assert_null(strstr(last + 1, "\n550\n"));
    double ltoes;
    char *lt = strstr(last, "\nltoes ");
    assert_non_null(lt);
    assert_int_equal(sscanf(lt + 7, "%lf", &ltoes), 1);
    int b = skel_find_bone(s, "ltoes");
    assert_true(b > 0);
    assert_float_equal(m.data[(size_t)(m.nframes - 1) * s->ndof + s->bones[b].dof_offset], ltoes,
                       1e-9);
    free(text);
    motion_free(&m);
    skel_destroy(s);
}

/* The file's text with the frame-number line "\n<from>\n" made "\n<to>\n"
 * (same length), parsed: the error's code, line and message. */
static void expect_refused(const char *from, const char *to, const char *want)
{
    mr_skel *s = NULL;
    mr_motion m = {0};
    mr_err err = {0};
    assert_int_equal(asf_load(ASF10, &s, &err), 0);
    size_t len;
    char *text = slurp(AMC1004, &len);
    assert_non_null(text);
    char *p = strstr(text, from);
    assert_non_null(p);
    assert_int_equal(strlen(from), strlen(to));
    memcpy(p, to, strlen(to));
    int line = 1;
    for (const char *q = text; q <= p; q++)
        line += *q == '\n';
    assert_int_equal(amc_parse(text, len, "10_04.amc", s, 120, &m, &err), MR_EFRAME);
    assert_int_equal(err.line, line);
    if (!strstr(err.msg, want) || !strstr(err.msg, "must be contiguous"))
        fail_msg("'%s' not in '%s'", want, err.msg);
    free(text);
    skel_destroy(s);
}

static void test_gap_refused(void **state)
{
    (void)state;
    expect_refused("\n105\n", "\n106\n", "10_04.amc:");
    expect_refused("\n105\n", "\n106\n", "frame 106 follows frame 104 (expected 105)");
    expect_refused("\n105\n", "\n104\n", "frame 104 follows frame 104 (expected 105)");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_excerpt_loads),
        cmocka_unit_test(test_gap_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
