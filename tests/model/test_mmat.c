/* Tests for model/mmat on the real CMU data: sizes and channel map of the
 * subject-07 walks, exact encode -> decode for both encodings, root_xz,
 * mixed skeletons, frame-rate checks, and Euler wrap handling on the hop
 * (131_04), the kata (135_06) and the BVH 131_01. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model/amc.h"
#include "model/asf.h"
#include "model/bvh.h"
#include "model/mmat.h"
#include "model/motion.h"
#include "model/skel.h"

#define NWALKS 11

typedef struct fixture {
    mr_skel *s07, *s02, *s131, *s135;
    mr_motion walk[NWALKS];
    mr_motion m0201, hop, kata;
} fixture;

static mr_skel *load_asf(const char *path)
{
    mr_skel *s = NULL;
    mr_err err = {0};
    if (asf_load(path, &s, &err))
        fail_msg("%s", err.msg);
    return s;
}

static void load_amc(const char *path, const mr_skel *s, mr_motion *m)
{
    mr_err err = {0};
    if (amc_load(path, s, 120, m, &err))
        fail_msg("%s", err.msg);
}

static int setup(void **state)
{
    fixture *F = calloc(1, sizeof *F);
    F->s07 = load_asf("data/cmu/subjects/07/07.asf");
    F->s02 = load_asf("data/cmu/subjects/02/02.asf");
    F->s131 = load_asf("data/cmu/subjects/131/131.asf");
    F->s135 = load_asf("data/cmu/subjects/135/135.asf");
    for (int i = 0; i < NWALKS; i++) {
        char p[64];
        snprintf(p, sizeof p, "data/cmu/subjects/07/07_%02d.amc", i + 1);
        load_amc(p, F->s07, &F->walk[i]);
    }
    load_amc("data/cmu/subjects/02/02_01.amc", F->s02, &F->m0201);
    load_amc("data/cmu/subjects/131/131_04.amc", F->s131, &F->hop);
    load_amc("data/cmu/subjects/135/135_06.amc", F->s135, &F->kata);
    *state = F;
    return 0;
}

static int teardown(void **state)
{
    fixture *F = *state;
    for (int i = 0; i < NWALKS; i++)
        motion_free(&F->walk[i]);
    motion_free(&F->m0201);
    motion_free(&F->hop);
    motion_free(&F->kata);
    skel_destroy(F->s07);
    skel_destroy(F->s02);
    skel_destroy(F->s131);
    skel_destroy(F->s135);
    free(F);
    return 0;
}

/* Angular distance in degrees between a and b, mod 360. */
static double ang_diff(double a, double b)
{
    return fabs(mmat_wrap180(a - b));
}

static int count_rot(const mr_skel *s)
{
    int r = 0;
    for (int b = 0; b < s->nbones; b++)
        for (int j = 0; j < s->bones[b].ndof; j++)
            r += skel_dof_is_rotation(s->bones[b].dof[j]);
    return r;
}

/* Decodes every motion of m with Xhat = m->X and compares with the source
 * motions: angles equal mod 360 within 1e-9, other values exactly (within
 * 1e-9), and every angle in (-180, 180]. */
static void check_roundtrip(const mmat *m, const mr_motion *const *src)
{
    mr_err err = {0};
    for (int k = 0; k < m->nmotions; k++) {
        mr_motion rec = {0};
        if (mmat_decode(m, k, m->X + m->start[k], m->n, NULL, &rec, &err))
            fail_msg("%s", err.msg);
        assert_int_equal(rec.nframes, src[k]->nframes);
        assert_ptr_equal(rec.skel, src[k]->skel);
        assert_string_equal(rec.name, src[k]->name);
        assert_true(rec.fps == src[k]->fps);
        const mr_skel *s = src[k]->skel;
        int nd = s->ndof;
        double worst = 0;
        for (int b = 0; b < s->nbones; b++)
            for (int j = 0; j < s->bones[b].ndof; j++) {
                int fv = s->bones[b].dof_offset + j;
                int rot = skel_dof_is_rotation(s->bones[b].dof[j]);
                for (int f = 0; f < rec.nframes; f++) {
                    double a = rec.data[(size_t)f * nd + fv];
                    double o = src[k]->data[(size_t)f * nd + fv];
                    double e = rot ? ang_diff(a, o) : fabs(a - o);
                    if (rot && !(a > -180 && a <= 180))
                        fail_msg("decoded angle %g outside (-180, 180]", a);
                    if (e > worst)
                        worst = e;
                }
            }
        if (worst > 1e-9)
            fail_msg("motion %s: decode(encode) differs by %g", m->names[k], worst);
        motion_free(&rec);
    }
}

