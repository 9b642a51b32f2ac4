/* show: the shown motion's panels and the comparison video. See show.h. */
#include "app/show.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/metrics.h"
#include "app/fold.h"
#include "core/fileio.h"
#include "core/path.h"
#include "model/amc.h"
#include "model/asf.h"
#include "model/mmat.h"
#include "model/skel.h"
#include "app/report.h"
#include "app/video_lib.h"

int show_init(show *s, const cfg *c, const mr_motion *m, double fps, mr_err *err)
{
    int n = c->video.npanels;
    *s = (show){ .motion = m, .skel = m->skel, .fps = fps, .nframes = m->nframes,
                 .njoints = m->skel->nbones, .npanels = n };
    s->panel = calloc((size_t)n, sizeof *s->panel);
    s->orig = motion_fk(m, NULL);
    if (!s->panel || !s->orig)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    return 0;
}

void show_free(show *s)
{
    for (int p = 0; s->panel && p < s->npanels; p++) {
        if (!s->panel[p].shared)
            free(s->panel[p].pos);
        skel_destroy(s->panel[p].own_asf);
    }
    free(s->panel);
    free(s->orig);
    *s = (show){0};
}

void show_take(show *s, const cfg *c, const char *motion, int method, int rank, fold_recon *r)
{
    if (!c->video.enabled || !c->video.motion || strcmp(motion, c->video.motion) != 0)
        return;
    const show_panel *first = NULL; /* the panel that took r's positions */
    for (int p = 0; p < c->video.npanels; p++) {
        const cfg_panel *cp = &c->video.panels[p];
        int pdim = cp->dim ? cp->dim : rank;
        if (cp->method != method || pdim != r->dim || s->panel[p].pos)
            continue;
        if (first) { /* the same reconstruction twice (`panels = pca:2 pca:2`) */
            s->panel[p] = *first;
            s->panel[p].shared = 1;
            continue;
        }
        s->panel[p] = (show_panel){ .pos = r->pos, .err = r->m.pos, .ang = r->m.ang,
                                    .dim = r->dim };
        r->pos = NULL;
        first = &s->panel[p];
    }
}

static void on_progress(const video_progress *p, void *ud)
{
    FILE *log = ud;
    fprintf(log, "\rvideo: %d/%d frames  %.0f fps  %.1f s left   ", p->done, p->total, p->fps, p->eta_s);
    if (p->done == p->total)
        fputc('\n', log);
    fflush(log);
}

static const char *preimage_words(cfg_preimage p)
{
    return p == CFG_PRE_KWOK_TSANG ? "Kwok\u2013Tsang" : p == CFG_PRE_FIXED_POINT ? "fixed point"
         : p == CFG_PRE_LEARNED ? "learned" : p == CFG_PRE_BARYCENTRIC ? "barycentric" : "default";
}

void show_method_label(const cfg_method *cm, int dim, char *buf, size_t cap)
{
    char r[24] = "";
    if (dim > 0)
        snprintf(r, sizeof r, " r = %d", dim);
    if (cm->type == CFG_PCA) {
        char vf[48] = "";
        if (cm->var_fraction > 0)
            snprintf(vf, sizeof vf, ", %g %% variance", 100 * cm->var_fraction);
        snprintf(buf, cap, "PCA%s%s%s", r, cm->uncentered ? ", uncentred" : "", vf);
    } else if (cm->type == CFG_KPCA) {
        char sg[48];
        if (cm->kernel_linear)
            snprintf(sg, sizeof sg, "linear kernel");
        else if (cm->auto_sigma)
            snprintf(sg, sizeof sg, "\u03c3 = auto");
        else if (cm->sigma > 0)
            snprintf(sg, sizeof sg, "\u03c3 = %g", cm->sigma);
        else if (cm->sigma_scale == 1)
            snprintf(sg, sizeof sg, "\u03c3 = median");
        else
            snprintf(sg, sizeof sg, "\u03c3 = %g \u00d7 median", cm->sigma_scale);
        snprintf(buf, cap, "Kernel PCA%s (%s, %s)", r, sg, preimage_words(cm->preimage));
    } else if (cm->type == CFG_GPLVM) {
        char m[32] = "exact";
        if (cm->inducing > 0)
            snprintf(m, sizeof m, "%d inducing", cm->inducing);
        snprintf(buf, cap, "GP-LVM%s (%s)", r, m);
    } else {
        char k[32];
        if (cm->auto_neighbors)
            snprintf(k, sizeof k, "k = auto");
        else
            snprintf(k, sizeof k, "k = %d", cm->neighbors);
        snprintf(buf, cap, "Isomap%s (%s, %s)", r, k, preimage_words(cm->preimage));
    }
}

