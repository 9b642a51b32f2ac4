/* The video's elements that show the difference (issue 17), checked on
 * pixels: left/right shades at projected joints, the error strip's cursor
 * moving with the frame, the ghost against the floor, the contact shadows'
 * darkness, BT.709 tags for HD (read back with libavformat) agreeing with
 * the pixels, and the joint-side classifier. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "render/video.h"
#include "render/video_renderer.h"
#include "render/video_style.h"
#include "render/layout.h"
#include "tests/render/helpers.h"

/* 1 s of walking at 120 fps (along +X); the "reconstruction" the same walk. */
typedef struct fixture {
    int n;
    double *orig, *recon, *ferr;
    signed char side[WALK_NJ];
} fixture;

static int setup(void **state)
{
    fixture *f = calloc(1, sizeof *f);
    f->n = 120;
    f->orig = walk_motion(f->n, 120, 110, -60);
    f->recon = walk_motion(f->n, 120, 110, -60);
    f->ferr = malloc(sizeof(double) * (size_t)f->n);
    for (int i = 0; i < f->n; i++) f->ferr[i] = 2 + 3 * sin(0.1 * i) * sin(0.1 * i);
    /* the helper's CMU order: 1-5 left leg, 6-10 right leg, 17-23 left arm, 24-30 right arm */
    for (int j = 0; j < WALK_NJ; j++)
        f->side[j] = (signed char)((j >= 1 && j <= 5) || (j >= 17 && j <= 23) ? -1
                                   : (j >= 6 && j <= 10) || j >= 24 ? 1 : 0);
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    fixture *f = *state;
    free(f->orig);
    free(f->recon);
    free(f->ferr);
    free(f);
    return 0;
}

/* A copy of the n frames of a moved by (dx, dy, 0) cm; caller frees. */
static double *moved(const double *a, int n, double dx, double dy)
{
    size_t nv = (size_t)n * WALK_NJ;
    double *m = malloc(sizeof(double) * 3 * nv);
    assert_non_null(m);
    memcpy(m, a, sizeof(double) * 3 * nv);
    for (size_t i = 0; i < nv; i++) {
        m[3 * i] += dx;
        m[3 * i + 1] += dy;
    }
    return m;
}

static video_desc desc_of(const char *name, char *path, int w, int h, const video_panel *p, int np,
                          int n)
{
    snprintf(path, 512, "%s/%s", tmpdir(), name);
    remove(path);
    return (video_desc){ .path = path, .width = w, .height = h, .fps = 30, .src_fps = 120,
                         .nframes = n, .njoints = WALK_NJ, .parent = walk_parent, .root_joint = 0,
                         .head_joint = WALK_HEAD, .panels = p, .npanels = np, .title = "diff",
                         .fov_deg = 40, .crf = 18, .preset = "veryfast", .threads = 2,
                         .camera_set = 1, .azimuth_deg = 0, .elevation_deg = 8 };
}

static video_renderer *open_r(const video_desc *d)
{
    mr_err err = {0};
    video_renderer *r = NULL;
    if (video_renderer_create(d, &r, &err) < 0) fail_msg("%s", err.msg);
    return r;
}

/* The mean RGB of the 3 x 3 pixels around (x, y) of a top-down RGB image. */
static void mean3(const uint8_t *rgb, int w, int x, int y, double out[3])
{
    out[0] = out[1] = out[2] = 0;
    for (int dy = -1; dy <= 1; dy++)
        for (int dx = -1; dx <= 1; dx++)
            for (int k = 0; k < 3; k++) out[k] += rgb[((size_t)(y + dy) * w + (x + dx)) * 3 + k] / 9.0;
}

static void decode(const char *path, int k, uint8_t **rgb)
{
    dec_info info;
    assert_int_equal(dec_video(path, &info, k, rgb), 0);
    assert_non_null(*rgb);
}

static void render_ok(const video_desc *d)
{
    mr_err err = {0};
    if (video_render(d, &err)) fail_msg("%s", err.msg);
}

