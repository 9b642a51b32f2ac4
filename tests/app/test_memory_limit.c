/* The memory limit of the exact methods: an exact kernel PCA or Isomap whose
 * N x N matrices would pass `[<method>] memory_limit` stops before any
 * fit, exit 2, at the method's section line, saying how much it would need
 * for how many poses and what to set; the dry run says the same and neither
 * writes anything. Under the limit, or with landmarks, the same data run.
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

static void test_exact_kpca_refuses(void **state)
{
    (void)state;
    char cfgp[700], outd[700], want[1000];
    write_cfg("kpca", "[kpca]\ndims = 5\nmemory_limit = 0.001\n\n", cfgp, outd);
    snprintf(want, sizeof want, "%s:6: error: [kpca] exact kernel PCA needs 1 MB for 329 "
             "poses (memory_limit = 0.001 GB): set landmarks = 164 (or memory_limit)", cfgp);
    refuses(cfgp, outd, want);
}

static void test_exact_isomap_refuses(void **state)
{
    (void)state;
    char cfgp[700], outd[700], want[1000];
    write_cfg("iso", "[isomap]\ndims = 5\nmemory_limit = 0.0015\n\n", cfgp, outd);
    snprintf(want, sizeof want, "%s:6: error: [isomap] exact Isomap needs 2 MB for 329 poses "
             "(memory_limit = 0.0015 GB)", cfgp);
    refuses(cfgp, outd, want);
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

int main(void)
{
    if (!getcwd(root, sizeof root) || !scratch_dir("memory_limit", tmp, sizeof tmp) ||
        !env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin))
        return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_exact_kpca_refuses),
        cmocka_unit_test(test_exact_isomap_refuses),
        cmocka_unit_test(test_given_sigma_fits),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
