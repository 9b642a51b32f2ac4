/* gl: the one OSMesa context of the process and its offscreen framebuffers.
 *
 * OSMesa (llvmpipe) renders without any display. The context is the one
 * documented module-level object of the render wing: it is created on the
 * first gl_begin() and kept for the rest of the run (creating a context costs
 * tens of milliseconds and llvmpipe compiles its shaders per context);
 * gl_shutdown() releases it (tests call it so leak checkers stay quiet).
 *
 *     gl_begin(&(gl_target){ .width = 1280, .height = 720, .samples = 4 }, &err);
 *     ... draw with plain OpenGL (compatibility profile) ...
 *     gl_read_bgra(pixels, &err);   // width*height*4 bytes, rows bottom-up
 *
 * Drawing goes to framebuffer objects of the target's size: a single-sample
 * one (colour + depth), always, which gl_read_bgra reads; and with
 * samples > 1 a multisample one (colour + depth renderbuffers) that
 * gl_resolve blits into the single-sample one, for the whole frame or for
 * rectangles only. The video renderer (video_renderer.c) uses a
 * single-sample target instead: the floor is computed on the CPU (floor.h)
 * and GL draws only the rectangles around the figures, each into a slot of
 * an atlas target just large enough for them (gl_clear, gl_read_rects),
 * antialiased by the figure shader's own coverage (scene.h), since on
 * llvmpipe 4x MSAA costs 7.0 ms CPU per 1280x720 six-panel frame, and its
 * clear + resolve of a whole 1280x720 frame about 10 ms by itself.
 * Pixels come back as bytes B,G,R,A per pixel, bottom row first (GL order).
 *
 * Threads: the context is current on the thread that called gl_begin; all
 * gl_* calls and drawing must come from that thread until it calls
 * gl_release; the next gl_begin, on any thread, takes it. Not reentrant.
 */
#ifndef MR_RENDER_GL_H
#define MR_RENDER_GL_H

#include <stdint.h>
#include "core/err.h"

typedef struct gl_target {
    int width, height;   /* pixels, ≥ 1 */
    int samples;         /* MSAA samples; ≤ 1 → none; clamped to GL_MAX_SAMPLES */
} gl_target;

/* The process-wide settings made before the first context, once: glibc's
 * heap trim threshold (see TOOLCHAIN.md), and llvmpipe rasterising on the
 * thread that draws (LP_NUM_THREADS=0) unless the environment already sets
 * LP_NUM_THREADS (gl_preinit.c says why). It sets an environment variable, so call
 * it before starting threads that may read the environment or create the
 * context (video_prepare does); gl_begin calls it too. */
void gl_preinit(void);

/* 1 when the process runs under an address-space limit (RLIMIT_AS). */
int gl_address_space_limited(void);

/* Makes the context current (creating it on first use, after gl_preinit),
 * makes sure the framebuffers have the requested size and sample count
 * (re-created only when they change) and binds the single-sample one for
 * drawing. Returns 0 or MR_EGL / MR_ENOMEM with err filled.
 * Under an address-space limit (RLIMIT_AS) it first checks that the context
 * (when it makes it) and the framebuffers will fit, with the room llvmpipe
 * needs to compile its shaders and draw (gl.c, GL_ROOM_BASE): llvmpipe
 * aborts or crashes where an allocation fails, so with too little room this
 * fails with MR_ENOMEM instead, naming the limit. */
int gl_begin(const gl_target *t, mr_err *err);

/* 0 when no OpenGL error is pending, else MR_ENOMEM (GL_OUT_OF_MEMORY) or
 * MR_EGL with a message ending in `what`; clears the pending errors. */
int gl_check(mr_err *err, const char *what);

/* The sample count of the multisample target (1 when there is none). */
int gl_samples(void);

/* Binds the multisample framebuffer (ms = 1, if there is one) or the
 * single-sample one (ms = 0) for drawing. */
void gl_bind(int ms);

/* Resolves the multisample framebuffer into the single-sample one inside
 * rect {x, y, w, h} (GL pixels, bottom-up), or everywhere when rect is NULL.
 * A no-op without multisampling. Leaves the multisample target bound. */
void gl_resolve(const int rect[4]);

/* Waits for rendering (glFinish) and reads the single-sample target as
 * B,G,R,A bytes, bottom row first, into out (width*height*4 bytes, owned by
 * the caller). Returns 0 or MR_EGL. Leaves the single-sample target bound. */
int gl_read_bgra(uint8_t *out, mr_err *err);

/* Clears colour and depth of the whole bound framebuffer to transparent
 * black and the far plane. On llvmpipe this is the fast clear (tile by
 * tile, at memory speed); a clear with a scissor smaller than the
 * framebuffer draws a quad through the fragment pipeline instead, several
 * times slower per pixel, so the renderer clears whole targets only. */
void gl_clear(void);

/* Like gl_read_bgra for n rectangles only: the pixels of rect i
 * {x, y, w, h} (GL pixels, bottom-up) go to out one rectangle after the
 * other, each packed (w pixels a row, bottom row first), so out needs the
 * sum of w*h*4 bytes. One wait for rendering, then the reads. Rects with w
 * or h <= 0 are skipped (take no room). Returns 0 or MR_EGL. */
int gl_read_rects(const int (*rects)[4], int n, uint8_t *out, mr_err *err);

/* Finishes pending work and makes the context current on no thread, so
 * another thread's gl_begin can take it (video_prepare creates it on a
 * thread of its own). A no-op without a context. */
void gl_release(void);

/* A counter that changes whenever a new context is created (0 before the
 * first), so modules holding GL objects (textures) know when to re-create
 * them. */
int gl_generation(void);

/* Destroys the framebuffers and the context; the next gl_begin creates a new
 * one. A no-op when there is none. */
void gl_shutdown(void);

/* The OSMesa API version the program was built against ("11.2.0", from
 * GL/osmesa.h's OSMESA_*_VERSION): OSMesa has no run-time version query
 * short of making a context and reading GL_VERSION, too costly for
 * --version. A string constant. */
const char *gl_osmesa_version(void);

#endif
