/* encoder: see encoder.h. */
#define _GNU_SOURCE /* dl_iterate_phdr */
#include "render/encoder.h"
#include "core/fileio.h"

#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/opt.h>
#include <libavutil/imgutils.h>
#include <libswscale/swscale.h>
#include <stdio.h>
#include <stdlib.h>
#include <errno.h>
#include <link.h>
#include <string.h>
#include <unistd.h>

struct enc {
    AVFormatContext *oc;
    AVCodecContext *c;
    AVStream *st;
    AVFrame *frame;
    AVPacket *pkt;
    struct SwsContext *sws;
    int width, height, nframes, finished, opened_io, header;
    char *path, *tmp;
};

const char *const enc_presets[] = { ENC_PRESET_NAMES, NULL };

static int av_fail(mr_err *err, int code, int averr, const char *what, const char *path)
{
    return mr_err_set(err, code, path, 0, "%s: %s", what, av_err2str(averr));
}

/* A required field the descriptor left at 0 or NULL. */
static int unset(mr_err *err, const char *path, const char *field, const char *what)
{
    return mr_err_set(err, MR_EARG, path, 0, "encoder: %s is not set (%s)", field, what);
}

/* Every field must be filled in (the config does it); nothing defaults here. */
static int check_desc(const enc_desc *d, mr_err *err)
{
    if (!d || !d->path || !d->path[0])
        return mr_err_set(err, MR_EARG, NULL, 0, "enc_open: no output path");
    if (!d->width || !d->height)
        return unset(err, d->path, d->width ? "height" : "width", "pixels, even, at least 16");
    if (d->width < 16 || d->height < 16 || (d->width & 1) || (d->height & 1))
        return mr_err_set(err, MR_ERANGE, d->path, 0,
                          "video size %dx%d: width and height must be even and at least 16 (yuv420p halves them)",
                          d->width, d->height);
    if (d->fps == 0) return unset(err, d->path, "fps", "output frames per second");
    if (d->crf == 0) return unset(err, d->path, "crf", "x264 constant rate factor, 1 to 51");
    if (!d->preset) return unset(err, d->path, "preset", "an x264 preset such as veryfast");
    if (d->threads == 0) return unset(err, d->path, "threads", "a fixed count, so output is reproducible");
    if (!(d->fps > 0) || d->crf < 0 || d->threads < 0)
        return mr_err_set(err, MR_ERANGE, d->path, 0, "encoder: fps %g, crf %d, threads %d: each must be positive",
                          d->fps, d->crf, d->threads);
    /* x264 reports an unknown preset on stderr by itself before libavcodec
     * hooks its logger, so check the name here. */
    for (int i = 0; enc_presets[i]; i++)
        if (!strcmp(d->preset, enc_presets[i])) return 0;
    return mr_err_set(err, MR_ECONFIG, NULL, 0,
                      "x264 preset '%s' is unknown (ultrafast, superfast, veryfast, faster, fast, "
                      "medium, slow, slower, veryslow, placebo)", d->preset);
}

/* The MP4 muxer on the temporary file, its one video stream and the
 * libx264 context (mux.c's add_stream): size, rate, pixel format, slice
 * threads and the colour tags: limited range, BT.709 for HD (enc_bt709),
 * BT.601 below. */
int enc_bt709(int height) { return height >= 720; }

