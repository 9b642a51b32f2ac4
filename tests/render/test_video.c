/* video_render end to end: every video is decoded back with libavformat /
 * libavcodec and checked the way a viewer would check it. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "render/video.h"
#include "render/video_renderer.h"
#include "render/layout.h"
#include "render/encoder.h"
#include "render/gl.h"
#include "tests/render/helpers.h"
#include "core/fileio.h"

#include <cairo.h>

typedef struct fixture {
    int n;
    double *orig, *recon;
    video_panel panels[12];
    char path[512];
} fixture;

static void path_in_tmp(char *buf, size_t n, const char *name)
{
    snprintf(buf, n, "%s/%s", tmpdir(), name);
}

/* 1 s of walking at 120 fps; the "reconstruction" is the walk shifted 4 cm
 * sideways with a small wobble, like a lossy reduction. */
static int setup(void **state)
{
    fixture *f = calloc(1, sizeof *f);
    f->n = 120;
    f->orig = walk_motion(f->n, 120, 110, -60);
    f->recon = walk_motion(f->n, 120, 110, -60);
    for (int i = 0; i < f->n * WALK_NJ; i++) {
        f->recon[3 * i + 2] += 4;
        f->recon[3 * i + 1] += 1.5 * sin(0.37 * i);
    }
    f->panels[0] = (video_panel){ .label = "original 07_01", .role = VIDEO_ROLE_ORIGINAL, .joints = f->orig };
    f->panels[1] = (video_panel){ .label = "PCA r=5   pos RMS 2.31 cm", .role = VIDEO_ROLE_RECON, .joints = f->recon };
    for (int i = 2; i < 12; i++)
        f->panels[i] = (video_panel){ .label = "kPCA r=8   pos RMS 3.02 cm", .role = VIDEO_ROLE_RECON,
                                      .joints = f->recon };
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    fixture *f = *state;
    free(f->orig);
    free(f->recon);
    free(f);
    return 0;
}

/* A complete descriptor (the renderer has no defaults): the automatic
 * view and framing, fov 40, x264 veryfast crf 23 on 2 threads. */
static video_desc base_desc(fixture *f, const char *path, int w, int h, int npanels)
{
    return (video_desc){ .path = path, .width = w, .height = h, .fps = 30, .src_fps = 120,
                         .nframes = f->n, .njoints = WALK_NJ, .parent = walk_parent,
                         .root_joint = 0, .head_joint = WALK_HEAD, .panels = f->panels,
                         .npanels = npanels, .title = "07_01 (held out)", .fov_deg = 40,
                         .crf = 23, .preset = "veryfast", .threads = 2 };
}

/* base_desc for a test's own video, <tmpdir()>/name, whose path goes to
 * path (512 bytes); an older file of that name is removed first, so a test
 * sees only what it writes. */
static video_desc tmp_desc(fixture *f, char *path, const char *name, int w, int h, int npanels)
{
    path_in_tmp(path, 512, name);
    remove(path);
    return base_desc(f, path, w, h, npanels);
}

/* Renders d, which must succeed, and decodes the video back: frame k as
 * RGB in *rgb (k < 0 and rgb NULL: none). */
static void render_decoded(const video_desc *d, dec_info *info, int k, uint8_t **rgb)
{
    mr_err err = {0};
    if (video_render(d, &err)) fail_msg("%s", err.msg);
    assert_int_equal(dec_video(d->path, info, k, rgb), 0);
}

/* The renderer of d, which must start, and the layout of d's panels in *L
 * (none when L is NULL). */
static video_renderer *open_renderer(const video_desc *d, layout *L)
{
    mr_err err = {0};
    video_renderer *r = NULL;
    assert_int_equal(video_renderer_create(d, &r, &err), 0);
    if (L)
        assert_int_equal(layout_compute(&(layout_desc){ .width = d->width, .height = d->height,
                                                        .npanels = d->npanels }, L, &err), 0);
    return r;
}

static const uint8_t *px(const uint8_t *rgb, int w, int x, int y)
{
    return rgb + ((size_t)y * (size_t)w + (size_t)x) * 3;
}

static int is_role_colour(const uint8_t *p, video_role role)
{
    if (role == VIDEO_ROLE_ORIGINAL) return p[2] > p[0] + 40 && p[2] > p[1] + 15;
    return p[0] > p[2] + 70 && p[0] > p[1] + 25;
}

