/* pipeline_int: what the pipeline's two files share (app/pipeline.c: the
 * run; app/pipeline_part.c: a shard's part and the merge of parts), inside
 * the pipeline only. See pipeline.h.
 */
#ifndef MR_PIPELINE_INT_H
#define MR_PIPELINE_INT_H

#include "core/err.h"
#include "app/cfg.h"
#include "app/load.h"
#include "app/part.h"
#include "app/pipeline.h"
#include "app/positions.h"
#include "app/regress.h"
#include "app/results.h"
#include "app/show.h"
#include "app/stage.h"

/* One run: its config, options, motions, rows and outputs. */
typedef struct run {
    const cfg *c;
    const pipeline_opts *o;
    const char *final_dir;  /* the output folder (for messages) */
    const char *out_dir;    /* where outputs are written: final_dir, then from
                               stage_open on the staging folder inside it */
    stage st;               /* moved into final_dir when the whole run succeeded */
    load_set ls;            /* the motions and their skeletons (app/load.h) */
    loaded *train; int ntrain;  /* ls's, for short */
    loaded *test; int ntest;
    const mr_motion **tr;   /* ntrain + 1 slots: the training motions, or a fold's */
    const mr_motion **te;   /* the test motions */
    double fps;             /* the analysis frame rate (the first training motion's) */
    int nfeatures;          /* feature columns of the training matrix */
    results res;
    positions pos;          /* [output] positions: the .npy files written */
    show show;              /* the video's motion, when there is a video */
    regress reg;            /* the comparison with --baseline (app/regress.h) */
} run;


/* fmt on the run's log when its verbosity is at least level. */
void pipeline_log(const run *R, int level, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* MR_EINTR once the run was asked to stop, else 0. */
int pipeline_interrupted(const run *R, mr_err *err);

/* Every motion and skeleton loaded and checked; the video's motion. */
int pipeline_load_all(run *R, mr_err *err);

/* manifest.json into the staging folder, then the swap into place. */
int pipeline_commit(run *R, mr_err *err);

/* The single run's outputs from R->res (the analysis' rows or a merge's),
 * committed, then the results table; analysis_s for the closing line. */
int pipeline_finish_single(run *R, double analysis_s, mr_err *err);

/* The staging folder opened, then the run (all: a merge's parts, or NULL). */
int pipeline_run_staged(run *R, part *all, mr_err *err);

void pipeline_run_free(run *R);

/* The plan on the log (app/pipeline_plan.c): the motions, the methods,
 * and every file the run will write. */
void pipeline_print_plan(const run *R);

/* ---- app/pipeline_part.c ---- */

/* 1 when the run does the unit of (fold, item): always, in a shard only
 * its own (app/units.h). */
int pipeline_wanted(const run *R, int fold, int item);

/* A shard of the single run after its analysis: its part, committed. */
int pipeline_finish_part(run *R, double analysis_s, mr_err *err);

/* The merged parts' outputs, in the staging folder, committed. */
int pipeline_run_merge(run *R, part *all, mr_err *err);

/* `mocaprender merge`: the parts checked, then the outputs; frees R. */
int pipeline_merge(run *R, mr_err *err);

#endif