static void test_walks_euler(void **state)
{
    fixture *F = *state;
    const mr_motion *w[NWALKS];
    int total = 0;
    for (int i = 0; i < NWALKS; i++) {
        w[i] = &F->walk[i];
        total += F->walk[i].nframes;
    }
    assert_int_equal(total, 4106); /* 316 + 329 + ... + 315 frames at 120 fps */
    mmat m = {0};
    mr_err err = {0};
    if (mmat_build(w, NWALKS, &(mmat_desc){ 0 }, NULL, &m, &err))
        fail_msg("%s", err.msg);
    assert_int_equal(m.n, 4106);
    assert_int_equal(m.d, 60);
    assert_int_equal(F->s07->ndof, 62);
    assert_int_equal(m.ndof, 62);
    assert_int_equal(m.nmotions, NWALKS);
    assert_true(m.fps == 120);
    assert_ptr_equal(m.skel, F->s07);
    for (int k = 0, row = 0; k < NWALKS; k++) {
        assert_int_equal(m.start[k], row);
        assert_int_equal(m.count[k], F->walk[k].nframes);
        assert_string_equal(m.names[k], F->walk[k].name);
        row += m.count[k];
    }
    /* carried: the root's TX and TZ (frame-vector entries 0 and 2) */
    assert_int_equal(m.ncarry, 2);
    assert_int_equal(m.carry_dof[0], 0);
    assert_int_equal(m.carry_dof[1], 2);
    /* channel map: frame-vector order, skipping 0 and 2, each column
     * naming its bone and DOF */
    int fv = 0;
    for (int j = 0; j < m.d; j++) {
        const mmat_chan *c = &m.chan[j];
        while (fv == 0 || fv == 2)
            fv++;
        assert_int_equal(c->fv, fv);
        assert_int_equal(c->part, 0);
        const mr_bone *b = &F->s07->bones[c->bone];
        assert_int_equal(b->dof_offset + c->dof, c->fv);
        assert_int_equal((int)b->dof[c->dof], c->kind);
        fv++;
    }
    assert_int_equal(m.chan[0].kind, MR_TY);
    assert_int_equal(m.chan[0].bone, 0);
    assert_int_equal(m.chan[1].kind, MR_RX);
    assert_int_equal(m.chan[3].kind, MR_RZ);
    int lfemur = skel_find_bone(F->s07, "lfemur");
    assert_true(lfemur > 0);
    assert_int_equal(m.chan[4].bone, lfemur); /* the first bone with DOFs after the root */
    /* values: column j of row start[k] + f is DOF fv of frame f (mod 360) */
    for (int k = 0; k < NWALKS; k += 5)
        for (int j = 0; j < m.d; j++)
            for (int f = 0; f < m.count[k]; f += 37) {
                double x = m.X[(size_t)j * m.n + m.start[k] + f];
                double o = F->walk[k].data[(size_t)f * 62 + m.chan[j].fv];
                assert_true(ang_diff(x, o) < 1e-9);
            }
    check_roundtrip(&m, w);

    /* a test matrix built against it has the same columns and references */
    mmat t = {0};
    const mr_motion *te[] = { &F->walk[0] };
    if (mmat_build(te, 1, &(mmat_desc){ .encoding = MMAT_SINCOS, .root_xz = 1 }, &m, &t, &err))
        fail_msg("%s", err.msg);
    assert_int_equal(t.d, 60); /* desc is ignored: the reference decides */
    assert_int_equal(t.encoding, MMAT_EULER);
    assert_int_equal(t.n, F->walk[0].nframes);
    assert_memory_equal(t.chan, m.chan, sizeof *m.chan * 60);
    assert_memory_equal(t.wrap_ref, m.wrap_ref, sizeof *m.wrap_ref * 60);
    /* the same motion gives the same rows as in the training matrix */
    for (int j = 0; j < 60; j++)
        for (int f = 0; f < t.n; f++)
            assert_true(t.X[(size_t)j * t.n + f] == m.X[(size_t)j * m.n + f]);
    check_roundtrip(&t, te);
    mmat_free(&t);

    /* decode argument checks */
    mr_motion rec = {0};
    assert_int_equal(mmat_decode(&m, NWALKS, m.X, m.n, NULL, &rec, &err), MR_EARG);
    assert_int_equal(mmat_decode(&m, 0, m.X, m.count[0] - 1, NULL, &rec, &err), MR_EARG);
    assert_int_equal(mmat_decode(&m, 0, NULL, m.n, NULL, &rec, &err), MR_EARG);
    assert_null(rec.data);
    /* a name is copied */
    if (mmat_decode(&m, 1, m.X + m.start[1], m.n, "07_02_pca_r5", &rec, &err))
        fail_msg("%s", err.msg);
    assert_string_equal(rec.name, "07_02_pca_r5");
    motion_free(&rec);
    mmat_free(&m);
    assert_null(m.X);
    mmat_free(&m);
    mmat_free(NULL);
}

