/* The memory limit of the exact methods: an exact kernel PCA or Isomap whose
 * N x N matrices would pass `[<method>] memory_limit` stops before any
 * fit, exit 2, at the method's section line, saying how much it would need
 * for how many poses and what to set; the dry run says the same and neither
 * writes anything. Under the limit, or with landmarks, the same data run,
 * and landmark kernel PCA reconstructs a held-out walk nearly as well as
 * the exact one.
 *
 * The data: the vendored 07_02 walk at 120 fps (N = 329 poses: kernel PCA
 * with a median sigma needs 1.5 N^2 doubles = 1.3 MB, Isomap 2 N^2 = 1.7 MB).
 * The binary is $MR_TEST_BIN; scratch files under $MR_TEST_TMP/memory_limit. */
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

/* <tmp>/name.ini: 07_02 at 120 fps, trained and reconstructed in-sample,
 * then `method` (its section header on line 6), no video; the output folder
 * <tmp>/name_out into outd (700 bytes). Path into cfgp (700). */
static void write_cfg(const char *name, const char *method, char *cfgp, char *outd)
{
    char text[4096];
    snprintf(cfgp, 700, "%s/%s.ini", tmp, name);
    snprintf(outd, 700, "%s/%s_out", tmp, name);
    snprintf(text, sizeof text,
             "[data]\n"
             "skeleton = %s/data/cmu/subjects/07/07.asf\n"
             "train = %s/data/cmu/subjects/07/07_02.amc\n"
             "fps = 120\n"
             "\n"
             "%s"
             "[output]\ndir = %s\namc = false\ntable = true\nplot = false\n",
             root, root, method, outd);
    write_file(cfgp, text);
}

/* The exit status of `bin opts cfgp`; its stderr into *errtext (caller frees). */
static int run(const char *opts, const char *cfgp, char **errtext)
{
    char outp[600], errp[600], args[1600];
    snprintf(outp, sizeof outp, "%s/stdout", tmp);
    snprintf(errp, sizeof errp, "%s/stderr", tmp);
    snprintf(args, sizeof args, "%s%s%s", opts, *opts ? " " : "", cfgp);
    int st = spawn_wait(&(spawn_desc){ .prog = bin, .argline = args, .out = outp, .err = errp },
                        300);
    *errtext = slurp(errp, NULL);
    assert_non_null(*errtext);
    return st;
}

/* The dry run and the real run of cfgp both exit 2 with `want` in their
 * message, and write nothing into outd. */
static void refuses(const char *cfgp, const char *outd, const char *want)
{
    const char *modes[] = { "-n", "" };
    for (int i = 0; i < 2; i++) {
        char *e = NULL;
        int st = run(modes[i], cfgp, &e);
        if (st != 2 || !strstr(e, want))
            fail_msg("mode '%s': exit %d, stderr:\n%s\nwanted: %s", modes[i], st, e, want);
        free(e);
        assert_false(file_exists(outd));
    }
}

/* The config of write_cfg with `method` is refused with the message
 * "<config>:6: error: " + want. */
static void refused_with(const char *name, const char *method, const char *want)
{
    char cfgp[700], outd[700], full[1000];
    write_cfg(name, method, cfgp, outd);
    snprintf(full, sizeof full, "%s:6: error: %s", cfgp, want);
    refuses(cfgp, outd, full);
}

static void test_exact_kpca_refuses(void **state)
{
    (void)state;
    refused_with("kpca", "[kpca]\ndims = 5\nmemory_limit = 0.001\n\n",
                 "[kpca] exact kernel PCA needs 1 MB for 329 poses (memory_limit = 0.001 GB): "
                 "set landmarks = 164 (or memory_limit)");
}

static void test_exact_isomap_refuses(void **state)
{
    (void)state;
    refused_with("iso", "[isomap]\ndims = 5\nmemory_limit = 0.0015\n\n",
                 "[isomap] exact Isomap needs 2 MB for 329 poses (memory_limit = 0.0015 GB): "
                 "set landmarks = 164 (or memory_limit)");
}

/* A given sigma needs no median: N^2 doubles (0.87 MB) pass 1 MB. */
static void test_given_sigma_fits(void **state)
{
    (void)state;
    char cfgp[700], outd[700];
    write_cfg("sigma", "[kpca]\ndims = 5\nsigma = 40\nmemory_limit = 0.001\n\n", cfgp, outd);
    char *e = NULL;
    int st = run("-n", cfgp, &e);
    if (st != 0)
        fail_msg("exit %d, stderr:\n%s", st, e);
    free(e);
}

/* <tmp>/name.ini: the ten walks 07_02 .. 07_11 at 30 fps (N = 953), 07_01
 * held out, `method`, the table only; path into cfgp (700), output folder
 * into outd (700). */