static int is_neutral(const uint8_t *p)
{
    int mx = p[0] > p[1] ? (p[0] > p[2] ? p[0] : p[2]) : (p[1] > p[2] ? p[1] : p[2]);
    int mn = p[0] < p[1] ? (p[0] < p[2] ? p[0] : p[2]) : (p[1] < p[2] ? p[1] : p[2]);
    return mx - mn < 30 && mx > 90;
}

/* Figure colour at the projected joints, neutral far away, text in each
 * label band and in the title band. */
static void check_frame(video_renderer *r, const layout *L, const uint8_t *rgb, int W, int k,
                        const video_panel *panels, int npanels)
{
    const int joints[] = { 0, 13, WALK_HEAD };
    for (int i = 0; i < npanels; i++) {
        const double *pose = video_renderer_pose(r, k, i);
        assert_non_null(pose);
        double pos[WALK_NJ * 3];
        memcpy(pos, pose, sizeof pos);
        for (size_t q = 0; q < sizeof joints / sizeof joints[0]; q++) {
            double x, y;
            assert_int_equal(video_project(r, k, i, pos + 3 * joints[q], &x, &y), 0);
            int ix = (int)x, iy = (int)y;
            assert_true(ix >= L->panel[i].x && ix < L->panel[i].x + L->panel[i].w);
            assert_true(iy >= L->panel[i].y && iy < L->panel[i].y + L->panel[i].h);
            const uint8_t *p = px(rgb, W, ix, iy);
            if (!is_role_colour(p, panels[i].role))
                fail_msg("panel %d frame %d joint %d at (%d,%d): rgb %d %d %d is not the figure colour",
                         i, k, joints[q], ix, iy, p[0], p[1], p[2]);
        }
        /* Far from the figure: the panel's lower-left corner (floor) and
         * just under the label band on the left (background). */
        const layout_rect *pr = &L->panel[i];
        const uint8_t *fl = px(rgb, W, pr->x + 3, pr->y + pr->h - 4);
        const uint8_t *bg = px(rgb, W, pr->x + 3, L->label[i].y + L->label[i].h + 3);
        if (!is_neutral(fl)) fail_msg("panel %d: floor pixel %d %d %d", i, fl[0], fl[1], fl[2]);
        if (!is_neutral(bg)) fail_msg("panel %d: background pixel %d %d %d", i, bg[0], bg[1], bg[2]);
        /* The floor is really there: its checker tiles are darker than the
         * background above the horizon. */
        int lf = fl[0] + fl[1] + fl[2], lbg = bg[0] + bg[1] + bg[2];
        if (lf > lbg - 45) fail_msg("panel %d: no floor (floor %d vs background %d)", i, lf, lbg);
        /* Label band: dark band with bright text. */
        const layout_rect *lb = &L->label[i];
        int bright = 0, dark = 0;
        for (int y = lb->y + 1; y < lb->y + lb->h - 1; y++)
            for (int x = lb->x + 1; x < lb->x + lb->w - 1; x++) {
                const uint8_t *q = px(rgb, W, x, y);
                int luma = (q[0] * 3 + q[1] * 6 + q[2]) / 10;
                bright += luma > 185;
                dark += luma < 110;
            }
        if (bright < 20 || dark < lb->w * lb->h / 4)
            fail_msg("panel %d label band: %d bright and %d dark pixels", i, bright, dark);
    }
    int bright = 0;
    for (int y = L->title.y; y < L->title.y + L->title.h; y++)
        for (int x = 0; x < W; x++) bright += px(rgb, W, x, y)[1] > 185;
    assert_true(bright > 40);
}

/* check_frame on frame k of d's video decoded to rgb (freed here), with
 * d's renderer; the layout of d's panels goes to *L. */
static void check_decoded(const video_desc *d, uint8_t *rgb, int k, layout *L)
{
    video_renderer *r = open_renderer(d, L);
    check_frame(r, L, rgb, d->width, k, d->panels, d->npanels);
    video_renderer_destroy(r);
    free(rgb);
}

