/* amc: Acclaim motion file (.amc) reader and writer.
 *
 *     mr_motion m = {0};
 *     if (amc_load("data/cmu/subjects/07/07_01.amc", skel, 120, &m, &err) < 0) ...
 *     amc_save("out/07_01_pca.amc", &m, &err);
 *     motion_free(&m);
 *
 * Reading: optional '#' comments, :FULLY-SPECIFIED, :DEGREES or :RADIANS
 * (radians converted to degrees), then numbered frames (any first number,
 * recorded in m.first_frame; no gaps), each listing every bone that has
 * DOFs exactly once, in any order, with exactly as many values as its dof
 * line. Errors name the file and line, e.g.
 *   07_03.amc:1187: error: bone 'lfemur' has 2 values, its dof line declares 3
 * Codes: MR_EEMPTY, MR_EBINARY, MR_ETRUNC (input ends inside a frame),
 * MR_EMISSBONE, MR_EUNKBONE, MR_EDUPBONE, MR_ECOUNT, MR_ENUMBER,
 * MR_ENONFINITE, MR_EFRAME, MR_ESKEL (motion written for another skeleton:
 * reported instead of EUNKBONE/ECOUNT when the first frame does not fit),
 * MR_ESYNTAX, MR_ENOMEM. The buffer need not be NUL-terminated.
 *
 * Writing: a '#' comment line, :FULLY-SPECIFIED, :DEGREES, frames 1..N,
 * bones in CMU's AMC line order (root, lowerback, upperback, ..., ltoes) for
 * the bones with CMU names, then any other bone with DOFs in skeleton order;
 * values with AMC_DIGITS significant
 * digits, so parse -> write -> parse reproduces every value within half a
 * unit in the 6th significant digit (|x - x'| <= 5e-6 |x|), and writing the
 * re-parsed motion again gives identical bytes. BVH skeletons are
 * refused (MR_ESKEL).
 */
#ifndef MR_AMC_H
#define MR_AMC_H

#include <stddef.h>

#include "core/err.h"
#include "model/motion.h"
#include "model/skel.h"

#define AMC_DIGITS 6 /* significant digits written per value ("%.6g") */

/* Parses len bytes of AMC text for skeleton s. name: file name in errors and,
 * by its stem, the motion name (NULL -> "<amc>"). fps: the frame rate to
 * record (<= 0 -> 120; AMC files do not carry one). On success *out is
 * filled (free with motion_free); on failure *out is zeroed. */
int amc_parse(const char *buf, size_t len, const char *name, const mr_skel *s,
              double fps, mr_motion *out, mr_err *err);

/* Reads and parses a file; fps 0 -> 120. The name in errors is path as given. */
int amc_load(const char *path, const mr_skel *s, double fps, mr_motion *out, mr_err *err);

/* Formats m as AMC text into a new buffer *buf of *len bytes (NUL-terminated,
 * not counted). Caller frees *buf. Returns 0, MR_ESKEL for a BVH skeleton,
 * MR_EARG, MR_ENONFINITE (a value is NaN/inf), MR_ENOMEM. */
int amc_format(const mr_motion *m, char **buf, size_t *len, mr_err *err);

/* amc_format + fio_write_atomic. */
int amc_save(const char *path, const mr_motion *m, mr_err *err);

#endif
