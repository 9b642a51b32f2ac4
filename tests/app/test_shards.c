/* Sharded studies through the real binary: --list-units, --shard K/N and
 * `mocaprender merge`. A small study of the shape of configs/study.ini
 * (four subject-07 walks, both encodings, baselines, PCA, kernel PCA with
 * sigma = auto and Isomap with neighbors = auto, each with its inner
 * search; `[output] reproducible = true`) is run whole and as shards:
 *
 *   - the merge of every split tried (3 shards given in any order; 2; an
 *     even-numbered shard of 2 with the odd ones of 4; an empty shard beside
 *     them) writes the single run's files byte for byte, manifest.json
 *     included, and prints its results table;
 *   - each refusal, one by one, exit status 2 with its message, no output
 *     folder made and an earlier one left as it was: a missing part (the
 *     message names its units and the command that reruns its shard), a
 *     part given twice, a part of another config, of another version, a
 *     part whose file changed after its shard wrote it, a part made before
 *     an input motion changed, a folder that is not a part;
 *   - a single run with a video (the merge renders it), AMC files and a
 *     report, and a leave-one-out single run with joint positions (the
 *     merge writes their joints.json): merged byte for byte too;
 *   - bad usage: --shard out of range or malformed, merge without parts or
 *     with run options, --shard on a config with no method.
 *
 * $MR_TEST_BIN: the binary; scratch files under $MR_TEST_TMP/shards. Runs
 * from the repository root. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tests/common/testutil.h"

static char tmp[512], bin[600], cfgp[700], data[700];

static void make_config(const char *path, const char *walk4, const char *dims)
{
    char text[4096];
    snprintf(text, sizeof text,
             "; a small study for the shard tests\n"
             "[data]\n"
             "skeleton = %s/07.asf\n"
             "train = %s/07_01.amc %s/07_02.amc %s/07_03.amc\n"
             "train = %s\n"
             "fps = 30\nleave_one_out = true\n"
             "[study]\nencodings = euler sincos\ninner_folds = 3\nthreads = 2\n"
             "sigma_grid = 1 2\nneighbors_grid = 8 12\npreimage_k_grid = 5 10\n"
             "ridge_grid = 1e-3 1e-2\nbaselines = true\n"
             "[pca]\ndims = %s\n"
             "[kpca]\ndims = 2 5\nsigma = auto\npreimage_k = auto\n"
             "[isomap]\ndims = 2 5\nneighbors = auto\n"
             "[output]\ndir = single\namc = false\nreproducible = true\n"
             "[video]\nenabled = false\n",
             data, data, data, data, walk4, dims);
    write_file(path, text);
}

/* Runs the binary with the argument line (split at spaces) in tmp, stdout
 * into tmp/out.txt and stderr into tmp/err.txt; its exit status. */
static int run(const char *argline)
{
    char out[700], err[700];
    snprintf(out, sizeof out, "%s/out.txt", tmp);
    snprintf(err, sizeof err, "%s/err.txt", tmp);
    return spawn_wait(&(spawn_desc){ .prog = bin, .argline = argline, .out = out, .err = err,
                                     .cwd = tmp }, 600);
}

static char *err_text(void)
{
    char p[700];
    snprintf(p, sizeof p, "%s/err.txt", tmp);
    char *s = slurp(p, NULL);
    assert_non_null(s);
    return s;
}

/* The exit status 2 and a message holding every one of the strings. */
static void expect_refusal(const char *argline, const char *const *want)
{
    assert_int_equal(run(argline), 2);
    char *e = err_text();
    for (int i = 0; want[i]; i++)
        if (!strstr(e, want[i]))
            fail_msg("'%s': stderr lacks \"%s\":\n%s", argline, want[i], e);
    free(e);
}

/* 1 when the folders a and b (under tmp) hold the same files, byte for byte. */
static int same_tree(const char *a, const char *b)
{
    char pa[700], pb[700];
    snprintf(pa, sizeof pa, "%s/%s", tmp, a);
    snprintf(pb, sizeof pb, "%s/%s", tmp, b);
    const char *args[] = { "-r", pa, pb, NULL };
    return spawn_wait(&(spawn_desc){ .prog = "/usr/bin/diff", .args = args }, 60) == 0;
}

