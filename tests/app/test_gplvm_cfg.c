/* [gplvm] method sections: configs/gplvm.ini loads, the keys' defaults and
 * ranges (`file:line: error:` for bad values), the study's refusal, the
 * plan's note, and a short run of the binary: every GP-LVM dim is a fit of
 * its own (one "fitted" line per dim in the -v log, each at its own r) and
 * gets its row in errors.csv.
 *
 * The binary is $MR_TEST_BIN; scratch files go under $MR_TEST_TMP/gplvm_cfg.
 * Runs from the repository root. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "app/cfg.h"
#include "tests/common/testutil.h"

#define DATA \
    "[data]\n" \
    "skeleton = subjects/07/07.asf\n" \
    "train = subjects/07/07_02.amc\n" \
    "test = subjects/07/07_01.amc\n"

static int parse(const char *text, cfg *c, mr_err *err)
{
    return cfg_parse(text, strlen(text), "t.ini", "cfgdir", c, err);
}

static void test_example(void **state)
{
    (void)state;
    cfg c;
    mr_err err = {0};
    if (cfg_load("configs/gplvm.ini", &c, &err))
        fail_msg("%s", err.msg);
    assert_int_equal(c.nmethods, 2);
    const cfg_method *g = &c.methods[1];
    assert_string_equal(g->id, "gplvm");
    assert_int_equal(g->type, CFG_GPLVM);
    assert_int_equal(g->ndims, 4);
    int dims[] = { 2, 3, 5, 10 };
    for (int i = 0; i < 4; i++)
        assert_int_equal(g->dims[i], dims[i]);
    assert_int_equal(g->inducing, 100);
    assert_int_equal(g->iterations, 100);
    int gp = 0;
    for (int p = 0; p < c.video.npanels; p++)
        gp += c.video.panels[p].method == 1;
    assert_int_equal(gp, 2);
    assert_int_equal(c.ntrain, 10);
    assert_true(c.fps == 30);
    cfg_free(&c);
}

static void test_defaults_and_suffix(void **state)
{
    (void)state;
    cfg c;
    mr_err err = {0};
    if (parse(DATA "[gplvm]\ndims = 2\n[gplvm.exact]\ndims = 3 2\ninducing = 0\niterations = 7\n",
              &c, &err))
        fail_msg("%s", err.msg);
    assert_int_equal(c.nmethods, 2);
    assert_int_equal(c.methods[0].inducing, 100);
    assert_int_equal(c.methods[0].iterations, 100);
    assert_string_equal(c.methods[1].id, "gplvm.exact");
    assert_int_equal(c.methods[1].type, CFG_GPLVM);
    assert_int_equal(c.methods[1].inducing, 0);
    assert_int_equal(c.methods[1].iterations, 7);
    assert_int_equal(c.methods[1].dims[0], 2);
    assert_string_equal(cfg_method_type_name(CFG_GPLVM), "gplvm");
    cfg_free(&c);
}

typedef struct bad {
    const char *text;
    int code, line;
    const char *msg;
} bad;

static void test_bad_values(void **state)
{
    (void)state;
    static const bad cases[] = {
        { DATA "[gplvm]\ndims = 2\ninducing = -1\n", MR_ERANGE, 7,
          "t.ini:7: error: [gplvm] inducing = -1 is out of range" },
        { DATA "[gplvm]\ndims = 2\niterations = 0\n", MR_ERANGE, 7,
          "t.ini:7: error: [gplvm] iterations = 0 is out of range" },
        { DATA "[gplvm]\ndims = 2\ninducing = many\n", MR_ECONFIG, 7,
          "t.ini:7: error: [gplvm] inducing: 'many' is not a whole number" },
        { DATA "[gplvm.x]\ndims = 2\nsigma = 3\n", MR_ECONFIG, 7,
          "t.ini:7: error: unknown key 'sigma' in [gplvm.x]" },
        { DATA "[pca]\ndims = 2\ninducing = 10\n", MR_ECONFIG, 7,
          "t.ini:7: error: unknown key 'inducing' in [pca]" },
        { DATA "[gplvm]\ninducing = 10\n", MR_ECONFIG, 5, "t.ini:5: error: [gplvm]" },
        { DATA "[gplvm]\ndims = 2\niterations = auto\n", MR_ECONFIG, 5,
          "t.ini:5: error: [gplvm]: 'auto' values are chosen by the study's inner" },
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        cfg c;
        mr_err err = {0};
        int rc = parse(cases[i].text, &c, &err);
        if (rc != cases[i].code || err.line != cases[i].line || !strstr(err.msg, cases[i].msg))
            fail_msg("case %zu: code %d line %d '%s', expected %d at %d containing '%s'", i, rc,
                     err.line, err.msg, cases[i].code, cases[i].line, cases[i].msg);
        cfg_free(&c);
    }
}

static char tmp[400], bin[512], root[512];

static int setup(void **state)
{
    (void)state;
    assert_non_null(scratch_dir("gplvm_cfg", tmp, sizeof tmp));
    assert_non_null(env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin));
    assert_non_null(getcwd(root, sizeof root));
    return 0;
}

/* Runs the binary with opts on the config text (written to <tmp>/c.ini);
 * returns its exit status, its stderr in *errtext (caller frees). */
