/* angle: angle arithmetic in degrees shared by the model (motion errors) and
 * the analysis (metrics, feature decoding).
 */
#ifndef MR_ANGLE_H
#define MR_ANGLE_H

/* Wraps an angle difference in degrees to (-180, 180]; a non-finite value is
 * returned as it is. */
double angle_wrap_deg(double d);

#endif