static int add_stream(enc *e, const enc_desc *d, const AVCodec **codec, mr_err *err)
{
    int r;
    *codec = avcodec_find_encoder_by_name("libx264");
    if (!*codec) return mr_err_set(err, MR_EAV, NULL, 0, "libx264 encoder not available in libavcodec");
    if ((r = avformat_alloc_output_context2(&e->oc, NULL, "mp4", e->tmp)) < 0 || !e->oc)
        return av_fail(err, MR_EAV, r, "cannot create an MP4 muxer", d->path);
    e->st = avformat_new_stream(e->oc, NULL);
    e->c = avcodec_alloc_context3(*codec);
    e->pkt = av_packet_alloc();
    if (!e->st || !e->c || !e->pkt) return mr_err_set(err, MR_ENOMEM, NULL, 0, "enc_open: out of memory");

    AVRational rate = av_d2q(d->fps, 100000);
    AVCodecContext *c = e->c;
    c->width = d->width;
    c->height = d->height;
    c->pix_fmt = AV_PIX_FMT_YUV420P;
    c->time_base = av_inv_q(rate);
    c->framerate = rate;
    c->sample_aspect_ratio = (AVRational){ 1, 1 };
    c->thread_count = d->threads;
    /* Slice threads, not x264's default frame threads: with frame threads
     * and its threaded lookahead, x264 0.164 wrote different bytes for the
     * same frames from run to run (3 outcomes in 12 runs at 320x180), and
     * they hold frames in flight, which a 79-frame video pays for twice. */
    c->thread_type = FF_THREAD_SLICE;
    c->color_range = AVCOL_RANGE_MPEG;
    int hd = enc_bt709(d->height);
    c->colorspace = hd ? AVCOL_SPC_BT709 : AVCOL_SPC_SMPTE170M;
    c->color_primaries = hd ? AVCOL_PRI_BT709 : AVCOL_PRI_SMPTE170M;
    c->color_trc = hd ? AVCOL_TRC_BT709 : AVCOL_TRC_SMPTE170M;
    if (e->oc->oformat->flags & AVFMT_GLOBALHEADER)
        c->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    return 0;
}

/* Opens libx264 with the preset and crf, copies its parameters to the
 * stream, and makes the frame and the BGRA → yuv420p converter (mux.c's
 * open_video). */
static int open_video(enc *e, const enc_desc *d, const AVCodec *codec, mr_err *err)
{
    int r;
    AVCodecContext *c = e->c;
    if ((r = av_opt_set(c->priv_data, "preset", d->preset, 0)) < 0)
        return mr_err_set(err, MR_ECONFIG, NULL, 0, "x264 preset '%s': %s", d->preset, av_err2str(r));
    char crf[16];
    snprintf(crf, sizeof crf, "%d", d->crf);
    if ((r = av_opt_set(c->priv_data, "crf", crf, 0)) < 0)
        return av_fail(err, MR_ECONFIG, r, "x264 crf", NULL);
    if ((r = avcodec_open2(c, codec, NULL)) < 0)
        return av_fail(err, MR_EAV, r, "cannot open libx264", NULL);
    if ((r = avcodec_parameters_from_context(e->st->codecpar, c)) < 0)
        return av_fail(err, MR_EAV, r, "codec parameters", NULL);
    e->st->time_base = c->time_base;
    e->st->avg_frame_rate = c->framerate;

    if (!(e->frame = av_frame_alloc())) return mr_err_set(err, MR_ENOMEM, NULL, 0, "enc_open: out of memory");
    e->frame->format = AV_PIX_FMT_YUV420P;
    e->frame->width = d->width;
    e->frame->height = d->height;
    if ((r = av_frame_get_buffer(e->frame, 0)) < 0)
        return av_fail(err, MR_ENOMEM, r, "frame buffer", NULL);
    e->sws = sws_getContext(d->width, d->height, AV_PIX_FMT_BGRA, d->width, d->height,
                            AV_PIX_FMT_YUV420P, SWS_BILINEAR, NULL, NULL, NULL);
    if (!e->sws) return mr_err_set(err, MR_EAV, NULL, 0, "cannot create the swscale context");
    /* Source full-range RGB, destination limited range in the matrix the
     * stream is tagged with (BT.709 for HD, else BT.601), so pixels and tags agree. */
    int cs = enc_bt709(d->height) ? SWS_CS_ITU709 : SWS_CS_ITU601;
    sws_setColorspaceDetails(e->sws, sws_getCoefficients(cs), 1, sws_getCoefficients(cs), 0, 0,
                             1 << 16, 1 << 16);
    return 0;
}

/* Opens the temporary file and writes the MP4 header (+faststart: the
 * trailer moves the index to the front). */
