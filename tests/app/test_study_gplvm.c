/* The study's GP-LVM rows through the real binary. A small study (walks
 * 07_01..07_03 held out in turn, 2 inner folds, the euler encoding, the
 * baselines, PCA and a [gplvm] with inducing = auto and iterations = auto
 * over small grids; `[output] reproducible = true`):
 *
 *   - runs, and study.csv holds one GP-LVM row per dim (2 and 3) with the
 *     values its inner cross-validation chose; study.json's fold rows hold
 *     one GP-LVM row per fold and dim, each below the mean training pose's
 *     error in that fold (the model learns something);
 *   - split into two shards and merged, it writes the single run's files
 *     byte for byte;
 *   - bad grid values and `auto` without [study] stop it with exit 2 and
 *     `file:line: error:` naming the key's line.
 *
 * $MR_TEST_BIN: the binary; scratch files under $MR_TEST_TMP/study_gplvm.
 * Runs from the repository root. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <cjson/cJSON.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tests/common/testutil.h"

static char tmp[512], bin[600], data[700], out_txt[700], err_txt[700];

/* The binary with the argument line in tmp (stdout, stderr into
 * out_txt, err_txt): its exit status. */
static int run(const char *argline)
{
    spawn_desc d = { .prog = bin, .argline = argline, .out = out_txt, .err = err_txt,
                     .cwd = tmp };
    return spawn_wait(&d, 900);
}

/* The small study with `study_extra` added to [study] and `gplvm` as the
 * [gplvm] section's keys. */
static void make_config(const char *name, const char *study_extra, const char *gplvm)
{
    char path[800], text[4096];
    snprintf(path, sizeof path, "%s/%s", tmp, name);
    snprintf(text, sizeof text,
             "; a small GP-LVM study\n"
             "[data]\nskeleton = %s/07.asf\n"
             "train = %s/07_01.amc %s/07_02.amc %s/07_03.amc\n"
             "fps = 30\nleave_one_out = true\n"
             "[features]\nroot_y = false\n"
             "[study]\nencodings = euler\ninner_folds = 2\ninner_stride = 2\nthreads = 2\n"
             "root_joint = false\nbaselines = true\n%s"
             "[pca]\ndims = 2 3\n"
             "[gplvm]\ndims = 2 3\n%s"
             "[output]\ndir = single\namc = false\nreproducible = true\n[video]\nenabled = false\n",
             data, data, data, data, study_extra, gplvm);
    write_file(path, text);
}

static char *slurp_tmp(const char *name)
{
    char p[800];
    snprintf(p, sizeof p, "%s/%s", tmp, name);
    char *s = slurp(p, NULL);
    if (!s)
        fail_msg("cannot read %s", p);
    return s;
}

static const char *const GOOD_GRIDS = "inducing_grid = 10 30\niterations_grid = 10 30\n";
static const char *const GOOD_GPLVM = "inducing = auto\niterations = auto\n";

static int setup(void **state)
{
    (void)state;
    if (!scratch_dir("study_gplvm", tmp, sizeof tmp) ||
        !env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin) ||
        !abs_path("data/cmu/subjects/07", data, sizeof data))
        return -1;
    snprintf(out_txt, sizeof out_txt, "%s/out.txt", tmp);
    snprintf(err_txt, sizeof err_txt, "%s/err.txt", tmp);
    make_config("small.ini", GOOD_GRIDS, GOOD_GPLVM);
    return run("-q small.ini") == 0 ? 0 : -1;
}

/* study.csv: a GP-LVM row at r = 2 and at r = 3 (no other), each over the
 * three folds, with the chosen grid values. */
static void test_csv_rows(void **state)
{
    (void)state;
    char *csv = slurp_tmp("single/study.csv");
    int seen[8] = {0}, n = 0;
    for (char *l = csv; l && *l; l = strchr(l, '\n') ? strchr(l, '\n') + 1 : NULL) {
        if (strncmp(l, "euler,gplvm,", 12))
            continue;
        n++;
        const char *label = l + 12;
        assert_true(!strncmp(label, "\"GP-LVM (inducing auto, iterations auto)\",", 42));
        int dim = -1, folds = -1;
        assert_int_equal(sscanf(label + 42, "%d,%d,", &dim, &folds), 2);
        assert_true(dim == 2 || dim == 3);
        assert_int_equal(folds, 3);
        seen[dim]++;
        char *eol = strchr(l, '\n');
        if (eol)
            *eol = 0;
        if (!strstr(l, "inducing ") || !strstr(l, "; iterations "))
            fail_msg("no chosen values in '%s'", l);
        if (eol)
            *eol = '\n';
    }
    assert_int_equal(n, 2);
    assert_int_equal(seen[2], 1);
    assert_int_equal(seen[3], 1);
    free(csv);
}

/* Field k of o, a number (or a string when is_str). */
static const cJSON *field(const cJSON *o, const char *k, int is_str)
{
    const cJSON *v = cJSON_GetObjectItem(o, k);
    if (is_str ? !cJSON_IsString(v) : !cJSON_IsNumber(v))
        fail_msg("no %s '%s'", is_str ? "string" : "number", k);
    return v;
}
#define num(o, k) (field((o), (k), 0)->valuedouble)
#define str(o, k) (field((o), (k), 1)->valuestring)

