/* load: the run's motions read from the files the config names, each AMC
 * motion on its own ASF skeleton (every distinct ASF file loaded once),
 * each BVH motion on the skeleton it carries, resampled to the analysis
 * rate ([data] fps) and checked against the first training motion: one
 * DOF layout (so that they share a motion matrix) and one frame rate.
 *
 *     load_set ls = {0};
 *     if (load_motions(&cfg, NULL, &ls, &err) < 0) ...   // err at the motion's config line
 *     ... ls.train[i].m, ls.test[j].m (each m.skel its own) ...
 *     load_free(&ls);
 *
 * Skeletons: AMC motions on different ASF files mix when their DOF layouts
 * match (mmat_layout_diff); a BVH skeleton mixes with another skeleton only
 * with [data] allow_mixed_skeletons (MR_ESKEL otherwise, and for layouts
 * that differ). Errors: the readers' (naming the file and line), MR_ESKEL
 * and MR_ECONFIG (another frame rate) at the motion's config line, MR_ENOMEM.
 * Ownership: the set owns the motions and the skeletons; the motions point
 * at the skeletons and the cfg_files (keep the cfg alive as long).
 */
#ifndef MR_APP_LOAD_H
#define MR_APP_LOAD_H

#include <stdio.h>

#include "core/err.h"
#include "app/cfg.h"
#include "model/motion.h"
#include "model/skel.h"

/* One loaded motion file, resampled to the analysis rate. */
typedef struct loaded {
    const cfg_file *file;
    mr_skel *own_skel;  /* BVH files carry their own skeleton; NULL for AMC */
    mr_motion m;
} loaded;

typedef struct load_set {
    loaded *train; int ntrain;  /* in the config's order */
    loaded *test; int ntest;
    mr_skel **asf;     /* the distinct ASF skeletons, in first-use order */
    char **asf_path;   /* their resolved paths (cfg_file.skeleton) */
    int nasf;
} load_set;

/* Loads and checks every motion of c into *out (zeroed first): the ASF
 * files first, then the motion files one per core (the error of a bad
 * file is the first in the config's order, as a serial load would find
 * it). progress non-NULL (a terminal): "loading: i/n motions" redrawn on
 * it, erased at the end. On failure
 * returns a negative MR_E* code with *err filled; *out holds what was
 * loaded so far, for load_free. */
int load_motions(const cfg *c, FILE *progress, load_set *out, mr_err *err);

/* Frees everything the set holds and zeroes it; a zeroed set is fine. */
void load_free(load_set *s);

#endif
