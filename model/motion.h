/* motion: a motion is nframes frame vectors for one skeleton, at a frame rate.
 *
 *     mr_motion m = {0};
 *     if (amc_load("data/cmu/subjects/07/07_01.amc", skel, 120, &m, &err) < 0) ...
 *     double *frame5 = m.data + 5 * skel->ndof;
 *     mr_motion half = {0};
 *     motion_resample(&m, 60, &half, &err);
 *     motion_free(&half); motion_free(&m);
 *
 * A motion does not own its skeleton: keep the skeleton alive as long as the
 * motion. Values are angles in DEGREES and translations in skeleton length
 * units, whatever the file used.
 */
#ifndef MR_MOTION_H
#define MR_MOTION_H

#include "core/err.h"
#include "model/skel.h"

typedef struct mr_motion {
    char *name;           /* trial name, file stem e.g. "07_01"; owned */
    const mr_skel *skel;  /* not owned */
    int nframes;
    double fps;           /* 120 for CMU */
    double *data;         /* nframes x skel->ndof, frame-major: frame f at data + f*ndof.
                             Angles always in DEGREES (RADIANS files converted on load),
                             translations in skeleton length units. owned */
    int first_frame;      /* number of the first frame in the source file (AMC: usually 1) */
} mr_motion;

/* Frees data and name and zeroes *m. NULL is a no-op; a zeroed motion is fine. */
void motion_free(mr_motion *m);

/* Fills *m with a zero-filled motion of nframes frames (nframes >= 0) for s,
 * a copy of name (NULL -> ""), fps > 0. On failure *m is zeroed and MR_ENOMEM
 * or MR_EARG is returned. */
int motion_alloc(mr_motion *m, const mr_skel *s, const char *name, int nframes,
                 double fps, mr_err *err);

/* Resample by time to `fps` (linear interpolation; for rotational DOFs
 * interpolate along the shorter way round +-180 degrees), duration preserved:
 * out frame k is at time k/fps, k = 0..floor((nframes-1)/in_fps*fps). Works
 * for any ratio. *out is a new motion (caller frees with motion_free); it must
 * not be `in`. An interpolated angle is the earlier key plus a fraction of
 * the shorter difference, not renormalised: between 170 and -170 it may be
 * 175, 180 or 185. Returns 0, MR_EARG (fps <= 0, empty input) or
 * MR_ENOMEM; on failure *out is zeroed. */
int motion_resample(const mr_motion *in, double fps, mr_motion *out, mr_err *err);

/* Forward kinematics of every frame of m into a new nframes x nbones x 3
 * array (frame-major, cm, Y up, as skel_fk; the caller frees). With path
 * non-NULL (same skeleton and frame count), path's root TX/TZ replace m's
 * first, so that an error against the original scores the pose, not the
 * path. NULL when out of memory. */
double *motion_fk(const mr_motion *m, const mr_motion *path);

/* RMS in degrees over every rotational DOF value of a and b (same skeleton
 * and frame count), each difference wrapped to (-180, 180]; 0 when there
 * are none. */
double motion_angle_rms(const mr_motion *a, const mr_motion *b);

#endif