static void test_joint_side_names(void **state)
{
    (void)state;
    const char *left[] = { "lfemur", "ltibia", "lfoot", "ltoes", "lhumerus", "lhand", "lthumb",
                           "LeftUpLeg", "LeftArm", "LHipJoint", "LThumb", "l_knee", "leftFoot" };
    const char *right[] = { "rfemur", "rhipjoint", "rclavicle", "rwrist", "RightLeg",
                            "RightHandIndex1", "RHipJoint", "r_elbow" };
    const char *centre[] = { "root", "lowerback", "upperback", "thorax", "lowerneck", "upperneck",
                             "head", "Hips", "LowerBack", "Spine", "Neck1", "Head", "ribs", "", NULL };
    for (size_t i = 0; i < sizeof left / sizeof *left; i++)
        if (video_joint_side(left[i]) != -1) fail_msg("'%s' is not left", left[i]);
    for (size_t i = 0; i < sizeof right / sizeof *right; i++)
        if (video_joint_side(right[i]) != 1) fail_msg("'%s' is not right", right[i]);
    for (size_t i = 0; i < sizeof centre / sizeof *centre; i++)
        if (video_joint_side(centre[i]) != 0) fail_msg("'%s' is not central", centre[i] ? centre[i] : "NULL");
}

/* Seen from the +Z side, the left leg (z = +9) is in front: at the
 * projected left and right knees (legs apart, frame 8 = 0.27 s) the decoded
 * pixels are the two shades of the reconstruction's orange, told apart by
 * their green-to-red ratio, which shading does not change. */
static void test_left_right_hues(void **state)
{
    fixture *f = *state;
    video_panel p = { .label = "PCA r = 5", .role = VIDEO_ROLE_RECON, .joints = f->recon };
    char path[512];
    video_desc d = desc_of("sides.mp4", path, 640, 360, &p, 1, 40);
    d.side = f->side;
    render_ok(&d);
    uint8_t *rgb = NULL;
    decode(path, 8, &rgb);
    video_renderer *r = open_r(&d);
    const double *pose = video_renderer_pose(r, 8, 0);
    double ratio[2];
    for (int s = 0; s < 2; s++) {
        int knee = s ? 7 : 2;   /* rfemur's end, lfemur's end */
        double x, y, c[3];
        assert_int_equal(video_project(r, 8, 0, pose + 3 * knee, &x, &y), 0);
        mean3(rgb, 640, (int)x, (int)y, c);
        assert_true(c[0] > c[2] + 40);   /* orange, not floor */
        ratio[s] = c[1] / c[0];
    }
    if (!(ratio[0] > 0.62 && ratio[1] < 0.50))
        fail_msg("left knee G/R %.2f, right knee G/R %.2f: not two shades", ratio[0], ratio[1]);
    video_renderer_destroy(r);
    free(rgb);
}

/* The white cursor of the strip: the columns of the strip's top inner row
 * (above the error curve but at its peak, so the cursor meets the dark
 * background there) that are near-white, their mean, or -1. */
static double cursor_at(const uint8_t *rgb, int w, const layout_rect *band)
{
    int y = band->y + 3, n = 0;
    double sx = 0;
    for (int x = band->x; x < band->x + band->w; x++) {
        const uint8_t *q = rgb + ((size_t)y * w + x) * 3;
        if (q[0] > 200 && q[1] > 200 && q[2] > 200) { sx += x; n++; }
    }
    return n ? sx / n : -1;
}

/* The strip under a reconstruction panel has its cursor where
 * video_strip_cursor_x says, moving right as the video plays; the
 * original's panel (no errors) has no strip. */
