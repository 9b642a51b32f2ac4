/* Test helpers for the render wing (header-only, static): a deterministic
 * walking stick figure with the CMU skeleton's 31 joints and parents, and an
 * MP4 decoder that reports what a viewer's player would see. */
#ifndef MR_TESTS_RENDER_HELPERS_H
#define MR_TESTS_RENDER_HELPERS_H

#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libswscale/swscale.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tests/common/testutil.h"

#define WALK_NJ 31
#define WALK_PI 3.14159265358979323846

/* CMU order: root, l/r leg chains, spine to head (16), l/r arms. */
static const int walk_parent[WALK_NJ] = {
    -1, 0, 1, 2, 3, 4, 0, 6, 7, 8, 9, 0, 11, 12, 13, 14, 15,
    13, 17, 18, 19, 20, 21, 20, 13, 24, 25, 26, 27, 28, 27 };
#define WALK_HEAD 16

static inline void walk_add(double *P, int j, int from, double dx, double dy, double dz)
{
    P[3 * j] = P[3 * from] + dx;
    P[3 * j + 1] = P[3 * from + 1] + dy;
    P[3 * j + 2] = P[3 * from + 2] + dz;
}

/* Pose at time t (s): walks along +X at speed cm/s, 1 stride per second,
 * pelvis at ~95 cm, starting at x0. Joint positions are bone ends (CMU). */
static inline void walk_pose(double t, double speed, double x0, double *P)
{
    double w = 2 * WALK_PI * 1.0;
    P[0] = x0 + speed * t;
    P[1] = 95 + 2 * cos(2 * w * t);
    P[2] = 0;
    for (int side = 0; side < 2; side++) {
        double s = side ? -1 : 1, ph = side ? WALK_PI : 0;
        int b = side ? 6 : 1;
        double a = 25 * WALK_PI / 180 * sin(w * t + ph);
        double k = 35 * WALK_PI / 180 * fmax(0, sin(w * t + ph + 1.2));
        walk_add(P, b, 0, 0, -6, s * 9);
        walk_add(P, b + 1, b, 42 * sin(a), -42 * cos(a), 0);
        walk_add(P, b + 2, b + 1, 42 * sin(a - k), -42 * cos(a - k), 0);
        walk_add(P, b + 3, b + 2, 13, -4, 0);
        walk_add(P, b + 4, b + 3, 6, 0, 0);
    }
    walk_add(P, 11, 0, 0, 12, 0);
    walk_add(P, 12, 11, 0, 12, 0);
    walk_add(P, 13, 12, 0, 14, 0);
    walk_add(P, 14, 13, 0, 8, 0);
    walk_add(P, 15, 14, 0, 6, 0);
    walk_add(P, 16, 15, 0, 10, 0);
    for (int side = 0; side < 2; side++) {
        double s = side ? -1 : 1, ph = side ? 0 : WALK_PI;
        int b = side ? 24 : 17;
        double g = 20 * WALK_PI / 180 * sin(w * t + ph), e = g + 15 * WALK_PI / 180;
        walk_add(P, b, 13, 0, -2, s * 17);
        walk_add(P, b + 1, b, 28 * sin(g), -28 * cos(g), 0);
        walk_add(P, b + 2, b + 1, 25 * sin(e), -25 * cos(e), 0);
        walk_add(P, b + 3, b + 2, 0, -5, 0);
        walk_add(P, b + 4, b + 3, 0, -6, 0);
        walk_add(P, b + 5, b + 4, 0, -4, 0);
        walk_add(P, b + 6, b + 3, 3, -4, 0);
    }
}

/* nframes × 31 × 3, caller frees. */
static inline double *walk_motion(int nframes, double fps, double speed, double x0)
{
    double *m = malloc(sizeof(double) * WALK_NJ * 3 * (size_t)nframes);
    if (!m) return NULL;
    for (int f = 0; f < nframes; f++) walk_pose(f / fps, speed, x0, m + (size_t)f * WALK_NJ * 3);
    return m;
}

