/* motion: frame storage, resampling, the FK of every frame of a motion and
 * the angle RMS between two motions. */
#include "model/motion.h"
#include "core/angle.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void motion_free(mr_motion *m)
{
    if (!m)
        return;
    free(m->data);
    free(m->name);
    memset(m, 0, sizeof *m);
}

int motion_alloc(mr_motion *m, const mr_skel *s, const char *name, int nframes,
                 double fps, mr_err *err)
{
    if (!m)
        return mr_err_set(err, MR_EARG, NULL, 0, "motion_alloc: NULL motion");
    memset(m, 0, sizeof *m);
    if (!s || nframes < 0 || !(fps > 0) || !isfinite(fps))
        return mr_err_set(err, MR_EARG, NULL, 0,
                          "motion_alloc: bad arguments (nframes %d, fps %g)", nframes, fps);
    size_t n = (size_t)nframes * (size_t)(s->ndof > 0 ? s->ndof : 1);
    m->name = strdup(name ? name : "");
    m->data = calloc(n ? n : 1, sizeof(double));
    if (!m->name || !m->data) {
        motion_free(m);
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory for %d frames", nframes);
    }
    m->skel = s;
    m->nframes = nframes;
    m->fps = fps;
    m->first_frame = 1;
    return 0;
}

/* Shortest signed angle from a to b, degrees, in [-180, 180). */
static double angle_delta(double a, double b)
{
    double d = b - a;
    if (d >= 180.0 || d < -180.0)
        d -= 360.0 * floor((d + 180.0) / 360.0);
    return d;
}

int motion_resample(const mr_motion *in, double fps, mr_motion *out, mr_err *err)
{
    int ret;
    if (!out)
        return mr_err_set(err, MR_EARG, NULL, 0, "motion_resample: NULL output");
    memset(out, 0, sizeof *out);
    if (!in || !in->skel || !in->data || in->nframes < 1 || !(in->fps > 0))
        return mr_err_set(err, MR_EARG, NULL, 0, "motion_resample: empty input motion");
    if (!(fps > 0) || !isfinite(fps))
        return mr_err_set(err, MR_EARG, NULL, 0, "motion_resample: bad frame rate %g", fps);
    const mr_skel *s = in->skel;
    int nd = s->ndof;
    /* Last output time must not pass the last input time; the epsilon
     * keeps exact ratios (120 -> 30) from losing their last frame. */
    double span = (double)(in->nframes - 1) / in->fps * fps;
    double last = floor(span + 1e-9);
    if (last > 2e9)
        return mr_err_set(err, MR_ERANGE, NULL, 0, "motion_resample: too many output frames");
    int nout = (int)last + 1;
    ret = motion_alloc(out, s, in->name, nout, fps, err);
    if (ret < 0)
        return ret;
    out->first_frame = 1;

    /* Which frame values are angles. */
    char *isrot = malloc(nd > 0 ? (size_t)nd : 1);
    if (!isrot) {
        motion_free(out);
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    }
    for (int b = 0; b < s->nbones; b++)
        for (int k = 0; k < s->bones[b].ndof; k++)
            isrot[s->bones[b].dof_offset + k] = (char)skel_dof_is_rotation(s->bones[b].dof[k]);

    for (int k = 0; k < nout; k++) {
        double t = (double)k * in->fps / fps; /* in input frames */
        double fl = floor(t + 1e-9);
        int i0 = (int)fl;
        double fr = t - fl;
        if (fr < 1e-9)
            fr = 0;
        double *o = out->data + (size_t)k * nd;
        if (i0 >= in->nframes - 1) {
            i0 = in->nframes - 1;
            fr = 0;
        }
        const double *a = in->data + (size_t)i0 * nd;
        if (fr == 0) {
            memcpy(o, a, sizeof(double) * (size_t)nd);
            continue;
        }
        const double *b = a + nd;
        for (int j = 0; j < nd; j++) {
            double d = isrot[j] ? angle_delta(a[j], b[j]) : b[j] - a[j];
            o[j] = a[j] + fr * d;
        }
    }
    free(isrot);
    return 0;
}

double *motion_fk(const mr_motion *m, const mr_motion *path)
{
    const mr_skel *s = m->skel;
    double *pos = malloc(sizeof(double) * 3 * (size_t)s->nbones * (size_t)m->nframes);
    double *frame = malloc(sizeof(double) * (size_t)s->ndof);
    if (!pos || !frame) {
        free(pos);
        free(frame);
        return NULL;
    }
    int tx = skel_dof_index(s, 0, MR_TX), tz = skel_dof_index(s, 0, MR_TZ);
    for (int f = 0; f < m->nframes; f++) {
        memcpy(frame, m->data + (size_t)f * s->ndof, sizeof(double) * (size_t)s->ndof);
        if (path) {
            const double *pf = path->data + (size_t)f * s->ndof;
            if (tx >= 0)
                frame[tx] = pf[tx];
            if (tz >= 0)
                frame[tz] = pf[tz];
        }
        skel_fk(s, frame, pos + (size_t)f * 3 * s->nbones);
    }
    free(frame);
    return pos;
}

double motion_angle_rms(const mr_motion *a, const mr_motion *b)
{
    const mr_skel *s = a->skel;
    double sum = 0;
    size_t n = 0;
    for (int i = 0; i < s->nbones; i++) {
        const mr_bone *bn = &s->bones[i];
        for (int k = 0; k < bn->ndof; k++) {
            if (!skel_dof_is_rotation(bn->dof[k]))
                continue;
            int j = bn->dof_offset + k;
            for (int f = 0; f < a->nframes; f++) {
                double d = angle_wrap_deg(a->data[(size_t)f * s->ndof + j] -
                                            b->data[(size_t)f * s->ndof + j]);
                sum += d * d;
                n++;
            }
        }
    }
    return n ? sqrt(sum / (double)n) : 0;
}
