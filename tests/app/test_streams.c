/* The two output streams of the mocaprender binary: stdout carries the
 * results table and nothing else (the single run's rows, the study's
 * summary), stderr the plan (printed before the analysis starts), progress,
 * the verbose log and errors; -q silences stderr but for errors; a dry run
 * and a failed run leave stdout empty; a stdout that cannot take the table
 * is a runtime failure.
 *
 * The binary is $MR_TEST_BIN (the Makefile sets it); scratch files go under
 * $MR_TEST_TMP/streams. Runs from the repository root. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "tests/common/testutil.h"

static char tmp[400];
static char bin[512];
static char root[512]; /* the repository root (cwd) */

/* Writes text to path with every "@/" replaced by the repository root. */
static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    for (const char *p = text; *p; p++) {
        if (p[0] == '@' && p[1] == '/')
            fputs(root, f);
        else
            fputc(*p, f);
    }
    assert_int_equal(fclose(f), 0);
}

/* <tmp>/name.ini: two training walks, 07_01 held out (or, with loo, a
 * third walk and every walk held out in turn), PCA at 2 and 5 and Isomap at 4, no video, then extra; the
 * output folder <tmp>/name_out. Its path into cfgp (700 bytes). */
static void write_cfg(char *cfgp, const char *name, int loo, const char *extra)
{
    char text[4096];
    snprintf(cfgp, 700, "%s/%s.ini", tmp, name);
    snprintf(text, sizeof text,
             "[data]\n"
             "skeleton = @/data/cmu/subjects/07/07.asf\n"
             "train = @/data/cmu/subjects/07/07_02.amc @/data/cmu/subjects/07/07_03.amc\n"
             "%s"
             "fps = 30\n"
             "[pca]\n"
             "dims = 2 5\n"
             "[isomap]\n"
             "dims = 4\n"
             "neighbors = 8\n"
             "[output]\n"
             "dir = %s/%s_out\n"
             "amc = false\n"
             "[video]\n"
             "enabled = false\n"
             "%s",
             loo ? "train = @/data/cmu/subjects/07/07_06.amc\nleave_one_out = true\n" : "test = @/data/cmu/subjects/07/07_01.amc\n",
             tmp, name, extra ? extra : "");
    write_text(cfgp, text);
}

/* The streams of one run: exit status, stdout, stderr (caller frees with
 * streams_free). merged: both streams into one file, in order (in *out). */
typedef struct streams {
    int st;
    char *out, *err;
} streams;

static streams run(const char *opts, const char *cfgp, int merged)
{
    char args[1600], outp[600], errp[600];
    snprintf(args, sizeof args, "%s%s%s", opts, *opts ? " " : "", cfgp);
    snprintf(outp, sizeof outp, "%s/stdout", tmp);
    snprintf(errp, sizeof errp, "%s/stderr", tmp);
    streams s;
    s.st = spawn_wait(&(spawn_desc){ .prog = bin, .argline = args, .out = outp,
                                     .err = merged ? outp : errp }, 300);
    s.out = slurp(outp, NULL);
    s.err = merged ? strdup("") : slurp(errp, NULL);
    assert_non_null(s.out);
    assert_non_null(s.err);
    return s;
}

static void streams_free(streams *s)
{
    free(s->out);
    free(s->err);
}

/* The number of lines of text (each ends in '\n'). */
static int nlines(const char *text)
{
    int n = 0;
    for (const char *p = text; *p; p++)
        n += *p == '\n';
    return n;
}

/* Line i (0-based) of text into buf. */
static const char *line_of(const char *text, int i, char *buf, size_t cap)
{
    const char *p = text;
    for (int k = 0; k < i && p; k++)
        p = strchr(p, '\n') ? strchr(p, '\n') + 1 : NULL;
    assert_non_null(p);
    const char *e = strchr(p, '\n');
    size_t n = e ? (size_t)(e - p) : strlen(p);
    snprintf(buf, cap, "%.*s", (int)(n < cap ? n : cap - 1), p);
    return buf;
}

/* stdout is the single run's table: the header and exactly the rows named
 * in want ("method dim motion", the baselines' dim "-"), in that order. */
static void expect_table(const char *out, const char *const *want, int nwant)
{
    char line[512];
    if (nlines(out) != 1 + nwant)
        fail_msg("stdout has %d lines, want the header and %d rows:\n%s", nlines(out), nwant, out);
    line_of(out, 0, line, sizeof line);
    assert_int_equal(strncmp(line, "method ", 7), 0);
    assert_non_null(strstr(line, "pos RMS"));
    for (int i = 0; i < nwant; i++) {
        char m[64], d[16], mo[64];
        line_of(out, i + 1, line, sizeof line);
        if (sscanf(line, "%63s %15s %63s", m, d, mo) != 3)
            fail_msg("row %d: '%s'", i + 1, line);
        char got[200];
        snprintf(got, sizeof got, "%s %s %s", m, d, mo);
        if (strcmp(got, want[i]))
            fail_msg("row %d is '%s', want '%s':\n%s", i + 1, got, want[i], out);
    }
}

static const char *const held_rows[] = {
    "mean_pose - 07_01", "nn_feature - 07_01", "nn_position - 07_01",
    "pca 2 07_01", "pca 5 07_01", "isomap 4 07_01",
};
enum { NHELD = sizeof held_rows / sizeof *held_rows };

