/* skel: an immutable skeleton (Acclaim ASF or BVH) and forward kinematics.
 *
 * A skeleton is a flat array of bones, parents always before children, built
 * by asf_parse() or bvh_parse() and destroyed by skel_destroy(). A pose is a
 * plain frame vector of skel->ndof doubles (angles in DEGREES, translations in
 * skeleton length units), laid out bone by bone: bone i's values start at
 * bones[i].dof_offset, in the order of bones[i].dof. FK is a pure function
 * from (skeleton, frame vector) to world joint positions in centimetres.
 *
 *     double *pos = malloc(sizeof(double) * 3 * s->nbones);
 *     skel_fk(s, m.data + f * s->ndof, pos);      // pos[3*i..3*i+2], cm, Y up
 *
 * Two rotation conventions, chosen by skel->bvh:
 *
 *  - Acclaim (ASF, bvh == 0). Each bone has an axis matrix C = R(axis) built
 *    in its axis order (for "XYZ": C = Rz*Ry*Rx, column vectors, x applied
 *    first) and a motion matrix M built from its rotational DOFs so that the
 *    FIRST listed DOF is applied first (dof "rx ry rz" gives M = Rz*Ry*Rx).
 *    The bone's world rotation is W_i = W_parent * C_i * M_i * C_i^-1, and
 *    its end point is end_parent + W_i * (dir_i * (length_i + l)), where l is
 *    the optional `l` DOF. The root (bones[0], length 0) uses the :root axis
 *    order and orientation for C and its `order` line for M; its position is
 *    the TX/TY/TZ values (components without a channel come from the :root
 *    position line). Translation DOFs of non-root bones move the bone's start
 *    by C_i * t in the parent's world frame: start = end_parent +
 *    W_parent * C_i * t.
 *
 *  - BVH (bvh == 1). bones[i].dir * bones[i].length is the joint's OFFSET
 *    from its parent joint, in the parent's frame. A joint's rotation turns
 *    its CHILDREN's offsets: W_i = W_parent * M_i with M_i the product of the
 *    rotation channels in the order listed (CHANNELS Z Y X gives M = Rz*Ry*Rx,
 *    the last listed applied first), and pos_i = pos_parent + W_parent *
 *    (offset_i + t_i) with t_i the joint's position channels (the root:
 *    offset + channels). End Sites are bones with ndof 0 named
 *    "<joint>_End".
 *
 * In both modes pos entry i is the END point of bone i in the Acclaim sense
 * (the joint where bone i's children attach); for the root it is the root
 * position; for a BVH joint it is that joint's origin. The parent joint of
 * joint i is bones[i].parent. Positions are multiplied by cm_per_unit.
 *
 * Ownership: the skeleton owns every string and array it points to.
 */
#ifndef MR_SKEL_H
#define MR_SKEL_H

#include <stddef.h>

#include "core/err.h"

typedef enum mr_dof { MR_RX, MR_RY, MR_RZ, MR_TX, MR_TY, MR_TZ, MR_L } mr_dof;

typedef struct mr_bone {
    char *name;          /* owned */
    int id;              /* ASF id (0 for root); BVH: index in file order */
    int parent;          /* index into skel->bones, -1 for the root */
    int ndof;            /* 0..7 */
    mr_dof dof[7];       /* in the order of the ASF dof line / BVH CHANNELS */
    int dof_offset;      /* index of this bone's first value in a frame vector */
    double dir[3];       /* unit direction, ASF world frame (BVH: offset direction in parent frame) */
    double length;       /* ASF length units (BVH: |offset|) */
    double axis[3];      /* degrees, ASF `axis` line (root: :root orientation); 0 for BVH */
    int axis_order[3];   /* axis rotation order, 0=x 1=y 2=z, first applied first */
    int nlimits;         /* number of limit pairs read (normally ndof) */
    double limits[7][2]; /* (min, max) per DOF: degrees for rotations, length units otherwise;
                            +-HUGE_VAL for "inf" */
    double C[9];         /* axis rotation C, row-major 3x3 (identity for BVH) */
    double Cinv[9];      /* C^-1 = C^T */
} mr_bone;

