/* mmat: the motion matrix: building it (argument checks, row bookkeeping,
 * channel map, each motion's columns encoded) and decoding rows back into a
 * motion. See mmat.h. */
#include "model/mmat.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model/motion.h"
#include "model/skel.h"

#define DEG2RAD (3.14159265358979323846 / 180.0)
#define RAD2DEG (180.0 / 3.14159265358979323846)

double mmat_wrap180(double deg)
{
    double r = fmod(deg, 360.0); /* (-360, 360) */
    if (r > 180.0)
        r -= 360.0;
    else if (r <= -180.0)
        r += 360.0;
    return r;
}

void mmat_free(mmat *m)
{
    if (!m)
        return;
    free(m->X);
    free(m->chan);
    free(m->start);
    free(m->count);
    if (m->names)
        for (int k = 0; k < m->nmotions; k++)
            free(m->names[k]);
    free(m->names);
    free(m->mskel);
    free(m->carry);
    free(m->carry_dof);
    free(m->wrap_ref);
    memset(m, 0, sizeof *m);
}

static const char *mname(const mr_motion *m, int k, char *buf, size_t n)
{
    if (m->name && *m->name)
        return m->name;
    snprintf(buf, n, "#%d", k + 1);
    return buf;
}

int mmat_layout_diff(const mr_skel *a, const mr_skel *b)
{
    int n = a->nbones < b->nbones ? a->nbones : b->nbones;
    for (int i = 0; i < n; i++) {
        const mr_bone *x = &a->bones[i], *y = &b->bones[i];
        if (strcmp(x->name, y->name) || x->ndof != y->ndof || x->dof_offset != y->dof_offset)
            return i + 1;
        for (int j = 0; j < x->ndof; j++)
            if (x->dof[j] != y->dof[j])
                return i + 1;
    }
    if (a->nbones != b->nbones || a->ndof != b->ndof)
        return n + 1;
    return 0;
}

static int is_carried(const mr_skel *s, int bone, mr_dof kind, int root_xz, int carry_ty)
{
    return !root_xz && bone == 0 && s->bones[0].parent < 0 &&
           (kind == MR_TX || kind == MR_TZ || (carry_ty && kind == MR_TY));
}

/* Channel map and carried DOFs of skeleton s. */
static int make_channels(mmat *o, const mr_skel *s, int encoding, int root_xz, int carry_ty,
                         mr_err *err)
{
    int d = 0, nc = 0;
    for (int b = 0; b < s->nbones; b++)
        for (int j = 0; j < s->bones[b].ndof; j++) {
            mr_dof k = s->bones[b].dof[j];
            if (is_carried(s, b, k, root_xz, carry_ty))
                nc++;
            else
                d += (encoding == MMAT_SINCOS && skel_dof_is_rotation(k)) ? 2 : 1;
        }
    o->chan = calloc((size_t)(d ? d : 1), sizeof *o->chan);
    o->carry_dof = calloc((size_t)(nc ? nc : 1), sizeof *o->carry_dof);
    o->wrap_ref = calloc((size_t)(d ? d : 1), sizeof *o->wrap_ref);
    if (!o->chan || !o->carry_dof || !o->wrap_ref)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory for the channel map");
    int c = 0, cc = 0;
    for (int b = 0; b < s->nbones; b++)
        for (int j = 0; j < s->bones[b].ndof; j++) {
            mr_dof k = s->bones[b].dof[j];
            int fv = s->bones[b].dof_offset + j;
            if (is_carried(s, b, k, root_xz, carry_ty)) {
                o->carry_dof[cc++] = fv;
                continue;
            }
            int parts = (encoding == MMAT_SINCOS && skel_dof_is_rotation(k)) ? 2 : 1;
            for (int p = 0; p < parts; p++)
                o->chan[c++] = (mmat_chan){ .bone = b, .dof = j, .kind = (int)k, .part = p,
                                            .fv = fv };
        }
    o->d = d;
    o->ncarry = nc;
    return 0;
}