static int run(const char *opts, const char *text, char **errtext)
{
    char cfgp[600], outp[600], errp[600], args[1400];
    snprintf(cfgp, sizeof cfgp, "%s/c.ini", tmp);
    snprintf(outp, sizeof outp, "%s/stdout", tmp);
    snprintf(errp, sizeof errp, "%s/stderr", tmp);
    write_file(cfgp, text);
    snprintf(args, sizeof args, "%s %s", opts, cfgp);
    int st = spawn_wait(&(spawn_desc){ .prog = bin, .argline = args, .out = outp, .err = errp },
                        600);
    *errtext = slurp(errp, NULL);
    assert_non_null(*errtext);
    return st;
}

/* Two training walks at 30 fps, 07_01 held out, a GP-LVM at r = 2 and 3. */
static void run_config(char *buf, size_t cap, int iterations)
{
    snprintf(buf, cap,
             "[data]\nskeleton = %s/data/cmu/subjects/07/07.asf\n"
             "train = %s/data/cmu/subjects/07/07_02.amc %s/data/cmu/subjects/07/07_03.amc\n"
             "test = %s/data/cmu/subjects/07/07_01.amc\nfps = 30\n"
             "[gplvm]\ndims = 2 3\ninducing = 30\niterations = %d\n"
             "[output]\ndir = %s/out\namc = false\ntable = true\nplot = false\n"
             "[video]\nenabled = false\n",
             root, root, root, root, iterations, tmp);
}

static void test_plan(void **state)
{
    (void)state;
    char text[4000], *err;
    run_config(text, sizeof text, 20);
    assert_int_equal(run("-n", text, &err), 0);
    if (!strstr(err, "method gplvm        gplvm  dims 2 3, 30 inducing inputs (variational "
                     "DTC), one fit per dim"))
        fail_msg("plan: %s", err);
    free(err);
}

static void test_run_fits_per_dim(void **state)
{
    (void)state;
    char text[4000], *err, path[700];
    run_config(text, sizeof text, 15);
    int st = run("-v", text, &err);
    if (st != 0)
        fail_msg("exit %d: %s", st, err);
    const char *a = strstr(err, "  gplvm: r = 2 fitted in "), *b = strstr(err, "  gplvm: r = 3 fitted in ");
    if (!a || !b || a > b)
        fail_msg("no fit per dim in the log: %s", err);
    assert_non_null(strstr(a, "30 inducing inputs, "));
    assert_null(strstr(b + 1, "  gplvm: r = ")); /* no third fit */
    free(err);
    snprintf(path, sizeof path, "%s/out/errors.csv", tmp);
    char *csv = slurp(path, NULL);
    assert_non_null(csv);
    assert_non_null(strstr(csv, "\ngplvm,gplvm,gp_mean,2,0,07_01,"));
    assert_non_null(strstr(csv, "\ngplvm,gplvm,gp_mean,3,0,07_01,"));
    free(csv);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_example),
        cmocka_unit_test(test_defaults_and_suffix),
        cmocka_unit_test(test_bad_values),
        cmocka_unit_test_setup(test_plan, setup),
        cmocka_unit_test_setup(test_run_fits_per_dim, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
