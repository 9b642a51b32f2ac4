/* video: see video.h. */
#include "render/video.h"

#include "render/camera.h"
#include "render/encoder.h"
#include "render/gl.h"
#include "render/layout.h"
#include "render/pngw.h"
#include "render/ring.h"
#include "render/scene.h"
#include "render/video_renderer.h"
#include "core/clock.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The target video_prepare makes: small, since the figure atlas's size is
 * known only from the poses (atlas_plan); its renderbuffers are remade at
 * that size by the renderer. */
static const gl_target PREP_TARGET = { .width = 64, .height = 64, .samples = 1 };

/* ---- video_prepare: the GL start-up on a thread of its own -------------- */

static struct {
    pthread_t th;
    int running;
} prep;

/* Creates the context and draws one small panel with every layer the
 * renderer draws in GL (figure and ghost; its shadows are on the CPU), so
 * llvmpipe compiles those shader variants now; then leaves the context
 * current nowhere. Errors are left for video_render to meet and report. */
static void *prepare_main(void *arg)
{
    (void)arg;
    scene *sc = NULL;
    if (gl_begin(&PREP_TARGET, NULL) < 0 || scene_create(&sc, NULL) < 0) {
        gl_release();
        return NULL;
    }
    static const double joints[4][3] = { { 0, 90, 0 }, { 0, 140, 0 }, { 0, 165, 0 }, { 10, 40, 5 } };
    static const int parent[4] = { -1, 0, 1, 0 };
    double tgt[3] = { 0, 90, 0 };
    cam_view v;
    cam_look(tgt, 30, 12, 400, 40, 1.0, &v);
    int rect[4] = { 0, 0, 64, 64 };
    scene_panel sp = {
        .view = &v, .vp = { 0, 0, 64, 64 }, .scissor = { 0, 0, 64, 64 }, .floor_y = 0,
        .fig = { .joints = &joints[0][0], .njoints = 4, .parent = parent, .head_joint = 2,
                 .rgba = { 0.3f, 0.4f, 0.7f, 1 }, .scale_cm = 170 },
        .ghost = { .joints = &joints[0][0], .njoints = 4, .parent = parent, .head_joint = 2,
                   .rgba = { 0.9f, 0.5f, 0.1f, VIDEO_GHOST_ALPHA }, .scale_cm = 170 },
    };
    sp.layers = SCENE_FIGURES;   /* as the renderer draws (its shadows are on the CPU) */
    static uint8_t px[64 * 64 * 4];
    gl_bind(0);
    gl_clear();
    if (scene_draw_panel(sc, &sp, NULL) == 0)
        gl_read_rects((const int (*)[4])&rect, 1, px, NULL);
    scene_destroy(sc);
    gl_release();
    return NULL;
}

int video_prepare(int width, int height)
{
    if (prep.running) return 0;
    if (width < 16 || height < 16 || width > 8192 || height > 8192) return -1;
    gl_preinit();   /* sets the environment: before the thread starts */
    if (pthread_create(&prep.th, NULL, prepare_main, NULL) != 0) return -1;
    prep.running = 1;
    return 0;
}

void video_prepare_wait(void)
{
    if (!prep.running) return;
    pthread_join(prep.th, NULL);
    prep.running = 0;
}

int video_output_frames(int nframes, double src_fps, double fps)
{
    if (nframes < 1 || !(src_fps > 0) || !(fps > 0)) return 0;
    double dur = (nframes - 1) / src_fps;
    return (int)floor(dur * fps + 1e-9) + 1;
}

/* One %d (flags and width allowed), any number of %%, nothing else. */
static int pattern_ok(const char *p)
{
    int n = 0;
    for (; *p; p++) {
        if (*p != '%') continue;
        p++;
        if (*p == '%') continue;
        while (*p == '0' || *p == '-' || *p == '+' || *p == ' ') p++;
        while (*p >= '0' && *p <= '9') p++;
        if (*p != 'd') return 0;
        n++;
    }
    return n == 1;
}

/* A required field the descriptor left at 0 or NULL. */
static int unset(mr_err *err, const char *where, const char *field, const char *what)
{
    return mr_err_set(err, MR_EARG, where, 0, "video: %s is not set (%s)", field, what);
}

/* The encoder's and the camera's settings, which have no defaults here: the
 * config fills them in. */
