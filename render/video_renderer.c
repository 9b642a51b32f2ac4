/* video_renderer: see video_renderer.h. */
#include "render/video_renderer.h"

#include "render/camera.h"
#include "render/floor.h"
#include "render/gl.h"
#include "render/layout.h"
#include "render/scene.h"
#include "render/text.h"
#include "render/video_style.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The automatic view (camera_set 0): a three-quarter front view, this
 * many degrees off the direction of travel, from this elevation. */
#define AUTO_AZ_OFF_DEG 60.0
#define AUTO_ELEV_DEG 12.0

static const float GUTTER_RGB[3] = { 0.20f, 0.21f, 0.24f };

struct video_renderer {
    video_desc d;
    int W, H, nout;
    double fps;
    layout L;
    cam_track track;
    double az, el, dist, fov;
    double floor_y, scale;
    int ref;                 /* panel the camera and floor come from */
    scene *sc;
    text_overlay *ov;
    double *pose;            /* njoints × 3 scratch for one interpolated pose */
    double *gpose;           /* same, ghost */
    uint8_t *bg;             /* W × H BGRA, rows bottom-up: the gutter colour */
    gl_target atlas;         /* the GL target: one slot per panel, see atlas_plan */
    int slot_w, slot_h;      /* a slot's size in GL pixels (the largest figure rectangle) */
    int slot_cols;           /* slots per atlas row */
    uint8_t *glbuf;          /* GL read-back of the figure rectangles, packed; room for the whole frame */
    uint8_t *floor;          /* fw × fh BGRA: the floor of the largest panel, per frame */
    int fw, fh;
    floor_table *ft;         /* that floor's per-pixel table (the camera only slides) */
    struct gspan { int y, x0, x1; } *gutter;   /* GL rows (bottom-up): pixels of no panel and no title */
    int ngutter;
    scene_blob *blobs;       /* njoints + 1: one panel's shadow blobs */
    uint8_t shadow_bgr[3];
    float *jrgb;             /* njoints × 3: one figure's joint colours (video_style.h) */
    int strips;              /* 1: some panel has per-frame errors (its strip is drawn) */
    double strip_max;        /* the strips' common scale: the largest per-frame error */
};

/* The pixels panel i's view is moved up by: half the label band's height
 * less, with strips, half the strip's, so the figure is centred between them. */
static double view_lift(const video_renderer *r, int i)
{
    return r->L.label[i].h - (r->strips ? r->L.strip[i].h : 0);
}

/* The resampled pose of array a at fractional source frame s. */
static void lerp_pose(const video_desc *d, const double *a, double s, double *out)
{
    int n = d->nframes, J = d->njoints;
    if (s < 0) s = 0;
    if (s > n - 1) s = n - 1;
    int i = (int)floor(s);
    if (i >= n - 1) i = n > 1 ? n - 2 : 0;
    double t = n > 1 ? s - i : 0;
    int i1 = n > 1 ? i + 1 : 0;
    const double *p0 = a + (size_t)i * (size_t)J * 3, *p1 = a + (size_t)i1 * (size_t)J * 3;
    for (int k = 0; k < J * 3; k++) out[k] = p0[k] + t * (p1[k] - p0[k]);
}

static double src_frame(const video_renderer *r, int k)
{
    return k * r->d.src_fps / r->fps;
}

static void view_for(const video_renderer *r, int k, int panel, cam_view *v)
{
    double tgt[3];
    cam_track_at(&r->track, src_frame(r, k), tgt);
    const layout_rect *p = &r->L.panel[panel];
    cam_look(tgt, r->az, r->el, r->dist, r->fov, (double)p->w / p->h, v);
    /* Centre the view in the part of the panel below the label band. */
    cam_shift(v, 0, -view_lift(r, panel) / p->h);
}

static void panel_scene(video_renderer *r, int k, int i, double s, cam_view *v, scene_panel *sp);
static void atlas_plan(video_renderer *r);

/* Pixel spans (GL rows, bottom-up) of no panel and no title: the gutters,
 * copied from r->bg into each frame. cov: W bytes of scratch. */