static void render_and_check(fixture *f, const char *name, int W, int H, int npanels, int check_k)
{
    char path[512];
    video_desc d = tmp_desc(f, path, name, W, H, npanels);
    mr_err err = {0};
    int ret = video_render(&d, &err);
    if (ret) fail_msg("video_render: %s", err.msg);
    assert_true(file_exists(path));
    char tmp[600];
    fio_temp_name(path, tmp, sizeof tmp);
    assert_false(file_exists(tmp));

    int nout = video_output_frames(f->n, 120, 30);
    assert_int_equal(nout, 30);   /* 119/120 s at 30 fps: frames 0..29 */
    dec_info info;
    uint8_t *rgb = NULL;
    assert_int_equal(dec_video(path, &info, check_k, &rgb), 0);
    assert_string_equal(info.codec, "h264");
    assert_int_equal(info.pix_fmt, AV_PIX_FMT_YUV420P);
    assert_int_equal(info.width, W);
    assert_int_equal(info.height, H);
    assert_true(fabs(info.fps - 30) < 1e-9);
    assert_int_equal(info.nframes, nout);
    assert_true(fabs(info.duration - nout / 30.0) < 0.02);
    assert_true(fabs(info.duration - f->n / 120.0) < 1.0 / 30);   /* the motion's own duration */
    assert_int_equal(info.color_range, AVCOL_RANGE_MPEG);
    assert_int_equal(info.colorspace, AVCOL_SPC_SMPTE170M);
    assert_non_null(rgb);

    layout L;
    check_decoded(&d, rgb, check_k, &L);
}

static void test_640x360_two_panels(void **state)
{
    render_and_check(*state, "video_640.mp4", 640, 360, 2, 17);
}

static void test_1280x720_six_panels(void **state)
{
    fixture *f = *state;
    char path[512];
    video_desc d = tmp_desc(f, path, "video_720.mp4", 1280, 720, 6);
    d.nframes = 40;   /* keep it short: 0.33 s */
    d.camera_set = 1;   /* the pipeline's default view: the walk seen from 30° off its axis */
    d.azimuth_deg = 60;
    d.elevation_deg = 12;
    d.fov_deg = 35;
    dec_info info;
    uint8_t *rgb = NULL;
    render_decoded(&d, &info, 5, &rgb);
    assert_int_equal(info.width, 1280);
    assert_int_equal(info.height, 720);
    assert_int_equal(info.nframes, video_output_frames(40, 120, 30));
    layout L;
    check_decoded(&d, rgb, 5, &L);
    assert_int_equal(L.rows, 2);
    assert_int_equal(L.cols, 3);
}

static void test_twelve_panels(void **state)
{
    char path[512];
    video_desc d = tmp_desc(*state, path, "video_12.mp4", 960, 540, 12);
    d.nframes = 13;
    dec_info info;
    uint8_t *rgb = NULL;
    render_decoded(&d, &info, 2, &rgb);
    assert_int_equal(info.nframes, 4);
    layout L;
    check_decoded(&d, rgb, 2, &L);
}

static void test_byte_identical(void **state)
{
    fixture *f = *state;
    char a[512], b[512];
    video_desc d = tmp_desc(f, a, "repro_a.mp4", 320, 180, 2);
    path_in_tmp(b, sizeof b, "repro_b.mp4");
    mr_err err = {0};
    assert_int_equal(video_render(&d, &err), 0);
    d.path = b;
    assert_int_equal(video_render(&d, &err), 0);
    assert_true(same_bytes(a, b) > 1000);
}

static void test_odd_size_rejected(void **state)
{
    fixture *f = *state;
    char p[512];
    video_desc d = tmp_desc(f, p, "odd.mp4", 641, 360, 1);
    mr_err err = {0};
    assert_int_equal(video_render(&d, &err), MR_ERANGE);
    assert_int_equal(err.code, MR_ERANGE);
    assert_non_null(strstr(err.msg, "641x360"));
    assert_non_null(strstr(err.msg, "even"));
    assert_false(file_exists(p));
    d.width = 640;
    d.height = 359;
    assert_int_equal(video_render(&d, &err), MR_ERANGE);
    assert_false(file_exists(p));
}