static int open_io(enc *e, mr_err *err)
{
    int r;
    if ((r = avio_open(&e->oc->pb, e->tmp, AVIO_FLAG_WRITE)) < 0)
        return mr_err_set(err, MR_EIO, e->path, 0, "cannot write the video: %s", av_err2str(r));
    e->opened_io = 1;
    AVDictionary *opts = NULL;
    av_dict_set(&opts, "movflags", "+faststart", 0);
    r = avformat_write_header(e->oc, &opts);
    av_dict_free(&opts);
    if (r < 0) return av_fail(err, MR_EAV, r, "cannot write the MP4 header", e->path);
    e->header = 1;
    return 0;
}

int enc_open(const enc_desc *d, enc **out, mr_err *err)
{
    int ret;
    const AVCodec *codec = NULL;
    if (!out) return mr_err_set(err, MR_EARG, NULL, 0, "enc_open: no output path");
    if ((ret = check_desc(d, err)) < 0) return ret;
    enc *e = calloc(1, sizeof *e);
    if (!e) return mr_err_set(err, MR_ENOMEM, NULL, 0, "enc_open: out of memory");
    e->width = d->width;
    e->height = d->height;
    size_t plen = strlen(d->path);
    e->path = malloc(plen + 1);
    e->tmp = malloc(plen + 64);
    if (!e->path || !e->tmp) { ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "enc_open: out of memory"); goto fail; }
    memcpy(e->path, d->path, plen + 1);
    if (fio_temp_name(d->path, e->tmp, plen + 64) < 0) {
        ret = mr_err_set(err, MR_EARG, d->path, 0, "cannot form a temporary name");
        goto fail;
    }
    /* Library code never prints: silence libav's and x264's informational
     * logging unless the program chose a level of its own. */
    if (av_log_get_level() == AV_LOG_INFO) av_log_set_level(AV_LOG_QUIET);
    if ((ret = add_stream(e, d, &codec, err)) < 0 || (ret = open_video(e, d, codec, err)) < 0 ||
        (ret = open_io(e, err)) < 0)
        goto fail;
    *out = e;
    return 0;
fail:
    enc_close(&e);
    return ret;
}

/* Sends frame (NULL flushes) and writes every packet the encoder hands back. */
static int drain(enc *e, AVFrame *frame, mr_err *err)
{
    int r = avcodec_send_frame(e->c, frame);
    if (r < 0) return av_fail(err, MR_EAV, r, "x264 rejected a frame", e->path);
    for (;;) {
        r = avcodec_receive_packet(e->c, e->pkt);
        if (r == AVERROR(EAGAIN) || r == AVERROR_EOF) return 0;
        if (r < 0) return av_fail(err, MR_EAV, r, "x264 encoding failed", e->path);
        av_packet_rescale_ts(e->pkt, e->c->time_base, e->st->time_base);
        e->pkt->stream_index = e->st->index;
        r = av_interleaved_write_frame(e->oc, e->pkt);   /* takes the packet's data; pkt is blank after */
        if (r < 0) return mr_err_set(err, MR_EIO, e->path, 0, "cannot write the video: %s", av_err2str(r));
    }
}

struct enc_frame {
    AVFrame *f;
};

int enc_frame_alloc(const enc *e, enc_frame **out, mr_err *err)
{
    enc_frame *f = calloc(1, sizeof *f);
    if (f) f->f = av_frame_alloc();
    if (f && f->f) {
        f->f->format = AV_PIX_FMT_YUV420P;
        f->f->width = e->width;
        f->f->height = e->height;
        if (av_frame_get_buffer(f->f, 0) == 0) {
            *out = f;
            return 0;
        }
    }
    enc_frame_free(&f);
    return mr_err_set(err, MR_ENOMEM, NULL, 0, "encoder: out of memory for a frame");
}

void enc_frame_free(enc_frame **pf)
{
    if (!pf || !*pf) return;
    av_frame_free(&(*pf)->f);
    free(*pf);
    *pf = NULL;
}