static void test_walks_sincos_and_root_xz(void **state)
{
    fixture *F = *state;
    const mr_motion *w[NWALKS];
    for (int i = 0; i < NWALKS; i++)
        w[i] = &F->walk[i];
    mmat m = {0};
    mr_err err = {0};
    if (mmat_build(w, NWALKS, &(mmat_desc){ .encoding = MMAT_SINCOS }, NULL, &m, &err))
        fail_msg("%s", err.msg);
    int nrot = count_rot(F->s07);
    assert_int_equal(nrot, 59); /* root RX RY RZ + 56 on the other bones */
    assert_int_equal(m.d, 2 * nrot + 1); /* + root TY; TX, TZ carried */
    assert_int_equal(m.d, 119);
    assert_int_equal(m.encoding, MMAT_SINCOS);
    for (int j = 0; j < m.d; j++) {
        const mmat_chan *c = &m.chan[j];
        if (skel_dof_is_rotation((mr_dof)c->kind)) {
            /* sin then cos of the same DOF */
            if (c->part == 0) {
                assert_true(j + 1 < m.d);
                assert_int_equal(m.chan[j + 1].fv, c->fv);
                assert_int_equal(m.chan[j + 1].part, 1);
            }
            for (int i = 0; i < m.n; i += 101) {
                double x = m.X[(size_t)j * m.n + i];
                assert_true(x >= -1 && x <= 1);
            }
            assert_true(m.wrap_ref[j] == 0);
        } else {
            assert_int_equal(c->part, 0);
        }
    }
    /* sin^2 + cos^2 = 1 */
    for (int i = 0; i < m.n; i += 53) {
        double s = m.X[(size_t)1 * m.n + i], c = m.X[(size_t)2 * m.n + i];
        assert_true(fabs(s * s + c * c - 1) < 1e-12);
    }
    check_roundtrip(&m, w);
    mmat_free(&m);

    if (mmat_build(w, NWALKS, &(mmat_desc){ .root_xz = 1 }, NULL, &m, &err))
        fail_msg("%s", err.msg);
    assert_int_equal(m.d, 62);
    assert_int_equal(m.ncarry, 0);
    for (int j = 0; j < 62; j++)
        assert_int_equal(m.chan[j].fv, j);
    check_roundtrip(&m, w);
    mmat_free(&m);
}

static void test_mixed_skeletons(void **state)
{
    fixture *F = *state;
    const mr_motion *mix[] = { &F->walk[0], &F->m0201 };
    mmat m = {0};
    mr_err err = {0};
    int rc = mmat_build(mix, 2, &(mmat_desc){ 0 }, NULL, &m, &err);
    assert_int_equal(rc, MR_ESKEL);
    assert_int_equal(err.code, MR_ESKEL);
    assert_non_null(strstr(err.msg, "'02_01'"));
    assert_non_null(strstr(err.msg, "'07_01'"));
    assert_non_null(strstr(err.msg, "allow_mixed_skeletons"));
    assert_null(m.X);

    if (mmat_build(mix, 2, &(mmat_desc){ .allow_mixed = 1 }, NULL, &m, &err))
        fail_msg("%s", err.msg);
    assert_int_equal(m.n, F->walk[0].nframes + F->m0201.nframes);
    assert_int_equal(m.d, 60);
    assert_ptr_equal(m.skel, F->s07);
    assert_ptr_equal(m.mskel[1], F->s02);
    check_roundtrip(&m, mix); /* motion 1 decodes onto its own skeleton */

    /* a test matrix on another skeleton: refused unless allowed */
    mmat t = {0};
    const mr_motion *te[] = { &F->m0201 };
    assert_int_equal(mmat_build(te, 1, &(mmat_desc){ 0 }, &m, &t, &err), MR_ESKEL);
    if (mmat_build(te, 1, &(mmat_desc){ .allow_mixed = 1 }, &m, &t, &err))
        fail_msg("%s", err.msg);
    assert_int_equal(t.d, 60);
    mmat_free(&t);
    mmat_free(&m);

    /* layouts that differ are refused even when mixing is allowed: a
     * skeleton whose ltoes has another DOF kind */
    mr_skel *s = load_asf("data/cmu/subjects/02/02.asf");
    int b = skel_find_bone(s, "ltoes");
    assert_true(b > 0 && s->bones[b].ndof >= 1);
    s->bones[b].dof[0] = s->bones[b].dof[0] == MR_RX ? MR_RY : MR_RX;
    mr_motion fake = {0};
    if (motion_alloc(&fake, s, "fake", 3, 120, &err))
        fail_msg("%s", err.msg);
    const mr_motion *bad[] = { &F->walk[0], &fake };
    rc = mmat_build(bad, 2, &(mmat_desc){ .allow_mixed = 1 }, NULL, &m, &err);
    assert_int_equal(rc, MR_ESKEL);
    assert_non_null(strstr(err.msg, "different DOF layouts"));
    assert_non_null(strstr(err.msg, "'ltoes'"));
    motion_free(&fake);
    skel_destroy(s);
}

