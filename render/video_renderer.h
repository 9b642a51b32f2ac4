/* video_renderer: a video's frames drawn one at a time into memory, what
 * video_render (video.h) runs on its render thread; used alone by tests
 * and benchmarks.
 *
 *     video_renderer *r = NULL;
 *     if (video_renderer_create(&desc, &r, &err) < 0) goto fail;   // desc as for video_render
 *     for (int k = 0; k < video_renderer_frames(r); k++)
 *         if (video_renderer_draw(r, k, bgra, &err) < 0) goto fail;
 *     video_renderer_destroy(r);
 *
 * A renderer checks d as video_render does (video_check: the path and the
 * stills may be unset), computes once what the whole video shares (the
 * layout, the floor height, the figure size, the camera's track, angles
 * and distance, the floor table, the text, the figure atlas), makes the
 * OSMesa context current on the calling thread and draws output frame k
 * (0-based, < video_renderer_frames) into a caller buffer of
 * width*height*4 bytes: B,G,R,A, rows BOTTOM-UP (OpenGL order).
 * Ownership: the desc is copied, but the arrays it points to must outlive
 * the renderer. Not thread-safe; use it on one thread.
 */
#ifndef MR_RENDER_VIDEO_RENDERER_H
#define MR_RENDER_VIDEO_RENDERER_H

#include "render/video_desc.h"
#include "render/video_style.h"
#include "core/err.h"

typedef struct video_renderer video_renderer;

/* Returns 0 with *out set, or the code video_render would return (MR_EARG,
 * MR_ERANGE, MR_ENONFINITE for the desc; MR_ENOMEM, MR_EGL, MR_EFONT). */
int video_renderer_create(const video_desc *d, video_renderer **out, mr_err *err);

/* Output frames (video_output_frames of the desc); 0 for NULL. */
int video_renderer_frames(const video_renderer *r);

/* The frame size in pixels. */
void video_renderer_size(const video_renderer *r, int *width, int *height);

/* Draws output frame k into bgra. Returns 0, MR_EARG for k out of range or
 * a NULL buffer, MR_EGL / MR_EFONT for GL or text failures. */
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

/* Starts the OpenGL start-up (creating the OSMesa context and compiling
 * the shaders the renderer uses, ~0.3 s on llvmpipe) on a thread of its
 * own, so that a video_render called later finds it done: call it early,
 * e.g. before an analysis whose results the video shows. The framebuffers
 * are not made here: their size comes from the poses (the figure atlas,
 * video_renderer.c), so width x height is only checked as video_render
 * will check it (antialiasing changes nothing here). Best effort: a
 * failure there is met and reported by video_render. Returns 0, or -1 for
 * a size video_render would reject (0 included) or when no thread can be
 * started (nothing is then running). A second call while one runs is a
 * no-op. */
int video_prepare(int width, int height);

/* Waits for video_prepare's thread, if one runs. video_render (and
 * video_renderer_create) wait by themselves; call it when no video
 * follows, before exit. */
void video_prepare_wait(void);

#endif
