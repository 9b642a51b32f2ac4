/* motion_out: the single run's reconstructed motions as files: on an ASF
 * skeleton as AMC, `amc/<motion>_<method>_r<dim>.amc`; on a BVH skeleton
 * as BVH, `bvh/<motion>_<method>_r<dim>.bvh` (the input's hierarchy,
 * channel order and units, at the analysis frame rate; model/bvh.h,
 * "Writing"). `[output] motions` (alias `amc`) turns both on.
 *
 *     motion_out_plan(c, log);                   // the plan's lines
 *     motion_out_dirs(c, stage_dir, &err);       // amc/, bvh/ as needed
 *     motion_out_write(c, stage_dir, &rec, "131_03", cm, 10, &err);
 *
 * Which kinds a run writes follows from the config alone (the reconstructed
 * motions are the test motions, or the training motions with leave_one_out
 * or without test motions), so the plan, the folders and app/outputs.c's
 * checks agree before anything is loaded. Errors: mr_err codes of the
 * writers and the file system. */
#ifndef MR_MOTION_OUT_H
#define MR_MOTION_OUT_H

#include <stdio.h>

#include "app/cfg.h"
#include "core/err.h"
#include "model/motion.h"

/* The motions the single run reconstructs: c->test, or c->train with
 * leave_one_out or without test motions; their count in *n. */
const cfg_file *motion_out_reconstructed(const cfg *c, int *n);

/* Whether the run writes reconstructions as AMC (*amc) and as BVH (*bvh):
 * [output] motions on and a reconstructed motion of that kind. */
void motion_out_kinds(const cfg *c, int *amc, int *bvh);

/* The plan's lines naming the reconstruction files (and, with [output]
 * positions, the joint positions of app/positions.h), to L. */
void motion_out_plan(const cfg *c, FILE *L);

/* Makes the folders (amc/, bvh/, positions/) of the kinds written, in dir. */
int motion_out_dirs(const cfg *c, const char *dir, mr_err *err);

/* Writes reconstruction rec of motion `motion` by method cm at dim into
 * dir (nothing when [output] motions is off). */
int motion_out_write(const cfg *c, const char *dir, const mr_motion *rec, const char *motion,
                     const cfg_method *cm, int dim, mr_err *err);

#endif