static void test_bad_args(void **state)
{
    fixture *F = *state;
    mmat m = {0};
    mr_err err = {0};
    mr_motion half = {0};
    if (motion_resample(&F->walk[1], 60, &half, &err))
        fail_msg("%s", err.msg);
    const mr_motion *two[] = { &F->walk[0], &half };
    assert_int_equal(mmat_build(two, 2, NULL, NULL, &m, &err), MR_EARG);
    assert_non_null(strstr(err.msg, "resample first"));
    const mr_motion *none[] = { NULL };
    assert_int_equal(mmat_build(none, 1, NULL, NULL, &m, &err), MR_EARG);
    assert_int_equal(mmat_build(two, 0, NULL, NULL, &m, &err), MR_EARG);
    assert_int_equal(mmat_build(two, 1, &(mmat_desc){ .encoding = 7 }, NULL, &m, &err),
                     MR_EARG);
    /* a test matrix at another rate than its reference */
    mmat tr = {0};
    if (mmat_build(two, 1, NULL, NULL, &tr, &err))
        fail_msg("%s", err.msg);
    const mr_motion *te[] = { &half };
    assert_int_equal(mmat_build(te, 1, NULL, &tr, &m, &err), MR_EARG);
    assert_null(m.X);
    mmat_free(&tr);
    motion_free(&half);
}

/* The largest jump between consecutive raw frames of any rotational DOF. */
static double biggest_raw_jump(const mr_motion *mo, int *fv_out, int *frame_out)
{
    const mr_skel *s = mo->skel;
    double best = 0;
    for (int b = 0; b < s->nbones; b++)
        for (int j = 0; j < s->bones[b].ndof; j++) {
            if (!skel_dof_is_rotation(s->bones[b].dof[j]))
                continue;
            int fv = s->bones[b].dof_offset + j;
            for (int f = 1; f < mo->nframes; f++) {
                double d = fabs(mo->data[(size_t)f * s->ndof + fv] -
                                mo->data[(size_t)(f - 1) * s->ndof + fv]);
                if (d > best) {
                    best = d;
                    *fv_out = fv;
                    *frame_out = f;
                }
            }
        }
    return best;
}

/* Largest step between consecutive frames over the rotational columns of a
 * matrix, within each motion. */
static double biggest_feature_step(const mmat *m)
{
    double worst = 0;
    for (int j = 0; j < m->d; j++) {
        if (!skel_dof_is_rotation((mr_dof)m->chan[j].kind))
            continue;
        for (int k = 0; k < m->nmotions; k++)
            for (int f = m->start[k] + 1; f < m->start[k] + m->count[k]; f++)
                worst = fmax(worst, fabs(m->X[(size_t)j * m->n + f] -
                                         m->X[(size_t)j * m->n + f - 1]));
    }
    return worst;
}

/* Euler wrap on the AMC hop and kata. In these files the angles are not
 * kept in (-180, 180]: several channels drift over more than a full turn
 * (131_04 rthumb spans -987 .. -42 degrees, 135_06 root RX 0.7 .. 1251),
 * with no step above 180. So (1) the features follow the raw values, (2) the
 * same motion written wrapped into (-180, 180], as other exporters (and our
 * own decoder) write it, jumps by more than 300 degrees between frames, yet
 * gives continuous features that equal the raw ones when built against the
 * raw training matrix, and (3) both decode to the raw values mod 360. */