static int setup(void **state)
{
    (void)state;
    if (!scratch_dir("shards", tmp, sizeof tmp))
        return -1;
    env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin);
    abs_path("data/cmu/subjects/07", data, sizeof data);
    snprintf(cfgp, sizeof cfgp, "%s/small.ini", tmp);
    char w4[800];
    snprintf(w4, sizeof w4, "%s/07_04.amc", data);
    make_config(cfgp, w4, "2 5");
    /* the whole study, its table kept */
    if (run("-q small.ini") != 0)
        return -1;
    char a[700], b[700];
    snprintf(a, sizeof a, "%s/out.txt", tmp);
    snprintf(b, sizeof b, "%s/single.txt", tmp);
    return rename(a, b);
}

static void test_list_units(void **state)
{
    (void)state;
    assert_int_equal(run("--list-units small.ini"), 0);
    char p[700];
    snprintf(p, sizeof p, "%s/out.txt", tmp);
    char *s = slurp(p, NULL);
    assert_non_null(s);
    int n = 0;
    for (const char *q = s; (q = strchr(q, '\n')); q++)
        n++;
    assert_int_equal(n, 32); /* 4 items x 2 encodings x 4 folds */
    assert_non_null(strstr(s, "0\teuler, fold 1 (holding out 07_01), baselines\n"));
    assert_non_null(strstr(s, "4\tsincos, fold 1 (holding out 07_01), baselines\n"));
    assert_non_null(strstr(s, "9\teuler, fold 2 (holding out 07_02), pca\n"));
    assert_non_null(strstr(s, "31\tsincos, fold 4 (holding out 07_04), isomap\n"));
    free(s);
}

static void shard_of(const char *config, const char *kn, const char *dir)
{
    char line[300];
    snprintf(line, sizeof line, "-q --shard %s -o %s %s", kn, dir, config);
    assert_int_equal(run(line), 0);
}

static void shard(const char *kn, const char *dir)
{
    shard_of("small.ini", kn, dir);
}

static void test_merge_same_bytes(void **state)
{
    (void)state;
    shard("0/3", "p3/0");
    shard("1/3", "p3/1");
    shard("2/3", "p3/2");
    /* the default part folder: <[output] dir>.shards/K-of-N */
    shard("0/2", "p2/0");
    assert_int_equal(run("-q --shard 1/2 small.ini"), 0);
    char p[700];
    snprintf(p, sizeof p, "%s/single.shards/1-of-2/part.tsv", tmp);
    assert_true(file_exists(p));
    shard("1/4", "p4/1");
    shard("3/4", "p4/3");
    shard("40/41", "empty");
    shard("0/1", "whole"); /* all 32 units in one part: a long units line */

    assert_int_equal(run("merge -q -o m3 small.ini p3/2 p3/0 p3/1"), 0);
    assert_true(same_tree("single", "m3"));
    /* the study's report: its summary (18 rows), both plots, every fold */
    snprintf(p, sizeof p, "%s/m3/report.html", tmp);
    char *html = slurp(p, NULL);
    assert_non_null(html);
    assert_non_null(strstr(html, "<img src=\"study_euler.png\""));
    assert_non_null(strstr(html, "<img src=\"study_sincos.png\""));
    assert_non_null(strstr(html, "href=\"study_folds.csv\""));
    int rows = 0;
    const char *res = strstr(html, "<section id=\"results\">");
    const char *end = res ? strstr(res, "</section>") : NULL;
    for (const char *q = res; q && q < end && (q = strstr(q, "<tr")) && q < end; q++)
        rows++;
    assert_int_equal(rows, 1 + 18); /* the header and 2 x (3 baselines + 3 methods x 2 dims) */
    free(html);
    char a[700], b[700];
    snprintf(a, sizeof a, "%s/out.txt", tmp);
    snprintf(b, sizeof b, "%s/single.txt", tmp);
    char *x = slurp(a, NULL), *y = slurp(b, NULL);
    assert_non_null(x);
    assert_non_null(y);
    assert_true(strlen(y) > 100);
    assert_string_equal(x, y); /* the same results table */
    free(x);
    free(y);

    assert_int_equal(run("merge -q -o m1 small.ini whole"), 0);
    assert_true(same_tree("single", "m1"));
    assert_int_equal(run("merge -q -o m2 small.ini p2/0 single.shards/1-of-2"), 0);
    assert_true(same_tree("single", "m2"));
    assert_int_equal(run("merge -q -o mx small.ini p4/3 empty p2/0 p4/1"), 0);
    assert_true(same_tree("single", "mx"));
}

