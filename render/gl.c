/* gl: see gl.h. */
#define GL_GLEXT_PROTOTYPES 1
#include "render/gl.h"

#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/mman.h>
#include <sys/resource.h>

/* The module-level context (see gl.h). OSMesa needs a colour buffer to make
 * the context current; all drawing goes to FBOs, so it stays tiny. */
static struct {
    OSMesaContext ctx;
    uint8_t osbuf[16 * 16 * 4];
    int width, height, samples, max_samples, generation;
    GLuint fbo_ms, rb_ms_color, rb_ms_depth;   /* multisample draw target, 0 when samples = 1 */
    GLuint fbo, rb_color, rb_depth;            /* single-sample target (resolve / direct) */
} g;

/* e (a glGetError code) as an error: MR_ENOMEM for GL_OUT_OF_MEMORY, MR_EGL
 * for any other; the message ends with what (printf format). */
#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
static int gl_error(GLenum e, mr_err *err, const char *fmt, ...)
{
    char what[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    if (e == GL_OUT_OF_MEMORY)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory (OpenGL) %s", what);
    return mr_err_set(err, MR_EGL, NULL, 0, "OpenGL error 0x%x %s", (unsigned)e, what);
}

int gl_check(mr_err *err, const char *what)
{
    GLenum e = glGetError();
    for (int i = 0; i < 8 && glGetError() != GL_NO_ERROR; i++) {}   /* a flag per kind of error */
    return e == GL_NO_ERROR ? 0 : gl_error(e, err, "%s", what);
}

static void free_targets(void)
{
    if (g.fbo_ms) glDeleteFramebuffers(1, &g.fbo_ms);
    if (g.rb_ms_color) glDeleteRenderbuffers(1, &g.rb_ms_color);
    if (g.rb_ms_depth) glDeleteRenderbuffers(1, &g.rb_ms_depth);
    if (g.fbo) glDeleteFramebuffers(1, &g.fbo);
    if (g.rb_color) glDeleteRenderbuffers(1, &g.rb_color);
    if (g.rb_depth) glDeleteRenderbuffers(1, &g.rb_depth);
    g.fbo_ms = g.rb_ms_color = g.rb_ms_depth = 0;
    g.fbo = g.rb_color = g.rb_depth = 0;
    g.width = g.height = g.samples = 0;
}

static GLuint make_rb(int samples, GLenum fmt, int w, int h)
{
    GLuint rb = 0;
    glGenRenderbuffers(1, &rb);
    glBindRenderbuffer(GL_RENDERBUFFER, rb);
    if (samples > 1)
        glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, fmt, w, h);
    else
        glRenderbufferStorage(GL_RENDERBUFFER, fmt, w, h);
    return rb;
}

static int make_fbo(GLuint *fbo, GLuint *color, GLuint *depth, int samples,
                    int w, int h, mr_err *err)
{
    glGenFramebuffers(1, fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, *fbo);
    *color = make_rb(samples, GL_RGBA8, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, *color);
    *depth = make_rb(samples, GL_DEPTH_COMPONENT24, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, *depth);
    GLenum e = glGetError();   /* GL_OUT_OF_MEMORY from the renderbuffers' storage */
    if (e != GL_NO_ERROR)
        return gl_error(e, err, "making a %dx%d framebuffer with %d samples", w, h, samples);
    GLenum st = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (st != GL_FRAMEBUFFER_COMPLETE)
        return mr_err_set(err, MR_EGL, NULL, 0,
                          "framebuffer %dx%d with %d samples is incomplete (status 0x%x)",
                          w, h, samples, (unsigned)st);
    return 0;
}

/* The address-space limit (RLIMIT_AS) in bytes, 0 when there is none. */
static size_t as_limit(void)
{
    struct rlimit rl;
    if (getrlimit(RLIMIT_AS, &rl) != 0 || rl.rlim_cur == RLIM_INFINITY) return 0;
    return rl.rlim_cur < 1 ? 1 : (size_t)rl.rlim_cur;
}