static int validate_settings(const video_desc *d, mr_err *err)
{
    const char *where = d->path;
    if (d->crf == 0) return unset(err, where, "crf", "x264 constant rate factor, 1 to 51");
    if (!d->preset) return unset(err, where, "preset", "an x264 preset such as veryfast");
    if (d->threads == 0) return unset(err, where, "threads", "encoder threads, a fixed count");
    if (d->fov_deg == 0) return unset(err, where, "fov_deg", "the vertical field of view in degrees");
    if (d->crf < 1 || d->crf > 51)
        return mr_err_set(err, MR_ERANGE, where, 0, "crf %d is out of range (1 to 51)", d->crf);
    if (d->threads < 1 || d->threads > 64)
        return mr_err_set(err, MR_ERANGE, where, 0, "encoder threads %d out of range (1 to 64)", d->threads);
    if (d->camera_set && (!isfinite(d->azimuth_deg) || !(d->elevation_deg > -89.9 && d->elevation_deg < 89.9)))
        return mr_err_set(err, MR_ERANGE, where, 0, "camera elevation %g must be within (-90, 90) degrees",
                          d->elevation_deg);
    if (d->distance_cm < 0 || !isfinite(d->distance_cm) ||
        d->fov_deg < 0 || d->fov_deg >= 170 || !isfinite(d->fov_deg))
        return mr_err_set(err, MR_ERANGE, where, 0, "camera distance %g cm / fov %g degrees out of range",
                          d->distance_cm, d->fov_deg);
    return 0;
}

/* Panel count, joint arrays and roles. */
static int validate_panels(const video_desc *d, mr_err *err)
{
    const char *where = d->path;
    if (!d->panels || d->npanels < 1 || d->npanels > LAYOUT_MAX_PANELS)
        return mr_err_set(err, MR_ERANGE, where, 0, "%d panels: a video holds 1 to %d",
                          d->panels ? d->npanels : 0, LAYOUT_MAX_PANELS);
    size_t nv = (size_t)d->nframes * (size_t)d->njoints * 3;
    for (int i = 0; i < d->npanels; i++) {
        const video_panel *p = &d->panels[i];
        if (!p->joints) return mr_err_set(err, MR_EARG, where, 0, "panel %d has no joint positions", i + 1);
        if (p->role != VIDEO_ROLE_ORIGINAL && p->role != VIDEO_ROLE_RECON)
            return mr_err_set(err, MR_EARG, where, 0, "panel %d has an unknown role %d", i + 1, (int)p->role);
        for (int g = 0; g < 2; g++) {
            const double *a = g ? p->ghost : p->joints;
            if (!a) continue;
            for (size_t k = 0; k < nv; k++)
                if (!isfinite(a[k]))
                    return mr_err_set(err, MR_ENONFINITE, where, 0,
                                      "panel %d%s: frame %zu joint %zu is not finite", i + 1,
                                      g ? " (ghost)" : "", k / 3 / (size_t)d->njoints + 1,
                                      k / 3 % (size_t)d->njoints);
        }
    }
    return 0;
}

/* The still frames and their file pattern. */
static int validate_stills(const video_desc *d, mr_err *err)
{
    const char *where = d->path;
    if (d->nstills < 0 || (d->nstills > 0 && !d->stills))
        return mr_err_set(err, MR_EARG, where, 0, "stills: %d requested without indices", d->nstills);
    if (d->nstills == 0) return 0;
    if (!d->stills_pattern || !pattern_ok(d->stills_pattern))
        return mr_err_set(err, MR_EARG, where, 0, "stills pattern '%s' must hold exactly one %%d",
                          d->stills_pattern ? d->stills_pattern : "(none)");
    int nout = video_output_frames(d->nframes, d->src_fps, d->fps);
    for (int i = 0; i < d->nstills; i++)
        if (d->stills[i] < 0 || d->stills[i] >= nout)
            return mr_err_set(err, MR_ERANGE, where, 0, "still frame %d is outside the video's %d frames",
                              d->stills[i], nout);
    return 0;
}

int video_check(const video_desc *d, mr_err *err)
{
    int ret;
    if (!d) return mr_err_set(err, MR_EARG, NULL, 0, "video: no description");
    const char *where = d->path;
    if (!d->width || !d->height)
        return unset(err, where, d->width ? "height" : "width", "pixels, even, 16 to 8192");
    int W = d->width, H = d->height;
    if (W < 16 || H < 16 || W > 8192 || H > 8192)
        return mr_err_set(err, MR_ERANGE, where, 0, "video size %dx%d is out of range (16 to 8192)", W, H);
    if ((W & 1) || (H & 1))
        return mr_err_set(err, MR_ERANGE, where, 0,
                          "video size %dx%d: width and height must be even (H.264 yuv420p halves them)", W, H);
    if (!(d->src_fps > 0) || !isfinite(d->src_fps))
        return mr_err_set(err, MR_ERANGE, where, 0, "source frame rate %g must be positive", d->src_fps);
    if (d->fps == 0) return unset(err, where, "fps", "output frames per second");
    if (d->fps < 0 || !isfinite(d->fps) || d->fps > 240)
        return mr_err_set(err, MR_ERANGE, where, 0, "output frame rate %g is out of range (0 to 240)", d->fps);
    if (d->nframes < 1 || d->njoints < 1)
        return mr_err_set(err, MR_ERANGE, where, 0, "%d frames of %d joints: need at least one of each",
                          d->nframes, d->njoints);
    if (!d->parent) return mr_err_set(err, MR_EARG, where, 0, "video: no parent array");
    for (int j = 0; j < d->njoints; j++)
        if (d->parent[j] < -1 || d->parent[j] >= d->njoints || d->parent[j] == j)
            return mr_err_set(err, MR_EARG, where, 0, "joint %d has parent %d (of %d joints)",
                              j, d->parent[j], d->njoints);
    if (d->root_joint < 0 || d->root_joint >= d->njoints)
        return mr_err_set(err, MR_ERANGE, where, 0, "root joint %d is not one of the %d joints",
                          d->root_joint, d->njoints);
    if (d->head_joint < -1 || d->head_joint >= d->njoints)
        return mr_err_set(err, MR_ERANGE, where, 0, "head joint %d is not one of the %d joints",
                          d->head_joint, d->njoints);
    if ((ret = validate_panels(d, err)) < 0 || (ret = validate_settings(d, err)) < 0) return ret;
    return validate_stills(d, err);
}

