/* metrics: reconstruction errors from two arrays of the same shape.
 *
 * Pure functions over plain numbers: metrics never calls forward kinematics;
 * the caller hands it angles (degrees) or joint positions (any length unit,
 * the result is in the same unit). No allocation, no failure: n == 0 or
 * nframes * njoints == 0 gives 0. NULL arrays are allowed only with a zero
 * count.
 *
 *     double rms_deg = metrics_angle_rms_deg(x, xhat, n);
 *     double rms, mpjpe;
 *     metrics_positions(P, Q, nframes, njoints, &rms, &mpjpe);
 */
#ifndef MR_METRICS_H
#define MR_METRICS_H

#include <stddef.h>

/* sqrt(mean((a-b)^2)) over n values. */
double metrics_rms(const double *a, const double *b, size_t n);

/* RMS of angle differences in degrees, each difference wrapped to
 * (-180, 180] first: 179 vs -179 is 2 degrees apart, not 358. */
double metrics_angle_rms_deg(const double *a, const double *b, size_t n);

/* P, Q: nframes x njoints x 3 (frame-major, xyz interleaved).
 * *rms = sqrt(mean over frames and joints of |p-q|^2);
 * *mean = mean over frames and joints of |p-q| (MPJPE).
 * Either out-pointer may be NULL. */
void metrics_positions(const double *P, const double *Q, int nframes, int njoints,
                       double *rms, double *mean);

/* The same over joints first .. njoints - 1 of each frame only (first = 1
 * leaves the root out). */
void metrics_positions_from(const double *P, const double *Q, int nframes, int njoints, int first,
                            double *rms, double *mean);

#endif
