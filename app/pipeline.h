/* pipeline: one run of the program, the only code above every wing
 * (model/, analysis/, render/).
 *
 * Takes a validated configuration (app/cfg.h), loads the motions and then
 * either runs the [study] (app/study.h) or the single run: builds the motion
 * matrices, fits every configured reducer, reconstructs the test motions,
 * measures the errors, and writes AMC files, the CSV/JSON table, the error
 * plot and the comparison video. All outputs are written into a staging
 * folder and moved into place only when the whole run has succeeded.
 *
 * Sharded runs: with o->shard_n the run does only its shard's units
 * (app/units.h) and writes a part folder (app/part.h) instead of the
 * outputs; with o->nparts it runs nothing and merges those parts
 * (app/merge.h) into the outputs a whole run writes, through the same code.
 *
 * Two streams: `out` takes the results table (the single run's or the
 * study's summary) and nothing else, once the analysis has succeeded; `log`
 * takes the plan (before the analysis starts), progress, the verbose log and
 * the closing summary. Errors are the caller's to print (from *err).
 *
 *     pipeline_opts o = { .out = stdout, .log = stderr, .progress = isatty(2) };
 *     if (pipeline_run(&cfg, &o, &err) < 0) { ... err.msg ... }
 */
#ifndef MR_PIPELINE_H
#define MR_PIPELINE_H

#include <signal.h>
#include <stdio.h>

#include "core/err.h"

struct cfg;

typedef struct pipeline_opts {
    const char *out_dir; /* overrides the config's output folder; NULL keeps it */
    int dry_run;         /* 1: load and validate everything, print the plan, write nothing */
    int verbosity;       /* -1 quiet (nothing on `log`), 0 normal, 1 verbose; `out` is
                            written whatever the verbosity */
    int progress;        /* 1: progress line on `log` (the caller checks isatty) */
    FILE *out;           /* where the results table goes (not in a dry run); NULL: nowhere */
    FILE *log;           /* where the plan, progress and summary go; NULL: nowhere */
    const volatile sig_atomic_t *cancel; /* non-NULL: once non-zero (a signal handler), the run
                                            stops with MR_EINTR between steps and mid-video,
                                            leaving no partial output */
    char *staging_path;  /* non-NULL: the staging folder's path is copied here before the
                            folder is made (staging_cap bytes, its first byte written
                            last), for a signal handler that must remove it; left ""
                            when it does not fit */
    size_t staging_cap;
    const char *baseline; /* --baseline DIR: an earlier run's output folder to compare
                             with (app/regress.h); NULL: none */
    int tol_set;         /* 1: tol_abs, tol_rel override [output] tolerance_abs, _rel */
    double tol_abs, tol_rel;
    int shard_k, shard_n; /* shard_n > 0: run only the units k, k + n, ... (app/units.h)
                             into a part folder (app/part.h), not the outputs */
    const char *const *parts; /* nparts > 0: merge these part folders into the outputs
                                 instead of running anything (app/merge.h) */
    int nparts;
} pipeline_opts;

/* Runs the whole job described by c. Returns 0 or a negative MR_E* code with
 * *err filled; on failure no output file is left under its final name,
 * except MR_EREGRESS: the run succeeded and its outputs are in place, but
 * a metric is worse than o->baseline's (the worsened metrics on o->log). */
int pipeline_run(const struct cfg *c, const pipeline_opts *o, mr_err *err);

#endif
