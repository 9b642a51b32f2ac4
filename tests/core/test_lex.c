/* Tests for core/lex's words, keywords, number words, the "not a number"
 * message and the line/token cursor (the number scanner itself and
 * lex_next_line are tested in test_fileio.c). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/lex.h"

/* [s, s + strlen(s)) */
#define RANGE(s) (s), (s) + strlen(s)

static void test_chars(void **state)
{
    (void)state;
    assert_true(lex_is_blank(' ') && lex_is_blank('\t') && lex_is_blank('\v') && lex_is_blank('\f'));
    assert_false(lex_is_blank('\n') || lex_is_blank('\r') || lex_is_blank('a') || lex_is_blank(0));
    assert_true(lex_is_eol('\n') && lex_is_eol('\r'));
    assert_false(lex_is_eol(' ') || lex_is_eol('x'));
    const char *s = " \t\v\fab c\nd";
    const char *end = s + strlen(s);
    const char *w = lex_skip_blanks(s, end);
    assert_ptr_equal(w, s + 4);
    assert_ptr_equal(lex_word_end(w, end), s + 6);
    assert_ptr_equal(lex_word_end(s + 7, end), s + 8); /* "c" ends at the LF */
    assert_ptr_equal(lex_skip_blanks(end, end), end);
    const char *sp = "  ";
    assert_ptr_equal(lex_skip_blanks(sp, sp + 2), sp + 2);
}

static void test_words(void **state)
{
    (void)state;
    const char *line = "  begin\tname  lfemur \v";
    const char *p = line, *end = line + strlen(line), *ws, *we;
    const char *want[] = {"begin", "name", "lfemur"};
    for (int i = 0; i < 3; i++) {
        assert_true(lex_word(&p, end, &ws, &we));
        assert_int_equal(we - ws, strlen(want[i]));
        assert_memory_equal(ws, want[i], strlen(want[i]));
        assert_ptr_equal(p, we);
    }
    assert_false(lex_word(&p, end, &ws, &we));
    assert_ptr_equal(p, end);
    /* a word never crosses a line end: p stops at it */
    const char *two = "a \r\nb";
    p = two;
    assert_true(lex_word(&p, two + 5, &ws, &we));
    assert_false(lex_word(&p, two + 5, &ws, &we));
    assert_ptr_equal(p, two + 2);
}

static void test_keywords(void **state)
{
    (void)state;
    const char *w = "Xrotation";
    assert_true(lex_eq(RANGE(w), "Xrotation"));
    assert_false(lex_eq(RANGE(w), "xrotation"));
    assert_false(lex_eq(w, w + 4, "Xrotation"));
    assert_true(lex_ieq(RANGE(w), "XROTATION"));
    assert_true(lex_ieq(RANGE(w), "xrotation"));
    assert_false(lex_ieq(RANGE(w), "Xrotatio"));
    assert_false(lex_ieq(w, w + 8, "Xrotation"));
    assert_true(lex_eq(w, w, ""));
    static const char *const kw[] = {":version", ":name", ":units"};
    const char *u = ":UNITS";
    assert_int_equal(lex_find(RANGE(u), kw, 3), 2);
    assert_int_equal(lex_find(u, u + 5, kw, 3), -1);
    assert_int_equal(lex_find(RANGE(u), kw, 0), -1);
    /* only ASCII letters fold */
    const char *e = "\xc3\xa9";
    assert_false(lex_ieq(RANGE(e), "\xc3\x89"));
    char *d = lex_dup(w + 1, w + 4);
    assert_non_null(d);
    assert_string_equal(d, "rot");
    free(d);
    d = lex_dup(w, w);
    assert_string_equal(d, "");
    free(d);
}

static void test_word_double(void **state)
{
    (void)state;
    double v = 0;
    const char *a = "-2.5e1", *b = "12abc", *c = "nan", *d = "1e";
    assert_int_equal(lex_word_double(RANGE(a), &v), 0);
    assert_true(v == -25.0);
    assert_int_equal(lex_word_double(RANGE(b), &v), -1);
    assert_int_equal(lex_word_double(RANGE(c), &v), 0);
    assert_true(isnan(v));
    assert_int_equal(lex_word_double(RANGE(d), &v), -1); /* the 'e' is left over */
    assert_int_equal(lex_word_double(a, a, &v), -1);
}

static void test_numbers_on_a_line(void **state)
{
    (void)state;
    const char *t = "  1.5 -2\t3e2 inf\r\nnext";
    const char *p = t, *end = t + strlen(t), *ns = NULL;
    double v, want[] = {1.5, -2, 300};
    for (int i = 0; i < 3; i++) {
        assert_int_equal(lex_number(&p, end, &v, &ns), 1);
        assert_true(v == want[i]);
        assert_true(ns < p);
    }
    assert_int_equal(lex_number(&p, end, &v, &ns), 1);
    assert_true(isinf(v));
    assert_int_equal(p - ns, 3);
    assert_int_equal(lex_number(&p, end, &v, &ns), 0);
    assert_int_equal(*p, '\r'); /* stops at the line end */
    assert_int_equal(lex_number(&p, end, &v, &ns), 0);

    const char *bad = "4 5x 6";
    p = bad;
    end = bad + strlen(bad);
    assert_int_equal(lex_number(&p, end, &v, &ns), 1);
    assert_int_equal(lex_number(&p, end, &v, &ns), -1);
    assert_ptr_equal(ns, bad + 2);
    assert_ptr_equal(p, bad + 1); /* unchanged */
    assert_ptr_equal(lex_word_end(ns, end), bad + 4);

    const char *last = "7";
    p = last;
    assert_int_equal(lex_number(&p, last + 1, &v, &ns), 1);
    assert_int_equal(lex_number(&p, last + 1, &v, &ns), 0);
    assert_ptr_equal(p, last + 1);
}