static void test_strip_cursor_moves(void **state)
{
    fixture *f = *state;
    video_panel p[2] = {
        { .label = "original", .role = VIDEO_ROLE_ORIGINAL, .joints = f->orig },
        { .label = "PCA r = 5", .role = VIDEO_ROLE_RECON, .joints = f->recon, .frame_err = f->ferr },
    };
    char path[512];
    video_desc d = desc_of("strip.mp4", path, 640, 360, p, 2, f->n);
    render_ok(&d);
    layout L;
    mr_err err = {0};
    assert_int_equal(layout_compute(&(layout_desc){ .width = 640, .height = 360, .npanels = 2 }, &L, &err), 0);
    int nout = video_output_frames(f->n, 120, 30);
    double prev = -1;
    int ks[3] = { 0, nout / 2, nout - 1 };
    for (int i = 0; i < 3; i++) {
        uint8_t *rgb = NULL;
        decode(path, ks[i], &rgb);
        double cx = cursor_at(rgb, 640, &L.strip[1]);
        double want = video_strip_cursor_x(&L.strip[1], f->n, ks[i] * 120.0 / 30) + 0.5;
        if (fabs(cx - want) > 1.5) fail_msg("frame %d: cursor at %.1f, expected %.1f", ks[i], cx, want);
        assert_true(cx > prev + 20);
        prev = cx;
        assert_true(cursor_at(rgb, 640, &L.strip[0]) < 0);   /* no strip on the original */
        free(rgb);
    }
}

/* The ghost of the original (45 cm behind the reconstruction along X)
 * stands out on the floor: at its projected joints the decoded pixel is
 * far from the floor there (the same video without the ghost) and blue. */
static void test_ghost_stands_out(void **state)
{
    fixture *f = *state;
    double *shifted = moved(f->orig, f->n, 45, 0);
    uint8_t *rgb[2] = { NULL, NULL };
    char path[512];
    video_renderer *r = NULL;
    for (int g = 0; g < 2; g++) {
        video_panel p = { .label = "overlay", .role = VIDEO_ROLE_RECON, .joints = shifted,
                          .ghost = g ? f->orig : NULL };
        video_desc d = desc_of(g ? "ghost_on.mp4" : "ghost_off.mp4", path, 640, 360, &p, 1, 13);
        render_ok(&d);
        decode(path, 2, &rgb[g]);
        if (g) r = open_r(&d);
    }
    const int joints[] = { 0, 3, 8, 13, 16 };   /* pelvis, knees... head */
    int seen = 0;
    for (size_t i = 0; i < sizeof joints / sizeof *joints; i++) {
        double q[3], x, y, on[3], off[3];
        memcpy(q, f->orig + 3 * ((size_t)2 * 4 * WALK_NJ + joints[i]), sizeof q);  /* frame 2 = source 8 */
        if (video_project(r, 2, 0, q, &x, &y) < 0) continue;
        mean3(rgb[1], 640, (int)x, (int)y, on);
        mean3(rgb[0], 640, (int)x, (int)y, off);
        double dist = fabs(on[0] - off[0]) + fabs(on[1] - off[1]) + fabs(on[2] - off[2]);
        if (!(dist > 90 && on[2] > on[0] + 50))
            fail_msg("joint %d: ghost %.0f %.0f %.0f over floor %.0f %.0f %.0f", joints[i], on[0], on[1],
                     on[2], off[0], off[1], off[2]);
        seen++;
    }
    assert_int_equal(seen, 5);
    video_renderer_destroy(r);
    free(rgb[0]);
    free(rgb[1]);
    free(shifted);
}

/* Contact shadows are dark enough to judge contact: on the floor just in
 * front of the foot that is down (frame 0: the left foot, seen from the
 * +Z side and above), the floor is at least 35 % darker than the same
 * floor point in a second panel whose figure is high in the air (no
 * shadow; both panels share the floor and the camera). */