static void check_wrap(const mr_motion *mo)
{
    mr_err err = {0};
    const mr_skel *s = mo->skel;
    int nd = s->ndof;
    /* the raw data: some channel spans more than a turn, no step > 180 */
    int fv = -1, frame = -1;
    double raw_jump = biggest_raw_jump(mo, &fv, &frame);
    assert_true(raw_jump <= 180);
    double span = 0;
    for (int b = 0; b < s->nbones; b++)
        for (int j = 0; j < s->bones[b].ndof; j++) {
            if (!skel_dof_is_rotation(s->bones[b].dof[j]))
                continue;
            int c = s->bones[b].dof_offset + j;
            double lo = 1e300, hi = -1e300;
            for (int f = 0; f < mo->nframes; f++) {
                lo = fmin(lo, mo->data[(size_t)f * nd + c]);
                hi = fmax(hi, mo->data[(size_t)f * nd + c]);
            }
            span = fmax(span, hi - lo);
        }
    assert_true(span > 360);

    const mr_motion *one[] = { mo };
    mmat raw = {0};
    if (mmat_build(one, 1, NULL, NULL, &raw, &err))
        fail_msg("%s", err.msg);
    for (int j = 0; j < raw.d; j++)
        for (int f = 0; f < raw.n; f++)
            assert_true(raw.X[(size_t)j * raw.n + f] == mo->data[(size_t)f * nd + raw.chan[j].fv]);
    check_roundtrip(&raw, one);

    /* the wrapped copy */
    mr_motion w = {0};
    if (motion_alloc(&w, s, mo->name, mo->nframes, mo->fps, &err))
        fail_msg("%s", err.msg);
    for (int b = 0; b < s->nbones; b++)
        for (int j = 0; j < s->bones[b].ndof; j++) {
            int c = s->bones[b].dof_offset + j;
            int rot = skel_dof_is_rotation(s->bones[b].dof[j]);
            for (int f = 0; f < mo->nframes; f++) {
                double v = mo->data[(size_t)f * nd + c];
                w.data[(size_t)f * nd + c] = rot ? mmat_wrap180(v) : v;
            }
        }
    double jump = biggest_raw_jump(&w, &fv, &frame);
    if (jump <= 300)
        fail_msg("%s wrapped: expected a jump > 300 degrees, largest %g", mo->name, jump);

    const mr_motion *onew[] = { &w };
    mmat mw = {0}, mt = {0};
    if (mmat_build(onew, 1, NULL, NULL, &mw, &err))
        fail_msg("%s", err.msg);
    int col = -1;
    for (int j = 0; j < mw.d; j++)
        if (mw.chan[j].fv == fv)
            col = j;
    assert_true(col >= 0);
    const double *x = mw.X + (size_t)col * mw.n;
    assert_true(fabs(x[frame] - x[frame - 1]) <= 180);
    assert_true(biggest_feature_step(&mw) <= 180);
    check_roundtrip(&mw, one); /* decodes to the raw values mod 360 */

    /* against the raw matrix as reference: the very same features */
    if (mmat_build(onew, 1, NULL, &raw, &mt, &err))
        fail_msg("%s", err.msg);
    double worst = 0;
    for (size_t i = 0; i < (size_t)raw.n * (size_t)raw.d; i++)
        worst = fmax(worst, fabs(mt.X[i] - raw.X[i]));
    if (worst > 1e-9)
        fail_msg("%s: wrapped copy differs from the raw features by %g", mo->name, worst);
    mmat_free(&mt);
    mmat_free(&mw);
    mmat_free(&raw);

    /* sincos has no wrap at all and also decodes back */
    if (mmat_build(onew, 1, &(mmat_desc){ .encoding = MMAT_SINCOS }, NULL, &mw, &err))
        fail_msg("%s", err.msg);
    check_roundtrip(&mw, one);
    mmat_free(&mw);
    motion_free(&w);
}

static void test_wrap_hop(void **state)
{
    fixture *F = *state;
    check_wrap(&F->hop);
}

static void test_wrap_kata(void **state)
{
    fixture *F = *state;
    check_wrap(&F->kata);
}

/* The cgspeed BVH 131_01 does wrap at +-180 in the file (a jump of 339
 * degrees at frame 238): the features are continuous and decode back. */