typedef struct dec_info {
    char codec[32];
    int pix_fmt, width, height, nframes;
    double fps;          /* stream r_frame_rate */
    double duration;     /* container duration, s */
    int color_range, colorspace;
} dec_info;

/* Decodes every frame of path; fills info; if want >= 0 and rgb is non-NULL,
 * returns frame number want converted to RGB24 (top-down, width*3 per row,
 * malloc'd) in *rgb. Returns 0 or -1. */
static inline int dec_video(const char *path, dec_info *info, int want, uint8_t **rgb)
{
    AVFormatContext *fc = NULL;
    AVCodecContext *c = NULL;
    AVFrame *fr = av_frame_alloc();
    AVPacket *pkt = av_packet_alloc();
    int ret = -1, si;
    memset(info, 0, sizeof *info);
    if (rgb) *rgb = NULL;
    if (avformat_open_input(&fc, path, NULL, NULL) < 0) goto out;
    if (avformat_find_stream_info(fc, NULL) < 0) goto out;
    si = av_find_best_stream(fc, AVMEDIA_TYPE_VIDEO, -1, -1, NULL, 0);
    if (si < 0) goto out;
    AVStream *st = fc->streams[si];
    const AVCodec *dc = avcodec_find_decoder(st->codecpar->codec_id);
    if (!dc) goto out;
    snprintf(info->codec, sizeof info->codec, "%s", avcodec_get_name(st->codecpar->codec_id));
    info->width = st->codecpar->width;
    info->height = st->codecpar->height;
    info->pix_fmt = st->codecpar->format;
    info->color_range = st->codecpar->color_range;
    info->colorspace = st->codecpar->color_space;
    info->fps = av_q2d(st->r_frame_rate);
    info->duration = fc->duration / (double)AV_TIME_BASE;
    c = avcodec_alloc_context3(dc);
    if (!c || avcodec_parameters_to_context(c, st->codecpar) < 0) goto out;
    c->thread_count = 1;
    if (avcodec_open2(c, dc, NULL) < 0) goto out;
    int eof = 0;
    while (!eof) {
        int r = av_read_frame(fc, pkt);
        if (r < 0) { eof = 1; avcodec_send_packet(c, NULL); }
        else if (pkt->stream_index == si) { avcodec_send_packet(c, pkt); av_packet_unref(pkt); }
        else { av_packet_unref(pkt); continue; }
        while (avcodec_receive_frame(c, fr) == 0) {
            if (info->nframes == want && rgb) {
                *rgb = malloc((size_t)fr->width * fr->height * 3);
                /* ACCURATE_RND: swscale's fast yuv420p -> RGB24 path
                 * converts 8 pixels at a time and leaves the last columns
                 * of a width like 100 unwritten */
                struct SwsContext *sw = sws_getContext(fr->width, fr->height, fr->format, fr->width,
                                                       fr->height, AV_PIX_FMT_RGB24, SWS_POINT | SWS_ACCURATE_RND, NULL, NULL, NULL);
                uint8_t *dst[4] = { *rgb, NULL, NULL, NULL };
                int ds[4] = { fr->width * 3, 0, 0, 0 };
                sws_scale(sw, (const uint8_t *const *)fr->data, fr->linesize, 0, fr->height, dst, ds);
                sws_freeContext(sw);
            }
            info->nframes++;
            av_frame_unref(fr);
        }
    }
    ret = 0;
out:
    avcodec_free_context(&c);
    avformat_close_input(&fc);
    av_frame_free(&fr);
    av_packet_free(&pkt);
    return ret;
}

/* The size of files a and b when both are readable and hold the same
 * bytes, else -1. */
static inline long same_bytes(const char *a, const char *b)
{
    size_t na = 0, nb = 0;
    unsigned char *ba = slurp(a, &na), *bb = slurp(b, &nb);
    long r = ba && bb && na == nb && memcmp(ba, bb, na) == 0 ? (long)na : -1;
    free(ba);
    free(bb);
    return r;
}

#endif