/* stdout: the table only; stderr: the plan, the verbose log, the timing. */
static void test_table_on_stdout(void **state)
{
    (void)state;
    char cfgp[700];
    write_cfg(cfgp, "split", 0, NULL);
    streams s = run("-v", cfgp, 0);
    assert_int_equal(s.st, 0);
    expect_table(s.out, held_rows, NHELD);
    assert_null(strstr(s.out, "writing into"));
    assert_null(strstr(s.out, "fitting"));
    const char *plan = strstr(s.err, "writing into");
    const char *fit = strstr(s.err, "fitting ");
    assert_non_null(plan);
    assert_non_null(fit);
    assert_true(plan < fit); /* the plan before the analysis' first log line */
    assert_non_null(strstr(s.err, "training motions"));
    assert_non_null(strstr(s.err, "outputs in"));
    assert_null(strstr(s.err, "MPJPE"));
    streams_free(&s);

    /* both streams into one file: the plan, then the analysis, then the table */
    s = run("-v", cfgp, 1);
    assert_int_equal(s.st, 0);
    const char *p = strstr(s.out, "writing into"), *f = strstr(s.out, "fitting ");
    const char *t = strstr(s.out, "\nmethod "); /* the plan's lines are "  method ..." */
    assert_non_null(p);
    assert_non_null(f);
    assert_non_null(t);
    assert_true(p < f && f < t);
    streams_free(&s);
}

/* -q: nothing on stderr; the same table on stdout. */
static void test_quiet(void **state)
{
    (void)state;
    char cfgp[700];
    write_cfg(cfgp, "quiet", 0, NULL);
    streams s = run("-q", cfgp, 0);
    assert_int_equal(s.st, 0);
    assert_string_equal(s.err, "");
    expect_table(s.out, held_rows, NHELD);
    streams_free(&s);
}

/* A dry run: the plan on stderr, nothing on stdout. */
static void test_dry_run_plan_only(void **state)
{
    (void)state;
    char cfgp[700];
    write_cfg(cfgp, "dry", 0, NULL);
    streams s = run("-n", cfgp, 0);
    assert_int_equal(s.st, 0);
    assert_string_equal(s.out, "");
    assert_non_null(strstr(s.err, "would write into"));
    streams_free(&s);
}

/* A failing run: its error on stderr, nothing on stdout, with and without
 * -q. */
static void test_failure_on_stderr(void **state)
{
    (void)state;
    char cfgp[700];
    write_cfg(cfgp, "fail", 0, "[kpca]\ndims = 500\n");
    for (int q = 0; q < 2; q++) {
        streams s = run(q ? "-q" : "", cfgp, 0);
        assert_int_equal(s.st, 2);
        assert_string_equal(s.out, "");
        char want[800];
        snprintf(want, sizeof want, "%s:16: error: [kpca] dims: 500 exceeds the 60 features",
                 cfgp);
        if (!strstr(s.err, want))
            fail_msg("stderr has no '%s':\n%s", want, s.err);
        streams_free(&s);
    }
}

/* The study: its summary table on stdout, the title and the time on
 * stderr. */
static void test_study_table_on_stdout(void **state)
{
    (void)state;
    char cfgp[700];
    write_cfg(cfgp, "study", 1, "[study]\nthreads = 1\ninner_folds = 2\n");
    /* the study needs no Isomap and a third walk for its inner folds */
    char *text = slurp(cfgp, NULL);
    assert_non_null(text);
    char *iso = strstr(text, "[isomap]");
    assert_non_null(iso);
    memmove(iso, strstr(iso, "[output]"), strlen(strstr(iso, "[output]")) + 1);
    write_text(cfgp, text);
    free(text);
    streams s = run("", cfgp, 0);
    if (s.st != 0)
        fail_msg("study: status %d\n%s", s.st, s.err);
    char line[512];
    /* header, three baselines, two PCA dims */
    assert_int_equal(nlines(s.out), 6);
    assert_int_equal(strncmp(line_of(s.out, 0, line, sizeof line), "enc ", 4), 0);
    assert_non_null(strstr(line_of(s.out, 1, line, sizeof line), "mean training pose"));
    assert_non_null(strstr(line_of(s.out, 5, line, sizeof line), "PCA"));
    assert_null(strstr(s.out, "study "));
    assert_non_null(strstr(s.err, ": study, 3 folds"));
    assert_non_null(strstr(s.err, "writing into"));
    streams_free(&s);
}

/* A stdout that cannot be written (a full disk): the outputs are in place,
 * but the exit status is 1 with a message on stderr. */
static void test_stdout_full(void **state)
{
    (void)state;
    if (access("/dev/full", W_OK) != 0)
        skip();
    char cfgp[700], errp[600], csv[800];
    write_cfg(cfgp, "full", 0, NULL);
    snprintf(errp, sizeof errp, "%s/full.stderr", tmp);
    const char *args[] = { "-q", cfgp, NULL };
    int st = spawn_wait(&(spawn_desc){ .prog = bin, .args = args, .out = "/dev/full",
                                       .err = errp }, 300);
    char *err = slurp(errp, NULL);
    assert_non_null(err);
    if (st != 1 || !strstr(err, "mocaprender: error: cannot write the results table: No space "
                                "left on device"))
        fail_msg("status %d, stderr:\n%s", st, err);
    snprintf(csv, sizeof csv, "%s/full_out/errors.csv", tmp);
    assert_true(file_exists(csv));
    free(err);
}

int main(void)
{
    if (!getcwd(root, sizeof root) || !scratch_dir("streams", tmp, sizeof tmp) ||
        !env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin))
        return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_table_on_stdout),
        cmocka_unit_test(test_quiet),
        cmocka_unit_test(test_dry_run_plan_only),
        cmocka_unit_test(test_failure_on_stderr),
        cmocka_unit_test(test_study_table_on_stdout),
        cmocka_unit_test(test_stdout_full),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
