/* Tests for app/cli: every option, bundling, and the bad-usage messages. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/cli.h"

#define ARGV(...) ((char *[]){ "mocaprender", __VA_ARGS__, NULL })
#define ARGC(...) ((int)(sizeof((char *[]){ "mocaprender", __VA_ARGS__ }) / sizeof(char *)))
#define PARSE(o, err, ...) cli_parse(ARGC(__VA_ARGS__), ARGV(__VA_ARGS__), (o), (err))

static void test_run(void **state)
{
    (void)state;
    cli_opts o;
    mr_err err = {0};
    assert_int_equal(PARSE(&o, &err, "configs/walk_study.ini"), 0);
    assert_int_equal(o.action, CLI_RUN);
    assert_string_equal(o.config, "configs/walk_study.ini");
    assert_null(o.out_dir);
    assert_int_equal(o.dry_run, 0);
    assert_int_equal(o.verbosity, 0);

    assert_int_equal(PARSE(&o, &err, "-n", "-o", "out/x", "-q", "a.ini"), 0);
    assert_int_equal(o.dry_run, 1);
    assert_string_equal(o.out_dir, "out/x");
    assert_int_equal(o.verbosity, -1);
    assert_string_equal(o.config, "a.ini");

    assert_int_equal(PARSE(&o, &err, "a.ini", "--dry-run", "--output", "d", "--verbose"), 0);
    assert_int_equal(o.dry_run, 1);
    assert_string_equal(o.out_dir, "d");
    assert_int_equal(o.verbosity, 1);

    assert_int_equal(PARSE(&o, &err, "--output=res", "--quiet", "a.ini"), 0);
    assert_string_equal(o.out_dir, "res");
    assert_int_equal(o.verbosity, -1);

    /* bundles, -oDIR, last of -q/-v wins, "--" ends the options */
    assert_int_equal(PARSE(&o, &err, "-nv", "-ores", "a.ini"), 0);
    assert_int_equal(o.dry_run, 1);
    assert_int_equal(o.verbosity, 1);
    assert_string_equal(o.out_dir, "res");
    assert_int_equal(PARSE(&o, &err, "-qvo", "dir", "a.ini"), 0);
    assert_int_equal(o.verbosity, 1);
    assert_string_equal(o.out_dir, "dir");
    assert_int_equal(PARSE(&o, &err, "-v", "-q", "--", "-odd.ini"), 0);
    assert_int_equal(o.verbosity, -1);
    assert_string_equal(o.config, "-odd.ini");
    assert_null(o.out_dir);
}

static void test_help_version(void **state)
{
    (void)state;
    cli_opts o;
    mr_err err = {0};
    assert_int_equal(PARSE(&o, &err, "-h"), 0);
    assert_int_equal(o.action, CLI_HELP);
    assert_int_equal(PARSE(&o, &err, "--help"), 0);
    assert_int_equal(o.action, CLI_HELP);
    /* help wins over other mistakes on the line */
    assert_int_equal(PARSE(&o, &err, "--bogus", "a.ini", "b.ini", "--help"), 0);
    assert_int_equal(o.action, CLI_HELP);
    assert_int_equal(PARSE(&o, &err, "--version"), 0);
    assert_int_equal(o.action, CLI_VERSION);
    assert_null(o.config);
    assert_int_equal(PARSE(&o, &err, "--config-reference"), 0);
    assert_int_equal(o.action, CLI_CONFIG_REFERENCE);
    assert_null(o.config);
    /* like --help, it wins over other mistakes; the first of them wins */
    assert_int_equal(PARSE(&o, &err, "--bogus", "--config-reference", "a.ini", "b.ini"), 0);
    assert_int_equal(o.action, CLI_CONFIG_REFERENCE);
    assert_int_equal(PARSE(&o, &err, "--config-reference", "--help"), 0);
    assert_int_equal(o.action, CLI_CONFIG_REFERENCE);
    assert_int_equal(PARSE(&o, &err, "-o", "--config-reference", "a.ini"), 0);
    assert_int_equal(o.action, CLI_RUN);
    /* "-o -h": -h is the folder's name, not help */
    assert_int_equal(PARSE(&o, &err, "-o", "-h", "a.ini"), 0);
    assert_int_equal(o.action, CLI_RUN);
    assert_string_equal(o.out_dir, "-h");

    /* the usage text names every option; the version line is exact */
    char buf[4096];
    FILE *f = fmemopen(buf, sizeof buf, "w");
    assert_non_null(f);
    cli_usage(f);
    fclose(f);
    const char *opts[] = { "-h, --help", "--version", "--config-reference", "-n, --dry-run",
                           "-o, --output DIR", "-q, --quiet", "-v, --verbose", "config.ini",
                           NULL };
    for (int i = 0; opts[i]; i++)
        if (!strstr(buf, opts[i]))
            fail_msg("usage lacks '%s'", opts[i]);
    f = fmemopen(buf, sizeof buf, "w");
    cli_version(f);
    fclose(f);
    assert_int_equal(strncmp(buf, "mocaprender 0.1.0\n", 18), 0);
    assert_non_null(strstr(buf, "cJSON"));
}