void show_error_label(double pos_cm, double ang_deg, char *buf, size_t cap)
{
    snprintf(buf, cap, "pos RMS %.2f cm \u00b7 angle %.1f\u00b0", pos_cm, ang_deg);
}

/* The skeleton an `amc:` panel is read on: the shown motion's, or the
 * panel's own `@<file>.asf` (loaded into sp->own_asf), which must have the
 * shown skeleton's DOF layout and bone hierarchy (the panel is measured
 * against the shown motion and drawn with its bones). */
static int amc_panel_skel(show *S, const cfg *c, const cfg_panel *cp, int p, const mr_skel **out,
                          mr_err *err)
{
    show_panel *sp = &S->panel[p];
    if (S->skel->bvh) /* cfg_check refuses it; a fault of the program if it comes here */
        return mr_err_set(err, MR_ECONFIG, c->path, cp->line,
                          "panel %d: '%s' is an AMC motion, but the shown motion '%s' is a BVH "
                          "motion", p + 1, cp->amc_path, c->video.motion);
    *out = S->skel;
    if (!cp->asf_path)
        return 0;
    int ret = asf_load(cp->asf_path, &sp->own_asf, err);
    if (ret < 0)
        return ret;
    if (!show_same_topology(S->skel, sp->own_asf))
        return mr_err_set(err, MR_ESKEL, c->path, cp->line,
                          "panel %d: skeleton '%s' does not have the bones of the shown "
                          "motion's skeleton '%s' (same names, DOFs and parents)", p + 1,
                          cp->asf_path, S->skel->name ? S->skel->name : "?");
    *out = sp->own_asf;
    return 0;
}

/* An `amc:<file>` panel: a motion read back from an AMC file (an earlier
 * run's reconstruction, say) at the analysis frame rate, on the shown
 * motion's skeleton or its own, measured against the shown motion with its
 * root path put back. */
static int load_amc_panel(show *S, const cfg *c, const cfg_panel *cp, int p, mr_err *err)
{
    mr_motion m = {0};
    const mr_skel *asf = NULL;
    int ret;
    if ((ret = amc_panel_skel(S, c, cp, p, &asf, err)) < 0 ||
        (ret = amc_load(cp->amc_path, asf, S->fps, &m, err)) < 0)
        return ret;
    if (m.nframes != S->motion->nframes) {
        ret = mr_err_set(err, MR_ECONFIG, c->path, cp->line,
                         "panel %d: '%s' has %d frames, the shown motion '%s' has %d at %g fps",
                         p + 1, cp->amc_path, m.nframes, c->video.motion, S->motion->nframes,
                         S->fps);
        motion_free(&m);
        return ret;
    }
    double *pos = motion_fk(&m, S->motion);
    if (!pos) {
        motion_free(&m);
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    }
    double mean;
    show_panel *sp = &S->panel[p];
    metrics_positions(S->orig, pos, S->nframes, S->njoints, &sp->err, &mean);
    sp->ang = motion_angle_rms(S->motion, &m);
    sp->pos = pos;
    sp->nframes = m.nframes;
    motion_free(&m);
    return 0;
}

/* The stills' 0-based frame numbers into stills (NULL: only checked). */
static int stills_frames(const show *S, const cfg *c, int *stills, mr_err *err)
{
    int nout = video_output_frames(S->nframes, S->fps, c->video.fps);
    if (nout < 1) /* the rates are positive here: the count is too large for an int */
        return mr_err_set(err, MR_ERANGE, c->path, c->video.file_line,
                          "[video] motion '%s': %d frames at %g fps make more than the %d frames "
                          "a video may have at %g fps", c->video.motion, S->nframes, S->fps,
                          VIDEO_MAX_FRAMES, c->video.fps);
    for (int i = 0; i < c->video.nstills; i++) {
        if (c->video.stills[i] > nout)
            return mr_err_set(err, MR_ERANGE, c->path, c->video.stills_line,
                              "[video] stills: frame %d is past the video's last frame (%d)",
                              c->video.stills[i], nout);
        if (stills)
            stills[i] = c->video.stills[i] - 1;
    }
    return 0;
}