/* Copies the channel map of ref. */
static int copy_channels(mmat *o, const mmat *ref, mr_err *err)
{
    int d = ref->d, nc = ref->ncarry;
    o->chan = malloc((size_t)(d ? d : 1) * sizeof *o->chan);
    o->carry_dof = malloc((size_t)(nc ? nc : 1) * sizeof *o->carry_dof);
    o->wrap_ref = malloc((size_t)(d ? d : 1) * sizeof *o->wrap_ref);
    if (!o->chan || !o->carry_dof || !o->wrap_ref)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory for the channel map");
    if (d) {
        memcpy(o->chan, ref->chan, (size_t)d * sizeof *o->chan);
        memcpy(o->wrap_ref, ref->wrap_ref, (size_t)d * sizeof *o->wrap_ref);
    }
    if (nc)
        memcpy(o->carry_dof, ref->carry_dof, (size_t)nc * sizeof *o->carry_dof);
    o->d = d;
    o->ncarry = nc;
    return 0;
}

/* The arguments of mmat_build are usable: motions present, one frame rate,
 * skeletons equal (or, with allow_mixed, of the same DOF layout) to base. */
static int check_motions(const mr_motion *const *motions, int nmotions, const mmat_desc *desc,
                         const mmat *ref, mr_err *err)
{
    char b1[32], b2[32];
    if (!motions || nmotions < 1)
        return mr_err_set(err, MR_EARG, NULL, 0, "mmat_build: no motions");
    for (int k = 0; k < nmotions; k++)
        if (!motions[k] || !motions[k]->skel || !motions[k]->data || motions[k]->nframes < 1)
            return mr_err_set(err, MR_EARG, NULL, 0, "mmat_build: motion %d is empty or NULL",
                              k + 1);
    if (ref && (!ref->skel || !ref->chan))
        return mr_err_set(err, MR_EARG, NULL, 0, "mmat_build: reference matrix is empty");
    if (!ref && desc->encoding != MMAT_EULER && desc->encoding != MMAT_SINCOS)
        return mr_err_set(err, MR_EARG, NULL, 0, "mmat_build: unknown encoding %d",
                          desc->encoding);

    const mr_skel *base = ref ? ref->skel : motions[0]->skel;
    const char *base_name = ref ? (ref->names ? ref->names[0] : "the training set")
                                : mname(motions[0], 0, b1, sizeof b1);
    double fps = ref ? ref->fps : motions[0]->fps;
    for (int k = 0; k < nmotions; k++) {
        const mr_motion *m = motions[k];
        if (fabs(m->fps - fps) > 1e-9 * fps)
            return mr_err_set(err, MR_EARG, NULL, 0, "motion '%s' is at %g fps but '%s' is at "
                              "%g fps: resample first", mname(m, k, b2, sizeof b2), m->fps,
                              base_name, fps);
        if (m->skel == base)
            continue;
        const char *sa = base->name ? base->name : "?", *sb = m->skel->name ? m->skel->name : "?";
        if (!desc->allow_mixed)
            return mr_err_set(err, MR_ESKEL, NULL, 0, "motion '%s' uses skeleton '%s' but motion "
                              "'%s' uses skeleton '%s' (set [data] allow_mixed_skeletons = true "
                              "to mix skeletons with the same DOF layout)",
                              mname(m, k, b2, sizeof b2), sb, base_name, sa);
        int diff = mmat_layout_diff(base, m->skel);
        if (diff) {
            const char *bn = diff <= m->skel->nbones ? m->skel->bones[diff - 1].name
                           : diff <= base->nbones ? base->bones[diff - 1].name : "(end)";
            return mr_err_set(err, MR_ESKEL, NULL, 0, "motion '%s' (skeleton '%s') and motion "
                              "'%s' (skeleton '%s') have different DOF layouts (from bone '%s' "
                              "on): they cannot share one motion matrix",
                              mname(m, k, b2, sizeof b2), sb, base_name, sa, bn);
        }
    }
    return 0;
}

/* The row bookkeeping: each motion's first row, count, name and skeleton,
 * and the total n. */