static void test_bad_descs(void **state)
{
    fixture *f = *state;
    char p[512];
    video_desc d = tmp_desc(f, p, "bad.mp4", 320, 180, 13);
    mr_err err = {0};
    assert_int_equal(video_render(NULL, &err), MR_EARG);
    assert_int_equal(video_render(&d, &err), MR_ERANGE);
    assert_non_null(strstr(err.msg, "13 panels"));
    d = base_desc(f, p, 320, 180, 1);
    d.src_fps = 0;
    assert_int_equal(video_render(&d, &err), MR_ERANGE);
    d = base_desc(f, p, 320, 180, 1);
    int bad_parent[WALK_NJ];
    memcpy(bad_parent, walk_parent, sizeof bad_parent);
    bad_parent[5] = 31;
    d.parent = bad_parent;
    assert_int_equal(video_render(&d, &err), MR_EARG);
    assert_non_null(strstr(err.msg, "joint 5 has parent 31"));
    d = base_desc(f, p, 320, 180, 1);
    double keep = f->orig[3 * 40 + 1];
    f->orig[3 * 40 + 1] = NAN;
    assert_int_equal(video_render(&d, &err), MR_ENONFINITE);
    f->orig[3 * 40 + 1] = keep;
    int still = 99;
    d.stills = &still;
    d.nstills = 1;
    d.stills_pattern = "x_%d.png";
    assert_int_equal(video_render(&d, &err), MR_ERANGE);
    still = 1;
    d.stills_pattern = "x_%s.png";
    assert_int_equal(video_render(&d, &err), MR_EARG);
    assert_false(file_exists(p));
}

/* No defaults: a required field left 0 or NULL is MR_EARG naming it, from
 * video_render, video_renderer_create and video_check alike; nothing is
 * written. Fields where 0 means something (distance, rows and cols,
 * camera_set, azimuth) are accepted at 0. */
static void test_unset_fields(void **state)
{
    fixture *f = *state;
    char p[512];
    path_in_tmp(p, sizeof p, "unset.mp4");
    remove(p);
    /* each required field, cleared to 0 / NULL */
#define FIELD(name) { #name, offsetof(video_desc, name), sizeof ((video_desc *)0)->name }
    static const struct { const char *name; size_t off, size; } fields[] = {
        FIELD(width), FIELD(height), FIELD(fps), FIELD(fov_deg), FIELD(crf), FIELD(preset), FIELD(threads),
    };
#undef FIELD
    for (size_t i = 0; i < sizeof fields / sizeof fields[0]; i++) {
        video_desc d = base_desc(f, p, 320, 180, 1);
        memset((char *)&d + fields[i].off, 0, fields[i].size);
        char want[64];
        snprintf(want, sizeof want, "%s is not set", fields[i].name);
        mr_err err = {0};
        assert_int_equal(video_render(&d, &err), MR_EARG);
        if (!strstr(err.msg, want)) fail_msg("unset %s: message '%s'", fields[i].name, err.msg);
        assert_int_equal(video_check(&d, &err), MR_EARG);
        video_renderer *r = NULL;
        assert_int_equal(video_renderer_create(&d, &r, &err), MR_EARG);
        assert_null(r);
        assert_false(file_exists(p));
    }
    video_desc d = base_desc(f, p, 320, 180, 1);
    d.crf = 52;
    mr_err err = {0};
    assert_int_equal(video_check(&d, &err), MR_ERANGE);
    d = base_desc(f, p, 320, 180, 1);
    d.camera_set = 1;   /* azimuth 0, elevation 0, distance 0 (automatic), rows / cols 0: all values */
    assert_int_equal(video_check(&d, &err), 0);
    assert_int_equal(video_output_frames(120, 120, 0), 0);
}

static void test_unwritable_folder(void **state)
{
    fixture *f = *state;
    char p[512];
    video_desc d = tmp_desc(f, p, "no-such-folder/x.mp4", 320, 180, 1);
    mr_err err = {0};
    assert_int_equal(video_render(&d, &err), MR_EIO);
    assert_int_equal(err.code, MR_EIO);
    assert_non_null(strstr(err.msg, "no-such-folder/x.mp4"));
    assert_false(file_exists(p));
}

/* A failure mid-video (a still that cannot be written at frame 6) leaves no
 * file under the final name, removes the temporary, and keeps an older file
 * already under the final name untouched. */
