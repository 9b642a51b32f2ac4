/* video_prepare: the GL start-up on a thread of its own (video_prepare,
 * video_prepare_wait; declared in video_renderer.h). */
#include "render/video_renderer.h"

#include "render/camera.h"
#include "render/gl.h"
#include "render/scene.h"

#include <pthread.h>
#include <stdint.h>
#include <stddef.h>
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
    /* Under an address-space limit the start-up waits for the renderer,
     * which makes the context after the analysis: running beside it, the
     * two would race for the room left, and llvmpipe crashes where an
     * allocation fails (gl.h, gl_begin). */
    if (gl_address_space_limited()) return 0;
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