int gl_address_space_limited(void)
{
    return as_limit() != 0;
}

/* The room llvmpipe needs, measured (an OSMesa context, the figure shader
 * compiled and one frame drawn and read back, with PROT_NONE mappings
 * taking the rest of a limit): 25-30 MB besides the framebuffers at 64x64
 * and at 1280x720, the framebuffers (colour + depth, 8 bytes a pixel and
 * sample) once more at 4096x1024. With less, LLVM throws std::bad_alloc
 * (abort) or the GLSL compiler dereferences a failed allocation (SIGSEGV,
 * inside glCompileShader): it cannot be made to fail cleanly, so gl_begin
 * checks first, with about twice the room measured. */
#define GL_ROOM_BASE ((size_t)64 << 20)

/* 0 when `bytes` more of address space fit under the limit (probed with a
 * mapping that has no access and no backing store: the limit counts it
 * all the same), else MR_ENOMEM with a message. */
static int check_room(size_t bytes, const gl_target *t, mr_err *err)
{
    size_t limit = as_limit();
    void *p = limit ? mmap(NULL, bytes, PROT_NONE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0)
                    : NULL;
    if (p != MAP_FAILED) {
        if (p) munmap(p, bytes);
        return 0;
    }
    return mr_err_set(err, MR_ENOMEM, NULL, 0,
                      "out of memory: OpenGL (llvmpipe) needs about %zu MB more address space "
                      "for a %dx%d target than the limit (ulimit -v) of %zu MB leaves; raise it",
                      (bytes >> 20) + 1, t->width, t->height, limit >> 20);
}

/* The room to check before making the context or framebuffers of target t
 * with `samples` samples: GL_ROOM_BASE and the framebuffers twice (see
 * GL_ROOM_BASE); 0 without an address-space limit. */
static int room_for_targets(const gl_target *t, int samples, mr_err *err)
{
    if (!as_limit()) return 0;
    size_t px = (size_t)t->width * (size_t)t->height * 8;   /* colour + depth */
    size_t fb = px * (size_t)(1 + (samples > 1 ? samples : 0));
    return check_room(GL_ROOM_BASE + 2 * fb, t, err);
}

int gl_begin(const gl_target *t, mr_err *err)
{
    int ret = 0;
    if (!t || t->width < 1 || t->height < 1)
        return mr_err_set(err, MR_EARG, NULL, 0, "gl_begin: invalid target size");
    int samples = t->samples <= 1 ? 1 : t->samples, checked = 0;
    if (!g.ctx) {
        gl_preinit();
        if ((ret = room_for_targets(t, samples, err)) < 0)
            return ret;
        checked = 1;
        const int attrs[] = { OSMESA_FORMAT, OSMESA_BGRA, OSMESA_DEPTH_BITS, 0,
                              OSMESA_STENCIL_BITS, 0, OSMESA_PROFILE, OSMESA_COMPAT_PROFILE, 0 };
        g.ctx = OSMesaCreateContextAttribs(attrs, NULL);
        if (!g.ctx)
            return mr_err_set(err, MR_EGL, NULL, 0, "OSMesaCreateContextAttribs failed");
        g.generation++;
    }
    if (!OSMesaMakeCurrent(g.ctx, g.osbuf, GL_UNSIGNED_BYTE, 16, 16))
        return mr_err_set(err, MR_EGL, NULL, 0, "OSMesaMakeCurrent failed");
    if (!g.max_samples) {
        GLint ms = 1;
        glGetIntegerv(GL_MAX_SAMPLES, &ms);
        g.max_samples = ms < 1 ? 1 : ms;
    }
    if (samples > g.max_samples) samples = g.max_samples;
    if (g.width != t->width || g.height != t->height || g.samples != samples) {
        free_targets();
        if ((!checked && (ret = room_for_targets(t, samples, err)) < 0) ||
            (ret = make_fbo(&g.fbo, &g.rb_color, &g.rb_depth, 1, t->width, t->height, err)) < 0)
            goto fail;
        if (samples > 1 &&
            (ret = make_fbo(&g.fbo_ms, &g.rb_ms_color, &g.rb_ms_depth, samples,
                            t->width, t->height, err)) < 0)
            goto fail;
        g.width = t->width;
        g.height = t->height;
        g.samples = samples;
    }
    glBindFramebuffer(GL_FRAMEBUFFER, g.fbo);
    glViewport(0, 0, g.width, g.height);
    GLenum e = glGetError();
    if (e != GL_NO_ERROR) {
        ret = gl_error(e, err, "while setting up a %dx%d target", t->width, t->height);
        goto fail;
    }
    return 0;
fail:
    free_targets();
    return ret;
}