/* ---- video_render: the render thread (the caller) and the encode thread */

/* Saves frame k (just drawn into b) as every still asked for it. */
static int save_stills(const video_desc *d, int W, int H, int k, const unsigned char *b, mr_err *err)
{
    for (int i = 0; i < d->nstills; i++) {
        if (d->stills[i] != k) continue;
        char name[4096];
        int nl = snprintf(name, sizeof name, d->stills_pattern, k + d->stills_number_base);
        if (nl < 0 || (size_t)nl >= sizeof name)
            return mr_err_set(err, MR_EARG, NULL, 0, "stills pattern gives a path longer than %zu bytes",
                              sizeof name - 1);
        int ret = pngw_write_bgra(name, b, W, H, 1, err);
        if (ret < 0) return ret;
    }
    return 0;
}

/* Reports done of total frames encoded since t0 (seconds, mr_now_s). */
static void report(const video_desc *d, int done, int total, double t0)
{
    double el = mr_now_s() - t0, fps = el > 0 ? done / el : 0;
    d->progress(&(video_progress){ .done = done, .total = total, .fps = fps,
                                   .eta_s = fps > 0 ? (total - done) / fps : 0 }, d->progress_ud);
}

/* Draws every frame into b, saves the stills, converts the frame into the
 * ring (swscale, ~2.5 ms a frame at 1280x720, on this thread, off the
 * encoder's: the encode thread's time per frame is then x264's alone, and
 * this thread, which draws a frame in under half the encoder's time,
 * absorbs it) and hands it to the encode thread. Stops early, returning
 * 0, when the encoder has failed (ring_finish reports it). */
static int render_frames(const video_desc *d, video_renderer *r, enc *e, ring *q, unsigned char *b,
                         double t0, mr_err *err)
{
    int ret, W, H, nout = video_renderer_frames(r);
    video_renderer_size(r, &W, &H);
    for (int k = 0; k < nout; k++) {
        if (d->cancel && *d->cancel)
            return mr_err_set(err, MR_EINTR, NULL, 0, "interrupted: '%s' not written", d->path);
        int done;
        enc_frame *f = ring_next(q, &done);
        if (!f) return 0;
        if ((ret = video_renderer_draw(r, k, b, err)) < 0 || (ret = save_stills(d, W, H, k, b, err)) < 0 ||
            (ret = enc_convert(e, b, f, err)) < 0)
            return ret;
        ring_push(q);
        if (d->progress && (k % 8 == 0)) report(d, done, nout, t0);
    }
    return 0;
}

int video_render(const video_desc *d, mr_err *err)
{
    int ret, W, H, nout;
    video_renderer *r = NULL;
    enc *e = NULL;
    ring *q = NULL;
    unsigned char *b = NULL;   /* the frame being drawn; converted into the ring */
    if (!d) return mr_err_set(err, MR_EARG, NULL, 0, "video: no description");
    if (!d->path || !d->path[0]) return mr_err_set(err, MR_EARG, NULL, 0, "video: no output path");
    if ((ret = video_renderer_create(d, &r, err)) < 0) return ret;   /* checks the rest of d */
    video_renderer_size(r, &W, &H);
    nout = video_renderer_frames(r);
    if ((ret = enc_open(&(enc_desc){ .path = d->path, .width = W, .height = H, .fps = d->fps,
                                     .crf = d->crf, .preset = d->preset, .threads = d->threads },
                        &e, err)) < 0)
        goto fail;
    if (!(b = malloc((size_t)W * (size_t)H * 4))) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "video: out of memory");
        goto fail;
    }
    if ((ret = ring_start(e, W, H, nout, &q, err)) < 0) goto fail;
    double t0 = mr_now_s();
    if ((ret = render_frames(d, r, e, q, b, t0, err)) < 0 || (ret = ring_finish(q, err)) < 0 ||
        (ret = enc_finish(e, err)) < 0)
        goto fail;
    if (d->progress) report(d, nout, nout, t0);
    ret = 0;
fail:
    ring_destroy(q);   /* stops the encode thread before the encoder goes */
    enc_close(&e);     /* removes the temporary unless finished */
    free(b);
    video_renderer_destroy(r);
    return ret;
}