/* Copies folder a to b (under tmp). */
static void copy_tree(const char *a, const char *b)
{
    char pa[700], pb[700];
    snprintf(pa, sizeof pa, "%s/%s", tmp, a);
    snprintf(pb, sizeof pb, "%s/%s", tmp, b);
    const char *args[] = { "-r", pa, pb, NULL };
    assert_int_equal(spawn_wait(&(spawn_desc){ .prog = "/bin/cp", .args = args }, 60), 0);
}

/* Replaces the first `from` in tmp/path by `to`. */
static void edit(const char *path, const char *from, const char *to)
{
    char p[700];
    snprintf(p, sizeof p, "%s/%s", tmp, path);
    char *s = slurp(p, NULL);
    assert_non_null(s);
    char *at = strstr(s, from);
    assert_non_null(at);
    size_t n = strlen(s) + strlen(to) + 1;
    char *t = malloc(n);
    assert_non_null(t);
    snprintf(t, n, "%.*s%s%s", (int)(at - s), s, to, at + strlen(from));
    write_file(p, t);
    free(t);
    free(s);
}

static void test_refusals(void **state)
{
    (void)state;
    /* an earlier merge's folder must come through every refusal unchanged */
    copy_tree("single", "keep");
    copy_tree("single", "keep.orig");
    static const char *const miss[] = { "the parts lack 11 of the 32 units",
                                        "1 (euler, fold 2 (holding out 07_02), baselines)",
                                        "shard 1/3's", "--shard 1/3 small.ini", NULL };
    expect_refusal("merge -o keep small.ini p3/0 p3/2", miss);
    static const char *const twice[] = { "p3/1: error: unit 1 (euler, fold 2 (holding out "
                                         "07_02), baselines) is also in p3/1", NULL };
    expect_refusal("merge -o keep small.ini p3/0 p3/1 p3/1 p3/2", twice);

    /* another config: the same study with other PCA dims */
    char w4[800], other[700];
    snprintf(w4, sizeof w4, "%s/07_04.amc", data);
    snprintf(other, sizeof other, "%s/other.ini", tmp);
    make_config(other, w4, "2 3");
    make_config(cfgp, w4, "2 5");
    assert_int_equal(run("-q --shard 1/3 -o o1 other.ini"), 0);
    static const char *const conf[] = { "o1: error: made from another config", NULL };
    expect_refusal("merge -o keep small.ini p3/0 o1 p3/2", conf);

    copy_tree("p3/1", "v1");
    edit("v1/manifest.json", "\"version\":\t\"0.1.0\"", "\"version\":\t\"0.0.9\"");
    static const char *const ver[] = { "v1: error: made by mocaprender 0.0.9, not by this "
                                       "mocaprender 0.1.0", NULL };
    expect_refusal("merge -o keep small.ini p3/0 v1 p3/2", ver);

    copy_tree("p3/1", "t1");
    edit("t1/part.tsv", "\t2\t", "\t3\t");
    static const char *const tamper[] = { "t1: error: part.tsv is missing, or not the file its "
                                          "manifest.json lists", NULL };
    expect_refusal("merge -o keep small.ini p3/0 t1 p3/2", tamper);

    static const char *const notpart[] = { "single: error: its manifest.json does not list "
                                           "part.tsv", NULL };
    expect_refusal("merge -o keep small.ini p3/0 single p3/2", notpart);
    static const char *const nomani[] = { "p3: error: no readable manifest.json", NULL };
    expect_refusal("merge -o keep small.ini p3", nomani);

    /* an input changed after the shards ran: a copy of 07_04 whose first
     * frame's root moves by 1 */
    char w4copy[700], cfg2[700];
    snprintf(w4copy, sizeof w4copy, "%s/07_04.amc", tmp);
    char *amc = slurp(w4, NULL);
    assert_non_null(amc);
    write_file(w4copy, amc);
    free(amc);
    snprintf(cfg2, sizeof cfg2, "%s/moved.ini", tmp);
    make_config(cfg2, w4copy, "2 5");
    assert_int_equal(run("-q --shard 0/2 -o i0 moved.ini"), 0);
    assert_int_equal(run("-q --shard 1/2 -o i1 moved.ini"), 0);
    edit("07_04.amc", "\nroot ", "\nroot 1");
    static const char *const input[] = { "i0: error: made from another", "07_04.amc",
                                         "its SHA-256 differs", NULL };
    expect_refusal("merge -o keep moved.ini i0 i1", input);

    /* a refused merge into a new folder makes none */
    expect_refusal("merge -o m-none small.ini p3/0 p3/2", miss);
    char p[700];
    snprintf(p, sizeof p, "%s/m-none", tmp);
    assert_false(file_exists(p));
    assert_true(same_tree("keep", "keep.orig"));
}

