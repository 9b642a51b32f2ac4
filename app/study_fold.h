/* study_fold: one outer fold of the study (one motion held out, the others
 * train, in one encoding): the three baselines, and each method at every one
 * of its dims. A method with `auto` values first runs an inner
 * cross-validation on the fold's training motions only: they are split into
 * [study] inner_folds groups (motion i in group i mod K), and each candidate
 * (fit parameter: sigma multiple or Isomap k; pre-image parameter:
 * neighbours, ridge) is scored by the summed held-out position RMS over the
 * training motions. Every dimension takes its own best candidate. The
 * held-out motion is never seen before the final fit on the fold's training
 * set.
 *
 * One fit serves every dim and every pre-image parameter (the reducer fits at
 * the method's largest dim and reconstructs smaller ones by truncation), so
 * a search costs one fit per fit parameter per inner fold.
 *
 *     study_fold f = { .x = ctx, .enc = 0, .fold = h + 1, .train = tr, .ntrain = n - 1,
 *                      .test = motions[h], .test_pos = pos[h], .rows = &rows };
 *     study_fold_baselines(&f, &err);
 *     for (int mi = 0; mi < cfg.nmethods; mi++) study_fold_method(&f, mi, &err);
 *
 * Errors: 0 or a negative MR_E* code with *err filled (the analysis' errors;
 * MR_EGRAPH when no candidate of a neighbours grid connects every inner
 * fold's graph). Rows added before a failure stay in the table.
 */
#ifndef MR_STUDY_FOLD_H
#define MR_STUDY_FOLD_H

#include "core/err.h"
#include "model/motion.h"
#include "app/fold.h"
#include "app/study_table.h"

typedef struct study_fold {
    fold_ctx x;                     /* the encoding, root joint in or out, threads per fit */
    int enc;                        /* index into c->study.encodings, for the rows */
    int fold;                       /* 1-based */
    const mr_motion *const *train;  /* every motion but the held-out one */
    int ntrain;
    const mr_motion *test;          /* the held-out motion */
    double *test_pos;               /* its joint positions (motion_fk), cm */
    study_table *rows;              /* where the fold's rows go */
} study_fold;

/* The baselines' rows: the mean training pose, the nearest training pose in
 * feature space and the nearest in joint positions (root path removed). */
int study_fold_baselines(const study_fold *f, mr_err *err);

/* Method mi's rows (one per dim), its search included; each row's time is
 * the method's whole time in this fold. */
int study_fold_method(const study_fold *f, int mi, mr_err *err);

#endif
