/* gl_preinit: the process-wide settings made before the first OSMesa
 * context (see gl.h). Apart from gl.c, which needs OSMesa, so that the
 * program can make them before it loads the video module on a thread of
 * its own (app/video_lib.c): setenv must not run beside threads that read
 * the environment, and here it runs before any is started. */
#include "render/gl.h"

#include <malloc.h>
#include <stdlib.h>

void gl_preinit(void)
{
    static int done;
    if (done) return;
    done = 1;
    /* llvmpipe allocates and frees megabytes per frame; without this,
     * glibc returns them to the kernel each time (2-3.6x slower). */
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
    /* llvmpipe hands each frame's triangles to rasteriser threads of its
     * own (one per core by default). The video's frames are a few hundred
     * small quads in an atlas of a few tiles, and the handing over and back
     * cost more CPU than the threads saved: on the drawing thread, rendering
     * alone took 3.7-4.3 ms of CPU a frame against 4.4-4.8 at the same
     * speed, and in the video pipeline, where x264's threads and the two of
     * ours already keep both cores busy, whole against encoding alone went
     * from 93.4, 94.6, 99.7 % to 104.7, 102.9, 99.8 % (bench_render, three
     * interleaved pairs, medians of five rounds). A user's setting stays. */
    setenv("LP_NUM_THREADS", "0", 0);
}