int gl_samples(void)
{
    return g.samples ? g.samples : 1;
}

void gl_bind(int ms)
{
    glBindFramebuffer(GL_FRAMEBUFFER, ms && g.samples > 1 ? g.fbo_ms : g.fbo);
}

void gl_resolve(const int rect[4])
{
    if (g.samples <= 1 || !g.fbo_ms) return;
    int x = 0, y = 0, w = g.width, h = g.height;
    if (rect) { x = rect[0]; y = rect[1]; w = rect[2]; h = rect[3]; }
    glDisable(GL_SCISSOR_TEST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, g.fbo_ms);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, g.fbo);
    glBlitFramebuffer(x, y, x + w, y + h, x, y, x + w, y + h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, g.fbo_ms);
}

int gl_read_bgra(uint8_t *out, mr_err *err)
{
    if (!g.ctx || !g.fbo)
        return mr_err_set(err, MR_EGL, NULL, 0, "gl_read_bgra without gl_begin");
    glBindFramebuffer(GL_FRAMEBUFFER, g.fbo);
    glFinish();
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glReadPixels(0, 0, g.width, g.height, GL_BGRA, GL_UNSIGNED_BYTE, out);
    return gl_check(err, "while reading pixels");
}

void gl_clear(void)
{
    glDisable(GL_SCISSOR_TEST);
    glClearColor(0, 0, 0, 0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

int gl_read_rects(const int (*rects)[4], int n, uint8_t *out, mr_err *err)
{
    if (!g.ctx || !g.fbo)
        return mr_err_set(err, MR_EGL, NULL, 0, "gl_read_rects without gl_begin");
    glBindFramebuffer(GL_FRAMEBUFFER, g.fbo);
    glFinish();
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    for (int i = 0; i < n; i++) {
        const int *r = rects[i];
        if (r[2] <= 0 || r[3] <= 0) continue;
        glReadPixels(r[0], r[1], r[2], r[3], GL_BGRA, GL_UNSIGNED_BYTE, out);
        out += (size_t)r[2] * (size_t)r[3] * 4;
    }
    return gl_check(err, "while reading pixels");
}

void gl_release(void)
{
    if (g.ctx) {
        glFinish();
        OSMesaMakeCurrent(NULL, NULL, 0, 0, 0);
    }
}

int gl_generation(void)
{
    return g.ctx ? g.generation : 0;
}

void gl_shutdown(void)
{
    if (!g.ctx) return;
    OSMesaMakeCurrent(g.ctx, g.osbuf, GL_UNSIGNED_BYTE, 16, 16);
    free_targets();
    OSMesaDestroyContext(g.ctx);
    g.ctx = NULL;
    g.max_samples = 0;
}

#define GL_STR_(x) #x
#define GL_STR(x) GL_STR_(x)

const char *gl_osmesa_version(void)
{
#ifdef OSMESA_PATCH_VERSION
    return GL_STR(OSMESA_MAJOR_VERSION) "." GL_STR(OSMESA_MINOR_VERSION) "." GL_STR(
        OSMESA_PATCH_VERSION);
#else
    return GL_STR(OSMESA_MAJOR_VERSION) "." GL_STR(OSMESA_MINOR_VERSION);
#endif
}
