/* What a dry run checks without fitting anything: every check a real run
 * makes after loading and before (or instead of) a fit, per fold as the
 * analysis builds them: dims against a fold's features and poses,
 * neighbourhoods against a fold's poses, training poses that are all one
 * pose, and the video's panel grid against its frame. Each case: the dry
 * run exits 2 with the same message as the real run, which names the
 * config line, and neither writes anything.
 *
 * The binary is $MR_TEST_BIN (the Makefile sets it); scratch files go under
 * $MR_TEST_TMP/dryrun. Runs from the repository root. */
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
static char root[512];

/* 07_02.amc's header and its frames first..first+n-1 (1-based), renumbered
 * from 1, into <tmp>/name.amc (path into out, 600 bytes); with still, frame
 * `first` repeated n times. */
static void write_excerpt(const char *name, int first, int n, int still, char *out)
{
    char src[700], key[32];
    snprintf(src, sizeof src, "%s/data/cmu/subjects/07/07_02.amc", root);
    snprintf(out, 600, "%s/%s.amc", tmp, name);
    char *amc = slurp(src, NULL);
    assert_non_null(amc);
    char *hdr_end = strstr(amc, "\n1\n");
    assert_non_null(hdr_end);
    FILE *f = fopen(out, "w");
    assert_non_null(f);
    fprintf(f, "%.*s\n", (int)(hdr_end - amc), amc);
    for (int i = 0; i < n; i++) {
        snprintf(key, sizeof key, "\n%d\n", still ? first : first + i);
        const char *b = strstr(amc, key);
        assert_non_null(b);
        b += strlen(key);
        snprintf(key, sizeof key, "\n%d\n", (still ? first : first + i) + 1);
        const char *e = strstr(b, key);
        assert_non_null(e);
        fprintf(f, "%d\n%.*s\n", i + 1, (int)(e - b), b);
    }
    assert_int_equal(fclose(f), 0);
    free(amc);
}

/* <tmp>/name.ini: [data] lines (with "@" for the data folder's subject 07
 * path prefix written out by the caller), then the rest; output folder
 * <tmp>/name_out (its path into outd, 700 bytes). Path into cfgp (700). */
static void write_cfg(const char *name, const char *data, const char *rest, char *cfgp,
                      char *outd)
{
    char text[8192];
    snprintf(cfgp, 700, "%s/%s.ini", tmp, name);
    snprintf(outd, 700, "%s/%s_out", tmp, name);
    snprintf(text, sizeof text,
             "[data]\nskeleton = %s/data/cmu/subjects/07/07.asf\n%s"
             "%s"
             "[output]\ndir = %s\n",
             root, data, rest, outd);
    write_file(cfgp, text);
}

/* stderr of `bin opts cfgp` (stdout must stay empty); the exit status into
 * *st. Caller frees. */
static char *run_err(const char *opts, const char *cfgp, int *st)
{
    char outp[600], errp[600], args[1600];
    snprintf(outp, sizeof outp, "%s/stdout", tmp);
    snprintf(errp, sizeof errp, "%s/stderr", tmp);
    snprintf(args, sizeof args, "%s%s%s", opts, *opts ? " " : "", cfgp);
    *st = spawn_wait(&(spawn_desc){ .prog = bin, .argline = args, .out = outp, .err = errp }, 300);
    char *out = slurp(outp, NULL), *err = slurp(errp, NULL);
    assert_non_null(out);
    assert_non_null(err);
    assert_string_equal(out, "");
    free(out);
    return err;
}

/* The dry run and the real run (both -q) exit 2 with the same stderr,
 * which holds "<cfgp>:<line>: error: <want>"; neither leaves outd. */
static void expect_same_error(const char *cfgp, const char *outd, int line, const char *want)
{
    int st_dry, st_real;
    char *dry = run_err("-q -n", cfgp, &st_dry);
    char *real = run_err("-q", cfgp, &st_real);
    char full[1200];
    snprintf(full, sizeof full, "%s:%d: error: %s", cfgp, line, want);
    if (st_dry != 2 || !strstr(dry, full))
        fail_msg("dry run: status %d, want 2 and '%s', stderr:\n%s", st_dry, full, dry);
    if (st_real != 2 || strcmp(dry, real))
        fail_msg("real run: status %d, stderr:\n%s\nthe dry run's:\n%s", st_real, real, dry);
    assert_false(file_exists(outd));
    free(dry);
    free(real);
}

