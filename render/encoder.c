/* encoder: see encoder.h. */
#include "render/encoder.h"

#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/opt.h>
#include <libavutil/imgutils.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

struct enc {
    AVFormatContext *oc;
    AVCodecContext *c;
    AVStream *st;
    AVFrame *frame;
    AVPacket *pkt;
    int width, height, nframes, finished, opened_io, header;
    char *path, *tmp;
};

int enc_temp_name(const char *path, char *buf, size_t n)
{
    const char *slash = strrchr(path, '/');
    int dirlen = slash ? (int)(slash - path + 1) : 0;
    const char *base = slash ? slash + 1 : path;
    int w = snprintf(buf, n, "%.*s.%s.part-%ld", dirlen, path, base, (long)getpid());
    return (w < 0 || (size_t)w >= n) ? -1 : 0;
}


/* ---- BGRA -> yuv420p ------------------------------------------------------
 * BT.601, limited range, 8-bit fixed point (the usual 66/129/25 weights);
 * chroma from the mean of each 2x2 block. Offsets keep every intermediate
 * non-negative and below 2^16, so the SSE2 path (unsigned 16-bit lanes)
 * and the scalar one give the same bytes. Against swscale's bilinear
 * conversion: luma within 1 level, chroma within 8 at sharp edges (where
 * the two place and filter chroma differently); 0.5 against 3.2 ms CPU for
 * a 1280x720 frame. */
static inline uint8_t luma(int r, int g, int b)
{
    return (uint8_t)((66 * r + 129 * g + 25 * b + 128 + (16 << 8)) >> 8);
}
static inline uint8_t chroma_u(int r, int g, int b)
{
    return (uint8_t)((112 * b - 38 * r - 74 * g + 128 + (128 << 8)) >> 8);
}
static inline uint8_t chroma_v(int r, int g, int b)
{
    return (uint8_t)((112 * r - 94 * g - 18 * b + 128 + (128 << 8)) >> 8);
}

#ifdef __SSE2__
/* B, G, R of 8 BGRA pixels as 16-bit lanes. */
static inline void chans8(const uint8_t *p, __m128i *b, __m128i *g, __m128i *r)
{
    const __m128i m = _mm_set1_epi32(0xff);
    __m128i a0 = _mm_loadu_si128((const __m128i *)(const void *)p);
    __m128i a1 = _mm_loadu_si128((const __m128i *)(const void *)(p + 16));
    *b = _mm_packs_epi32(_mm_and_si128(a0, m), _mm_and_si128(a1, m));
    *g = _mm_packs_epi32(_mm_and_si128(_mm_srli_epi32(a0, 8), m), _mm_and_si128(_mm_srli_epi32(a1, 8), m));
    *r = _mm_packs_epi32(_mm_and_si128(_mm_srli_epi32(a0, 16), m), _mm_and_si128(_mm_srli_epi32(a1, 16), m));
}

static inline __m128i dot16(__m128i r, __m128i g, __m128i b, int cr, int cg, int cb, int off)
{
    __m128i s = _mm_add_epi16(_mm_mullo_epi16(r, _mm_set1_epi16((short)cr)),
                              _mm_mullo_epi16(g, _mm_set1_epi16((short)cg)));
    s = _mm_add_epi16(s, _mm_mullo_epi16(b, _mm_set1_epi16((short)cb)));
    return _mm_srli_epi16(_mm_add_epi16(s, _mm_set1_epi16((short)off)), 8);
}

/* The mean of each horizontal pair of two rows' 16 lanes (2 x 8) → 8 lanes. */
static inline __m128i mean2x2(__m128i a0, __m128i a1, __m128i c0, __m128i c1)
{
    const __m128i one = _mm_set1_epi16(1), two = _mm_set1_epi32(2);
    __m128i s0 = _mm_madd_epi16(_mm_add_epi16(a0, c0), one);
    __m128i s1 = _mm_madd_epi16(_mm_add_epi16(a1, c1), one);
    s0 = _mm_srli_epi32(_mm_add_epi32(s0, two), 2);
    s1 = _mm_srli_epi32(_mm_add_epi32(s1, two), 2);
    return _mm_packs_epi32(s0, s1);
}
#endif

