/* encoder: BGRA frames in, H.264 (libx264) in an MP4 out, written atomically.
 *
 *     enc *e = NULL;
 *     if (enc_open(&(enc_desc){ .path = "out/a.mp4", .width = 1280, .height = 720, .fps = 30,
 *                               .crf = 23, .preset = "veryfast", .threads = 2 }, &e, &err) < 0)
 *         goto fail;
 *     for each frame: enc_write_bgra(e, pixels, &err);  // rows bottom-up
 *       (or, converting on another thread: enc_convert(e, pixels, f, &err)
 *        there, enc_write_frame(e, f, &err) here; see enc_frame)
 *     enc_finish(e, &err);      // flush, trailer, rename into place
 *     enc_close(&e);            // frees; removes the temporary if not finished
 *
 * Frames are B,G,R,A bytes, width*4 bytes per row, bottom row first (as
 * OpenGL reads them); swscale converts them to yuv420p (limited range,
 * bilinear; BT.709 for HD, height >= 720, else BT.601), flipping for free
 * through a negative stride. The stream is tagged with that matrix,
 * primaries and transfer (BT.709 or BT.601/SMPTE 170M); time base 1/fps; the MP4 is written with
 * movflags=+faststart. x264 runs a fixed number of slice threads (not frame
 * threads, whose output varied from run to run) so the same input gives the
 * same bytes.
 *
 * Atomic output: the file is written under fio_temp_name(path) (core/fileio.h)
 * and renamed to the final path by enc_finish. Ownership: enc_open
 * copies the path; the caller keeps the frame buffers.
 */
#ifndef MR_RENDER_ENCODER_H
#define MR_RENDER_ENCODER_H

#include <stddef.h>
#include <stdint.h>
#include "core/err.h"

/* Every field is required: the encoder has no defaults of its own (the
 * config's [video] section supplies them). A field left 0 or NULL is
 * MR_EARG, naming the field. */
typedef struct enc_desc {
    const char *path;     /* final MP4 path */
    int width, height;    /* pixels, even, ≥ 16 */
    double fps;           /* output frames per second, > 0; the stream's time base is 1/fps */
    int crf;              /* x264 constant rate factor, ≥ 1 (the config allows 1..51) */
    const char *preset;   /* one of enc_presets, e.g. "veryfast" */
    int threads;          /* x264 slice threads, ≥ 1: a fixed count, since x264's bytes depend on it */
} enc_desc;

typedef struct enc enc;

/* x264's presets, fastest first: the names enc_desc.preset (and the config's
 * [video] preset) may take. A list of string literals, so that the config can
 * check a name without linking the encoder; enc_presets is the same list,
 * NULL-terminated. */
#define ENC_PRESET_NAMES "ultrafast", "superfast", "veryfast", "faster", "fast", \
                         "medium", "slow", "slower", "veryslow", "placebo"
extern const char *const enc_presets[];

/* Opens the encoder and the temporary output. Returns 0, MR_EARG for a NULL
 * desc or path or a required field left unset, MR_ERANGE for odd or too
 * small sizes and negative fps / crf / threads, MR_ECONFIG for an unknown
 * preset, MR_EIO when the temporary file cannot be created, MR_EAV for
 * libav failures (message via av_err2str). On failure *out is untouched. */
int enc_open(const enc_desc *d, enc **out, mr_err *err);

/* 1 when a frame of this height is encoded and tagged BT.709 (HD: 720 rows
 * or more), 0 for BT.601. */
int enc_bt709(int height);

/* Converts and encodes one frame. Returns 0 or MR_EAV / MR_EIO. */
int enc_write_bgra(enc *e, const uint8_t *bgra_bottom_up, mr_err *err);

/* A frame in the encoder's own format (yuv420p), for a pipeline that
 * converts on one thread while another encodes: enc_convert fills it from
 * BGRA, enc_write_frame encodes it. enc_convert may run while
 * enc_write_frame works on another frame, but not beside enc_write_bgra or
 * another enc_convert (they share the converter). */
typedef struct enc_frame enc_frame;

/* Allocates a frame of e's size. Returns 0 or MR_ENOMEM. */
int enc_frame_alloc(const enc *e, enc_frame **out, mr_err *err);
void enc_frame_free(enc_frame **f);

/* Converts one BGRA frame (rows bottom-up) into f. Returns 0 or MR_EAV. */
int enc_convert(enc *e, const uint8_t *bgra_bottom_up, enc_frame *f, mr_err *err);

/* Encodes f as the next frame. f may be converted into again on return.
 * Returns 0 or MR_EAV / MR_EIO. */
int enc_write_frame(enc *e, enc_frame *f, mr_err *err);

/* Flushes the encoder, writes the trailer (faststart rewrite), closes and
 * renames the file into place. Returns 0 or MR_EAV / MR_EIO; on failure the
 * temporary stays for enc_close to remove. */
int enc_finish(enc *e, mr_err *err);

/* Frames written so far. */
int enc_frames(const enc *e);

/* Frees everything and nulls *e; if enc_finish did not succeed, the
 * temporary file is removed. NULL or *e NULL is a no-op. */
void enc_close(enc **e);

/* Versions of the encoding libraries the program runs with (for --version
 * and the manifest), each written into buf (cap bytes), truncated to fit:
 * libavcodec's and libavformat's "major.minor.micro" at run time
 * (avcodec_version(), avformat_version()), the former followed by FFmpeg's
 * release (av_version_info()). */
void enc_version_avcodec(char *buf, size_t cap);
void enc_version_avformat(char *buf, size_t cap);

/* libx264's build number (X264_BUILD, "164") and its file name, read from
 * the soname of the libx264 loaded into the process (libavcodec links it;
 * x264 has no version call and the program does not include x264.h):
 * "build 164 (libx264.so.164)". Returns 0, or -1 with "not loaded" in buf
 * when no libx264 is mapped (an FFmpeg built without it). */
int enc_version_x264(char *buf, size_t cap);

#endif
