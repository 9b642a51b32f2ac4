/* video_desc: the descriptor's checks and the output frame count. See
 * video_desc.h. */
#include "render/video_desc.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "render/layout.h"

int video_output_frames(int nframes, double src_fps, double fps)
{
    if (nframes < 1 || !(src_fps > 0) || !(fps > 0)) return 0;
    double dur = (nframes - 1) / src_fps;
    double n = floor(dur * fps + 1e-9) + 1;   /* in double: it may not fit an int */
    return n <= VIDEO_MAX_FRAMES ? (int)n : 0;   /* inf and NaN fail the test too */
}

int video_joint_side(const char *name)
{
    static const char *const limbs[] = { "hipjoint", "femur", "tibia", "foot", "toes", "clavicle",
                                         "humerus", "radius", "wrist", "hand", "fingers", "thumb" };
    if (!name || !name[0]) return 0;
    if (strncmp(name, "Left", 4) == 0 || strncmp(name, "left", 4) == 0) return -1;
    if (strncmp(name, "Right", 5) == 0 || strncmp(name, "right", 5) == 0) return 1;
    int side = name[0] == 'l' || name[0] == 'L' ? -1 : name[0] == 'r' || name[0] == 'R' ? 1 : 0;
    if (!side) return 0;
    if (name[1] == '_' || (name[1] >= 'A' && name[1] <= 'Z')) return side;
    for (size_t i = 0; i < sizeof limbs / sizeof limbs[0]; i++)
        if (strcmp(name + 1, limbs[i]) == 0) return side;
    return 0;
}

/* One %d (flags and width allowed), any number of %%, nothing else. */
static int pattern_ok(const char *p)
{
    int n = 0;
    for (; *p; p++) {
        if (*p != '%') continue;
        p++;
        if (*p == '%') continue;
        while (*p == '0' || *p == '-' || *p == '+' || *p == ' ') p++;
        while (*p >= '0' && *p <= '9') p++;
        if (*p != 'd') return 0;
        n++;
    }
    return n == 1;
}

/* A required field the descriptor left at 0 or NULL. */
static int unset(mr_err *err, const char *where, const char *field, const char *what)
{
    return mr_err_set(err, MR_EARG, where, 0, "video: %s is not set (%s)", field, what);
}

/* The encoder's and the camera's settings, which have no defaults here: the
 * config fills them in. */
static int validate_settings(const video_desc *d, mr_err *err)
{
    const char *where = d->path;
    if (d->crf == 0) return unset(err, where, "crf", "x264 constant rate factor, 1 to 51");
    if (!d->preset) return unset(err, where, "preset", "an x264 preset such as veryfast");
    if (d->threads == 0) return unset(err, where, "threads", "encoder threads, a fixed count");
    if (d->fov_deg == 0) return unset(err, where, "fov_deg", "the vertical field of view in degrees");
    if (d->crf < 1 || d->crf > 51)
        return mr_err_set(err, MR_ERANGE, where, 0, "crf %d is out of range (1 to 51)", d->crf);
    if (d->threads < 1 || d->threads > 64)
        return mr_err_set(err, MR_ERANGE, where, 0, "encoder threads %d out of range (1 to 64)", d->threads);
    if (d->camera_set && (!isfinite(d->azimuth_deg) || !(d->elevation_deg > -89.9 && d->elevation_deg < 89.9)))
        return mr_err_set(err, MR_ERANGE, where, 0, "camera elevation %g must be within (-90, 90) degrees",
                          d->elevation_deg);
    if (d->distance_cm < 0 || !isfinite(d->distance_cm) ||
        d->fov_deg < 0 || d->fov_deg >= 170 || !isfinite(d->fov_deg))
        return mr_err_set(err, MR_ERANGE, where, 0, "camera distance %g cm / fov %g degrees out of range",
                          d->distance_cm, d->fov_deg);
    return 0;
}

/* Panel count, joint arrays and roles. */
static int validate_panels(const video_desc *d, mr_err *err)
{
    const char *where = d->path;
    if (!d->panels || d->npanels < 1 || d->npanels > LAYOUT_MAX_PANELS)
        return mr_err_set(err, MR_ERANGE, where, 0, "%d panels: a video holds 1 to %d",
                          d->panels ? d->npanels : 0, LAYOUT_MAX_PANELS);
    size_t nv = (size_t)d->nframes * (size_t)d->njoints * 3;
    for (int i = 0; i < d->npanels; i++) {
        const video_panel *p = &d->panels[i];
        if (!p->joints) return mr_err_set(err, MR_EARG, where, 0, "panel %d has no joint positions", i + 1);
        if (p->role != VIDEO_ROLE_ORIGINAL && p->role != VIDEO_ROLE_RECON)
            return mr_err_set(err, MR_EARG, where, 0, "panel %d has an unknown role %d", i + 1, (int)p->role);
        for (int g = 0; g < 2; g++) {
            const double *a = g ? p->ghost : p->joints;
            if (!a) continue;
            for (size_t k = 0; k < nv; k++)
                if (!isfinite(a[k]))
                    return mr_err_set(err, MR_ENONFINITE, where, 0,
                                      "panel %d%s: frame %zu joint %zu is not finite", i + 1,
                                      g ? " (ghost)" : "", k / 3 / (size_t)d->njoints + 1,
                                      k / 3 % (size_t)d->njoints);
        }
    }
    return 0;
}

