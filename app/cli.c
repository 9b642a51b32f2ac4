/* cli: argument parsing for mocaprender. See cli.h. */
#include "app/cli.h"

#include <stdlib.h>
#include <string.h>

#include "app/versions.h"

#define PROG "mocaprender"
#define HINT "\ntry '" PROG " --help'"

static int usage_err(mr_err *err, const char *what, const char *arg)
{
    if (arg)
        return mr_err_set(err, MR_EUSAGE, PROG, 0, "%s '%s'" HINT, what, arg);
    return mr_err_set(err, MR_EUSAGE, PROG, 0, "%s" HINT, what);
}

/* --tolerance ABS,REL: two numbers >= 0 (cm or degrees, and a fraction). */
static int parse_tolerance(cli_opts *o, const char *v, mr_err *err)
{
    char *end;
    double a = strtod(v, &end), r = -1;
    if (end != v && *end == ',') {
        const char *q = end + 1;
        r = strtod(q, &end);
        if (end == q)
            r = -1;
    }
    if (!(a >= 0 && r >= 0 && a < 1e9 && r < 1e9) || *end)
        return usage_err(err, "option '--tolerance' needs ABS,REL (two numbers >= 0, e.g. "
                              "0.01,0.02), not", v);
    o->tol_abs = a;
    o->tol_rel = r;
    o->tolerance = 1;
    return 0;
}

/* --shard K/N: 0 <= K < N. */
static int parse_shard(cli_opts *o, const char *v, mr_err *err)
{
    char *end;
    long k = strtol(v, &end, 10), n = -1;
    if (end != v && *end == '/') {
        const char *q = end + 1;
        n = strtol(q, &end, 10);
        if (end == q)
            n = -1;
    }
    if (*end || n < 1 || k < 0 || k >= n || n > 1000000 || v[0] == '-' || v[0] == '+')
        return usage_err(err, "option '--shard' needs K/N with 0 <= K < N (e.g. 0/4, the "
                              "first of four shards), not", v);
    o->shard_k = (int)k;
    o->shard_n = (int)n;
    return 0;
}

/* --NAME VALUE or --NAME=VALUE for the options with a value: 1 when a is
 * one (its value taken, *i advanced past it), 0 when not, or the error. */
static int long_value(int argc, char **argv, int *i, const char *name, cli_opts *o,
                      mr_err *err)
{
    static const char *const names[] = { "output", "baseline", "tolerance", "shard" };
    static const char *const need[] = { "a folder", "a folder", "ABS,REL", "K/N" };
    for (int k = 0; k < 4; k++) {
        size_t n = strlen(names[k]);
        if (strncmp(name, names[k], n) || (name[n] && name[n] != '='))
            continue;
        const char *v = name[n] ? name + n + 1 : *i + 1 < argc ? argv[*i + 1] : NULL;
        if (!v || !*v) {
            char what[64];
            snprintf(what, sizeof what, "option '--%s' needs %s", names[k], need[k]);
            return usage_err(err, what, NULL);
        }
        if (!name[n])
            (*i)++;
        if (k == 0)
            o->out_dir = v;
        else if (k == 1)
            o->baseline = v;
        else if ((k == 2 ? parse_tolerance(o, v, err) : parse_shard(o, v, err)) < 0)
            return err ? err->code : MR_EUSAGE;
        return 1;
    }
    return 0;
}

static int add_config(cli_opts *o, char **argv, int i, mr_err *err)
{
    const char *path = argv[i];
    if (o->config && o->action == CLI_MERGE) { /* the parts follow the config */
        if (!o->nparts)
            o->parts = (const char *const *)argv + i;
        else if (o->parts + o->nparts != (const char *const *)argv + i)
            return mr_err_set(err, MR_EUSAGE, PROG, 0, "merge: give the part folders "
                              "together, after the config ('%s')" HINT, path);
        o->nparts++;
        return 0;
    }
    if (o->config)
        return mr_err_set(err, MR_EUSAGE, PROG, 0,
                          "more than one config file ('%s' and '%s')" HINT, o->config, path);
    o->config = path;
    return 0;
}

/* `merge`: a config, at least one part, and no option that runs anything. */
static int check_merge(const cli_opts *o, int list, mr_err *err)
{
    if (!o->config || !o->nparts)
        return usage_err(err, "merge needs the config and its part folders (usage: " PROG
                              " merge [-o DIR] config.ini PART...)", NULL);
    if (list || o->shard_n || o->dry_run || o->baseline || o->tolerance)
        return usage_err(err, "merge takes only -o, -q and -v (--shard, --list-units, "
                              "--dry-run, --baseline and --tolerance are for runs)", NULL);
    return 0;
}