static void test_contact_shadow_dark(void **state)
{
    fixture *f = *state;
    double *lifted = moved(f->orig, f->n, 0, 400);
    video_panel p[2] = {
        { .label = "original", .role = VIDEO_ROLE_ORIGINAL, .joints = f->orig },
        { .label = "lifted", .role = VIDEO_ROLE_RECON, .joints = lifted },
    };
    char path[512];
    video_desc d = desc_of("shadow.mp4", path, 640, 360, p, 2, 4);
    d.elevation_deg = 35;
    d.distance_cm = 420;
    video_renderer *r = open_r(&d);
    int W, H;
    video_renderer_size(r, &W, &H);
    uint8_t *bgra = malloc((size_t)W * H * 4);
    mr_err err = {0};
    assert_int_equal(video_renderer_draw(r, 0, bgra, &err), 0);
    const double *pose = video_renderer_pose(r, 0, 0);
    /* the lower foot: its toe end, on the floor, 9 cm towards the camera */
    int toe = pose[3 * 5 + 1] < pose[3 * 10 + 1] ? 5 : 10;
    double q[3] = { pose[3 * toe], video_renderer_floor(r), pose[3 * toe + 2] + 9 };
    double lum[2];
    for (int i = 0; i < 2; i++) {
        double x, y;
        assert_int_equal(video_project(r, 0, i, q, &x, &y), 0);
        const uint8_t *b = bgra + ((size_t)(H - 1 - (int)y) * W + (int)x) * 4;   /* rows bottom-up */
        lum[i] = 0.11 * b[0] + 0.59 * b[1] + 0.30 * b[2];
    }
    if (!(lum[0] < 0.65 * lum[1]))
        fail_msg("floor by the foot %.0f, without a shadow %.0f: shadow too faint", lum[0], lum[1]);
    video_renderer_destroy(r);
    free(bgra);
    free(lifted);
}

/* The stream's colour tags as the muxer wrote them. */
static void read_tags(const char *path, int *space, int *prim, int *trc, int *range)
{
    AVFormatContext *fc = NULL;
    assert_int_equal(avformat_open_input(&fc, path, NULL, NULL), 0);
    assert_true(avformat_find_stream_info(fc, NULL) >= 0);
    int si = av_find_best_stream(fc, AVMEDIA_TYPE_VIDEO, -1, -1, NULL, 0);
    assert_true(si >= 0);
    const AVCodecParameters *cp = fc->streams[si]->codecpar;
    *space = cp->color_space;
    *prim = cp->color_primaries;
    *trc = cp->color_trc;
    *range = cp->color_range;
    avformat_close_input(&fc);
}

/* Frame k of path decoded to RGB with the given swscale matrix. */
static uint8_t *decode_with(const char *path, int k, int cs, int *w, int *h)
{
    AVFormatContext *fc = NULL;
    AVCodecContext *c = NULL;
    AVFrame *fr = av_frame_alloc();
    AVPacket *pkt = av_packet_alloc();
    uint8_t *rgb = NULL;
    int n = 0;
    assert_int_equal(avformat_open_input(&fc, path, NULL, NULL), 0);
    assert_true(avformat_find_stream_info(fc, NULL) >= 0);
    int si = av_find_best_stream(fc, AVMEDIA_TYPE_VIDEO, -1, -1, NULL, 0);
    const AVCodec *dc = avcodec_find_decoder(fc->streams[si]->codecpar->codec_id);
    c = avcodec_alloc_context3(dc);
    avcodec_parameters_to_context(c, fc->streams[si]->codecpar);
    c->thread_count = 1;
    assert_int_equal(avcodec_open2(c, dc, NULL), 0);
    for (int eof = 0; !eof && !rgb;) {
        if (av_read_frame(fc, pkt) < 0) { eof = 1; avcodec_send_packet(c, NULL); }
        else if (pkt->stream_index == si) { avcodec_send_packet(c, pkt); av_packet_unref(pkt); }
        else { av_packet_unref(pkt); continue; }
        while (!rgb && avcodec_receive_frame(c, fr) == 0) {
            if (n++ == k) {
                *w = fr->width;
                *h = fr->height;
                rgb = malloc((size_t)fr->width * fr->height * 3);
                struct SwsContext *sw = sws_getContext(fr->width, fr->height, fr->format, fr->width, fr->height,
                                                       AV_PIX_FMT_RGB24, SWS_POINT | SWS_ACCURATE_RND, NULL, NULL, NULL);
                sws_setColorspaceDetails(sw, sws_getCoefficients(cs), 0, sws_getCoefficients(cs), 1, 0,
                                         1 << 16, 1 << 16);
                uint8_t *dst[4] = { rgb, NULL, NULL, NULL };
                int ds[4] = { fr->width * 3, 0, 0, 0 };
                sws_scale(sw, (const uint8_t *const *)fr->data, fr->linesize, 0, fr->height, dst, ds);
                sws_freeContext(sw);
            }
            av_frame_unref(fr);
        }
    }
    avcodec_free_context(&c);
    avformat_close_input(&fc);
    av_frame_free(&fr);
    av_packet_free(&pkt);
    return rgb;
}

