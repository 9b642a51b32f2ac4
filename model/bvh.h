/* bvh: Biovision hierarchy (.bvh) reader into the same skeleton/motion model.
 *
 *     mr_skel *s = NULL; mr_motion m = {0};
 *     if (bvh_load("data/cmu/bvh/131_01.bvh", &s, &m, &err) < 0) ...
 *     ... skel_fk(s, m.data + f * s->ndof, pos) ...
 *     motion_free(&m); skel_destroy(s);
 *
 * HIERARCHY with ROOT/JOINT/End Site, OFFSET, CHANNELS in any order (the six
 * Xposition.. Zrotation names), then MOTION, Frames:, Frame Time: (fps =
 * 1 / frame time) and one line of values per frame. LF/CRLF/mixed endings.
 * The skeleton has skel->bvh = 1 (BVH FK semantics: a joint's rotation moves
 * its children's offsets; see skel.h). Each joint is one bone whose dof list
 * is its CHANNELS (Xposition -> MR_TX, Zrotation -> MR_RZ, ...); each End
 * Site is a bone with no DOF named "<parent joint>_End".
 *
 * Writing (bvh_format, bvh_save; model/bvh_write.c): a motion on a BVH
 * skeleton as plain BVH: HIERARCHY with the skeleton's ROOT, JOINT and End
 * Site names (a bone "<joint>_End" without channels or children is written
 * as that joint's End Site), each OFFSET (dir x length, in the skeleton's
 * length units: the file's own) and CHANNELS in the bone's DOF order, then
 * MOTION, Frames:, Frame Time: 1/fps and one line per frame, the values in
 * the order of the joints in the hierarchy. Tabs indent (at most
 * BVH_MAX_INDENT), LF ends lines. Every number has BVH_DIGITS significant
 * digits, so parse -> write -> parse reproduces every value within half a
 * unit in the 8th significant digit (|x - x'| <= 5e-8 |x|; OFFSETs, angles
 * in degrees, positions in file units), and writing the re-parsed motion
 * again gives identical bytes.
 *
 * Units: BVH has no unit field. The cgspeed CMU conversions keep the ASF
 * length units (offsets equal ASF direction x length; 1 unit = 1/0.45 inch =
 * 5.644 cm), so cm_per_unit defaults to 2.54/0.45; bvh_parse_ex and
 * bvh_load_ex take another scale (bvh_unit_cm), and bvh_rest_height gives
 * the figure's size in file units, so a caller can check a declared or
 * assumed unit against the size of a person.
 */
#ifndef MR_BVH_H
#define MR_BVH_H

#include <stddef.h>

#include "core/err.h"
#include "model/motion.h"
#include "model/skel.h"

#define BVH_CGSPEED_CM_PER_UNIT (2.54 / 0.45)

#define BVH_DIGITS 8      /* significant digits written per number ("%.8g") */
#define BVH_MAX_INDENT 32 /* tabs: deeper joints are indented like depth 32 */

/* Parses len bytes of BVH text. name: file name in errors; its stem names
 * the skeleton and the motion (NULL -> "<bvh>"). On success *skel is a new
 * skeleton (skel_destroy) and *out a motion pointing at it (motion_free); on
 * failure *skel is NULL, *out zeroed. Codes: MR_EEMPTY, MR_EBINARY,
 * MR_ESYNTAX, MR_ENUMBER, MR_ENONFINITE, MR_ECOUNT (a line with too few or
 * too many values, or Frames: not matching the lines), MR_ETRUNC, MR_ENOMEM. */
int bvh_parse(const char *buf, size_t len, const char *name, mr_skel **skel,
              mr_motion *out, mr_err *err);

/* bvh_parse with an explicit scale: cm_per_unit > 0 overrides the cgspeed
 * default (e.g. 1.0 for a file in centimetres). */
int bvh_parse_ex(const char *buf, size_t len, const char *name, double cm_per_unit,
                 mr_skel **skel, mr_motion *out, mr_err *err);

/* Reads and parses a file; the name in errors is path as given. */
int bvh_load(const char *path, mr_skel **skel, mr_motion *out, mr_err *err);

/* bvh_load with an explicit scale, as bvh_parse_ex. */
int bvh_load_ex(const char *path, double cm_per_unit, mr_skel **skel, mr_motion *out,
                mr_err *err);

/* Formats m (on a BVH skeleton, skel->bvh == 1) as BVH text into a new
 * buffer *buf of *len bytes (NUL-terminated, not counted; caller frees).
 * Returns 0; MR_ESKEL for an Acclaim skeleton (its FK differs), one with an
 * `l` DOF, or bones the root does not reach; MR_ENONFINITE (a value or
 * OFFSET is NaN/inf, message names frame and joint); MR_EEMPTY (no frames:
 * BVH readers need one); MR_EARG; MR_ENOMEM. */
int bvh_format(const mr_motion *m, char **buf, size_t *len, mr_err *err);

/* bvh_format + fio_write_atomic (the file appears complete or not at all). */
int bvh_save(const char *path, const mr_motion *m, mr_err *err);

/* The length units a BVH file's OFFSETs and position channels may be in. */
typedef enum bvh_unit {
    BVH_UNIT_CGSPEED, /* the CMU cgspeed conversion: 1 unit = 1/0.45 inch = 5.644 cm */
    BVH_UNIT_CM,
    BVH_UNIT_MM,
    BVH_UNIT_M,
    BVH_UNIT_INCH,
    BVH_NUNITS
} bvh_unit;

/* Centimetres per unit u (2.54/0.45, 1, 0.1, 100, 2.54); 0 for a value
 * outside 0 .. BVH_NUNITS - 1. */
double bvh_unit_cm(bvh_unit u);

/* The unit's name ("cgspeed", "cm", "mm", "m", "inch"), "?" outside. */
const char *bvh_unit_name(bvh_unit u);

/* The skeleton's standing height in its file's length units: the extent,
 * along its longest axis, of the rest pose (every channel 0: the joints and
 * End Sites at their OFFSETs), i.e. from the toes' End Sites to the head's
 * for an upright figure (a T-pose's arm span is about its height, so a
 * figure lying along another axis measures about the same). Multiply by
 * bvh_unit_cm for centimetres. Works for any skeleton (positions are
 * divided by s->cm_per_unit). Returns 0; MR_EARG for NULL arguments or a
 * skeleton without a positive cm_per_unit; MR_ENOMEM. */
int bvh_rest_height(const mr_skel *s, double *units);

#endif