/* study.json's fold rows: one GP-LVM row per (fold, dim), each beating the
 * mean training pose of its fold. */
static void test_fold_rows(void **state)
{
    (void)state;
    char *js = slurp_tmp("single/study.json");
    cJSON *root = cJSON_Parse(js);
    free(js);
    assert_non_null(root);
    double mean_pose[4] = {0};
    int count[4][4] = {{0}};
    const cJSON *r;
    cJSON_ArrayForEach(r, cJSON_GetObjectItem(root, "folds_rows"))
        if (!strcmp(str(r, "method"), "mean_pose"))
            mean_pose[(int)num(r, "fold")] = num(r, "pos_rms_cm");
    cJSON_ArrayForEach(r, cJSON_GetObjectItem(root, "folds_rows")) {
        if (strcmp(str(r, "method"), "gplvm"))
            continue;
        int fold = (int)num(r, "fold"), dim = (int)num(r, "dim");
        assert_true(fold >= 1 && fold <= 3 && (dim == 2 || dim == 3));
        count[fold][dim]++;
        double pos = num(r, "pos_rms_cm");
        assert_true(mean_pose[fold] > 0);
        if (!(pos > 0 && pos < mean_pose[fold]))
            fail_msg("fold %d r = %d: GP-LVM %.3f cm, mean pose %.3f cm", fold, dim, pos,
                     mean_pose[fold]);
    }
    for (int f = 1; f <= 3; f++)
        for (int d = 2; d <= 3; d++)
            assert_int_equal(count[f][d], 1);
    cJSON_Delete(root);
}

/* Two shards merged: the single run's files, byte for byte. */
static void test_shards_merge(void **state)
{
    (void)state;
    assert_int_equal(run("-q --shard 0/2 -o p0 small.ini"), 0);
    assert_int_equal(run("-q --shard 1/2 -o p1 small.ini"), 0);
    assert_int_equal(run("merge -q -o merged small.ini p1 p0"), 0);
    char pa[700], pb[700];
    snprintf(pa, sizeof pa, "%s/single", tmp);
    snprintf(pb, sizeof pb, "%s/merged", tmp);
    const char *args[] = { "-r", pa, pb, NULL };
    assert_int_equal(spawn_wait(&(spawn_desc){ .prog = "/usr/bin/diff", .args = args }, 60), 0);
}

/* Bad grids and a misplaced auto: exit 2, `bad.ini:LINE: error:`. Line 16
 * is the line after [study]'s fixed keys (see make_config), line 20 the
 * [gplvm] key when no grid line comes before it. */
static void test_bad_values(void **state)
{
    (void)state;
    static const struct { const char *grids, *gplvm, *msg; } cases[] = {
        { "inducing_grid = 10 -5\n", "inducing = auto\n",
          "bad.ini:16: error: [study] inducing_grid: -5 is out of range (0 .. 1000000)" },
        { "iterations_grid = 0 10\n", "iterations = auto\n",
          "bad.ini:16: error: [study] iterations_grid: 0 is out of range (1 .. 1000000)" },
        { "inducing_grid = 20 20\n", "inducing = auto\n",
          "bad.ini:16: error: [study] inducing_grid: 20 is given twice" },
        { "iterations_grid = 10 many\n", "iterations = auto\n",
          "bad.ini:16: error: [study] iterations_grid: 'many' is not a whole number" },
        { "", "inducing = sometimes\n",
          "bad.ini:20: error: [gplvm] inducing: 'sometimes' is not a whole number" },
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        make_config("bad.ini", cases[i].grids, cases[i].gplvm);
        assert_int_equal(run("-q -o bad bad.ini"), 2);
        char *e = slurp_tmp("err.txt");
        if (!strstr(e, cases[i].msg))
            fail_msg("case %zu: stderr lacks \"%s\":\n%s", i, cases[i].msg, e);
        free(e);
    }
    /* `auto` without [study]: a single run over the same walks */
    char path[800], text[4096];
    snprintf(path, sizeof path, "%s/single.ini", tmp);
    snprintf(text, sizeof text,
             "[data]\nskeleton = %s/07.asf\ntrain = %s/07_02.amc\ntest = %s/07_01.amc\n"
             "[gplvm]\ndims = 2\ninducing = auto\n[output]\namc = false\n", data, data, data);
    write_file(path, text);
    assert_int_equal(run("-q -o s single.ini"), 2);
    char *e = slurp_tmp("err.txt");
    if (!strstr(e, "single.ini:5: error: [gplvm]: 'auto' values are chosen by the study's "
                   "inner cross-validation; add a [study] section"))
        fail_msg("stderr: %s", e);
    free(e);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_csv_rows),
        cmocka_unit_test(test_fold_rows),
        cmocka_unit_test(test_shards_merge),
        cmocka_unit_test(test_bad_values),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