static void write_walks(const char *name, const char *method, char *cfgp, char *outd)
{
    char text[8192], train[4096] = "";
    for (int w = 2; w <= 11; w++) {
        size_t l = strlen(train);
        snprintf(train + l, sizeof train - l, "train = %s/data/cmu/subjects/07/07_%02d.amc\n",
                 root, w);
    }
    snprintf(cfgp, 700, "%s/%s.ini", tmp, name);
    snprintf(outd, 700, "%s/%s_out", tmp, name);
    snprintf(text, sizeof text,
             "[data]\nskeleton = %s/data/cmu/subjects/07/07.asf\n%s"
             "test = %s/data/cmu/subjects/07/07_01.amc\nfps = 30\n\n%s"
             "[output]\ndir = %s\namc = false\ntable = true\nplot = false\n"
             "[video]\nenabled = false\n",
             root, train, root, method, outd);
    write_file(cfgp, text);
}

/* pos_rms_cm of errors.csv's row for `method` (its type and pre-image: "kpca,kwok_tsang")
 * at dim in outd. */
static double pos_rms(const char *outd, const char *method, const char *type, int dim)
{
    char path[800], want[96];
    snprintf(path, sizeof path, "%s/errors.csv", outd);
    char *csv = slurp(path, NULL);
    assert_non_null(csv);
    snprintf(want, sizeof want, "\n%s,%s,%d,0,07_01,", method, type, dim);
    char *row = strstr(csv, want);
    if (!row)
        fail_msg("no row '%s' in %s:\n%s", want + 1, path, csv);
    double angle = 0.0, pos = 0.0;
    assert_int_equal(sscanf(row + strlen(want), "%lf,%lf", &angle, &pos), 2);
    free(csv);
    return pos;
}

/* Landmarks lift the limit: with memory_limit far below the exact fits'
 * 10.9 MB (kernel PCA) and 14.5 MB (Isomap), landmarks = 200 runs, says so
 * in the plan, and reconstructs the held-out walk within 3 % of the exact
 * fit's position RMS (measured: kernel PCA 4.129 against 4.118 cm at 10
 * dims, 3.323 against 3.342 at 20; Isomap 4.237 against 4.278 at 10). */
static void test_landmarks_pass_the_limit(void **state)
{
    (void)state;
    char cfgp[700], outd[700], cfge[700], oute[700];
    write_walks("walks_lm", "[kpca]\ndims = 10 20\nlandmarks = 200\nmemory_limit = 0.001\n\n"
                "[isomap]\ndims = 10\nlandmarks = 200\nmemory_limit = 0.001\n\n", cfgp, outd);
    write_walks("walks_ex", "[kpca]\ndims = 10 20\n\n[isomap]\ndims = 10\n\n", cfge, oute);
    char *e = NULL;
    int st = run("", cfgp, &e);
    if (st != 0 || !strstr(e, "kpca   dims 10 20, 200 landmarks\n") ||
        !strstr(e, "isomap dims 10, 200 landmarks\n"))
        fail_msg("exit %d, stderr:\n%s", st, e);
    free(e);
    st = run("", cfge, &e);
    if (st != 0)
        fail_msg("exit %d, stderr:\n%s", st, e);
    free(e);
    static const struct { const char *method, *type; int dim; } rows[] = {
        { "kpca", "kpca,kwok_tsang", 10 }, { "kpca", "kpca,kwok_tsang", 20 },
        { "isomap", "isomap,barycentric", 10 } };
    for (int i = 0; i < 3; i++) {
        double lm = pos_rms(outd, rows[i].method, rows[i].type, rows[i].dim);
        double ex = pos_rms(oute, rows[i].method, rows[i].type, rows[i].dim);
        print_message("%s dims %d: position RMS %.3f cm with 200 landmarks, %.3f exact\n",
                      rows[i].method, rows[i].dim, lm, ex);
        assert_true(ex > 1.0 && ex < 10.0);
        assert_true(lm < 1.03 * ex);
    }
}

/* landmarks = auto: exact at 953 poses, stated in the plan. */
static void test_auto_plan(void **state)
{
    (void)state;
    char cfgp[700], outd[700];
    write_walks("walks_auto", "[kpca]\ndims = 10\nlandmarks = auto\n\n", cfgp, outd);
    char *e = NULL;
    int st = run("-n", cfgp, &e);
    if (st != 0 || !strstr(e, "dims 10, exact (landmarks = auto: 953 training poses, at most "
                              "5000)\n"))
        fail_msg("exit %d, stderr:\n%s", st, e);
    free(e);
}

int main(void)
{
    if (!getcwd(root, sizeof root) || !scratch_dir("memory_limit", tmp, sizeof tmp) ||
        !env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin))
        return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_exact_kpca_refuses),
        cmocka_unit_test(test_exact_isomap_refuses),
        cmocka_unit_test(test_given_sigma_fits),
        cmocka_unit_test(test_landmarks_pass_the_limit),
        cmocka_unit_test(test_auto_plan),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