static void gutter_spans(video_renderer *r, unsigned char *cov)
{
    for (int y = 0; y < r->H; y++) {   /* y top-down */
        if (y >= r->L.title.y && y < r->L.title.y + r->L.title.h) continue;   /* the title band covers it */
        memset(cov, 0, (size_t)r->W);
        for (int i = 0; i < r->d.npanels; i++) {
            const layout_rect *pr = &r->L.panel[i];
            if (y >= pr->y && y < pr->y + pr->h) memset(cov + pr->x, 1, (size_t)pr->w);
        }
        for (int x = 0; x < r->W;) {
            if (cov[x]) { x++; continue; }
            int x0 = x;
            while (x < r->W && !cov[x]) x++;
            r->gutter[r->ngutter++] = (struct gspan){ r->H - 1 - y, x0, x };
        }
    }
}

/* The panels' layout and the buffers sized from it: poses, the gutter
 * background and spans, the floor image (the largest panel's), the shadow
 * blobs and the GL read-back. */
static int plan_frame(video_renderer *r, mr_err *err)
{
    int ret;
    const video_desc *d = &r->d;
    r->pose = malloc(sizeof(double) * 3 * (size_t)d->njoints);
    r->gpose = malloc(sizeof(double) * 3 * (size_t)d->njoints);
    r->jrgb = malloc(sizeof(float) * 3 * (size_t)d->njoints);
    r->bg = malloc((size_t)r->W * r->H * 4);
    if (!r->pose || !r->gpose || !r->jrgb || !r->bg) return mr_err_set(err, MR_ENOMEM, NULL, 0, "video: out of memory");
    /* the gutters never change; the panels' floors are drawn per frame */
    uint8_t g[4] = { (uint8_t)(GUTTER_RGB[2] * 255 + 0.5f), (uint8_t)(GUTTER_RGB[1] * 255 + 0.5f),
                     (uint8_t)(GUTTER_RGB[0] * 255 + 0.5f), 255 };
    for (size_t i = 0; i < (size_t)r->W * r->H; i++)
        memcpy(r->bg + 4 * i, g, 4);
    int lines = 1;   /* the most lines of a label */
    for (int i = 0; i < d->npanels; i++) {
        int nl = 1;
        for (const char *q = d->panels[i].label; q && *q; q++) nl += *q == '\n';
        if (nl > lines) lines = nl;
    }
    if ((ret = layout_compute(&(layout_desc){ .width = r->W, .height = r->H, .npanels = d->npanels,
                                              .rows = d->rows, .cols = d->cols, .label_lines = lines },
                              &r->L, err)) < 0)
        return ret;
    for (int i = 0; i < d->npanels; i++) {
        if (r->L.panel[i].w > r->fw) r->fw = r->L.panel[i].w;
        if (r->L.panel[i].h > r->fh) r->fh = r->L.panel[i].h;
    }
    r->floor = malloc((size_t)r->fw * r->fh * 4);
    r->blobs = malloc(sizeof *r->blobs * (size_t)(d->njoints + 1));
    for (int k = 0; k < 3; k++)
        r->shadow_bgr[k] = (uint8_t)(scene_shadow_rgb[2 - k] * 255 + 0.5f);
    r->glbuf = malloc((size_t)r->W * r->H * 4);
    /* at most one span per gap between panels per row */
    r->gutter = malloc(sizeof *r->gutter * (size_t)r->H * (size_t)(d->npanels + 1));
    unsigned char *cov = malloc((size_t)r->W);
    if (!r->floor || !r->glbuf || !r->gutter || !cov || !r->blobs) {
        free(cov);
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "video: out of memory");
    }
    gutter_spans(r, cov);
    free(cov);
    return 0;
}

/* The reference panel (the first original, else the first) and, from its
 * motion, the floor height and the figure size, once per video so neither
 * jumps. */
static void measure_figure(video_renderer *r)
{
    const video_desc *d = &r->d;
    r->ref = 0;
    for (int i = 0; i < d->npanels; i++)
        if (d->panels[i].role == VIDEO_ROLE_ORIGINAL) { r->ref = i; break; }
    const double *J = d->panels[r->ref].joints;
    int N = d->nframes, NJ = d->njoints;
    double miny = INFINITY, ext = 0;
    for (int f = 0; f < N; f++) {
        double lo = INFINITY, hi = -INFINITY;
        for (int j = 0; j < NJ; j++) {
            double y = J[((size_t)f * NJ + j) * 3 + 1];
            if (y < lo) lo = y;
            if (y > hi) hi = y;
        }
        if (lo < miny) miny = lo;
        if (hi - lo > ext) ext = hi - lo;
    }
    r->scale = ext < 30 ? 30 : ext > 400 ? 400 : ext;
    /* The floor touches the bottom of the lowest joint sphere (radius
     * 0.026 × figure height, see scene.c), i.e. the lowest joint centre
     * minus that radius. */
    r->floor_y = miny - 0.026 * r->scale;
    for (int i = 0; i < d->npanels; i++)
        for (int f = 0; d->panels[i].frame_err && f < N; f++) {
            double e = d->panels[i].frame_err[f];
            r->strips = 1;
            if (isfinite(e) && e > r->strip_max) r->strip_max = e;
        }
}

