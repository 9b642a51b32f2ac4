/* baseline: what a learned pose space must beat, for the held-out motions
 * of one fold: the mean training pose, the nearest training pose in
 * feature space and the nearest training pose in joint positions (the root
 * path removed, so the nearest pose is found by shape, not by where it
 * stands). Each is a reconstruction of every held-out pose from the
 * training matrix alone, measured like a method's (fold_measure: the
 * original's root path, FK on the held-out motion's skeleton). The study
 * (app/study_fold.c) and the single run (app/pipeline.c) share it.
 *
 *     baseline_job j = { .train = &mtr, .test = &mte, .train_motions = tr,
 *                        .ntrain = ntr, .motions = te, .pos = pos,
 *                        .on_meas = keep, .ud = &mine };
 *     baseline_eval(&x, &j, &err);   // keep() sees every (baseline, motion)
 *
 * Errors: 0 or a negative MR_E* code with *err filled (MR_ENOMEM, the
 * measurement's and on_meas's errors). Nothing here prints.
 */
#ifndef MR_BASELINE_H
#define MR_BASELINE_H

#include "core/err.h"
#include "model/mmat.h"
#include "model/motion.h"
#include "app/fold.h"

enum {
    BASELINE_MEAN_POSE,    /* the mean training pose (in feature space) */
    BASELINE_NN_FEATURE,   /* the nearest training pose in feature space */
    BASELINE_NN_POSITION,  /* the nearest training pose in joint positions */
    BASELINE_N
};

/* "mean_pose", "nn_feature", "nn_position": baseline b's name in the
 * tables. */
const char *baseline_name(int b);

/* The b whose baseline_name is name, or -1. */
int baseline_index(const char *name);

typedef struct baseline_job {
    const mmat *train, *test;                /* from fold_matrices (test: nte > 0) */
    const mr_motion *const *train_motions;   /* the training matrix's motions, in its order */
    int ntrain;
    const mr_motion *const *motions;         /* the test matrix's motions, in its order */
    double *const *pos;                      /* their joint positions (fold_fk_all) */
    /* every measured (baseline b, test motion t); time_s: the seconds since
     * baseline b began. A negative return stops the evaluation. */
    int (*on_meas)(void *ud, int b, int t, const fold_meas *m, double time_s, mr_err *err);
    void *ud;
} baseline_job;

/* Evaluates every baseline in order on every test motion of j (see
 * baseline_job). x: skip_root leaves the root out of the errors and of the
 * nearest-position search. */
int baseline_eval(const fold_ctx *x, const baseline_job *j, mr_err *err);

#endif