static int convert(enc *e, const uint8_t *bgra, AVFrame *f, mr_err *err)
{
    /* libavcodec drops its reference before avcodec_send_frame returns
     * (drain takes every packet), so this copies only if it did not. */
    int r = av_frame_make_writable(f);
    if (r < 0) return av_fail(err, MR_EAV, r, "frame not writable", e->path);
    int stride = e->width * 4;
    /* Bottom-up rows: start at the last row, walk backwards. */
    const uint8_t *src[4] = { bgra + (size_t)(e->height - 1) * (size_t)stride, NULL, NULL, NULL };
    const int srcs[4] = { -stride, 0, 0, 0 };
    sws_scale(e->sws, src, srcs, 0, e->height, f->data, f->linesize);
    return 0;
}

int enc_convert(enc *e, const uint8_t *bgra, enc_frame *f, mr_err *err)
{
    return convert(e, bgra, f->f, err);
}

/* Encodes f as the next frame and writes what x264 hands back. */
static int write_next(enc *e, AVFrame *f, mr_err *err)
{
    f->pts = e->nframes++;
    return drain(e, f, err);
}

int enc_write_frame(enc *e, enc_frame *f, mr_err *err)
{
    return write_next(e, f->f, err);
}

int enc_write_bgra(enc *e, const uint8_t *bgra, mr_err *err)
{
    int r = convert(e, bgra, e->frame, err);
    return r < 0 ? r : write_next(e, e->frame, err);
}

int enc_finish(enc *e, mr_err *err)
{
    int ret, r;
    if ((ret = drain(e, NULL, err)) < 0) return ret;
    if ((r = av_write_trailer(e->oc)) < 0)
        return mr_err_set(err, MR_EIO, e->path, 0, "cannot finish the MP4: %s", av_err2str(r));
    e->header = 0;
    if ((r = avio_closep(&e->oc->pb)) < 0)
        return mr_err_set(err, MR_EIO, e->path, 0, "cannot close the video: %s", av_err2str(r));
    e->opened_io = 0;
    if (rename(e->tmp, e->path) != 0)
        return mr_err_set(err, MR_EIO, e->path, 0, "cannot rename the finished video into place: %s",
                          strerror(errno));
    e->finished = 1;
    return 0;
}

int enc_frames(const enc *e)
{
    return e ? e->nframes : 0;
}

void enc_close(enc **pe)
{
    if (!pe || !*pe) return;
    enc *e = *pe;
    if (e->oc) {
        if (e->opened_io) avio_closep(&e->oc->pb);
        avformat_free_context(e->oc);
    }
    if (!e->finished && e->tmp) remove(e->tmp);   /* never created: harmless */
    avcodec_free_context(&e->c);
    av_frame_free(&e->frame);
    av_packet_free(&e->pkt);
    sws_freeContext(e->sws);
    free(e->path);
    free(e->tmp);
    free(e);
    *pe = NULL;
}

/* ---- versions ------------------------------------------------------------ */

void enc_version_avcodec(char *buf, size_t cap)
{
    unsigned v = avcodec_version();
    snprintf(buf, cap, "%u.%u.%u (FFmpeg %s)", v >> 16, (v >> 8) & 0xff, v & 0xff,
             av_version_info());
}

void enc_version_avformat(char *buf, size_t cap)
{
    unsigned v = avformat_version();
    snprintf(buf, cap, "%u.%u.%u", v >> 16, (v >> 8) & 0xff, v & 0xff);
}

/* dl_iterate_phdr's callback: the first object whose file name holds
 * "libx264.so." copied into the buffer of ud. */
typedef struct x264_find {
    char *buf;
    size_t cap;
    int found;
} x264_find;

static int find_x264(struct dl_phdr_info *info, size_t size, void *ud)
{
    (void)size;
    x264_find *f = ud;
    const char *name = info->dlpi_name ? strrchr(info->dlpi_name, '/') : NULL;
    name = name ? name + 1 : info->dlpi_name;
    if (!name || strncmp(name, "libx264.so.", 11) != 0)
        return 0;
    int build = atoi(name + 11);
    snprintf(f->buf, f->cap, "build %d (%s)", build, name);
    f->found = 1;
    return 1;
}

int enc_version_x264(char *buf, size_t cap)
{
    x264_find f = {.buf = buf, .cap = cap};
    dl_iterate_phdr(find_x264, &f);
    if (!f.found)
        snprintf(buf, cap, "not loaded");
    return f.found ? 0 : -1;
}