int cli_parse(int argc, char **argv, cli_opts *o, mr_err *err)
{
    memset(o, 0, sizeof *o);
    /* help and version first: they win over any other mistake on the line */
    for (int i = 1; i < argc && argv[i]; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--"))
            break;
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            o->action = CLI_HELP;
            return 0;
        }
        if (!strcmp(a, "--version")) {
            o->action = CLI_VERSION;
            return 0;
        }
        if (!strcmp(a, "--config-reference")) {
            o->action = CLI_CONFIG_REFERENCE;
            return 0;
        }
        if (!strcmp(a, "-o") || !strcmp(a, "--output") || !strcmp(a, "--baseline") ||
            !strcmp(a, "--tolerance") || !strcmp(a, "--shard"))
            i++; /* its value is not an option */
    }

    int only_files = 0, first = 1, list = 0;
    if (argc > 1 && argv[1] && !strcmp(argv[1], "merge")) {
        o->action = CLI_MERGE;
        first = 2;
    }
    for (int i = first; i < argc && argv[i]; i++) {
        const char *a = argv[i];
        if (only_files || a[0] != '-' || !a[1]) {
            if (add_config(o, argv, i, err))
                return err ? err->code : MR_EUSAGE;
            continue;
        }
        if (!strcmp(a, "--")) {
            only_files = 1;
            continue;
        }
        if (a[1] == '-') {
            const char *name = a + 2;
            if (!strcmp(name, "dry-run"))
                o->dry_run = 1;
            else if (!strcmp(name, "quiet"))
                o->verbosity = -1;
            else if (!strcmp(name, "verbose"))
                o->verbosity = 1;
            else if (!strcmp(name, "list-units"))
                list = 1;
            else {
                int r = long_value(argc, argv, &i, name, o, err);
                if (r < 0)
                    return r;
                if (r == 0)
                    return usage_err(err, "unknown option", a);
            }
            continue;
        }
        /* a bundle of short options: -nq, -vo DIR, -oDIR */
        for (const char *c = a + 1; *c; c++) {
            if (*c == 'n')
                o->dry_run = 1;
            else if (*c == 'q')
                o->verbosity = -1;
            else if (*c == 'v')
                o->verbosity = 1;
            else if (*c == 'o') {
                if (c[1]) {
                    o->out_dir = c + 1;
                } else {
                    if (i + 1 >= argc || !argv[i + 1] || !*argv[i + 1])
                        return usage_err(err, "option '-o' needs a folder", NULL);
                    o->out_dir = argv[++i];
                }
                break;
            } else {
                char opt[3] = { '-', *c, 0 };
                return usage_err(err, "unknown option", opt);
            }
        }
    }
    if (o->action == CLI_MERGE)
        return check_merge(o, list, err);
    if (!o->config)
        return usage_err(err, "no config file given (usage: " PROG " [options] config.ini)",
                         NULL);
    if (list && (o->shard_n || o->dry_run))
        return usage_err(err, "--list-units takes no --shard or --dry-run", NULL);
    o->action = list ? CLI_LIST_UNITS : CLI_RUN;
    return 0;
}

void cli_usage(FILE *f)
{
    fputs("usage: " PROG " [options] config.ini\n"
          "       " PROG " merge [-o DIR] [-q|-v] config.ini PART...\n"
          "\n"
          "Learns a pose space from motion capture (CMU ASF/AMC or BVH), reconstructs\n"
          "motions through PCA, kernel PCA and Isomap, and writes the error tables, a\n"
          "plot, reconstructed AMC files and a side-by-side comparison video, as the\n"
          "config file says (every key: --config-reference, or the README).\n"
          "\n"
          "options:\n"
          "  -h, --help          show this help and exit\n"
          "      --version       show the version and exit\n"
          "      --config-reference\n"
          "                      print every config section and key (type, default,\n"
          "                      range, meaning) as Markdown and exit\n"
          "  -n, --dry-run       load and check everything, print what would be\n"
          "                      produced, write nothing\n"
          "  -o, --output DIR    write the outputs to DIR (overrides [output] dir)\n"
          "  -q, --quiet         nothing on stderr but errors (the results table\n"
          "                      still goes to stdout)\n"
          "  -v, --verbose       print more detail: the time of each stage (loading,\n"
          "                      matrices, fits, pre-images, FK and metrics, video)\n"
          "      --baseline DIR  compare the results with an earlier run's output\n"
          "                      folder (its errors.csv); exit 3 when a metric worsened\n"
          "      --tolerance ABS,REL\n"
          "                      how much worse counts as a regression (overrides\n"
          "                      [output] tolerance_abs and tolerance_rel)\n"
          "      --shard K/N     run only units K, K+N, K+2N, ... of the config's work\n"
          "                      (0 <= K < N) into a part folder (-o, default\n"
          "                      <[output] dir>.shards/K-of-N), for `merge`\n"
          "      --list-units    print the config's units of work and exit\n"
          "\n"
          "merge: checks the part folders of one config's shards (same config,\n"
          "inputs and version, every unit once) and writes the outputs a single run\n"
          "writes (-o, default [output] dir); exit 2 naming what is missing.\n"
          "\n"
          "The results table goes to stdout; the plan, progress, the verbose log\n"
          "and errors go to stderr.\n"
          "\n"
          "exit status: 0 success, 1 runtime failure, 2 bad usage, config or input,\n"
          "3 a metric worse than --baseline's beyond the tolerance (outputs written),\n"
          "129 / 130 / 143 stopped by SIGHUP / SIGINT / SIGTERM (nothing left behind)\n", f);
}

void cli_version(FILE *f)
{
    versions_print(f);
}