static int make_rows(mmat *out, const mr_motion *const *motions, int nmotions, mr_err *err)
{
    char b2[32];
    out->start = malloc((size_t)nmotions * sizeof *out->start);
    out->count = malloc((size_t)nmotions * sizeof *out->count);
    out->names = calloc((size_t)nmotions, sizeof *out->names);
    out->mskel = malloc((size_t)nmotions * sizeof *out->mskel);
    if (!out->start || !out->count || !out->names || !out->mskel)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    long long n = 0;
    for (int k = 0; k < nmotions; k++) {
        out->start[k] = (int)n;
        out->count[k] = motions[k]->nframes;
        out->mskel[k] = motions[k]->skel;
        n += motions[k]->nframes;
        const char *nm = mname(motions[k], k, b2, sizeof b2);
        if (!(out->names[k] = strdup(nm)))
            return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    }
    if (n > 0x7fffffff)
        return mr_err_set(err, MR_EARG, NULL, 0, "mmat_build: %lld poses are too many", n);
    out->n = (int)n;
    return 0;
}

/* Euler column j of motion k (cnt values from src, stride nd) into dst:
 * unwrapped over time, then shifted by the multiple of 360 that brings its
 * mean nearest wrap_ref[j] (which the first training motion sets). */
static void euler_column(mmat *out, int j, int set_ref, const double *src, size_t nd, int cnt,
                         double *dst)
{
    /* each value is the raw angle plus the multiple of 360 nearest the
     * previous unwrapped value */
    dst[0] = src[0];
    double sum = dst[0];
    for (int f = 1; f < cnt; f++) {
        double v = src[(size_t)f * nd];
        dst[f] = v + 360.0 * nearbyint((dst[f - 1] - v) / 360.0);
        sum += dst[f];
    }
    double mean = sum / cnt;
    if (set_ref) {
        out->wrap_ref[j] = mean;
        return;
    }
    double shift = 360.0 * nearbyint((out->wrap_ref[j] - mean) / 360.0);
    if (shift != 0)
        for (int f = 0; f < cnt; f++)
            dst[f] += shift;
}

double mmat_length_scale(const mr_skel *s)
{
    return s && s->cm_per_unit > 0 ? s->cm_per_unit / MMAT_CM_PER_LENGTH : 1.0;
}

/* Motion k's rows: its carried DOFs and its feature columns. */
static void fill_motion(mmat *out, const mr_motion *m, int k, int set_ref)
{
    size_t nn = (size_t)out->n, nd = (size_t)out->ndof;
    int s0 = out->start[k], cnt = out->count[k];
    double ts = mmat_length_scale(m->skel);
    for (int c = 0; c < out->ncarry; c++) {
        double *dst = out->carry + (size_t)c * nn + (size_t)s0;
        int fv = out->carry_dof[c];
        for (int f = 0; f < cnt; f++)
            dst[f] = m->data[(size_t)f * nd + (size_t)fv];
    }
    for (int j = 0; j < out->d; j++) {
        const mmat_chan *ch = &out->chan[j];
        double *dst = out->X + (size_t)j * nn + (size_t)s0;
        const double *src = m->data + ch->fv;
        int rot = skel_dof_is_rotation((mr_dof)ch->kind);
        if (out->encoding == MMAT_SINCOS && rot) {
            for (int f = 0; f < cnt; f++) {
                double a = src[(size_t)f * nd] * DEG2RAD;
                dst[f] = ch->part ? cos(a) : sin(a);
            }
        } else if (rot) {
            euler_column(out, j, set_ref, src, nd, cnt, dst);
        } else {
            for (int f = 0; f < cnt; f++)
                dst[f] = src[(size_t)f * nd] * ts;
        }
    }
}

