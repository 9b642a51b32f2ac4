/* video_module: the video wing's OSMesa and FFmpeg part behind one table.
 *
 * OSMesa (with LLVM) and FFmpeg (with x264 and its codecs) are about 150
 * shared libraries; loading and relocating them takes ~0.11 s, which every
 * run paid even when it drew no video. So the part of render/ that needs
 * them (video.c and what it calls: gl, scene, encoder, the renderer) is
 * also built as a shared module, `lib/mocaprender/video.so` beside the
 * binary's `bin/`, linked with OSMesa and FFmpeg and exporting only
 * video_module_get; the program (app/video_lib.h) loads it when a run draws
 * a video or a still, or prints --version. A program linked with render/
 * statically (the tests, the fault-injection binary) finds
 * video_module_get in itself and loads nothing.
 *
 *     const video_module *vm = video_module_get();
 *     vm->prepare(1280, 720);            // video_prepare
 *     ret = vm->render(&desc, &err);     // video_render
 *
 * Every entry is the function of the same name in render/ (see video.h,
 * video_renderer.h, gl.h, encoder.h); abi and desc_size tell a module built
 * from other sources, whose table must not be used.
 */
#ifndef MR_RENDER_VIDEO_MODULE_H
#define MR_RENDER_VIDEO_MODULE_H

#include <stddef.h>

#include "core/err.h"
#include "render/video_desc.h"

/* Changes whenever the table below or video_desc changes shape. */
#define VIDEO_MODULE_ABI 2

typedef struct video_module {
    int abi;                  /* VIDEO_MODULE_ABI of the module's build */
    size_t desc_size;         /* sizeof (video_desc) there */
    int (*render)(const video_desc *d, mr_err *err);   /* video_render */
    int (*prepare)(int width, int height);             /* video_prepare */
    void (*prepare_wait)(void);                        /* video_prepare_wait */
    const char *(*osmesa_version)(void);               /* gl_osmesa_version */
    void (*avcodec_version)(char *buf, size_t cap);    /* enc_version_avcodec */
    void (*avformat_version)(char *buf, size_t cap);   /* enc_version_avformat */
    int (*x264_version)(char *buf, size_t cap);        /* enc_version_x264 */
} video_module;

/* The module's table (static, never freed). The one symbol the shared
 * module exports; dlsym looks it up by this name. */
#define VIDEO_MODULE_SYMBOL "video_module_get"
__attribute__((visibility("default"))) const video_module *video_module_get(void);

#endif