static void test_failure_midway_leaves_nothing(void **state)
{
    fixture *f = *state;
    char p[512], still[600], tmp[600];
    video_desc d = tmp_desc(f, p, "midway.mp4", 320, 180, 2);
    snprintf(still, sizeof still, "%s/no-such-folder/s_%%d.png", tmpdir());
    int k = 6;
    mr_err err = {0};
    d.stills = &k;
    d.nstills = 1;
    d.stills_pattern = still;
    assert_int_equal(video_render(&d, &err), MR_EIO);
    assert_false(file_exists(p));
    fio_temp_name(p, tmp, sizeof tmp);
    assert_false(file_exists(tmp));

    FILE *o = fopen(p, "wb");
    assert_non_null(o);
    fputs("older video", o);
    fclose(o);
    assert_int_equal(video_render(&d, &err), MR_EIO);
    size_t n;
    unsigned char *b = slurp(p, &n);
    assert_int_equal(n, 11);
    assert_memory_equal(b, "older video", 11);
    free(b);
    assert_false(file_exists(tmp));
    remove(p);
}

typedef struct prog_log { int calls, last_done, total, monotonic; } prog_log;
static void on_progress(const video_progress *p, void *ud)
{
    prog_log *l = ud;
    if (p->done < l->last_done) l->monotonic = 0;
    l->calls++;
    l->last_done = p->done;
    l->total = p->total;
}

static void test_stills_and_progress(void **state)
{
    fixture *f = *state;
    char p[512], pat[600], s0[600];
    video_desc d = tmp_desc(f, p, "stills.mp4", 640, 360, 2);
    snprintf(pat, sizeof pat, "%s/still_%%04d.png", tmpdir());
    int ks[2] = { 0, 12 };
    prog_log log = { .monotonic = 1 };
    mr_err err = {0};
    d.stills = ks;
    d.nstills = 2;
    d.stills_pattern = pat;
    d.progress = on_progress;
    d.progress_ud = &log;
    assert_int_equal(video_render(&d, &err), 0);
    assert_true(log.calls >= 2);
    assert_true(log.monotonic);
    assert_int_equal(log.last_done, 30);
    assert_int_equal(log.total, 30);

    snprintf(s0, sizeof s0, "%s/still_0012.png", tmpdir());
    cairo_surface_t *img = cairo_image_surface_create_from_png(s0);
    assert_int_equal(cairo_surface_status(img), CAIRO_STATUS_SUCCESS);
    assert_int_equal(cairo_image_surface_get_width(img), 640);
    assert_int_equal(cairo_image_surface_get_height(img), 360);
    /* The still is lossless: the head is exactly figure-coloured. */
    video_renderer *r = open_renderer(&d, NULL);
    double head[3], x, y;
    memcpy(head, video_renderer_pose(r, 12, 0) + 3 * WALK_HEAD, sizeof head);
    assert_int_equal(video_project(r, 12, 0, head, &x, &y), 0);
    const uint8_t *data = cairo_image_surface_get_data(img);
    int st = cairo_image_surface_get_stride(img);
    const uint8_t *q = data + (size_t)(int)y * (size_t)st + 4 * (size_t)(int)x;   /* B,G,R,A */
    uint8_t rgbp[3] = { q[2], q[1], q[0] };
    assert_true(is_role_colour(rgbp, VIDEO_ROLE_ORIGINAL));
    video_renderer_destroy(r);
    cairo_surface_destroy(img);
    snprintf(s0, sizeof s0, "%s/still_0000.png", tmpdir());
    assert_true(file_exists(s0));
}

/* Overlay mode: the ghost (original) shows translucent, bluish but paler
 * than the solid figure, where it does not overlap the reconstruction. */
