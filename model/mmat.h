/* mmat: the motion matrix, poses of several motions stacked as rows of one
 * n x d feature matrix, with the channel map that says which skeleton DOF
 * each column is, and the decoder that turns (reconstructed) feature rows
 * back into a full motion.
 *
 *     const mr_motion *tr[] = { &m2, &m3 };
 *     mmat train = {0}, test = {0};
 *     mmat_desc d = { .encoding = MMAT_EULER };            // zero = defaults
 *     if (mmat_build(tr, 2, &d, NULL, &train, &err) < 0) ...
 *     const mr_motion *te[] = { &m1 };
 *     if (mmat_build(te, 1, &d, &train, &test, &err) < 0) ... // same columns
 *     ... reduce test.X (test.n x test.d, column-major, ld test.n) into Xhat ...
 *     mr_motion rec = {0};
 *     mmat_decode(&test, 0, Xhat + test.start[0], test.n, "07_01_pca_r5", &rec, &err);
 *     motion_free(&rec); mmat_free(&test); mmat_free(&train);
 *
 * Columns: every entry of the frame vector, in frame-vector order, except
 * root TX and TZ (the ground-plane path), which are "carried" alongside
 * unchanged unless root_xz is set (and root TY too with carry_ty). Euler encoding: one column per DOF,
 * angles in degrees, unwrapped over time (see below). Sincos encoding: two
 * columns per rotational DOF (sin, then cos, unitless), translations plain.
 * Length features (translations, `l`) are in one unit whatever the file's:
 * CMU's ASF length unit, MMAT_CM_PER_LENGTH cm (1/0.45 inch), so the same
 * motion gives the same matrix from an ASF, a cgspeed BVH or a BVH in
 * centimetres, and motions of files in different units share a matrix on
 * equal terms (decoding converts back to each skeleton's own units; CMU's
 * ASF and cgspeed files scale by exactly 1). Carried DOFs are copied as
 * they are. Nothing else is dropped; constant columns stay.
 *
 * Wrap handling (Euler): AMC angles wrap at +-180 degrees. Within each motion
 * every rotational column is unwrapped over time (a step larger than 180
 * degrees gets a multiple of 360 added), then the whole motion's column is
 * shifted by the multiple of 360 that brings its mean closest to the
 * column's reference, wrap_ref[j]: the mean of the first motion's unwrapped
 * column for a training matrix, the reference matrix's wrap_ref for a test
 * matrix. So one pose never shows up as two far-apart feature values, and a
 * reconstruction never spins a bone through 360 degrees. Decoding wraps
 * every angle back into (-180, 180].
 *
 * Skeletons: all motions must share one skeleton (pointer-equal), else
 * MR_ESKEL naming both motions; with allow_mixed, motions whose DOF layouts
 * match (same bone names with the same DOF kinds in the same order) may mix,
 * and the first motion's skeleton is used.
 *
 * Ownership: an mmat owns all its arrays and its copies of the motion names;
 * it borrows the skeleton (m->skel must outlive it). mmat_free(NULL) and
 * mmat_free on a zeroed mmat are no-ops. On failure the out-mmat is left
 * zeroed.
 */
#ifndef MR_MMAT_H
#define MR_MMAT_H

#include "core/err.h"

struct mr_skel;
struct mr_motion;

/* The length unit of the length feature columns, in cm: CMU's (ASF `length
 * 0.45`, 1/0.45 inch), in which its ASF and cgspeed BVH files are. */
#define MMAT_CM_PER_LENGTH (2.54 / 0.45)

/* The factor from skeleton s's length units to the feature unit:
 * s->cm_per_unit / MMAT_CM_PER_LENGTH (1 when s has no scale). */
double mmat_length_scale(const struct mr_skel *s);

/* Encodings (numerically equal to cfg_encoding's CFG_ENC_*). */
enum { MMAT_EULER = 0, MMAT_SINCOS = 1 };

