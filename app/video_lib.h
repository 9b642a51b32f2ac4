/* video_lib: the video module (render/video_module.h), loaded only by runs
 * that draw a video or a still, and by --version.
 *
 * The module is `../lib/mocaprender/video.so` from the folder of the
 * running binary (out/bin/ -> out/lib/mocaprender/, and the same under
 * `make install`'s PREFIX). A binary linked with render/ statically (the
 * tests, the fault-injection binary) uses its own table and loads nothing.
 *
 *     video_lib_start(1280, 720, &err);     // early: load + GL start-up on a thread
 *     ... the analysis ...
 *     const video_module *vm = video_lib_get(&err);   // waits; NULL + err on failure
 *     vm->render(&desc, &err);
 *     video_lib_finish();                   // before exit
 *
 * Main thread only (the loading thread is its own).
 */
#ifndef MR_APP_VIDEO_LIB_H
#define MR_APP_VIDEO_LIB_H

#include "core/err.h"
#include "render/video_module.h"

/* Starts loading the module on a thread, which then starts the OpenGL
 * start-up of a width x height video (vm->prepare). Returns 0, or MR_EIO
 * with err filled when the module is not there (nothing started), so that
 * a run stops before the work whose video it cannot draw; a failure to
 * load it is reported by video_lib_get. A second call returns the first's
 * result. */
int video_lib_start(int width, int height, mr_err *err);

/* The module, loaded (waiting for video_lib_start's thread, or loading it
 * here); NULL with err set (MR_EIO: the module's path and dlerror's reason,
 * and what to do) when it cannot be loaded. */
const video_module *video_lib_get(mr_err *err);

/* The module if it is loaded and ready, else NULL (never waits or loads):
 * for the versions of a run's manifest, which name the video libraries
 * only when the run used them. */
const video_module *video_lib_loaded(void);

/* Waits for every thread video_lib_start started (the loading and the
 * module's GL start-up). Call before exit; harmless when nothing ran. */
void video_lib_finish(void);

#endif