static void test_err_number(void **state)
{
    (void)state;
    mr_err err = {0};
    const char *w = "12abc";
    assert_int_equal(lex_err_number(&err, "07_01.amc", 12, RANGE(w), "bone '%s'", "lfemur"),
                     MR_ENUMBER);
    assert_int_equal(err.code, MR_ENUMBER);
    assert_int_equal(err.line, 12);
    assert_string_equal(err.msg, "07_01.amc:12: error: bone 'lfemur': '12abc' is not a number");
    /* a runaway word is shown up to 40 characters */
    char longw[100];
    memset(longw, 'x', sizeof longw);
    assert_int_equal(lex_err_number(&err, "a.bvh", 3, longw, longw + sizeof longw, "frame %d", 2),
                     MR_ENUMBER);
    char want[200];
    snprintf(want, sizeof want, "a.bvh:3: error: frame 2: '%.40s' is not a number", longw);
    assert_string_equal(err.msg, want);
    assert_int_equal(lex_err_number(NULL, "a", 1, RANGE(w), "x"), MR_ENUMBER);
}

static void test_cursor_lines(void **state)
{
    (void)state;
    const char *t = "a\r\nbb\ncc\r\rd";
    lex_cursor c = {t, t + strlen(t), 1};
    const char *ls, *le;
    const char *want[] = {"a", "bb", "cc", "", "d"};
    for (int i = 0; i < 5; i++) {
        assert_int_equal(lex_cursor_line(&c, &ls, &le), i + 1);
        assert_int_equal(le - ls, strlen(want[i]));
        assert_memory_equal(ls, want[i], (size_t)(le - ls));
    }
    assert_int_equal(lex_cursor_line(&c, &ls, &le), 0);
    assert_int_equal(c.line, 5); /* the last line has no terminator */
    const char *u = "x\n";
    c = (lex_cursor){u, u + 2, 1};
    assert_int_equal(lex_cursor_line(&c, &ls, &le), 1);
    assert_int_equal(lex_cursor_line(&c, &ls, &le), 0);
    assert_int_equal(c.line, 2); /* one past the last line */
}

static void test_cursor_end_line(void **state)
{
    (void)state;
    const char *t = "1 2 3\r\n# x\rlast";
    lex_cursor c = {t, t + strlen(t), 1};
    c.p = t + 2; /* read up to "2" */
    lex_cursor_end_line(&c);
    assert_ptr_equal(c.p, t + 7);
    assert_int_equal(c.line, 2);
    lex_cursor_end_line(&c);
    assert_ptr_equal(c.p, t + 11);
    assert_int_equal(c.line, 3);
    lex_cursor_end_line(&c);
    assert_ptr_equal(c.p, c.end);
    assert_int_equal(c.line, 3);
    lex_cursor_end_line(&c); /* at the end: nothing */
    assert_ptr_equal(c.p, c.end);
}

static void test_cursor_tokens(void **state)
{
    (void)state;
    const char *t = "ROOT hip{\r\n  OFFSET 0 0\r\r\n}}\nEnd";
    lex_cursor c = {t, t + strlen(t), 1};
    const char *ts, *te;
    const char *want[] = {"ROOT", "hip", "{", "OFFSET", "0", "0", "}", "}", "End"};
    const int lines[] = {1, 1, 1, 2, 2, 2, 4, 4, 5};
    for (int i = 0; i < 9; i++) {
        assert_int_equal(lex_cursor_token(&c, "{}", &ts, &te), lines[i]);
        assert_int_equal(te - ts, strlen(want[i]));
        assert_memory_equal(ts, want[i], (size_t)(te - ts));
    }
    assert_int_equal(lex_cursor_token(&c, "{}", &ts, &te), 0);
    assert_int_equal(c.line, 5);
    /* without punctuation a brace is part of a word */
    c = (lex_cursor){t, t + strlen(t), 1};
    assert_int_equal(lex_cursor_token(&c, NULL, &ts, &te), 1);
    assert_int_equal(lex_cursor_token(&c, NULL, &ts, &te), 1);
    assert_int_equal(te - ts, 4);
    assert_memory_equal(ts, "hip{", 4);
    /* trailing line ends are counted before the end is reported */
    const char *u = "a\n\n";
    c = (lex_cursor){u, u + 3, 1};
    assert_int_equal(lex_cursor_token(&c, NULL, &ts, &te), 1);
    assert_int_equal(lex_cursor_token(&c, NULL, &ts, &te), 0);
    assert_int_equal(c.line, 3);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_chars),
        cmocka_unit_test(test_words),
        cmocka_unit_test(test_keywords),
        cmocka_unit_test(test_word_double),
        cmocka_unit_test(test_numbers_on_a_line),
        cmocka_unit_test(test_err_number),
        cmocka_unit_test(test_cursor_lines),
        cmocka_unit_test(test_cursor_end_line),
        cmocka_unit_test(test_cursor_tokens),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