static void test_ghost_overlay(void **state)
{
    fixture *f = *state;
    double *shifted = malloc(sizeof(double) * 3 * WALK_NJ * (size_t)f->n);
    for (int i = 0; i < f->n * WALK_NJ; i++) {
        shifted[3 * i] = f->orig[3 * i] + 45;
        shifted[3 * i + 1] = f->orig[3 * i + 1];
        shifted[3 * i + 2] = f->orig[3 * i + 2];
    }
    video_panel p = { .label = "overlay", .role = VIDEO_ROLE_RECON, .joints = shifted, .ghost = f->orig };
    char path[512];
    video_desc d = tmp_desc(f, path, "ghost.mp4", 640, 360, 1);
    d.nframes = 13;
    d.panels = &p;
    d.camera_set = 1;
    d.azimuth_deg = 0;    /* look along -Z: the 45 cm X shift separates the figures */
    d.elevation_deg = 5;
    dec_info info;
    uint8_t *rgb = NULL;
    render_decoded(&d, &info, 2, &rgb);
    video_renderer *r = open_renderer(&d, NULL);
    double gh[3], fh[3], x, y;
    const double *pose = video_renderer_pose(r, 2, 0);
    memcpy(fh, pose + 3 * WALK_HEAD, sizeof fh);
    gh[0] = fh[0] - 45; gh[1] = fh[1]; gh[2] = fh[2];
    assert_int_equal(video_project(r, 2, 0, fh, &x, &y), 0);
    const uint8_t *solid = px(rgb, 640, (int)x, (int)y);
    assert_true(is_role_colour(solid, VIDEO_ROLE_RECON));
    assert_int_equal(video_project(r, 2, 0, gh, &x, &y), 0);
    const uint8_t *g = px(rgb, 640, (int)x, (int)y);
    if (!(g[2] > g[0] + 12 && g[0] > 90))
        fail_msg("ghost head pixel %d %d %d is not a translucent blue", g[0], g[1], g[2]);
    video_renderer_destroy(r);
    free(rgb);
    free(shifted);
}

/* The default camera follows the root: the pelvis stays near the panel's
 * centre while the figure walks 1.1 m; a fixed camera lets it cross. */
static void test_camera_follows_or_stays(void **state)
{
    video_desc d = base_desc(*state, NULL, 640, 360, 1);
    d.camera_set = 1;     /* side view: the walk along +X crosses the screen */
    d.azimuth_deg = 0;
    d.elevation_deg = 10;
    for (int fixed = 0; fixed < 2; fixed++) {
        d.camera_fixed = fixed;
        layout L;
        video_renderer *r = open_renderer(&d, &L);
        int n = video_renderer_frames(r);
        double xmin = 1e9, xmax = -1e9;
        for (int k = 0; k < n; k++) {
            double root[3], x, y;
            memcpy(root, video_renderer_pose(r, k, 0), sizeof root);
            assert_int_equal(video_project(r, k, 0, root, &x, &y), 0);
            if (x < xmin) xmin = x;
            if (x > xmax) xmax = x;
        }
        double cx = L.panel[0].x + L.panel[0].w / 2.0;
        if (!fixed) {
            assert_true(xmin > cx - 0.12 * L.panel[0].w);
            assert_true(xmax < cx + 0.12 * L.panel[0].w);
        } else {
            assert_true(xmax - xmin > 0.2 * L.panel[0].w);
        }
        video_renderer_destroy(r);
    }
}

/* The floor is seen through the same camera as the figures and follows
 * it: at tile centres around the walker (away from its shadow and body),
 * projected with the renderer's own camera, the odd tiles are the lighter
 * ones, at the first and the last frame (the camera has moved ~1 m). */
