/* positions: the single run's joint positions as NumPy files, for checking
 * a number or plotting elsewhere without one's own forward kinematics
 * (`[output] positions = true`):
 *
 *   positions/<motion>.npy                  an original (each reconstructed
 *                                           motion, once), FK of its frames
 *   positions/<motion>_<method>_r<dim>.npy  a reconstruction: FK with the
 *                                           original's root path (TX, TZ),
 *                                           the positions errors.csv measures
 *   positions/joints.json                   per file: motion, method, dim,
 *                                           frame rate, frames, skeleton,
 *                                           joint names and parent indices
 *
 * Each .npy is float64, shape (frames, joints, 3), centimetres, Y up, at the
 * analysis frame rate; joint j is the end point of bone j of the motion's
 * skeleton (the root: its position; a BVH joint: its origin), its parent
 * joints.json's parents[j] (-1 for the root). core/npy.h writes the files.
 *
 *     positions p = {0};
 *     positions_add(&p, c, dir, orig, cm, rec, &err);   // from on_recon
 *     positions_finish(&p, dir, &err);                  // joints.json
 *     positions_free(&p);
 *
 * The skeletons are borrowed: keep the motions alive until
 * positions_finish. Errors: MR_ENOMEM, MR_EIO (naming the file). */
#ifndef MR_POSITIONS_H
#define MR_POSITIONS_H

#include "app/cfg.h"
#include "app/fold.h"
#include "core/err.h"
#include "model/motion.h"

typedef struct positions_file {
    char *name;           /* "07_01_pca_r2.npy", in positions/; owned */
    char *motion;         /* the original's name; owned */
    const char *method;   /* the method id, NULL for an original (the cfg's) */
    int dim;              /* 0 for an original */
    double fps;
    int nframes;
    const mr_skel *skel;  /* borrowed */
} positions_file;

typedef struct positions {
    positions_file *v;
    int n, cap;
} positions;

/* With [output] positions on: writes reconstruction r of motion orig by
 * method cm into dir/positions/, and orig's own positions the first time
 * orig is seen. Nothing otherwise. */
int positions_add(positions *p, const cfg *c, const char *dir, const mr_motion *orig,
                  const cfg_method *cm, const fold_recon *r, mr_err *err);

/* What positions_add records, without writing the files: a merge of
 * shards (app/merge.h), whose parts wrote them, replays the single run's
 * reconstructions (of motion orig by method cm at dim) in its order. */
int positions_note(positions *p, const cfg *c, const mr_motion *orig, const cfg_method *cm,
                   int dim, mr_err *err);

/* Writes dir/positions/joints.json for every file added (nothing when none
 * was). */
int positions_finish(const positions *p, const char *dir, mr_err *err);

/* Frees the list and zeroes *p; NULL is a no-op. */
void positions_free(positions *p);

#endif
