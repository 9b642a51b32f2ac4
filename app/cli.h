/* cli: the command line of the mocaprender program.
 *
 *     cli_opts o;
 *     mr_err err = {0};
 *     if (cli_parse(argc, argv, &o, &err) < 0) {
 *         fprintf(stderr, "%s\n", err.msg);   // mocaprender: error: ...\ntry 'mocaprender --help'
 *         return mr_err_exit_status(err.code); // 2
 *     }
 *     if (o.action == CLI_HELP) cli_usage(stdout);
 *
 * Usage: mocaprender [options] config.ini
 *        mocaprender merge [-o DIR] [-q|-v] config.ini PART...
 *   -h, --help          usage, then exit 0
 *       --version       version and the libraries' versions (app/versions.h), exit 0
 *       --config-reference  every config key as Markdown (README's reference), exit 0
 *   -n, --dry-run       load and validate everything, print the plan, write nothing
 *   -o, --output DIR    output folder (overrides [output] dir); also -oDIR, --output=DIR
 *   -q, --quiet         only errors
 *   -v, --verbose       more detail
 *       --baseline DIR  compare with an earlier run's DIR/errors.csv (app/regress.h)
 *       --tolerance ABS,REL  the regression tolerance (also --baseline=DIR, --tolerance=A,R)
 *       --shard K/N     run units K, K+N, ... into a part folder (app/units.h, app/part.h)
 *       --list-units    the config's units of work on stdout, exit 0
 * Short flags bundle (-nq); "--" ends the options. -q and -v: the last wins.
 *
 * cli_parse never prints and never exits, so it can be unit-tested; the
 * strings in cli_opts point into argv. Bad usage is MR_EUSAGE (exit status
 * 2) with a message that starts "mocaprender: error: " and ends with the
 * hint line "try 'mocaprender --help'".
 */
#ifndef MR_CLI_H
#define MR_CLI_H

#include <stdio.h>

#include "core/err.h"

#define MR_VERSION "0.1.0"

typedef enum cli_action {
    CLI_RUN = 0, CLI_HELP, CLI_VERSION, CLI_CONFIG_REFERENCE,
    CLI_LIST_UNITS, /* --list-units: the config's units of work, one a line */
    CLI_MERGE       /* `mocaprender merge [options] config.ini PART...` */
} cli_action;

typedef struct cli_opts {
    cli_action action;   /* CLI_RUN unless -h, --version or --config-reference was given */
    const char *config;  /* the config path (in argv); NULL unless CLI_RUN */
    const char *out_dir; /* -o DIR, or NULL */
    int dry_run;         /* -n */
    int verbosity;       /* -1 quiet, 0 normal, 1 verbose */
    const char *baseline; /* --baseline DIR, or NULL */
    int tolerance;       /* 1: --tolerance given: tol_abs, tol_rel hold it */
    double tol_abs;      /* cm or degrees, >= 0 */
    double tol_rel;      /* a fraction of the baseline's value, >= 0 */
    int shard_k, shard_n; /* --shard K/N (0 <= K < N); shard_n 0 without */
    const char *const *parts; /* CLI_MERGE: the part folders (in argv) */
    int nparts;
} cli_opts;

/* Parses argv[1..argc-1] into *o (zeroed first). Returns 0, or MR_EUSAGE
 * with *err filled: unknown option, -o without a value, no config file,
 * more than one config file. -h / --help, --version and --config-reference
 * succeed whatever else is on the line (the first of them wins). */
int cli_parse(int argc, char **argv, cli_opts *o, mr_err *err);

/* Writes the usage text (every option) to f. */
void cli_usage(FILE *f);

/* Writes "mocaprender 0.1.0" and the library versions (app/versions.h) to f. */
void cli_version(FILE *f);

#endif