/* The automatic distance (distance_cm 0): the camera's, at which the
 * sphere around the reference motion seen from its tracked target fits
 * the part of panel 1 below its label band. */
static double fit_distance(const video_renderer *r)
{
    const double *J = r->d.panels[r->ref].joints;
    int N = r->d.nframes, NJ = r->d.njoints;
    double R = 0;
    for (int f = 0; f < N; f++) {
        double t[3];
        cam_track_at(&r->track, f, t);
        for (int j = 0; j < NJ; j++) {
            const double *p = J + ((size_t)f * NJ + j) * 3;
            double q = sqrt((p[0] - t[0]) * (p[0] - t[0]) + (p[1] - t[1]) * (p[1] - t[1]) +
                            (p[2] - t[2]) * (p[2] - t[2]));
            if (q > R) R = q;
        }
    }
    R += 0.07 * r->scale;   /* head sphere and bone radius */
    /* the half-angle tangents of that part of the panel, vertical and horizontal */
    const layout_rect *p0 = &r->L.panel[0];
    double t = tan(r->fov * 3.14159265358979323846 / 360);
    double tv = t * (p0->h - r->L.label[0].h - (r->strips ? r->L.strip[0].h : 0)) / p0->h, th = t * p0->w / p0->h;
    return R * 1.02 / sin(atan(tv < th ? tv : th));
}

/* The camera: its track over the reference motion, its angles (given, or
 * the automatic view) and its distance (given, or fit_distance). */
static int place_camera(video_renderer *r, mr_err *err)
{
    int ret;
    const video_desc *d = &r->d;
    int N = d->nframes;
    if ((ret = cam_track_compute(&(cam_track_desc){ .joints = d->panels[r->ref].joints, .nframes = N,
                                     .njoints = d->njoints, .root = d->root_joint, .src_fps = d->src_fps,
                                     .fixed = d->camera_fixed, .height = 0.5 * r->scale,
                                     .floor_y = r->floor_y }, &r->track, err)) < 0)
        return ret;
    r->fov = d->fov_deg;
    if (d->camera_set) {
        r->az = d->azimuth_deg;
        r->el = d->elevation_deg;
    } else {
        /* A three-quarter front view of the direction of travel, if any. */
        double dx = r->track.x[N - 1] - r->track.x[0], dz = r->track.z[N - 1] - r->track.z[0];
        double head = hypot(dx, dz) > 30 ? atan2(dx, dz) * 180 / 3.14159265358979323846 : 0;
        r->az = head + AUTO_AZ_OFF_DEG;
        r->el = AUTO_ELEV_DEG;
    }
    r->dist = d->distance_cm > 0 ? d->distance_cm : fit_distance(r);
    return 0;
}

/* The floor table for the target at frame 0; later frames slide it. */
static int make_floor(video_renderer *r, mr_err *err)
{
    /* (cam_look clears its output first, so the target goes in a copy.) */
    cam_view v;
    double tg[3];
    cam_track_at(&r->track, 0, tg);
    cam_look(tg, r->az, r->el, r->dist, r->fov, (double)r->fw / r->fh, &v);
    cam_shift(&v, 0, -view_lift(r, 0) / r->fh);
    if (floor_table_create(&v, r->fw, r->fh, r->floor_y, scene_default_bg, &r->ft) < 0)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "video: out of memory");
    return 0;
}

/* The title and the panels' labels, rendered once. */
static int make_overlay(video_renderer *r, mr_err *err)
{
    const video_desc *d = &r->d;
    const char **labels = malloc(sizeof(char *) * (size_t)d->npanels);
    if (!labels) return mr_err_set(err, MR_ENOMEM, NULL, 0, "video: out of memory");
    for (int i = 0; i < d->npanels; i++) labels[i] = d->panels[i].label;
    int ret = text_overlay_create(&r->L, d->title, labels, &r->ov, err);
    free(labels);
    return ret;
}

