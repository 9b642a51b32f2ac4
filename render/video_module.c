/* video_module: the table of the video wing's OSMesa and FFmpeg entry
 * points; see video_module.h. */
#include "render/video_module.h"

#include "render/encoder.h"
#include "render/gl.h"
#include "render/video.h"
#include "render/video_renderer.h"

static const video_module table = {
    .abi = VIDEO_MODULE_ABI,
    .desc_size = sizeof(video_desc),
    .render = video_render,
    .prepare = video_prepare,
    .prepare_wait = video_prepare_wait,
    .osmesa_version = gl_osmesa_version,
    .avcodec_version = enc_version_avcodec,
    .avformat_version = enc_version_avformat,
    .x264_version = enc_version_x264,
};

const video_module *video_module_get(void) { return &table; }
