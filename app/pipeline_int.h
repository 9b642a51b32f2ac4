/* pipeline_int: what the pipeline's files share among themselves (pipeline.c,
 * pipeline_study.c). Not a public API: only app/pipeline*.c include it.
 * Same error and ownership rules as pipeline.h.
 */
#ifndef MR_PIPELINE_INT_H
#define MR_PIPELINE_INT_H

#include "core/err.h"
#include "analysis/reducer.h"
#include "model/mmat.h"
#include "app/pipeline.h"

struct cfg;
struct mr_motion;

/* The motion matrix options the config asks for, in the given encoding
 * (cfg.encoding for a plain run, each [study] encoding in turn). */
mmat_desc pipeline_matrix_desc(const struct cfg *c, int encoding);

/* The reducer settings of config method cm, fitted at dimension r. */
struct cfg_method;
reducer_desc pipeline_method_desc(const struct cfg_method *cm, int r);

/* The [study] mode: leave-one-motion-out over the n training motions (loaded
 * and resampled), for every encoding in [study] encodings: the baselines and
 * every method, `auto` parameters chosen per fold and dimension by inner
 * cross-validation on that fold's training motions only. Writes study.csv,
 * study.json, study_folds.csv and study_<encoding>.png into out_dir (which
 * must exist). Returns 0 or a negative MR_E* code with *err filled; no
 * output is left under its final name on failure. */
int pipeline_study(const struct cfg *c, const pipeline_opts *o, const char *out_dir,
                   const struct mr_motion *const *motions, int n, mr_err *err);

#endif