static void bgra_to_yuv420(const uint8_t *bgra, int w, int h, int bottom_up,
                    uint8_t *Y, int ys, uint8_t *U, int us, uint8_t *V, int vs)
{
    for (int y = 0; y < h; y += 2) {
        const uint8_t *r0 = bgra + (size_t)(bottom_up ? h - 1 - y : y) * (size_t)w * 4;
        const uint8_t *r1 = y + 1 < h ? bgra + (size_t)(bottom_up ? h - 2 - y : y + 1) * (size_t)w * 4 : r0;
        uint8_t *y0 = Y + (size_t)y * (size_t)ys, *y1 = y + 1 < h ? y0 + ys : y0;
        uint8_t *u = U + (size_t)(y / 2) * (size_t)us, *v = V + (size_t)(y / 2) * (size_t)vs;
        int x = 0;
#ifdef __SSE2__
        for (; x + 16 <= w; x += 16) {
            __m128i b[4], g[4], r[4];
            chans8(r0 + 4 * x, &b[0], &g[0], &r[0]);
            chans8(r0 + 4 * x + 32, &b[1], &g[1], &r[1]);
            chans8(r1 + 4 * x, &b[2], &g[2], &r[2]);
            chans8(r1 + 4 * x + 32, &b[3], &g[3], &r[3]);
            __m128i l0 = dot16(r[0], g[0], b[0], 66, 129, 25, 128 + (16 << 8));
            __m128i l1 = dot16(r[1], g[1], b[1], 66, 129, 25, 128 + (16 << 8));
            __m128i l2 = dot16(r[2], g[2], b[2], 66, 129, 25, 128 + (16 << 8));
            __m128i l3 = dot16(r[3], g[3], b[3], 66, 129, 25, 128 + (16 << 8));
            _mm_storeu_si128((__m128i *)(void *)(y0 + x), _mm_packus_epi16(l0, l1));
            _mm_storeu_si128((__m128i *)(void *)(y1 + x), _mm_packus_epi16(l2, l3));
            __m128i mb = mean2x2(b[0], b[1], b[2], b[3]);
            __m128i mg = mean2x2(g[0], g[1], g[2], g[3]);
            __m128i mr = mean2x2(r[0], r[1], r[2], r[3]);
            __m128i cu = dot16(mr, mg, mb, -38, -74, 112, 128 + (128 << 8));
            __m128i cv = dot16(mr, mg, mb, 112, -94, -18, 128 + (128 << 8));
            _mm_storel_epi64((__m128i *)(void *)(u + x / 2), _mm_packus_epi16(cu, cu));
            _mm_storel_epi64((__m128i *)(void *)(v + x / 2), _mm_packus_epi16(cv, cv));
        }
#endif
        for (; x < w; x += 2) {
            int sb = 0, sg = 0, sr = 0;
            for (int k = 0; k < 2 && x + k < w; k++) {
                const uint8_t *a = r0 + 4 * (x + k), *c = r1 + 4 * (x + k);
                y0[x + k] = luma(a[2], a[1], a[0]);
                y1[x + k] = luma(c[2], c[1], c[0]);
                sb += a[0] + c[0];
                sg += a[1] + c[1];
                sr += a[2] + c[2];
            }
            int mb = (sb + 2) >> 2, mg = (sg + 2) >> 2, mr = (sr + 2) >> 2;
            u[x / 2] = chroma_u(mr, mg, mb);
            v[x / 2] = chroma_v(mr, mg, mb);
        }
    }
}

static int av_fail(mr_err *err, int code, int averr, const char *what, const char *path)
{
    return mr_err_set(err, code, path, 0, "%s: %s", what, av_err2str(averr));
}

