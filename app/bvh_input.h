/* bvh_input: a [data] BVH motion loaded in its declared units, or, when
 * `[data] bvh_units` is not given, in cgspeed units after checking that the
 * skeleton then has the height of a person.
 *
 *     mr_skel *s = NULL; mr_motion m = {0};
 *     if (bvh_input_load(c, &c->train[i], &s, &m, &err) < 0) ...  // err names the file
 *     motion_free(&m); skel_destroy(s);
 *
 * BVH files carry no unit. Read in the wrong one, every position error and
 * the drawn figure are off by the ratio of the units (5.644 for a file in
 * centimetres read as cgspeed), with no other sign: so the assumed unit is
 * never a silent guess. Without the key, a skeleton whose rest height
 * (bvh_rest_height) in cgspeed units falls outside BVH_INPUT_MIN_CM ..
 * BVH_INPUT_MAX_CM is refused (MR_ERANGE, exit status 2) with a message at
 * the file that names the height under every unit, the config line of the
 * motion and the key to set:
 *
 *     x.bvh: error: the skeleton is 773.1 cm tall if its units are cgspeed
 *     (137.0 cm if cm, 13.7 cm if mm, 13697.4 cm if m, 347.9 cm if inch), not
 *     the 100 to 230 cm of a person: set [data] bvh_units (configs/x.ini:4
 *     names the motion)
 *
 * Ownership and failure as bvh_load: on failure *skel is NULL, *out zeroed. */
#ifndef MR_BVH_INPUT_H
#define MR_BVH_INPUT_H

#include "app/cfg.h"
#include "core/err.h"
#include "model/motion.h"
#include "model/skel.h"

/* The heights, in centimetres, a BVH skeleton read without [data]
 * bvh_units may have in cgspeed units. */
#define BVH_INPUT_MIN_CM 100.0
#define BVH_INPUT_MAX_CM 230.0

/* Loads f (a .bvh of c's [data]) in c's bvh_units, checked as above when
 * the key is absent. */
int bvh_input_load(const cfg *c, const cfg_file *f, mr_skel **skel, mr_motion *out,
                   mr_err *err);

#endif