/* 1280x720 is tagged BT.709 (matrix, primaries, transfer; limited range)
 * and its pixels decode through the BT.709 matrix to the renderer's own
 * colours (the orange head, the strip's orange fill), closer than through
 * BT.601; 640x360 stays BT.601 (SMPTE 170M). */
static void test_bt709_for_hd(void **state)
{
    fixture *f = *state;
    video_panel p = { .label = "PCA r = 5", .role = VIDEO_ROLE_RECON, .joints = f->recon };
    char path[512];
    int sp, pr, trc, rg;
    video_desc d = desc_of("sd.mp4", path, 640, 360, &p, 1, 8);
    render_ok(&d);
    read_tags(path, &sp, &pr, &trc, &rg);
    assert_int_equal(sp, AVCOL_SPC_SMPTE170M);
    assert_int_equal(pr, AVCOL_PRI_SMPTE170M);
    assert_int_equal(trc, AVCOL_TRC_SMPTE170M);
    d = desc_of("hd.mp4", path, 1280, 720, &p, 1, 8);
    render_ok(&d);
    read_tags(path, &sp, &pr, &trc, &rg);
    assert_int_equal(sp, AVCOL_SPC_BT709);
    assert_int_equal(pr, AVCOL_PRI_BT709);
    assert_int_equal(trc, AVCOL_TRC_BT709);
    assert_int_equal(rg, AVCOL_RANGE_MPEG);
    video_renderer *r = open_r(&d);
    uint8_t *bgra = malloc(1280 * 720 * 4);
    mr_err err = {0};
    assert_int_equal(video_renderer_draw(r, 1, bgra, &err), 0);
    double x, y;
    const double *pose = video_renderer_pose(r, 1, 0);
    assert_int_equal(video_project(r, 1, 0, pose + 3 * WALK_HEAD, &x, &y), 0);
    double e[2] = { 0, 0 };
    int cs[2] = { SWS_CS_ITU709, SWS_CS_ITU601 };
    for (int m = 0; m < 2; m++) {
        int w = 0, h = 0;
        uint8_t *rgb = decode_with(path, 1, cs[m], &w, &h);
        assert_non_null(rgb);
        double dec[3], ref[3] = { 0, 0, 0 };
        mean3(rgb, w, (int)x, (int)y, dec);
        for (int dy = -1; dy <= 1; dy++)
            for (int dx = -1; dx <= 1; dx++) {
                const uint8_t *b = bgra + ((size_t)(719 - ((int)y + dy)) * 1280 + (size_t)((int)x + dx)) * 4;
                for (int k = 0; k < 3; k++) ref[k] += b[2 - k] / 9.0;
            }
        for (int k = 0; k < 3; k++) e[m] = fmax(e[m], fabs(dec[k] - ref[k]));
        free(rgb);
    }
    if (!(e[0] < 10 && e[0] < e[1]))
        fail_msg("head colour off by %.1f levels through BT.709, %.1f through BT.601", e[0], e[1]);
    video_renderer_destroy(r);
    free(bgra);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_joint_side_names),
        cmocka_unit_test(test_left_right_hues),
        cmocka_unit_test(test_strip_cursor_moves),
        cmocka_unit_test(test_ghost_stands_out),
        cmocka_unit_test(test_contact_shadow_dark),
        cmocka_unit_test(test_bt709_for_hd),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