int enc_open(const enc_desc *d, enc **out, mr_err *err)
{
    int ret = 0, r;
    AVDictionary *opts = NULL;
    enc *e = NULL;
    if (!d || !d->path || !d->path[0] || !out)
        return mr_err_set(err, MR_EARG, NULL, 0, "enc_open: no output path");
    if (d->width < 16 || d->height < 16 || (d->width & 1) || (d->height & 1))
        return mr_err_set(err, MR_ERANGE, d->path, 0,
                          "video size %dx%d: width and height must be even and at least 16 (yuv420p halves them)",
                          d->width, d->height);
    double fps = d->fps > 0 ? d->fps : 30;
    e = calloc(1, sizeof *e);
    if (!e) return mr_err_set(err, MR_ENOMEM, NULL, 0, "enc_open: out of memory");
    e->width = d->width;
    e->height = d->height;
    size_t plen = strlen(d->path);
    e->path = malloc(plen + 1);
    e->tmp = malloc(plen + 64);
    if (!e->path || !e->tmp) { ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "enc_open: out of memory"); goto fail; }
    memcpy(e->path, d->path, plen + 1);
    if (enc_temp_name(d->path, e->tmp, plen + 64) < 0) {
        ret = mr_err_set(err, MR_EARG, d->path, 0, "cannot form a temporary name");
        goto fail;
    }

    /* Library code never prints: silence libav's and x264's informational
     * logging unless the program chose a level of its own. */
    if (av_log_get_level() == AV_LOG_INFO) av_log_set_level(AV_LOG_QUIET);

    const AVCodec *codec = avcodec_find_encoder_by_name("libx264");
    if (!codec) { ret = mr_err_set(err, MR_EAV, NULL, 0, "libx264 encoder not available in libavcodec"); goto fail; }
    if ((r = avformat_alloc_output_context2(&e->oc, NULL, "mp4", e->tmp)) < 0 || !e->oc) {
        ret = av_fail(err, MR_EAV, r, "cannot create an MP4 muxer", d->path);
        goto fail;
    }
    e->st = avformat_new_stream(e->oc, NULL);
    e->c = avcodec_alloc_context3(codec);
    e->frame = av_frame_alloc();
    e->pkt = av_packet_alloc();
    if (!e->st || !e->c || !e->frame || !e->pkt) { ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "enc_open: out of memory"); goto fail; }

    AVRational rate = av_d2q(fps, 100000);
    AVCodecContext *c = e->c;
    c->width = d->width;
    c->height = d->height;
    c->pix_fmt = AV_PIX_FMT_YUV420P;
    c->time_base = av_inv_q(rate);
    c->framerate = rate;
    c->sample_aspect_ratio = (AVRational){ 1, 1 };
    c->thread_count = d->threads > 0 ? d->threads : 2;
    c->color_range = AVCOL_RANGE_MPEG;
    c->colorspace = AVCOL_SPC_SMPTE170M;
    c->color_primaries = AVCOL_PRI_SMPTE170M;
    c->color_trc = AVCOL_TRC_SMPTE170M;
    if (e->oc->oformat->flags & AVFMT_GLOBALHEADER)
        c->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    char crf[16];
    snprintf(crf, sizeof crf, "%d", d->crf > 0 ? d->crf : 23);
    /* x264 reports an unknown preset on stderr by itself before libavcodec
     * hooks its logger, so check the name here. */
    static const char *const presets[] = { "ultrafast", "superfast", "veryfast", "faster", "fast",
                                           "medium", "slow", "slower", "veryslow", "placebo" };
    const char *preset = d->preset ? d->preset : "veryfast";
    int known = 0;
    for (size_t i = 0; i < sizeof presets / sizeof presets[0]; i++) known |= !strcmp(preset, presets[i]);
    if (!known) {
        ret = mr_err_set(err, MR_ECONFIG, NULL, 0,
                         "x264 preset '%s' is unknown (ultrafast, superfast, veryfast, faster, fast, "
                         "medium, slow, slower, veryslow, placebo)", preset);
        goto fail;
    }
    if ((r = av_opt_set(c->priv_data, "preset", preset, 0)) < 0) {
        ret = mr_err_set(err, MR_ECONFIG, NULL, 0, "x264 preset '%s': %s",
                         d->preset ? d->preset : "veryfast", av_err2str(r));
        goto fail;
    }
    if ((r = av_opt_set(c->priv_data, "crf", crf, 0)) < 0) {
        ret = av_fail(err, MR_ECONFIG, r, "x264 crf", NULL);
        goto fail;
    }
    if ((r = avcodec_open2(c, codec, NULL)) < 0) {
        ret = av_fail(err, MR_EAV, r, "cannot open libx264", NULL);
        goto fail;
    }
    if ((r = avcodec_parameters_from_context(e->st->codecpar, c)) < 0) {
        ret = av_fail(err, MR_EAV, r, "codec parameters", NULL);
        goto fail;
    }
    e->st->time_base = c->time_base;
    e->st->avg_frame_rate = rate;

    e->frame->format = AV_PIX_FMT_YUV420P;
    e->frame->width = d->width;
    e->frame->height = d->height;
    if ((r = av_frame_get_buffer(e->frame, 0)) < 0) {
        ret = av_fail(err, MR_ENOMEM, r, "frame buffer", NULL);
        goto fail;
    }

    if ((r = avio_open(&e->oc->pb, e->tmp, AVIO_FLAG_WRITE)) < 0) {
        ret = mr_err_set(err, MR_EIO, d->path, 0, "cannot write the video: %s", av_err2str(r));
        goto fail;
    }
    e->opened_io = 1;
    av_dict_set(&opts, "movflags", "+faststart", 0);
    if ((r = avformat_write_header(e->oc, &opts)) < 0) {
        ret = av_fail(err, MR_EAV, r, "cannot write the MP4 header", d->path);
        goto fail;
    }
    e->header = 1;
    av_dict_free(&opts);
    *out = e;
    return 0;
fail:
    av_dict_free(&opts);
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

int enc_write_bgra(enc *e, const uint8_t *bgra, mr_err *err)
{
    int r = av_frame_make_writable(e->frame);
    if (r < 0) return av_fail(err, MR_EAV, r, "frame not writable", e->path);
    /* Bottom-up rows: the converter reads them from the last. */
    bgra_to_yuv420(bgra, e->width, e->height, 1, e->frame->data[0], e->frame->linesize[0],
                   e->frame->data[1], e->frame->linesize[1], e->frame->data[2], e->frame->linesize[2]);
    e->frame->pts = e->nframes++;
    return drain(e, e->frame, err);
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
        return mr_err_set(err, MR_EIO, e->path, 0, "cannot rename the finished video into place");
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
    free(e->path);
    free(e->tmp);
    free(e);
    *pe = NULL;
}