int video_renderer_create(const video_desc *d, video_renderer **out, mr_err *err)
{
    int ret;
    if ((ret = video_check(d, err)) < 0) return ret;
    video_prepare_wait();   /* the context, if video_prepare is making it */
    video_renderer *r = calloc(1, sizeof *r);
    if (!r) return mr_err_set(err, MR_ENOMEM, NULL, 0, "video: out of memory");
    r->d = *d;
    r->W = d->width;
    r->H = d->height;
    r->fps = d->fps;
    r->nout = video_output_frames(d->nframes, d->src_fps, d->fps);
    if ((ret = plan_frame(r, err)) < 0)
        goto fail;
    measure_figure(r);
    if ((ret = place_camera(r, err)) < 0 || (ret = make_floor(r, err)) < 0 ||
        (ret = scene_create(&r->sc, err)) < 0 || (ret = make_overlay(r, err)) < 0)
        goto fail;
    atlas_plan(r);
    if ((ret = gl_begin(&r->atlas, err)) < 0)
        goto fail;
    *out = r;
    return 0;
fail:
    video_renderer_destroy(r);
    return ret;
}

int video_renderer_frames(const video_renderer *r) { return r ? r->nout : 0; }

void video_renderer_size(const video_renderer *r, int *width, int *height)
{
    *width = r->W;
    *height = r->H;
}

double video_renderer_floor(const video_renderer *r) { return r->floor_y; }

const double *video_renderer_pose(video_renderer *r, int k, int panel)
{
    if (!r || k < 0 || k >= r->nout || panel < 0 || panel >= r->d.npanels) return NULL;
    lerp_pose(&r->d, r->d.panels[panel].joints, src_frame(r, k), r->pose);
    return r->pose;
}

int video_project(const video_renderer *r, int k, int panel, const double p[3], double *x, double *y)
{
    if (!r || k < 0 || k >= r->nout || panel < 0 || panel >= r->d.npanels) return -1;
    cam_view v;
    view_for(r, k, panel, &v);
    const layout_rect *pr = &r->L.panel[panel];
    double px, py;
    if (cam_project(&v, p, pr->w, pr->h, &px, &py) < 0) return -1;
    *x = pr->x + px;
    *y = pr->y + py;
    return 0;
}

/* The scene description of panel i at output frame k (source frame s):
 * its view, viewport, floor and figures (posed into r->pose / r->gpose,
 * so valid until the next call). */
static void panel_scene(video_renderer *r, int k, int i, double s, cam_view *v, scene_panel *sp)
{
    const video_desc *d = &r->d;
    const video_panel *p = &d->panels[i];
    const layout_rect *pr = &r->L.panel[i];
    view_for(r, k, i, v);
    lerp_pose(d, p->joints, s, r->pose);
    const float *c = video_role_rgb[p->role == VIDEO_ROLE_RECON];
    *sp = (scene_panel){
        .view = v, .vp = { pr->x, r->H - (pr->y + pr->h), pr->w, pr->h },
        .floor_y = r->floor_y, .no_antialias = d->no_antialias,
        .fig = { .joints = r->pose, .njoints = d->njoints, .parent = d->parent,
                 .head_joint = d->head_joint, .rgba = { c[0], c[1], c[2], 1 }, .scale_cm = r->scale },
    };
    if (d->side || p->joint_err) {
        /* the per-joint errors of the nearest source frame */
        int f = (int)lround(s < 0 ? 0 : s > d->nframes - 1 ? d->nframes - 1 : s);
        video_joint_colours(c, d->side, p->joint_err ? p->joint_err + (size_t)f * d->njoints : NULL,
                            d->njoints, r->jrgb);
        sp->fig.joint_rgb = r->jrgb;
    }
    if (p->ghost) {
        const float *gc = video_ghost_rgb;
        lerp_pose(d, p->ghost, s, r->gpose);
        sp->ghost = (scene_figure){ .joints = r->gpose, .njoints = d->njoints, .parent = d->parent,
                                    .head_joint = d->head_joint,
                                    .rgba = { gc[0], gc[1], gc[2], VIDEO_GHOST_ALPHA }, .scale_cm = r->scale };
    }
}

/* The rectangle around the figures of panel scene sp (frame pixels, GL
 * bottom-up), set up for the figure pass; returns 0 when none is in view. */
static int figure_rect(scene_panel *sp, int rect[4])
{
    sp->layers = SCENE_FIGURES;   /* the shadows are on the CPU floor */
    return scene_figure_rect(sp, rect);
}

/* The GL target is an atlas of one slot per panel, each as large as the
 * largest rectangle around that video's figures in any panel and frame.
 * Each frame clears the whole atlas, which llvmpipe does tile by tile at
 * memory speed, where a scissored clear of the rectangles of a frame-sized
 * target runs a quad through the fragment pipeline (measured at 1280x720,
 * 6 panels, figures as in configs/walk_study.ini: ~4 ms per frame for 0.8 M
 * samples). */