static void test_floor_under_camera(void **state)
{
    fixture *f = *state;
    enum { W = 640, H = 360 };
    video_desc d = base_desc(f, NULL, W, H, 1);
    layout L;
    video_renderer *r = open_renderer(&d, &L);
    mr_err err = {0};
    uint8_t *img = malloc((size_t)W * H * 4);
    double fy = video_renderer_floor(r);
    int last = video_renderer_frames(r) - 1;
    for (int k = 0; k <= last; k += last) {
        assert_int_equal(video_renderer_draw(r, k, img, &err), 0);
        const double *pose = video_renderer_pose(r, k, 0);
        double rx = pose[0], rz = pose[2], bx0 = 1e9, bx1 = -1e9, by0 = 1e9, by1 = -1e9;
        for (int j = 0; j < WALK_NJ; j++) {
            double x, y;
            if (video_project(r, k, 0, pose + 3 * j, &x, &y) < 0) continue;
            if (x < bx0) bx0 = x;
            if (x > bx1) bx1 = x;
            if (y < by0) by0 = y;
            if (y > by1) by1 = y;
        }
        double sum[2] = { 0, 0 };
        int n[2] = { 0, 0 };
        for (int i = -8; i <= 8; i++)
            for (int j = -8; j <= 8; j++) {
                double p[3] = { (floor(rx / 50) + i + 0.5) * 50, fy, (floor(rz / 50) + j + 0.5) * 50 };
                double g = hypot(p[0] - rx, p[2] - rz), x, y;
                if (g < 90 || g > 260) continue;   /* off the shadows, before the fog */
                if (video_project(r, k, 0, p, &x, &y) < 0) continue;
                if (x < L.panel[0].x + 6 || x > L.panel[0].x + L.panel[0].w - 6 ||
                    y < L.label[0].y + L.label[0].h + 6 || y > L.panel[0].y + L.panel[0].h - 6)
                    continue;
                if (x > bx0 - 15 && x < bx1 + 15 && y > by0 - 15 && y < by1 + 15) continue;   /* the body */
                const uint8_t *q = img + ((size_t)(H - 1 - (int)y) * W + (size_t)x) * 4;
                int odd = ((int)floor(p[0] / 50) + (int)floor(p[2] / 50)) & 1;
                sum[odd] += q[1];
                n[odd]++;
            }
        assert_true(n[0] >= 4 && n[1] >= 4);
        /* 0.09 of 255 apart without fog; allow a little fog */
        if (sum[1] / n[1] - sum[0] / n[0] < 15)
            fail_msg("frame %d: odd tiles %.1f, even %.1f (%d, %d samples)", k, sum[1] / n[1],
                     sum[0] / n[0], n[1], n[0]);
    }
    free(img);
    video_renderer_destroy(r);
}

/* video_prepare makes the context on a thread of its own; a video after
 * it, one after a prepare for another size (the size is only checked:
 * the renderer makes its own buffers), and a prepare no
 * video follows (waited for) all work. */
static void test_prepare(void **state)
{
    fixture *f = *state;
    char path[512];
    assert_int_equal(video_prepare(320, 180), 0);
    assert_int_equal(video_prepare(320, 180), 0);   /* one runs: a no-op */
    video_desc d = tmp_desc(f, path, "prepared.mp4", 320, 180, 2);
    dec_info info;
    render_decoded(&d, &info, -1, NULL);
    assert_int_equal(info.nframes, video_output_frames(f->n, 120, 30));
    assert_int_equal(video_prepare(640, 360), 0);
    d = base_desc(f, path, 320, 180, 2);
    render_decoded(&d, &info, -1, NULL);
    assert_int_equal(info.width, 320);
    assert_int_equal(video_prepare(320, 180), 0);
    video_prepare_wait();
    video_prepare_wait();   /* none runs: a no-op */
    assert_int_equal(video_prepare(15, 180), -1);
    assert_int_equal(video_prepare(0, 180), -1);   /* no default size */
    assert_int_equal(video_prepare(9000, 180), -1);
}

/* One source frame: one output frame, still a valid MP4. */
static void test_single_frame(void **state)
{
    char path[512];
    video_desc d = tmp_desc(*state, path, "single.mp4", 320, 180, 2);
    d.nframes = 1;
    dec_info info;
    render_decoded(&d, &info, -1, NULL);
    assert_int_equal(info.nframes, 1);
    assert_int_equal(info.width, 320);
}

static int global_teardown(void **state)
{
    teardown(state);
    gl_shutdown();
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_640x360_two_panels),
        cmocka_unit_test(test_1280x720_six_panels),
        cmocka_unit_test(test_twelve_panels),
        cmocka_unit_test(test_byte_identical),
        cmocka_unit_test(test_odd_size_rejected),
        cmocka_unit_test(test_bad_descs),
        cmocka_unit_test(test_unset_fields),
        cmocka_unit_test(test_unwritable_folder),
        cmocka_unit_test(test_failure_midway_leaves_nothing),
        cmocka_unit_test(test_stills_and_progress),
        cmocka_unit_test(test_ghost_overlay),
        cmocka_unit_test(test_camera_follows_or_stays),
        cmocka_unit_test(test_floor_under_camera),
        cmocka_unit_test(test_prepare),
        cmocka_unit_test(test_single_frame),
    };
    return cmocka_run_group_tests(tests, setup, global_teardown);
}