int mmat_build(const mr_motion *const *motions, int nmotions, const mmat_desc *desc,
               const mmat *ref, mmat *out, mr_err *err)
{
    static const mmat_desc zero_desc = { 0 };
    int ret = 0;
    memset(out, 0, sizeof *out);
    if (!desc)
        desc = &zero_desc;
    if ((ret = check_motions(motions, nmotions, desc, ref, err)) < 0)
        return ret;
    const mr_skel *base = ref ? ref->skel : motions[0]->skel;
    out->skel = motions[0]->skel;
    out->ndof = base->ndof;
    out->fps = ref ? ref->fps : motions[0]->fps;
    out->nmotions = nmotions;
    out->encoding = ref ? ref->encoding : desc->encoding;
    out->root_xz = ref ? ref->root_xz : (desc->root_xz != 0);
    out->carry_ty = ref ? ref->carry_ty : (desc->carry_ty != 0);
    if ((ret = make_rows(out, motions, nmotions, err)) < 0)
        goto fail;
    ret = ref ? copy_channels(out, ref, err)
              : make_channels(out, base, out->encoding, out->root_xz, out->carry_ty, err);
    if (ret < 0)
        goto fail;
    size_t nn = (size_t)out->n;
    out->X = malloc(nn * (size_t)(out->d ? out->d : 1) * sizeof *out->X);
    out->carry = malloc(nn * (size_t)(out->ncarry ? out->ncarry : 1) * sizeof *out->carry);
    if (!out->X || !out->carry) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory for a %d x %d motion matrix",
                         out->n, out->d);
        goto fail;
    }
    for (int k = 0; k < nmotions; k++)
        fill_motion(out, motions[k], k, !ref && k == 0);
    return 0;
fail:
    mmat_free(out);
    return ret;
}

int mmat_decode(const mmat *m, int k, const double *Xhat, int ldx, const char *name,
                mr_motion *out, mr_err *err)
{
    memset(out, 0, sizeof *out);
    if (!m || !m->X || !Xhat || k < 0 || k >= m->nmotions)
        return mr_err_set(err, MR_EARG, NULL, 0, "mmat_decode: motion %d of %d, or NULL input",
                          k, m ? m->nmotions : 0);
    int cnt = m->count[k];
    if (ldx < cnt || ldx < 1)
        return mr_err_set(err, MR_EARG, NULL, 0, "mmat_decode: leading dimension %d < %d rows",
                          ldx, cnt);
    const mr_skel *s = m->mskel ? m->mskel[k] : m->skel;
    int ret = motion_alloc(out, s, name ? name : m->names[k], cnt, m->fps, err);
    if (ret < 0)
        return ret;
    size_t nd = (size_t)m->ndof, nn = (size_t)m->n, ld = (size_t)ldx;
    size_t s0 = (size_t)m->start[k];
    double ts = mmat_length_scale(s);
    for (int c = 0; c < m->ncarry; c++) {
        const double *src = m->carry + (size_t)c * nn + s0;
        int fv = m->carry_dof[c];
        for (int f = 0; f < cnt; f++)
            out->data[(size_t)f * nd + (size_t)fv] = src[f];
    }
    for (int j = 0; j < m->d; j++) {
        const mmat_chan *ch = &m->chan[j];
        const double *src = Xhat + (size_t)j * ld;
        int rot = skel_dof_is_rotation((mr_dof)ch->kind);
        if (m->encoding == MMAT_SINCOS && rot) {
            if (ch->part)
                continue; /* the sin column handles the pair */
            const double *cs = (j + 1 < m->d && m->chan[j + 1].fv == ch->fv) ? src + ld : NULL;
            for (int f = 0; f < cnt; f++) {
                double a = cs ? atan2(src[f], cs[f]) * RAD2DEG : asin(fmax(-1, fmin(1, src[f]))) * RAD2DEG;
                out->data[(size_t)f * nd + (size_t)ch->fv] = mmat_wrap180(a);
            }
        } else if (rot) {
            for (int f = 0; f < cnt; f++)
                out->data[(size_t)f * nd + (size_t)ch->fv] = mmat_wrap180(src[f]);
        } else {
            for (int f = 0; f < cnt; f++)
                out->data[(size_t)f * nd + (size_t)ch->fv] = src[f] / ts;
        }
    }
    return 0;
}
