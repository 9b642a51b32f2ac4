/* study: the [study] mode: leave-one-motion-out over the training motions,
 * for every encoding in [study] encodings: the baselines and every method
 * (see app/study_fold.h), the (encoding, fold) pairs spread over [study]
 * threads threads, then the summary and the tables and plots of
 * app/study_table.h.
 *
 *     if (study_run(&cfg, &opts, dir, motions, n, &err) < 0) ... err.msg ...
 *
 * The work is one task per unit (app/units.h: an (encoding, fold) pair's
 * baselines, or one method on it), drawn by the threads in unit order.
 * The result does not depend on the number of threads: each task keeps its
 * rows apart until all are done. With o->shard_n, only the shard's units
 * run, and their rows go into dir/part.tsv (app/part.h) instead of the
 * tables.
 */
#ifndef MR_STUDY_H
#define MR_STUDY_H

#include "core/err.h"
#include "model/motion.h"
#include "app/cfg.h"
#include "app/pipeline.h"

/* What a dry run of the study checks (and the real one, before it starts):
 * the n training motions' matrix in each [study] encoding, and every
 * method's largest dim against its features (MR_ERANGE at the method's
 * section). The first encoding's feature count into *nfeatures. */
int study_check(const cfg *c, const mr_motion *const *motions, int n, int *nfeatures,
                mr_err *err);

/* Runs the study over the n training motions (loaded and resampled) and
 * writes study.csv, study.json, study_folds.csv and study_<encoding>.png
 * into dir (which must exist). o: the run's options (log, progress,
 * verbosity, cancel; NULL: none). Returns 0 or a negative MR_E* code with
 * *err filled (MR_EINTR once o->cancel is set); no output is left under its
 * final name on failure. */
int study_run(const cfg *c, const pipeline_opts *o, const char *dir,
              const mr_motion *const *motions, int n, mr_err *err);

#endif