/* Three motions of 10, 10 and 20 poses at 30 fps, leave_one_out: a fold
 * holding out the long one trains on 20 poses only (the whole set has 40).
 * Their [data] lines into data (2000 bytes). */
static void loo_data(char *data)
{
    char a[600], b[600], c[600];
    write_excerpt("short_a", 1, 40, 0, a);
    write_excerpt("short_b", 41, 40, 0, b);
    write_excerpt("long_c", 81, 80, 0, c);
    snprintf(data, 2000, "train = %s %s\ntrain = %s\nleave_one_out = true\nfps = 30\n", a, b, c);
}

/* dims against the poses of the third fold (20 training poses). */
static void test_fold_dims_vs_poses(void **state)
{
    (void)state;
    char data[2000], cfgp[700], outd[700];
    loo_data(data);
    write_cfg("dims", data, "[pca]\ndims = 2 25\n[video]\nenabled = false\n", cfgp, outd);
    expect_same_error(cfgp, outd, 7,
                      "[pca] dims: 25 needs more than 20 training poses (at most 19 dims)");
}

/* Isomap's neighbours against the third fold's poses. */
static void test_fold_neighbours(void **state)
{
    (void)state;
    char data[2000], cfgp[700], outd[700];
    loo_data(data);
    write_cfg("neigh", data, "[pca]\ndims = 2\n[isomap]\ndims = 2\nneighbors = 22\n"
              "[video]\nenabled = false\n", cfgp, outd);
    expect_same_error(cfgp, outd, 9,
                      "[isomap] neighbors: 22, but there are only 20 training poses (k must be "
                      "smaller than N)");
}

/* Kernel PCA's pre-image neighbours against the third fold's poses. */
static void test_fold_preimage_k(void **state)
{
    (void)state;
    char data[2000], cfgp[700], outd[700];
    loo_data(data);
    write_cfg("prek", data, "[kpca]\ndims = 2\npreimage_k = 25\n[video]\nenabled = false\n",
              cfgp, outd);
    expect_same_error(cfgp, outd, 7,
                      "[kpca] preimage_k: 25, but there are only 20 training poses (k must be "
                      "smaller than N)");
}

/* Training poses that are all one pose (one frame repeated). */
static void test_identical_poses(void **state)
{
    (void)state;
    char still[600], data[2000], cfgp[700], outd[700];
    write_excerpt("still", 1, 60, 1, still);
    snprintf(data, sizeof data, "train = %s\nfps = 30\n", still);
    write_cfg("still", data, "[pca]\ndims = 2\n[video]\nenabled = false\n", cfgp, outd);
    expect_same_error(cfgp, outd, 3,
                      "[data] train: the 15 training poses are all identical (every frame is "
                      "the same pose)");
}

/* Nine panels forced into one column of a 64x64 frame: found before the
 * analysis, at the [video] rows line. */
static void test_video_grid(void **state)
{
    (void)state;
    char data[2000], cfgp[700], outd[700];
    snprintf(data, sizeof data, "train = %s/data/cmu/subjects/07/07_02.amc\n"
             "test = %s/data/cmu/subjects/07/07_01.amc\nfps = 30\n", root, root);
    write_cfg("grid", data, "[pca]\ndims = 1 2 3 4 5 6 7 8\n[video]\nwidth = 64\nheight = 64\n"
              "rows = 9\npanels = original pca:1 pca:2 pca:3 pca:4 pca:5 pca:6 pca:7 pca:8\n",
              cfgp, outd);
    expect_same_error(cfgp, outd, 11, "[video] frame 64x64 is too small for a 9 x 1 grid");
}

int main(void)
{
    if (!getcwd(root, sizeof root) || !scratch_dir("dryrun", tmp, sizeof tmp) ||
        !env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin))
        return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fold_dims_vs_poses),
        cmocka_unit_test(test_fold_neighbours),
        cmocka_unit_test(test_fold_preimage_k),
        cmocka_unit_test(test_identical_poses),
        cmocka_unit_test(test_video_grid),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
