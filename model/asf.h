/* asf: Acclaim skeleton file (.asf) parser.
 *
 *     mr_skel *s = NULL;
 *     if (asf_load("data/cmu/subjects/07/07.asf", &s, &err) < 0) { err.msg ... }
 *     ...
 *     skel_destroy(s);
 *
 * Reads :version, :name, :units (mass, length, angle deg|rad), :documentation,
 * :root (order, axis, position, orientation), :bonedata (id, name, direction,
 * length, axis + order, dof with any subset/order of rx ry rz tx ty tz l,
 * limits over several lines, bodymass/cofmass ignored) and :hierarchy.
 * LF, CRLF, CR and mixed line endings; '#' comments; no fixed caps. The
 * buffer need not be NUL-terminated. Bones are reordered so parents come
 * before children (root first, then :bonedata order wherever that already
 * satisfies it — always for CMU files). Angles are stored in degrees.
 *
 * Frame-vector layout: bone array order (root, then :bonedata order), each
 * bone's values in its dof order, at bones[i].dof_offset. For CMU files this
 * is NOT the AMC line order (AMC lists root, lowerback, upperback, ...;
 * :bonedata starts lhipjoint, lfemur, ...): always go through dof_offset /
 * skel_dof_index, never assume the AMC order.
 * Errors carry the file name and line.
 */
#ifndef MR_ASF_H
#define MR_ASF_H

#include <stddef.h>

#include "core/err.h"
#include "model/skel.h"

/* Parses len bytes of ASF text; name (file name used in error messages and,
 * by its stem, as skel->name; NULL -> "<asf>"). On success *out is a new
 * skeleton (free with skel_destroy); on failure *out is NULL and a negative
 * code is returned: MR_EEMPTY, MR_EBINARY, MR_ESYNTAX, MR_ENUMBER,
 * MR_ENONFINITE, MR_ETRUNC, MR_EUNKBONE, MR_EDUPBONE, MR_ESKEL, MR_ENOMEM. */
int asf_parse(const char *buf, size_t len, const char *name, mr_skel **out, mr_err *err);

/* Reads and parses a file; the name in errors is path as given. */
int asf_load(const char *path, mr_skel **out, mr_err *err);

#endif