static void atlas_plan(video_renderer *r)
{
    const video_desc *d = &r->d;
    int mw = 1, mh = 1;
    for (int k = 0; k < r->nout; k++) {
        double s = src_frame(r, k);
        for (int i = 0; i < d->npanels; i++) {
            cam_view v;
            scene_panel sp;
            int rc[4];
            panel_scene(r, k, i, s, &v, &sp);
            if (!figure_rect(&sp, rc)) continue;
            if (rc[2] > mw) mw = rc[2];
            if (rc[3] > mh) mh = rc[3];
        }
    }
    r->slot_w = mw;
    r->slot_h = mh;
    /* A row of slots, wrapped at 8192 GL pixels (llvmpipe allows 16384). */
    int cols = d->npanels;
    while (cols > 1 && cols * r->slot_w > 8192) cols--;
    r->slot_cols = cols;
    int rows = (d->npanels + cols - 1) / cols;
    r->atlas = (gl_target){ .width = cols * r->slot_w, .height = rows * r->slot_h, .samples = 1 };
}

/* Panel i's floor, a centred crop of the one floor image, and its
 * figure's contact shadows, into the frame (rows bottom-up) at dst. */
static void draw_floor(video_renderer *r, int i, const scene_panel *sp, const double tgt[3], uint8_t *dst)
{
    const layout_rect *pr = &r->L.panel[i];
    size_t stride = (size_t)r->W * 4;
    int ox = (r->fw - pr->w) / 2, oy = (r->fh - pr->h) / 2;
    for (int y = 0; y < pr->h; y++)
        memcpy(dst + (size_t)y * stride, r->floor + ((size_t)(y + oy) * r->fw + (size_t)ox) * 4,
               4 * (size_t)pr->w);
    /* The contact shadows, on the CPU too: each floor pixel's ground point
     * is in the floor table, and a soft blob needs no supersampling. */
    int nb = scene_shadow_blobs(&sp->fig, r->floor_y, r->blobs);
    for (int b = 0; b < nb; b++) {
        int box[4];
        if (scene_blob_rect(sp, &r->blobs[b], box) < 0) {
            box[0] = box[1] = 0;   /* partly behind the camera: test every pixel */
            box[2] = pr->w;
            box[3] = pr->h;
        } else {
            int y0 = pr->h - box[3], y1 = pr->h - box[1];   /* top-down → bottom-up */
            box[1] = y0 < 0 ? 0 : y0;
            box[3] = y1 > pr->h ? pr->h : y1;
            if (box[0] < 0) box[0] = 0;
            if (box[2] > pr->w) box[2] = pr->w;
        }
        const scene_blob *sb = &r->blobs[b];
        floor_blob fb = { sb->x, sb->z, sb->r, sb->alpha, { r->shadow_bgr[0], r->shadow_bgr[1], r->shadow_bgr[2] } };
        floor_table_blob(r->ft, tgt[0], tgt[2], &fb, box, ox, oy, dst, stride);
    }
}

/* Panel i's figures, drawn by GL into the panel's slot of the atlas
 * (atlas_plan). rect: the rectangle around them in the frame (GL pixels,
 * bottom-up), q: where it lies in the atlas; q stays empty when no figure
 * is in view. */
static int draw_figures(video_renderer *r, int i, scene_panel *sp, int rect[4], int q[4], mr_err *err)
{
    memset(q, 0, 4 * sizeof *q);
    if (!figure_rect(sp, rect)) return 0;
    /* atlas_plan sized the slots from these very rectangles */
    if (rect[2] > r->slot_w) rect[2] = r->slot_w;
    if (rect[3] > r->slot_h) rect[3] = r->slot_h;
    int sx = i % r->slot_cols * r->slot_w, sy = i / r->slot_cols * r->slot_h;
    q[0] = sx;
    q[1] = sy;
    q[2] = rect[2];
    q[3] = rect[3];
    /* the panel's viewport, moved so the rectangle lands in the slot */
    sp->vp[0] += sx - rect[0];
    sp->vp[1] += sy - rect[1];
    memcpy(sp->scissor, q, sizeof sp->scissor);
    return scene_draw_panel(r->sc, sp, err);
}

/* Reads the atlas slots back and lays each figure rectangle, premultiplied,
 * over the frame. */
