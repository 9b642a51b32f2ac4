/* data_cases: what test_subjects.c and test_render_only.c share: runs of
 * the real binary on configs that name the vendored CMU files
 * (data/cmu/subjects/) by absolute path, each case in its own scratch
 * folder. Header-only, for cmocka test files (include after <cmocka.h>):
 * one static copy per including file. Call data_cases_init() first. */
#ifndef MR_TESTS_APP_DATA_CASES_H
#define MR_TESTS_APP_DATA_CASES_H

#include <stdio.h>
#include <string.h>

#include "tests/common/testutil.h"

static char data[600]; /* absolute path of data/cmu/subjects */
static char bin[600];  /* $MR_TEST_BIN, absolute */

static void data_cases_init(void)
{
    assert_non_null(abs_path("data/cmu/subjects", data, sizeof data));
    assert_non_null(env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin));
}

/* A fresh scratch folder <tmpdir>/<group>/<name> into dir (700 bytes). */
static void case_dir_in(const char *group, const char *name, char *dir)
{
    char rel[200];
    snprintf(rel, sizeof rel, "%s/%s", group, name);
    assert_non_null(scratch_dir(rel, dir, 700));
}

/* Runs the binary with args (split at spaces) in dir: its exit status, and
 * its stdout and stderr, in order, into *out (caller frees). */
static int run_in(const char *dir, const char *args, char **out)
{
    char log[800];
    snprintf(log, sizeof log, "%s/run.log", dir);
    int code = spawn_wait(&(spawn_desc){ .prog = bin, .argline = args, .cwd = dir, .out = log,
                                         .err = log }, 300);
    *out = slurp(log, NULL);
    assert_non_null(*out);
    return code;
}

/* dir/config.ini: text with every "@D" replaced by data. */
static void write_config(const char *dir, const char *text)
{
    char path[800], buf[8192];
    size_t o = 0;
    for (const char *p = text; *p; p++) {
        if (p[0] == '@' && p[1] == 'D') {
            o += (size_t)snprintf(buf + o, sizeof buf - o, "%s", data);
            p++;
        } else {
            buf[o++] = *p;
        }
        assert_true(o < sizeof buf - 1);
    }
    buf[o] = 0;
    snprintf(path, sizeof path, "%s/config.ini", dir);
    write_file(path, buf);
}

/* The text of data/cmu/subjects/<rel> (caller frees). */
static char *read_data(const char *rel)
{
    char src[800];
    snprintf(src, sizeof src, "%s/%s", data, rel);
    char *text = slurp(src, NULL);
    assert_non_null(text);
    return text;
}

#endif