static void test_wrap_bvh(void **state)
{
    (void)state;
    mr_skel *s = NULL;
    mr_motion mo = {0};
    mr_err err = {0};
    if (bvh_load("data/cmu/bvh/131_01.bvh", &s, &mo, &err))
        fail_msg("%s", err.msg);
    int fv = -1, frame = -1;
    double jump = biggest_raw_jump(&mo, &fv, &frame);
    assert_true(jump > 300);
    const mr_motion *one[] = { &mo };
    mmat m = {0};
    if (mmat_build(one, 1, NULL, NULL, &m, &err))
        fail_msg("%s", err.msg);
    assert_int_equal(m.ncarry, 2); /* Xposition, Zposition of the root */
    assert_int_equal(m.d, s->ndof - 2);
    int col = -1;
    for (int j = 0; j < m.d; j++)
        if (m.chan[j].fv == fv)
            col = j;
    assert_true(col >= 0);
    const double *x = m.X + (size_t)col * m.n;
    assert_true(fabs(x[frame] - x[frame - 1]) < 360 - jump + 1e-9);
    assert_true(biggest_feature_step(&m) <= 180);
    check_roundtrip(&m, one);
    mmat_free(&m);
    motion_free(&mo);
    skel_destroy(s);
}

/* A copy of a motion with 360 added to every rotational DOF lands on the
 * same features: the per-motion shift follows the reference mean. */
static void test_shift_to_reference(void **state)
{
    fixture *F = *state;
    const mr_motion *src = &F->hop;
    mr_motion sh = {0};
    mr_err err = {0};
    if (motion_alloc(&sh, src->skel, "131_04_shifted", src->nframes, src->fps, &err))
        fail_msg("%s", err.msg);
    const mr_skel *s = src->skel;
    for (int f = 0; f < src->nframes; f++)
        for (int b = 0; b < s->nbones; b++)
            for (int j = 0; j < s->bones[b].ndof; j++) {
                int fv = s->bones[b].dof_offset + j;
                double v = src->data[(size_t)f * s->ndof + fv];
                int rot = skel_dof_is_rotation(s->bones[b].dof[j]);
                sh.data[(size_t)f * s->ndof + fv] = rot ? v + ((b + j) % 2 ? 360 : -720) : v;
            }
    const mr_motion *two[] = { src, &sh };
    mmat m = {0};
    if (mmat_build(two, 2, NULL, NULL, &m, &err))
        fail_msg("%s", err.msg);
    int n0 = src->nframes;
    double worst = 0;
    for (int j = 0; j < m.d; j++)
        for (int f = 0; f < n0; f++)
            worst = fmax(worst, fabs(m.X[(size_t)j * m.n + f] - m.X[(size_t)j * m.n + n0 + f]));
    assert_true(worst < 1e-9);
    check_roundtrip(&m, two);

    /* as a test matrix against the unshifted training matrix: same rows */
    mmat tr = {0}, te = {0};
    const mr_motion *one[] = { src }, *one_sh[] = { &sh };
    if (mmat_build(one, 1, NULL, NULL, &tr, &err) || mmat_build(one_sh, 1, NULL, &tr, &te, &err))
        fail_msg("%s", err.msg);
    worst = 0;
    for (size_t i = 0; i < (size_t)tr.n * (size_t)tr.d; i++)
        worst = fmax(worst, fabs(tr.X[i] - te.X[i]));
    assert_true(worst < 1e-9);
    mmat_free(&te);
    mmat_free(&tr);
    mmat_free(&m);
    motion_free(&sh);
}

static void test_wrap180(void **state)
{
    (void)state;
    assert_true(mmat_wrap180(180) == 180);
    assert_true(mmat_wrap180(-180) == 180);
    assert_true(mmat_wrap180(190) == -170);
    assert_true(mmat_wrap180(-190) == 170);
    assert_true(mmat_wrap180(720 + 5) == 5);
    assert_true(mmat_wrap180(-540) == 180);
    assert_true(mmat_wrap180(0) == 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_walks_euler),
        cmocka_unit_test(test_walks_sincos_and_root_xz),
        cmocka_unit_test(test_mixed_skeletons),
        cmocka_unit_test(test_bad_args),
        cmocka_unit_test(test_wrap_hop),
        cmocka_unit_test(test_wrap_kata),
        cmocka_unit_test(test_wrap_bvh),
        cmocka_unit_test(test_shift_to_reference),
        cmocka_unit_test(test_wrap180),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
