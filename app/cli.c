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

/* --NAME VALUE or --NAME=VALUE for the options with a value: 1 when a is
 * one (its value taken, *i advanced past it), 0 when not, or the error. */
static int long_value(int argc, char **argv, int *i, const char *name, cli_opts *o,
                      mr_err *err)
{
    static const char *const names[] = { "output", "baseline", "tolerance" };
    static const char *const need[] = { "a folder", "a folder", "ABS,REL" };
    for (int k = 0; k < 3; k++) {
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
        else if (parse_tolerance(o, v, err) < 0)
            return err ? err->code : MR_EUSAGE;
        return 1;
    }
    return 0;
}

static int add_config(cli_opts *o, const char *path, mr_err *err)
{
    if (o->config)
        return mr_err_set(err, MR_EUSAGE, PROG, 0,
                          "more than one config file ('%s' and '%s')" HINT, o->config, path);
    o->config = path;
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
            !strcmp(a, "--tolerance"))
            i++; /* its value is not an option */
    }

    int only_files = 0;
    for (int i = 1; i < argc && argv[i]; i++) {
        const char *a = argv[i];
        if (only_files || a[0] != '-' || !a[1]) {
            if (add_config(o, a, err))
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
    if (!o->config)
        return usage_err(err, "no config file given (usage: " PROG " [options] config.ini)",
                         NULL);
    o->action = CLI_RUN;
    return 0;
}

void cli_usage(FILE *f)
{
    fputs("usage: " PROG " [options] config.ini\n"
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
          "  -v, --verbose       print more detail\n"
          "      --baseline DIR  compare the results with an earlier run's output\n"
          "                      folder (its errors.csv); exit 3 when a metric worsened\n"
          "      --tolerance ABS,REL\n"
          "                      how much worse counts as a regression (overrides\n"
          "                      [output] tolerance_abs and tolerance_rel)\n"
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