static void test_bad_usage(void **state)
{
    (void)state;
    const struct {
        int argc;
        char **argv;
        const char *msg;
    } cases[] = {
        { ARGC("--frobnicate", "a.ini"), ARGV("--frobnicate", "a.ini"),
          "mocaprender: error: unknown option '--frobnicate'\ntry 'mocaprender --help'" },
        { ARGC("-x", "a.ini"), ARGV("-x", "a.ini"),
          "mocaprender: error: unknown option '-x'\ntry 'mocaprender --help'" },
        { ARGC("-nz", "a.ini"), ARGV("-nz", "a.ini"),
          "mocaprender: error: unknown option '-z'\ntry 'mocaprender --help'" },
        { ARGC("-n"), ARGV("-n"),
          "mocaprender: error: no config file given (usage: mocaprender [options] config.ini)"
          "\ntry 'mocaprender --help'" },
        { ARGC("a.ini", "b.ini"), ARGV("a.ini", "b.ini"),
          "mocaprender: error: more than one config file ('a.ini' and 'b.ini')\n"
          "try 'mocaprender --help'" },
        { ARGC("a.ini", "-o"), ARGV("a.ini", "-o"),
          "mocaprender: error: option '-o' needs a folder\ntry 'mocaprender --help'" },
        { ARGC("a.ini", "--output"), ARGV("a.ini", "--output"),
          "mocaprender: error: option '--output' needs a folder\ntry 'mocaprender --help'" },
        { ARGC("a.ini", "--output="), ARGV("a.ini", "--output="),
          "mocaprender: error: option '--output' needs a folder\ntry 'mocaprender --help'" },
        { ARGC("--dry"), ARGV("--dry"),
          "mocaprender: error: unknown option '--dry'\ntry 'mocaprender --help'" },
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        cli_opts o;
        mr_err err = {0};
        int rc = cli_parse(cases[i].argc, cases[i].argv, &o, &err);
        if (rc != MR_EUSAGE || strcmp(err.msg, cases[i].msg))
            fail_msg("case %zu: got %s '%s', want '%s'", i, mr_err_name(rc), err.msg,
                     cases[i].msg);
        assert_int_equal(err.code, MR_EUSAGE);
        assert_int_equal(mr_err_exit_status(rc), 2);
    }
    /* no arguments at all */
    cli_opts o;
    mr_err err = {0};
    char *argv0[] = { "mocaprender", NULL };
    assert_int_equal(cli_parse(1, argv0, &o, &err), MR_EUSAGE);
    assert_non_null(strstr(err.msg, "no config file given"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_run),
        cmocka_unit_test(test_help_version),
        cmocka_unit_test(test_bad_usage),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