static void test_bad_usage(void **state)
{
    (void)state;
    static const char *const range[] = { "option '--shard' needs K/N with 0 <= K < N", NULL };
    expect_refusal("--shard 3/3 small.ini", range);
    expect_refusal("--shard 1 small.ini", range);
    expect_refusal("--shard -1/2 small.ini", range);
    static const char *const noparts[] = { "merge needs the config and its part folders", NULL };
    expect_refusal("merge small.ini", noparts);
    static const char *const opts[] = { "merge takes only -o, -q and -v", NULL };
    expect_refusal("merge --shard 0/2 small.ini p3/0", opts);
    expect_refusal("merge -n small.ini p3/0", opts);
    /* nothing to cut: no method section */
    char p[700], text[2600];
    snprintf(p, sizeof p, "%s/render.ini", tmp);
    snprintf(text, sizeof text, "[data]\nskeleton = %s/07.asf\ntrain = %s/07_02.amc\n"
             "[video]\nwidth = 160\nheight = 120\n", data, data);
    write_file(p, text);
    static const char *const none[] = { "render.ini has no method section: no units", NULL };
    expect_refusal("--shard 0/2 render.ini", none);
}

/* A single run, whole and as shards: the held-out walk 07_01 with its
 * video (a panel shown twice among them), the AMC and BVH-less motion
 * files, the table, plots and report; and leave-one-out over three walks. */
static void test_single_runs(void **state)
{
    (void)state;
    char p[700], text[6000];
    snprintf(p, sizeof p, "%s/video.ini", tmp);
    snprintf(text, sizeof text,
             "[data]\nskeleton = %s/07.asf\ntrain = %s/07_02.amc %s/07_03.amc %s/07_04.amc\n"
             "test = %s/07_01.amc %s/07_05.amc\nfps = 30\n"
             "[pca]\ndims = 2 5\n[kpca]\ndims = 5\nsigma = median\n"
             "[isomap]\ndims = 5\nneighbors = 10\n"
             "[output]\ndir = v1\namc = true\nreproducible = true\n"
             "[video]\nmotion = 07_01\nwidth = 320\nheight = 240\n"
             "panels = original pca:2 kpca:5 pca:2 isomap:5\nstills = 3\n",
             data, data, data, data, data, data);
    write_file(p, text);
    assert_int_equal(run("-q video.ini"), 0);
    shard_of("video.ini", "0/4", "vp/0");
    shard_of("video.ini", "1/4", "vp/1");
    shard_of("video.ini", "2/4", "vp/2");
    shard_of("video.ini", "3/4", "vp/3");
    char v[800];
    snprintf(v, sizeof v, "%s/vp/0/comparison.mp4", tmp);
    assert_false(file_exists(v)); /* the merge renders the video */
    assert_int_equal(run("merge -q -o v2 video.ini vp/3 vp/1 vp/0 vp/2"), 0);
    snprintf(v, sizeof v, "%s/v2/comparison.mp4", tmp);
    assert_true(file_exists(v));
    assert_true(same_tree("v1", "v2"));

    snprintf(p, sizeof p, "%s/loo.ini", tmp);
    snprintf(text, sizeof text,
             "[data]\nskeleton = %s/07.asf\ntrain = %s/07_02.amc %s/07_03.amc %s/07_04.amc\n"
             "fps = 30\nleave_one_out = true\n"
             "[pca]\ndims = 2 5\n[isomap]\ndims = 5\nneighbors = 10\n"
             "[output]\ndir = l1\namc = false\npositions = true\nreproducible = true\n"
             "[video]\nenabled = false\n",
             data, data, data, data);
    write_file(p, text);
    assert_int_equal(run("-q loo.ini"), 0);
    assert_int_equal(run("-q --shard 0/2 -o lp/0 loo.ini"), 0);
    assert_int_equal(run("-q --shard 1/2 -o lp/1 loo.ini"), 0);
    assert_int_equal(run("merge -q -o l2 loo.ini lp/1 lp/0"), 0);
    assert_true(same_tree("l1", "l2"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_list_units),
        cmocka_unit_test(test_merge_same_bytes),
        cmocka_unit_test(test_refusals),
        cmocka_unit_test(test_bad_usage),
        cmocka_unit_test(test_single_runs),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
