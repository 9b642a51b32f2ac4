/* camera: where the virtual camera looks, and the projection it uses.
 *
 * A camera orbits a target point at an azimuth, elevation and distance, with
 * a vertical field of view. The target follows the motion's root on the floor
 * plane: cam_track_compute smooths the root's (x, z) path once over the whole
 * motion with a centred moving average (±window seconds, default 1 s,
 * narrowed symmetrically near the ends so the target never lags), so the
 * gait's side-to-side sway does not shake the view, and keeps the target
 * height constant (no vertical bob). A fixed camera looks at the mean root.
 *
 *     cam_track tr = {0};
 *     cam_track_compute(&(cam_track_desc){ .joints = j, .nframes = n,
 *         .njoints = 31, .root = 0, .src_fps = 120 }, &tr, &err);
 *     double tgt[3]; cam_track_at(&tr, 12.5, tgt);     // source frame 12.5
 *     cam_view v; cam_look(tgt, 30, 15, 450, 40, 16.0/9, &v);
 *     double px, py; cam_project(&v, joint, 640, 360, &px, &py);
 *     cam_track_free(&tr);
 *
 * Units: centimetres, degrees, world Y up. Azimuth 0° puts the camera on the
 * +Z side of the target looking towards -Z; 90° puts it on +X. Elevation is
 * above the horizon. Matrices are column-major 4×4 as OpenGL wants them.
 * Ownership: a cam_track owns its arrays; cam_track_free releases them.
 */
#ifndef MR_RENDER_CAMERA_H
#define MR_RENDER_CAMERA_H

#include "core/err.h"

typedef struct cam_track_desc {
    const double *joints;   /* nframes × njoints × 3, world cm (as video_panel.joints) */
    int nframes, njoints;
    int root;               /* joint to follow */
    double src_fps;         /* frames per second of joints, > 0 */
    double window_s;        /* half-width of the moving average in seconds; 0 → 1 */
    int fixed;              /* 1 → the target is the mean root for every frame */
    double height;          /* target height above the floor in cm; 0 → mean root height */
    double floor_y;         /* floor height, used with height */
} cam_track_desc;

typedef struct cam_track {
    int n;          /* source frames */
    double *x, *z;  /* smoothed target per source frame */
    double y;       /* constant target height */
} cam_track;

/* Computes the target path. Returns 0, MR_EARG for a bad desc, MR_ENOMEM. */
int cam_track_compute(const cam_track_desc *d, cam_track *out, mr_err *err);

/* The target at fractional source frame s (clamped to [0, n-1]), linearly
 * interpolated. */
void cam_track_at(const cam_track *t, double s, double target[3]);

/* Frees the arrays and zeroes *t; NULL or an empty track is a no-op. */
void cam_track_free(cam_track *t);

typedef struct cam_view {
    double eye[3], target[3];
    double view[16], proj[16];  /* column-major */
    double fov_deg, aspect;
} cam_view;

/* Builds the view and projection matrices for a camera at the given angles
 * (degrees), distance (cm, > 0), vertical field of view (degrees) and
 * viewport aspect (width / height). Near and far planes follow the distance. */
void cam_look(const double target[3], double azimuth_deg, double elevation_deg,
              double distance_cm, double fov_deg, double aspect, cam_view *v);

/* Shifts the image by (dx, dy) in normalised device units (2 = the whole
 * viewport; +dy moves the picture up), e.g. to centre the figure in the part
 * of a panel not covered by its label band. cam_project follows. */
void cam_shift(cam_view *v, double dx_ndc, double dy_ndc);

/* Projects world point p into a viewport of vp_w × vp_h pixels: *x from the
 * left edge, *y from the TOP edge, in pixels (pixel centres at +0.5).
 * Returns 0, or -1 when p is behind the camera (x, y then untouched). */
int cam_project(const cam_view *v, const double p[3], double vp_w, double vp_h,
                double *x, double *y);

/* The distance (cm) at which a sphere of radius_cm around the target fits in
 * the view with the given vertical fov (degrees) and aspect, with margin
 * (e.g. 1.1 for 10 % room). */
double cam_fit_distance(double radius_cm, double fov_deg, double aspect, double margin);

#endif