typedef struct mr_skel {
    char *name;          /* e.g. "07" (file stem) or the ASF :name; owned */
    int nbones;          /* bones[0] is the root */
    mr_bone *bones;      /* parents always come before children; owned */
    int ndof;            /* values per frame (62 for CMU ASF, 96 for cgspeed BVH) */
    double cm_per_unit;  /* centimetres per length unit, from :units length
                            (CMU length 0.45 -> 2.54/0.45); BVH: the cgspeed
                            convention 2.54/0.45 unless bvh_parse is told otherwise */
    int bvh;             /* 0: Acclaim FK semantics, 1: BVH semantics (see above) */
    double mass;         /* :units mass (1 when absent) */
    double length_unit;  /* :units length as written (1 when absent) */
    int file_radians;    /* 1 if the ASF said `angle rad` (values are stored in degrees anyway) */
    double root_position[3];    /* :root position, length units */
    double root_orientation[3]; /* :root orientation, degrees */
    char *version;       /* :version text or NULL; owned */
    char *asf_name;      /* :name text or NULL; owned */
    char *documentation; /* :documentation lines joined with '\n', or NULL; owned */
} mr_skel;

/* World joint positions in centimetres, Y up, for one frame vector `frame`
 * (skel->ndof values: angles in DEGREES, translations in length units).
 * pos gets nbones x 3 doubles: entry i is the END point of bone i (for the
 * root: the root position). Pure function: no allocation. Returns 0, or
 * MR_EARG if s, frame or pos is NULL. A NULL frame is not allowed; use a
 * zero vector for the rest pose. */
int skel_fk(const mr_skel *s, const double *frame, double *pos);

/* Like skel_fk but also writes each bone's world rotation (row-major 3x3,
 * nbones x 9 doubles) into rot when rot is non-NULL. Acclaim: W_i; BVH: the
 * frame the joint's children are expressed in. */
int skel_fk_rot(const mr_skel *s, const double *frame, double *pos, double *rot);

/* Index of the bone called name (exact match), or -1 if none / NULL args. */
int skel_find_bone(const mr_skel *s, const char *name);

/* Index of the first frame value of DOF d of bone b, or -1 when the bone
 * has no such DOF. */
int skel_dof_index(const mr_skel *s, int b, mr_dof d);

/* 1 for MR_RX/RY/RZ (angles, wrap at +-180 degrees), 0 otherwise. */
int skel_dof_is_rotation(mr_dof d);

/* Short lower-case name of a DOF ("rx" ... "l"). */
const char *skel_dof_name(mr_dof d);

/* The DOF named by [ws, we) in any case ("rx" ... "l", as skel_dof_name
 * writes them), or -1. */
int skel_dof_parse(const char *ws, const char *we);

/* An axis order such as "XYZ" or "zyx" (a permutation of x, y, z in any
 * case, first applied first) into order[0..2] (0=x 1=y 2=z, as axis_order
 * and skel_euler take it). Returns 0, or -1 when [ws, we) is not one. */
int skel_order_parse(const char *ws, const char *we, int order[3]);

/* Rotation matrix (row-major 3x3) of Euler angles deg[0..2] (degrees) about
 * axes order[0..2] (0=x 1=y 2=z), order[0] applied first: R = R(o2)R(o1)R(o0). */
void skel_euler(const double deg[3], const int order[3], double R[9]);

/* For parsers building a bone array: appends a blank bone (zeroed, parent
 * -1, axis order x y z) to the growable array *bones of *n bones and
 * capacity *cap (see core/vec.h). Returns its index, or MR_ENOMEM with the
 * array unchanged. */
int skel_bone_push(mr_bone **bones, int *n, int *cap);

/* The index of the bone in bones[0..n) named exactly [name, name + len)
 * (bones without a name are skipped), or -1. A linear scan: the parsers,
 * which look up every name they read, keep a core/strmap instead. */
int skel_bone_lookup(const mr_bone *bones, int n, const char *name, size_t len);

/* Reorders bones[0..n) in place so that parents come before children,
 * rewriting the parent indices: bones[0] (the root) stays first, then every
 * bone whose parent is already placed, in input order, pass after pass (so
 * an order that already satisfies the rule is kept); the order is computed
 * in O(n), not pass by pass. Every bone but bones[0] must have a parent in
 * 0..n-1. Returns 0; MR_ESKEL when some bones form a
 * parent cycle, with *bad the input index of the first of them and bones
 * unchanged; MR_ENOMEM. Nothing is reported through mr_err: the caller
 * knows where the bones came from. */
int skel_sort_bones(mr_bone *bones, int n, int *bad);

/* Finishes a skeleton built by a parser: checks parents come before their
 * children, assigns dof_offset and ndof, and computes C and Cinv from axis
 * and axis_order (identity when bvh). Returns 0 or MR_ESKEL (message names
 * `name`). Parsers call this; users normally never need to. */
int skel_finalize(mr_skel *s, const char *name, mr_err *err);

/* Frees the skeleton and everything it owns. NULL is a no-op. */
void skel_destroy(mr_skel *s);

#endif
