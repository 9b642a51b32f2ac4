/* video: joint positions in, a labelled multi-panel H.264/MP4 out.
 *
 * The render wing's front door. The caller hands over one or more panels of
 * joint positions (world centimetres, Y up) that share one skeleton topology
 * (a parent-index array), and gets an MP4 whose panels show each motion as a
 * shaded 3-D figure on a checkered floor, under a title line with the running
 * time. Rendering (OSMesa, see gl.h) and encoding (libx264, see encoder.h)
 * run on two threads over a small ring of frames: the render thread draws
 * a frame and converts it to the encoder's yuv420p, the encode thread only
 * encodes.
 *
 *     video_panel p[2] = {
 *         { .label = "original", .role = VIDEO_ROLE_ORIGINAL, .joints = orig },
 *         { .label = "PCA r=5",  .role = VIDEO_ROLE_RECON,    .joints = rec  },
 *     };
 *     mr_err err = {0};
 *     if (video_render(&(video_desc){ .path = "out/07_01.mp4", .src_fps = 120,
 *                          .nframes = n, .njoints = 31, .parent = parent,
 *                          .panels = p, .npanels = 2, .title = "07_01" },
 *                      &err) < 0)
 *         fprintf(stderr, "%s\n", err.msg);
 *
 * The camera, the floor height and the figure size come from one reference
 * panel, the first with VIDEO_ROLE_ORIGINAL (else panel 1), and are shared
 * by all panels; the floor is computed once per video (the lowest joint of
 * the reference motion over all frames, minus the joint-sphere radius, so
 * the lowest sphere just touches it). Azimuth is in the world frame: 0° puts
 * the camera on the +Z side of the target looking towards -Z, 90° on +X.
 * Without camera_set the renderer picks a three-quarter front view of the
 * direction of travel (60° off it) at 12° elevation. The floor and the
 * contact shadows are computed on the CPU (floor.h); GL draws only the
 * figures, inside the rectangle around each. Antialiasing is analytic: the
 * figure shader writes each pixel's coverage of the outline (scene.h), so
 * it costs about what hard edges cost; it replaced 2×2 supersampling of the
 * rectangles (four times the pixels to rasterise, read back and average).
 *
 * Ownership: video_render only reads the desc and the arrays it points to;
 * they must stay valid for the duration of the call. Nothing is retained.
 * Outputs are atomic: the MP4 (and every still PNG) is written under a
 * temporary name in the same folder and renamed when complete; on any failure
 * the temporary is removed and nothing appears under the final name.
 * Library code never prints: progress goes through the callback only.
 */
#ifndef MR_RENDER_VIDEO_H
#define MR_RENDER_VIDEO_H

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
} video_panel;

/* Progress report: done of total output frames encoded, the running output
 * rate in frames per second and the estimated seconds left. */
typedef struct video_progress { int done, total; double fps, eta_s; } video_progress;

typedef struct video_desc {
    const char *path;       /* final MP4 path; written under a temporary name in the same folder and renamed when complete */
    int width, height;      /* pixels; 0 → 1280 × 720; odd sizes: MR_ERANGE with a clear message */
    double fps;             /* output rate, 0 → 30; source frames resampled by time (linear interpolation of joints) */
    double src_fps;         /* rate of the joint arrays (120 for CMU); must be > 0 */
    int nframes, njoints;   /* frames and joints per frame in every joints/ghost array; both ≥ 1 */
    const int *parent;      /* njoints entries, -1 for the root; parent[j] < njoints */
    int root_joint;         /* joint the camera follows (0) */
    int head_joint;         /* drawn larger; -1 none (0 is a valid joint, so set -1 explicitly) */
    const video_panel *panels; int npanels;   /* 1..12 */
    int rows, cols;         /* grid; 0 → automatic (suiting 16:9); rows*cols must hold npanels */
    const char *title;      /* e.g. "07_01 (held out)"; the running time / frame number is added by the renderer; NULL none */
    int camera_fixed;       /* 0 → follows the root smoothly (no gait jitter), 1 → fixed on the motion's mean root */
    int camera_set;         /* 1: azimuth/elevation used as given (0° is a valid angle); 0: renderer defaults */
    double azimuth_deg, elevation_deg, distance_cm, fov_deg;  /* degrees / cm; distance/fov 0 → automatic framing / default fov */
    int crf;                /* x264 constant rate factor; 0 → 23 */
    const char *preset;     /* x264 preset; NULL → "veryfast" */
    int threads;            /* encoder threads, 0 → 2 (fixed, so output is byte-reproducible) */
    int no_antialias;       /* 1 → hard outlines (no faster since antialiasing is analytic) */
    const int *stills; int nstills;   /* output frame indices to also save as PNG (out-of-range: MR_ERANGE) */
    const char *stills_pattern;       /* printf pattern with one %d, e.g. "out/x/still_%04d.png"; written atomically */
    int stills_number_base;           /* the %d gets index + this (0: 0-based index; 1: 1-based frame number) */
    void (*progress)(const video_progress *p, void *ud); void *progress_ud;  /* called every few frames; NULL none. Library code never prints. */
    const volatile sig_atomic_t *cancel; /* non-NULL: read before every frame; once non-zero the video
                                            stops with MR_EINTR and leaves no file (e.g. set by a SIGINT handler) */
} video_desc;