static int composite_figures(video_renderer *r, int rects[][4], int qr[][4], uint8_t *bgra, mr_err *err)
{
    int ret;
    if ((ret = gl_read_rects((const int (*)[4])qr, r->d.npanels, r->glbuf, err)) < 0) return ret;
    size_t stride = (size_t)r->W * 4;
    const uint8_t *g = r->glbuf;   /* the rectangles, packed one after the other */
    for (int i = 0; i < r->d.npanels; i++) {
        if (rects[i][2] <= 0) continue;
        size_t gs = (size_t)qr[i][2] * 4;   /* one row of the layer */
        for (int y = 0; y < rects[i][3]; y++, g += gs) {
            uint8_t *o = bgra + (size_t)(rects[i][1] + y) * stride + 4 * (size_t)rects[i][0];
            floor_composite_over(o, g, (size_t)rects[i][2]);
        }
    }
    return 0;
}

int video_renderer_draw(video_renderer *r, int k, unsigned char *bgra, mr_err *err)
{
    int ret;
    if (!r || !bgra || k < 0 || k >= r->nout)
        return mr_err_set(err, MR_EARG, NULL, 0, "video_renderer_draw: frame %d of %d", k, r ? r->nout : 0);
    const video_desc *d = &r->d;
    if ((ret = gl_begin(&r->atlas, err)) < 0)
        return ret;
    /* The frame is put together on the CPU: gutters, then every panel's
     * floor (floor.h, one image shared by all panels) with its figure's
     * contact shadows, then the figures, which GL draws over a transparent
     * background only inside the rectangle around each, composited over
     * the floor, then the text. Outside those rectangles GL does nothing. */
    double s = src_frame(r, k);
    int rects[LAYOUT_MAX_PANELS][4], qr[LAYOUT_MAX_PANELS][4];
    memset(rects, 0, sizeof rects);
    size_t stride = (size_t)r->W * 4;
    for (int i = 0; i < r->ngutter; i++) {
        const struct gspan *g = &r->gutter[i];
        size_t o = (size_t)g->y * stride + 4 * (size_t)g->x0;
        memcpy(bgra + o, r->bg + o, 4 * (size_t)(g->x1 - g->x0));
    }
    /* One floor image for every panel: the panels of a grid differ in size
     * by a pixel at most (1280 / 3), which moves the floor by under half a
     * pixel; each panel takes a centred crop of it. */
    double tgt[3];
    cam_track_at(&r->track, s, tgt);
    floor_table_draw(r->ft, tgt[0], tgt[2], r->floor, (size_t)r->fw * 4);
    /* The figures are antialiased by the scene's shader (analytic
     * coverage, scene.h). */
    gl_bind(0);
    gl_clear();
    for (int i = 0; i < d->npanels; i++) {
        const layout_rect *pr = &r->L.panel[i];
        cam_view v;
        scene_panel sp;
        panel_scene(r, k, i, s, &v, &sp);
        draw_floor(r, i, &sp, tgt, bgra + (size_t)(r->H - (pr->y + pr->h)) * stride + 4 * (size_t)pr->x);
        if ((ret = draw_figures(r, i, &sp, rects[i], qr[i], err)) < 0) return ret;
    }
    if ((ret = composite_figures(r, rects, qr, bgra, err)) < 0) return ret;
    if (s > d->nframes - 1) s = d->nframes - 1;   /* clamped before the conversion */
    for (int i = 0; i < d->npanels; i++)
        if (d->panels[i].frame_err)
            video_strip_draw(bgra, r->W, r->H, &r->L.strip[i], d->panels[i].frame_err, d->nframes,
                             r->strip_max, s, video_role_rgb[d->panels[i].role == VIDEO_ROLE_RECON]);
    char tt[96];
    int sf = s > 0 ? (int)lround(s) : 0;
    snprintf(tt, sizeof tt, "t = %.2f s   frame %d/%d", k / r->fps, sf + 1, d->nframes);
    return text_overlay_apply(r->ov, tt, bgra, err);
}

void video_renderer_destroy(video_renderer *r)
{
    if (!r) return;
    cam_track_free(&r->track);
    scene_destroy(r->sc);
    text_overlay_destroy(r->ov);
    floor_table_destroy(r->ft);
    void *bufs[] = { r->pose, r->gpose, r->jrgb, r->bg, r->glbuf, r->blobs, r->gutter, r->floor, r };
    for (size_t i = 0; i < sizeof bufs / sizeof bufs[0]; i++) free(bufs[i]);
}