/* The still frames and their file pattern. */
static int validate_stills(const video_desc *d, mr_err *err)
{
    const char *where = d->path;
    if (d->nstills < 0 || (d->nstills > 0 && !d->stills))
        return mr_err_set(err, MR_EARG, where, 0, "stills: %d requested without indices", d->nstills);
    if (d->poster_path) {
        int n = video_output_frames(d->nframes, d->src_fps, d->fps);
        if (d->poster_frame < 0 || d->poster_frame >= n)
            return mr_err_set(err, MR_ERANGE, where, 0, "poster frame %d is outside the video's %d "
                              "frames", d->poster_frame, n);
    }
    if (d->nstills == 0) return 0;
    if (!d->stills_pattern || !pattern_ok(d->stills_pattern))
        return mr_err_set(err, MR_EARG, where, 0, "stills pattern '%s' must hold exactly one %%d",
                          d->stills_pattern ? d->stills_pattern : "(none)");
    int nout = video_output_frames(d->nframes, d->src_fps, d->fps);
    for (int i = 0; i < d->nstills; i++)
        if (d->stills[i] < 0 || d->stills[i] >= nout)
            return mr_err_set(err, MR_ERANGE, where, 0, "still frame %d is outside the video's %d frames",
                              d->stills[i], nout);
    return 0;
}

int video_check(const video_desc *d, mr_err *err)
{
    int ret;
    if (!d) return mr_err_set(err, MR_EARG, NULL, 0, "video: no description");
    const char *where = d->path;
    if (!d->width || !d->height)
        return unset(err, where, d->width ? "height" : "width", "pixels, even, 16 to 8192");
    int W = d->width, H = d->height;
    if (W < 16 || H < 16 || W > 8192 || H > 8192)
        return mr_err_set(err, MR_ERANGE, where, 0, "video size %dx%d is out of range (16 to 8192)", W, H);
    if ((W & 1) || (H & 1))
        return mr_err_set(err, MR_ERANGE, where, 0,
                          "video size %dx%d: width and height must be even (H.264 yuv420p halves them)", W, H);
    if (!(d->src_fps > 0) || !isfinite(d->src_fps))
        return mr_err_set(err, MR_ERANGE, where, 0, "source frame rate %g must be positive", d->src_fps);
    if (d->fps == 0) return unset(err, where, "fps", "output frames per second");
    if (d->fps < 0 || !isfinite(d->fps) || d->fps > 240)
        return mr_err_set(err, MR_ERANGE, where, 0, "output frame rate %g is out of range (0 to 240)", d->fps);
    if (d->nframes < 1 || d->njoints < 1)
        return mr_err_set(err, MR_ERANGE, where, 0, "%d frames of %d joints: need at least one of each",
                          d->nframes, d->njoints);
    if (!video_output_frames(d->nframes, d->src_fps, d->fps))
        return mr_err_set(err, MR_ERANGE, where, 0,
                          "%d source frames at %g fps last %g s: at %g fps that is over the %d "
                          "output frames a video may have", d->nframes, d->src_fps,
                          (d->nframes - 1) / d->src_fps, d->fps, VIDEO_MAX_FRAMES);
    if (!d->parent) return mr_err_set(err, MR_EARG, where, 0, "video: no parent array");
    for (int j = 0; j < d->njoints; j++)
        if (d->parent[j] < -1 || d->parent[j] >= d->njoints || d->parent[j] == j)
            return mr_err_set(err, MR_EARG, where, 0, "joint %d has parent %d (of %d joints)",
                              j, d->parent[j], d->njoints);
    if (d->root_joint < 0 || d->root_joint >= d->njoints)
        return mr_err_set(err, MR_ERANGE, where, 0, "root joint %d is not one of the %d joints",
                          d->root_joint, d->njoints);
    if (d->head_joint < -1 || d->head_joint >= d->njoints)
        return mr_err_set(err, MR_ERANGE, where, 0, "head joint %d is not one of the %d joints",
                          d->head_joint, d->njoints);
    if ((ret = validate_panels(d, err)) < 0 || (ret = validate_settings(d, err)) < 0) return ret;
    return validate_stills(d, err);
}