/* Build options; all-zero means Euler, root TX/TZ carried, one skeleton. */
typedef struct mmat_desc {
    int root_xz;     /* 1: root TX, TZ become feature columns */
    int encoding;    /* MMAT_EULER or MMAT_SINCOS */
    int allow_mixed; /* 1: layout-identical skeletons may mix */
    int carry_ty;    /* 1: root TY (height) is carried like TX, TZ, not a feature
                        (ignored with root_xz) */
} mmat_desc;

/* What one feature column is. */
typedef struct mmat_chan {
    int bone;  /* bone index in the skeleton */
    int dof;   /* index within that bone's dof list */
    int kind;  /* the DOF's mr_dof value (MR_RX ... MR_L) */
    int part;  /* 0: the value (Euler angle in degrees / translation) or sin; 1: cos */
    int fv;    /* index of the DOF in the frame vector (bone dof_offset + dof) */
} mmat_chan;

typedef struct mmat {
    int n, d;            /* rows (poses of all motions), feature columns */
    double *X;           /* n x d column-major, leading dimension n */
    mmat_chan *chan;     /* d entries */
    int nmotions;
    int *start, *count;  /* motion k occupies rows start[k] .. start[k]+count[k]-1 */
    char **names;        /* nmotions motion names (copies) */
    double fps;          /* frame rate shared by all motions */
    const struct mr_skel *skel; /* skeleton of the first motion (borrowed) */
    const struct mr_skel **mskel; /* nmotions: each motion's own skeleton (borrowed;
                                     all equal to skel unless allow_mixed mixed them) */
    int ndof;            /* frame-vector length of that skeleton */
    int encoding;        /* MMAT_EULER or MMAT_SINCOS */
    int root_xz;         /* as built */
    int carry_ty;        /* as built: root TY carried too */
    double *carry;       /* n x ncarry column-major: frame-vector entries that are
                            not features (root TX, TZ unless root_xz), as loaded */
    int ncarry;
    int *carry_dof;      /* ncarry frame-vector indices of the carried entries */
    double *wrap_ref;    /* d entries: Euler rotational column j's reference mean
                            in degrees (0 for other columns and for sincos) */
} mmat;

/* Builds the matrix from nmotions >= 1 motions with equal fps (the caller
 * resamples first; a different fps is MR_EARG, as are nmotions < 1 and NULL
 * motions). ref: NULL for a training matrix; for a test matrix the training
 * matrix, whose encoding, channel map and wrap references are reused (its
 * skeleton layout must match, else MR_ESKEL; desc is then ignored except
 * allow_mixed). Returns 0 or a negative code (MR_ENOMEM, MR_EARG, MR_ESKEL)
 * with *err filled and *out zeroed. */
int mmat_build(const struct mr_motion *const *motions, int nmotions,
               const mmat_desc *desc, const mmat *ref, mmat *out, mr_err *err);

/* Decodes motion k's rows of a feature matrix Xhat (count[k] x d, row i of
 * the motion at Xhat[i + j*ldx] for column j, ldx >= count[k]) into a new
 * motion: features -> DOF values (sincos -> atan2 in degrees), every angle
 * wrapped to (-180, 180], carried DOFs copied from the original rows (so the
 * root path is the original). out gets motion k's own skeleton
 * (m->mskel[k], which is m->skel unless skeletons were mixed), fps = m->fps and a
 * copy of name (NULL: motion k's name); free it with motion_free. Returns 0
 * or MR_EARG (bad k / ldx / NULL) or MR_ENOMEM, *out zeroed on failure. */
int mmat_decode(const mmat *m, int k, const double *Xhat, int ldx,
                const char *name, struct mr_motion *out, mr_err *err);

/* 0 when skeletons a and b have the same DOF layout (the same bones, by
 * name, with the same DOFs in the same order: their frame vectors line up
 * and they may share one matrix with allow_mixed); otherwise the index of
 * the first differing bone + 1 (nbones + 1 when only the bone counts
 * differ). */
int mmat_layout_diff(const struct mr_skel *a, const struct mr_skel *b);

/* Frees everything m owns and zeroes it. NULL is a no-op. */
void mmat_free(mmat *m);

/* Wraps an angle in degrees into (-180, 180]. */
double mmat_wrap180(double deg);

#endif
