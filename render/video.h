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
 *     if (video_render(&(video_desc){ .path = "out/07_01.mp4", .width = 1280, .height = 720,
 *                          .fps = 30, .src_fps = 120, .nframes = n, .njoints = 31,
 *                          .parent = parent, .head_joint = 16, .panels = p, .npanels = 2,
 *                          .title = "07_01", .fov_deg = 35, .crf = 23,
 *                          .preset = "veryfast", .threads = 2 }, &err) < 0)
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
 * it costs about what hard edges cost. video_renderer.h draws the frames
 * alone (tests, benchmarks).
 *
 * Ownership: video_render only reads the desc and the arrays it points to;
 * they must stay valid for the duration of the call. Nothing is retained.
 * Outputs are atomic: the MP4 (and every still PNG) is written under a
 * temporary name in the same folder and renamed when complete; on any failure
 * the temporary is removed and nothing appears under the final name.
 * Library code never prints: progress goes through the callback only.
 *
 * The descriptor and its checks are in video_desc.h; the GL start-up
 * (video_prepare) and drawing frames alone are in video_renderer.h.
 */
#ifndef MR_RENDER_VIDEO_H
#define MR_RENDER_VIDEO_H

#include "core/err.h"
#include "render/video_desc.h"

/* Renders and encodes the whole video described by d. Returns 0 on success,
 * or a negative MR_E* code with err (if non-NULL) filled: MR_EARG for a NULL
 * or inconsistent desc or a required field left unset, MR_ERANGE for odd
 * or out-of-range sizes, rates and settings and panel counts outside
 * 1..12, MR_EGL for OSMesa failures, MR_EFONT for text, MR_EAV for libav
 * failures, MR_EIO when the output cannot be written, MR_EINTR when
 * cancelled.
 * On failure no file exists under d->path (a previous file there is kept). */
int video_render(const video_desc *d, mr_err *err);

#endif
