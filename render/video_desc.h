/* video_desc: what a comparison video is made of, as video_render
 * (video.h) and video_renderer_create (video_renderer.h) take it: panels of
 * joint positions sharing one skeleton topology, the frame size and rate,
 * the camera, the encoder's settings, stills and progress; and the checks
 * both run on it before drawing anything.
 *
 * No defaults: the descriptor comes filled in (the config supplies every
 * value). A required field left 0 or NULL (width, height, fps, fov_deg,
 * crf, preset, threads) is MR_EARG with a message naming it. Where 0 is a
 * value, it keeps its meaning: distance_cm 0 frames the motion
 * automatically, rows/cols 0 choose the grid, camera_set 0 the view.
 */
#ifndef MR_RENDER_VIDEO_DESC_H
#define MR_RENDER_VIDEO_DESC_H

#include <signal.h>

#include "core/err.h"

/* Which figure colour a panel uses: the original in slate blue, a
 * reconstruction in orange. */
typedef enum video_role { VIDEO_ROLE_ORIGINAL = 0, VIDEO_ROLE_RECON } video_role;

typedef struct video_panel {
    const char *label;      /* e.g. "PCA r=5   pos RMS 2.31 cm" (UTF-8); NULL or "" for none */
    video_role role;        /* picks the figure colour */
    const double *joints;   /* nframes × njoints × 3, world cm, Y up: frame f joint j at joints[(f*njoints + j)*3] */
    const double *ghost;    /* optional second figure (same layout) drawn translucent in this panel (overlay mode), NULL for none */
    const double *frame_err;/* optional nframes values (cm, e.g. the position RMS over joints per frame):
                               drawn as an error-over-time strip along the panel's bottom with a cursor at
                               the current frame, every strip on the scale of the largest; NULL none */
    const double *joint_err;/* optional nframes × njoints errors (cm): each joint and the bone to it
                               coloured from the panel's shade (0) to red (VIDEO_JOINT_ERR_FULL_CM); NULL none */
} video_panel;

/* The per-joint error (cm) drawn fully red (video_panel.joint_err). */
#define VIDEO_JOINT_ERR_FULL_CM 15.0

/* Which side of the body a joint is on, from its name: -1 left, 1 right,
 * 0 neither. CMU ASF names ("lfemur", "rhumerus": 'l'/'r' and a limb bone;
 * "lowerback" and "root" are neither), BVH names ("LeftUpLeg",
 * "RightHand", "LHipJoint", "LThumb": Left/Right or L/R before a capital)
 * and "l_"/"r_" prefixes. */
int video_joint_side(const char *name);

/* Progress report: done of total output frames encoded, the running output
 * rate in frames per second and the estimated seconds left. */
typedef struct video_progress { int done, total; double fps, eta_s; } video_progress;

/* Where a video's time went (video_desc.stats), seconds: the set-up (the
 * renderer: GL context, fonts, floor, layout; the encoder opened), the
 * render thread's drawing (stills included) and conversion to yuv420p,
 * the encode thread's x264 time, the flush (delayed frames, the MP4's
 * trailer), and the whole call. */
typedef struct video_stats {
    double setup_s, draw_s, convert_s, encode_s, flush_s, wall_s;
    int frames;
} video_stats;

typedef struct video_desc {
    const char *path;       /* final MP4 path; written under a temporary name in the same folder and renamed when complete */
    int width, height;      /* pixels, required, 16 to 8192; odd sizes: MR_ERANGE with a clear message */
    double fps;             /* output rate, required, up to 240; source frames resampled by time (linear interpolation of joints) */
    double src_fps;         /* rate of the joint arrays (120 for CMU); must be > 0 */
    int nframes, njoints;   /* frames and joints per frame in every joints/ghost array; both ≥ 1 */
    const int *parent;      /* njoints entries, -1 for the root; parent[j] < njoints */
    int root_joint;         /* joint the camera follows (0) */
    int head_joint;         /* drawn larger; -1 none (0 is a valid joint, so set -1 explicitly) */
    const signed char *side;/* optional njoints entries (video_joint_side): left limbs in a light shade of
                               the panel's colour, right limbs in a dark one; NULL → one colour */
    const video_panel *panels; int npanels;   /* 1..12 */
    int rows, cols;         /* grid; 0 → automatic (suiting 16:9); rows*cols must hold npanels */
    const char *title;      /* e.g. "07_01 (held out)"; the running time / frame number is added by the renderer; NULL none */
    int camera_fixed;       /* 0 → follows the root smoothly (no gait jitter), 1 → fixed on the motion's mean root */
    int camera_set;         /* 1: azimuth/elevation used as given (0° is a valid angle); 0: the automatic
                               view, 60° off the direction of travel at 12° elevation */
    double azimuth_deg, elevation_deg;   /* degrees, world frame (see above) */
    double distance_cm;     /* camera to target, cm; 0 → automatic framing (the motion fills the panel) */
    double fov_deg;         /* vertical field of view, degrees, required, below 170 */
    int crf;                /* x264 constant rate factor, required, 1 to 51 */
    const char *preset;     /* x264 preset, required: one of enc_presets (encoder.h) */
    int threads;            /* encoder threads, required, 1 to 64 (fixed, so output is byte-reproducible) */
    int no_antialias;       /* 1 → hard outlines (no faster since antialiasing is analytic) */
    const int *stills; int nstills;   /* output frame indices to also save as PNG (out-of-range: MR_ERANGE) */
    const char *stills_pattern;       /* printf pattern with one %d, e.g. "out/x/still_%04d.png"; written atomically */
    int stills_number_base;           /* the %d gets index + this (0: 0-based index; 1: 1-based frame number) */
    const char *poster_path;          /* non-NULL: output frame poster_frame also saved as this PNG */
    int poster_frame;                 /* (a poster for a page that shows the video; out-of-range: MR_ERANGE) */
    void (*progress)(const video_progress *p, void *ud); void *progress_ud;  /* called every few frames; NULL none. Library code never prints. */
    video_stats *stats;               /* non-NULL: filled with where the time went (a successful call) */
    const volatile sig_atomic_t *cancel; /* non-NULL: read before every frame; once non-zero the video
                                            stops with MR_EINTR and leaves no file (e.g. set by a SIGINT handler) */
} video_desc;

/* The most output frames a video may have (about 39 hours at 60 fps): a
 * longer one is MR_ERANGE in video_check, never an int overflow. */
#define VIDEO_MAX_FRAMES 8388608

/* The number of output frames video_render writes for nframes source frames
 * at src_fps resampled to fps: the duration is kept, i.e.
 * floor((nframes-1)/src_fps * fps) + 1. Returns 0 for invalid arguments
 * (nframes < 1, a rate not > 0) and when the count would be over
 * VIDEO_MAX_FRAMES (computed in double, so no rate makes it overflow). */
int video_output_frames(int nframes, double src_fps, double fps);

/* Checks d as video_render does before drawing anything, except that the
 * path may be unset (video_renderer_create's check). Returns 0 or the
 * code video_render would return, with err filled. */
int video_check(const video_desc *d, mr_err *err);

#endif
