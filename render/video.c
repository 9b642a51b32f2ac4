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
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- video_render: the render thread (the caller) and the encode thread */

/* Saves frame k (just drawn into b) as every still asked for it, and as
 * the poster. */
static int save_stills(const video_desc *d, int W, int H, int k, const unsigned char *b, mr_err *err)
{
    if (d->poster_path && d->poster_frame == k) {
        int ret = pngw_write_bgra(d->poster_path, b, W, H, 1, err);
        if (ret < 0) return ret;
    }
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
                         double t0, video_stats *st, mr_err *err)
{
    int ret, W, H, nout = video_renderer_frames(r);
    video_renderer_size(r, &W, &H);
    for (int k = 0; k < nout; k++) {
        if (d->cancel && *d->cancel)
            return mr_err_set(err, MR_EINTR, NULL, 0, "interrupted: '%s' not written", d->path);
        int done;
        enc_frame *f = ring_next(q, &done);
        if (!f) return 0;
        double ta = mr_now_s();
        if ((ret = video_renderer_draw(r, k, b, err)) < 0 || (ret = save_stills(d, W, H, k, b, err)) < 0)
            return ret;
        double tb = mr_now_s();
        if ((ret = enc_convert(e, b, f, err)) < 0)
            return ret;
        st->draw_s += tb - ta;
        st->convert_s += mr_now_s() - tb;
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
    video_stats st = {0};
    double tw = mr_now_s();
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
    st.setup_s = t0 - tw;
    if ((ret = render_frames(d, r, e, q, b, t0, &st, err)) < 0 || (ret = ring_finish(q, err)) < 0)
        goto fail;
    double tf = mr_now_s();
    if ((ret = enc_finish(e, err)) < 0)
        goto fail;
    if (d->progress) report(d, nout, nout, t0);
    st.flush_s = mr_now_s() - tf;
    st.encode_s = ring_encode_seconds(q);
    st.frames = nout;
    st.wall_s = mr_now_s() - tw;
    if (d->stats) *d->stats = st;
    ret = 0;
fail:
    ring_destroy(q);   /* stops the encode thread before the encoder goes */
    enc_close(&e);     /* removes the temporary unless finished */
    free(b);
    video_renderer_destroy(r);
    return ret;
}