int show_same_topology(const mr_skel *a, const mr_skel *b)
{
    if (a == b)
        return 1;
    if (mmat_layout_diff(a, b))
        return 0;
    for (int j = 0; j < a->nbones; j++)
        if (a->bones[j].parent != b->bones[j].parent)
            return 0;
    return 1;
}

/* A motion panel (a config without methods): motion m's joint positions,
 * drawn with the shown motion's bones, so its skeleton must have them. */
static int load_motion_panel(show *S, const cfg *c, const cfg_panel *cp, int p,
                             const mr_motion *m, mr_err *err)
{
    if (!show_same_topology(S->skel, m->skel))
        return mr_err_set(err, MR_ESKEL, c->path, cp->line,
                          "[video] panel %d: motion '%s' is on skeleton '%s', whose bones differ "
                          "from those of '%s' (skeleton '%s'): the panels of one video share one "
                          "bone hierarchy", p + 1, m->name, m->skel->name ? m->skel->name : "?",
                          S->motion->name, S->skel->name ? S->skel->name : "?");
    if (!(S->panel[p].pos = motion_fk(m, NULL)))
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    S->panel[p].nframes = m->nframes;
    S->panel[p].motion = m;
    return 0;
}

/* *pos (have frames of nj joints) made n frames long, the last frame held. */
static int hold_last(double **pos, int have, int n, int nj)
{
    if (have >= n)
        return 0;
    size_t fsz = 3 * (size_t)nj;
    double *q = realloc(*pos, sizeof(double) * fsz * (size_t)n);
    if (!q)
        return -1;
    for (int f = have; f < n; f++)
        memcpy(q + (size_t)f * fsz, q + (size_t)(have - 1) * fsz, sizeof(double) * fsz);
    *pos = q;
    return 0;
}

/* Without a method, panels of motions of different lengths: the video runs
 * to the longest, a shorter motion holds its last frame; and every motion
 * panel follows the shown motion's ground path (its root's x, z), as a
 * reconstruction does, so that the one camera keeps every figure in view. */
static int align_motion_panels(show *S, const cfg *c, mr_err *err)
{
    int n = S->nframes, nj = S->njoints;
    for (int p = 0; p < S->npanels; p++)
        if (S->panel[p].pos && S->panel[p].nframes > n)
            n = S->panel[p].nframes;
    if (hold_last(&S->orig, S->nframes, n, nj) < 0)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    for (int p = 0; p < S->npanels; p++) {
        show_panel *sp = &S->panel[p];
        if (!sp->pos || hold_last(&sp->pos, sp->nframes, n, nj) < 0) {
            if (sp->pos)
                return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
            continue;
        }
        for (int f = 0; c->video.panels[p].motion >= 0 && f < n; f++) {
            double *q = sp->pos + (size_t)f * 3 * nj;
            const double *o = S->orig + (size_t)f * 3 * nj;
            double dx = o[0] - q[0], dz = o[2] - q[2];
            for (int j = 0; j < nj; j++) {
                q[3 * j] += dx;
                q[3 * j + 2] += dz;
            }
        }
    }
    S->nframes = n;
    return 0;
}

int show_prepare(show *S, const cfg *c, const mr_motion *const *motions, mr_err *err)
{
    int ret = 0;
    for (int p = 0; ret == 0 && p < c->video.npanels; p++) {
        const cfg_panel *cp = &c->video.panels[p];
        if (cp->method == CFG_PANEL_AMC)
            ret = load_amc_panel(S, c, cp, p, err);
        else if (cp->method < 0 && cp->motion >= 0)
            ret = load_motion_panel(S, c, cp, p, motions[cp->motion], err);
    }
    if (ret == 0 && c->render_only)
        ret = align_motion_panels(S, c, err);
    return ret ? ret : stills_frames(S, c, NULL, err);
}