/* Renders and encodes the whole video described by d. Returns 0 on success,
 * or a negative MR_E* code with err (if non-NULL) filled: MR_EARG for a NULL
 * or inconsistent desc, MR_ERANGE for odd or non-positive sizes and panel
 * counts outside 1..12, MR_EGL for OSMesa failures, MR_EFONT for text,
 * MR_EAV for libav failures, MR_EIO when the output cannot be written.
 * On failure no file exists under d->path (a previous file there is kept). */
int video_render(const video_desc *d, mr_err *err);

/* Starts the OpenGL start-up (creating the OSMesa context and compiling
 * the shaders the renderer uses, ~0.3 s on llvmpipe) on a thread of its
 * own, so that a video_render called later finds it done: call it early,
 * e.g. before an analysis whose results the video shows. The framebuffers
 * are not made here: their size comes from the poses (the figure atlas,
 * video.c), so width x height (0 → 1280 × 720) is only checked as
 * video_render will check it (antialiasing changes nothing here). Best effort: a failure there is
 * met and reported by video_render. Returns 0, or -1 for a size
 * video_render would reject or when no thread can be started (nothing is
 * then running). A second call while one runs is a no-op. */
int video_prepare(int width, int height);

/* Waits for video_prepare's thread, if one runs. video_render (and
 * video_renderer_create) wait by themselves; call it when no video
 * follows, before exit. */
void video_prepare_wait(void);

/* The number of output frames video_render writes for nframes source frames
 * at src_fps resampled to fps (0 → 30): the duration is kept, i.e.
 * floor((nframes-1)/src_fps * fps) + 1. Returns 0 for invalid arguments. */
int video_output_frames(int nframes, double src_fps, double fps);

/* ---- lower level: the frame renderer alone (tests, benchmarks) -----------
 * video_render is video_renderer_* and enc_convert on one thread plus
 * enc_write_frame on another.
 * A renderer validates d like video_render (path and stills may be unset),
 * makes the OSMesa context current on the calling thread and draws output
 * frame k (0-based, < video_renderer_frames) into a caller buffer of
 * width*height*4 bytes: B,G,R,A, rows BOTTOM-UP (OpenGL order). The desc's
 * arrays must outlive the renderer. Not thread-safe; use it on one thread. */
typedef struct video_renderer video_renderer;

int video_renderer_create(const video_desc *d, video_renderer **out, mr_err *err);
int video_renderer_frames(const video_renderer *r);
void video_renderer_size(const video_renderer *r, int *width, int *height);
int video_renderer_draw(video_renderer *r, int k, unsigned char *bgra, mr_err *err);

/* Where world point p (cm) lands in output frame k when drawn in panel i,
 * with exactly the renderer's camera and layout: *x, *y in pixels from the
 * frame's top-left corner. Returns 0, or -1 when p is behind the camera or
 * k / i are out of range. */
int video_project(const video_renderer *r, int k, int panel, const double p[3],
                  double *x, double *y);

/* The joint positions panel i shows at output frame k (njoints × 3, cm,
 * resampled by time); NULL when out of range. Valid until the next call. */
const double *video_renderer_pose(video_renderer *r, int k, int panel);

/* The floor height (cm) used for the whole video. */
double video_renderer_floor(const video_renderer *r);

/* NULL is a no-op. */
void video_renderer_destroy(video_renderer *r);

#endif