void show_frame_errors(const show *S, const double *pos, double *fe, double *je)
{
    int nj = S->njoints;
    for (int f = 0; f < S->nframes; f++) {
        double sum = 0;
        for (int j = 0; j < nj; j++) {
            const double *a = pos + ((size_t)f * nj + j) * 3, *b = S->orig + ((size_t)f * nj + j) * 3;
            double d2 = (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                        (a[2] - b[2]) * (a[2] - b[2]);
            sum += d2;
            if (je)
                je[(size_t)f * nj + j] = sqrt(d2);
        }
        fe[f] = sqrt(sum / nj);
    }
}

/* The video's panels in config order, with their labels. */
static int build_panels(show *S, const cfg *c, video_panel *vp, char (*labels)[256],
                        double *errs, mr_err *err)
{
    for (int p = 0; p < c->video.npanels; p++) {
        const cfg_panel *cp = &c->video.panels[p];
        if (cp->method == CFG_PANEL_AMC) { /* read by show_prepare */
            char *stem = path_stem(cp->amc_path);
            if (!stem)
                return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
            char el[64];
            show_error_label(S->panel[p].err, S->panel[p].ang, el, sizeof el);
            snprintf(labels[p], sizeof labels[p], "%s\n%s", stem, el);
            free(stem);
        } else if (cp->method < 0) {
            const mr_motion *m = cp->motion >= 0 ? S->panel[p].motion : S->motion;
            if (c->render_only)
                snprintf(labels[p], sizeof labels[p], "%s   skeleton %s", m->name,
                         m->skel->name ? m->skel->name : "?");
            else
                snprintf(labels[p], sizeof labels[p], "original");
            vp[p] = (video_panel){ .label = labels[p], .role = VIDEO_ROLE_ORIGINAL,
                                   .joints = cp->motion >= 0 ? S->panel[p].pos : S->orig };
            continue;
        } else {
            const cfg_method *cm = &c->methods[cp->method];
            if (!S->panel[p].pos) /* a fault of the program, not of the config */
                return mr_err_set(err, MR_ECONFIG, c->path, cp->line,
                                  "panel %d (%s) has no reconstruction of '%s'", p + 1, cm->id,
                                  c->video.motion);
            char ml[128], el[64];
            show_method_label(cm, S->panel[p].dim, ml, sizeof ml);
            show_error_label(S->panel[p].err, S->panel[p].ang, el, sizeof el);
            snprintf(labels[p], sizeof labels[p], "%s\n%s", ml, el);
        }
        double *fe = errs + (size_t)p * S->nframes * (1 + S->njoints);
        double *je = c->video.joint_errors ? fe + S->nframes : NULL;
        show_frame_errors(S, S->panel[p].pos, fe, je);
        vp[p] = (video_panel){ .label = labels[p], .role = VIDEO_ROLE_RECON,
                               .joints = S->panel[p].pos,
                               .ghost = c->video.overlay ? S->orig : NULL,
                               .frame_err = fe, .joint_err = je };
    }
    return 0;
}

/* "07_01 (held out)": "held out" only when the space was learned without
 * this motion. */
static void video_title(const show *S, const cfg *c, char *title, size_t cap)
{
    int in_train = 0;
    if (c->render_only) { /* "07_01", or "3 motions on the path of 07_01" */
        if (c->video.npanels > 1)
            snprintf(title, cap, "%d motions on the path of %s", c->video.npanels,
                     c->video.motion);
        else
            snprintf(title, cap, "%s", c->video.motion);
        return;
    }
    for (int i = 0; i < c->ntrain; i++)
        in_train |= strcmp(c->train[i].path, S->motion->name) == 0 ||
                    strcmp(c->train[i].stem, c->video.motion) == 0;
    snprintf(title, cap, "%s (%s)", c->video.motion,
             c->leave_one_out ? "held out in turn" : in_train ? "in the training set" : "held out");
}

/* "<dir>/stills/<stem>_%d.png" as a printf pattern: every '%' of the
 * folder and the stem doubled ("100%.mp4" -> "stills/100%%_%d.png"). A new
 * string, NULL when out of memory. */
static char *stills_pattern(const char *dir, const char *stem)
{
    size_t n = strlen(dir) + strlen(stem), o = 0;
    char *s = malloc(2 * n + sizeof "/stills/_%d.png");
    if (!s)
        return NULL;
    for (int part = 0; part < 2; part++) {
        for (const char *q = part ? stem : dir; *q; q++) {
            s[o++] = *q;
            if (*q == '%')
                s[o++] = '%';
        }
        strcpy(s + o, part ? "_%d.png" : "/stills/");
        o += strlen(s + o);
    }
    return s;
}

/* The stills' 0-based frame numbers into stills, and when there are any the
 * folder dir/stills and the file pattern of "<dir>/stills/<video stem>_<n>.png"
 * (a new string) into *pattern. */
static int stills_setup(const show *S, const cfg *c, const char *dir, int *stills,
                        char **pattern, mr_err *err)
{
    int ret = stills_frames(S, c, stills, err);
    if (ret < 0 || !c->video.nstills)
        return ret;
    char *stem = path_stem(c->video.file);
    if (!stem)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    *pattern = stills_pattern(dir, stem);
    free(stem);
    char *sdir = path_join(dir, "stills");
    ret = *pattern && sdir ? fio_mkdirs(sdir, err)
                               : mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    free(sdir);
    return ret;
}

int show_write_video(show *S, const cfg *c, const char *dir,
                     FILE *progress, const volatile sig_atomic_t *cancel, mr_err *err)
{
    int n = c->video.npanels, ret = 0;
    video_panel *vp = calloc((size_t)n, sizeof *vp);
    char (*labels)[256] = calloc((size_t)n, sizeof *labels);
    int *parent = malloc(sizeof(int) * (size_t)S->njoints);
    signed char *side = malloc((size_t)S->njoints);
    /* per panel: nframes frame errors, then nframes x njoints joint errors */
    double *errs = malloc(sizeof(double) * (size_t)n * S->nframes * (1 + (size_t)S->njoints));
    int *stills = malloc(sizeof(int) * (size_t)(c->video.nstills + 1));
    char *path = path_join(dir, c->video.file);
    char *stills_pattern = NULL, *poster = NULL;
    char title[256];
    if (!vp || !labels || !parent || !side || !errs || !stills || !path) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        goto fail;
    }
    for (int j = 0; j < S->njoints; j++) {
        parent[j] = S->skel->bones[j].parent;
        side[j] = (signed char)video_joint_side(S->skel->bones[j].name);
    }
    if ((ret = build_panels(S, c, vp, labels, errs, err)) < 0)
        goto fail;
    video_title(S, c, title, sizeof title);
    if ((ret = stills_setup(S, c, dir, stills, &stills_pattern, err)) < 0)
        goto fail;
    int no_memory = 0; /* report.html's poster when no still is asked for: the middle frame */
    char *poster_name = report_poster_name(c, &no_memory);
    poster = poster_name ? path_join(dir, poster_name) : NULL;
    free(poster_name);
    if (no_memory || (poster_name && !poster)) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        goto fail;
    }
    int head = skel_find_bone(S->skel, "head");
    if (head < 0)
        head = skel_find_bone(S->skel, "Head");
    video_desc vd = {
        .path = path, .width = c->video.width, .height = c->video.height,
        .fps = c->video.fps, .src_fps = S->fps, .nframes = S->nframes, .njoints = S->njoints,
        .parent = parent, .root_joint = 0, .head_joint = head, .side = side,
        .panels = vp, .npanels = n, .rows = c->video.rows, .cols = c->video.cols,
        .title = title, .camera_fixed = c->video.camera_fixed, .camera_set = 1,
        .azimuth_deg = c->video.azimuth, .elevation_deg = c->video.elevation,
        .distance_cm = c->video.distance, .fov_deg = c->video.fov,
        .crf = c->video.crf, .preset = c->video.preset, .threads = c->video.threads,
        .no_antialias = !c->video.antialias,
        .stills = stills, .nstills = c->video.nstills, .stills_pattern = stills_pattern,
        .stills_number_base = 1,
        .poster_path = poster, .poster_frame = video_output_frames(S->nframes, S->fps, c->video.fps) / 2,
        .progress = progress ? on_progress : NULL, .progress_ud = progress,
        .cancel = cancel, .stats = &S->stats,
    };
    const video_module *vm = video_lib_get(err);
    ret = vm ? vm->render(&vd, err) : MR_EIO;
    if (ret < 0 && ret != MR_EINTR && err && !err->file[0]) /* e.g. a grid the frame cannot hold */
        ret = fold_err_at(err, ret, c->path, 0, "[video] ");
fail:
    free(vp);
    free(labels);
    free(parent);
    free(side);
    free(errs);
    free(stills);
    free(path);
    free(stills_pattern);
    free(poster);
    return ret;
}
