/* Tests for model/bvh: both vendored cgspeed files parse; their hierarchy
 * matches 131.asf (offsets = direction x length); the zero poses agree; and,
 * constructively, 131_04.amc frames converted to the cgspeed BVH channel
 * convention give the same joint positions through BVH FK as through
 * Acclaim FK. Plus malformed inputs built from the real file.
 *
 * Measured fact about the cgspeed conversion (asserted below): it drops the
 * length of three ASF bones - thorax, lwrist and rwrist - whose BVH children
 * have zero offsets. Joints beyond them are shifted by those bone vectors
 * against the ASF; every bone VECTOR still matches. */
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
#include "core/fileio.h"

/* BVH joint -> the ASF bone whose rotation it carries (its children's
 * offsets are that bone's vector). */
static const char *const joint_map[][2] = {
    {"Hips", "root"},          {"LHipJoint", "lhipjoint"}, {"LeftHip", "lfemur"},
    {"LeftKnee", "ltibia"},    {"LeftAnkle", "lfoot"},     {"LeftToe", "ltoes"},
    {"RHipJoint", "rhipjoint"}, {"RightHip", "rfemur"},    {"RightKnee", "rtibia"},
    {"RightAnkle", "rfoot"},   {"RightToe", "rtoes"},      {"lowerback", "lowerback"},
    {"Chest", "upperback"},    {"Chest2", "thorax"},       {"lowerneck", "lowerneck"},
    {"Neck", "upperneck"},     {"Head", "head"},           {"LeftCollar", "lclavicle"},
    {"LeftShoulder", "lhumerus"}, {"LeftElbow", "lradius"}, {"LeftWrist", "lwrist"},
    {"lhand", "lhand"},        {"LFingers", "lfingers"},   {"LThumb", "lthumb"},
    {"RightCollar", "rclavicle"}, {"RightShoulder", "rhumerus"}, {"RightElbow", "rradius"},
    {"RightWrist", "rwrist"},  {"rhand", "rhand"},         {"RFingers", "rfingers"},
    {"RThumb", "rthumb"},
};
#define NMAP ((int)(sizeof joint_map / sizeof joint_map[0]))

/* Joints (and End Sites) whose offset equals the carried ASF bone of their
 * parent in direction too; the arms' rest pose points down in the BVH. */
static const char *const same_dir[] = {
    "LeftHip", "LeftKnee", "LeftAnkle", "LeftToe", "LeftToe_End", "RightHip", "RightKnee",
    "RightAnkle", "RightToe", "RightToe_End", "Chest", "Chest2", "Neck", "Head", "Head_End",
    "LeftShoulder", "RightShoulder",
};
/* Joints whose absolute position matches the ASF (no dropped bone above). */
static const char *const same_pos[] = {
    "Hips", "LHipJoint", "LeftHip", "LeftKnee", "LeftAnkle", "LeftToe", "LeftToe_End",
    "RHipJoint", "RightHip", "RightKnee", "RightAnkle", "RightToe", "RightToe_End",
    "lowerback", "Chest", "Chest2",
};

typedef struct fixture {
    mr_skel *asf, *bvh;
    mr_motion bm, am;
    int *map;   /* bvh bone -> asf bone carried (-1 for End Sites) */
} fixture;

static int setup(void **state)
{
    fixture *f = calloc(1, sizeof *f);
    mr_err err = {0};
    if (!f || asf_load("data/cmu/subjects/131/131.asf", &f->asf, &err) < 0 ||
        amc_load("data/cmu/subjects/131/131_04.amc", f->asf, 120, &f->am, &err) < 0 ||
        bvh_load("data/cmu/bvh/131_01.bvh", &f->bvh, &f->bm, &err) < 0)
        return -1;
    f->map = malloc(sizeof(int) * (size_t)f->bvh->nbones);
    for (int i = 0; i < f->bvh->nbones; i++) {
        f->map[i] = -1;
        for (int k = 0; k < NMAP; k++)
            if (!strcmp(f->bvh->bones[i].name, joint_map[k][0]))
                f->map[i] = skel_find_bone(f->asf, joint_map[k][1]);
    }
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    fixture *f = *state;
    motion_free(&f->bm);
    motion_free(&f->am);
    skel_destroy(f->bvh);
    skel_destroy(f->asf);
    free(f->map);
    free(f);
    return 0;
}

static int in_list(const char *n, const char *const *l, size_t k)
{
    for (size_t i = 0; i < k; i++)
        if (!strcmp(n, l[i]))
            return 1;
    return 0;
}

static void test_both_files_parse(void **state)
{
    (void)state;
    static const struct {
        const char *path;
        int frames;
    } files[] = {{"data/cmu/bvh/131_01.bvh", 994}, {"data/cmu/bvh/131_03.bvh", 1102}};
    for (int i = 0; i < 2; i++) {
        mr_err err = {0};
        mr_skel *s = NULL;
        mr_motion m;
        if (bvh_load(files[i].path, &s, &m, &err) < 0)
            fail_msg("%s", err.msg);
        assert_int_equal(m.nframes, files[i].frames);
        assert_int_equal(s->ndof, 96);
        assert_int_equal(s->bvh, 1);
        assert_int_equal(s->nbones, 31 + 7); /* 31 joints, 7 End Sites */
        assert_true(m.fps == 120);           /* Frame Time .0083333 snapped */
        assert_true(fabs(s->cm_per_unit - 2.54 / 0.45) < 1e-12);
        assert_string_equal(s->bones[0].name, "Hips");
        assert_int_equal(s->bones[0].ndof, 6);
        assert_int_equal(s->bones[0].dof[0], MR_TX);
        assert_int_equal(s->bones[0].dof[3], MR_RZ);
        assert_int_equal(s->bones[0].dof[5], MR_RX);
        int ls = skel_find_bone(s, "LeftShoulder");
        assert_int_equal(s->bones[ls].dof[1], MR_RX); /* Zrotation Xrotation Yrotation */
        assert_int_equal(skel_find_bone(s, "LeftToe_End") > 0, 1);
        motion_free(&m);
        skel_destroy(s);
    }
    /* first values of 131_01, frame 1: "5.2300 16.9002 -33.8986 -5.4029 ..." */
    fixture *f = *state;
    assert_true(f->bm.data[0] == 5.23 && f->bm.data[2] == -33.8986 && f->bm.data[3] == -5.4029);
}

static void test_offsets_equal_asf(void **state)
{
    fixture *f = *state;
    const mr_skel *b = f->bvh, *a = f->asf;
    int nsame = 0, nlen = 0;
    for (int k = 1; k < b->nbones; k++) {
        const mr_bone *bk = &b->bones[k];
        int ab = f->map[bk->parent];
        assert_true(ab >= 0);
        const mr_bone *A = &a->bones[ab];
        double off[3], vec[3];
        for (int i = 0; i < 3; i++) {
            off[i] = bk->dir[i] * bk->length;
            vec[i] = A->dir[i] * A->length;
        }
        if (in_list(bk->name, same_dir, sizeof same_dir / sizeof same_dir[0])) {
            for (int i = 0; i < 3; i++)
                if (fabs(off[i] - vec[i]) > 1e-4)
                    fail_msg("%s offset %g, %s direction x length %g", bk->name, off[i], A->name, vec[i]);
            nsame++;
        } else if (bk->length > 0) {
            /* the arms: same length, rest pose pointing another way */
            if (fabs(bk->length - A->length) > 1e-4)
                fail_msg("%s |offset| %g, %s length %g", bk->name, bk->length, A->name, A->length);
            nlen++;
        } else {
            /* zero offsets: ASF bones of no length (hip joints, root) and the
             * three bones the conversion drops */
            int dropped = !strcmp(A->name, "thorax") || !strcmp(A->name, "lwrist") ||
                          !strcmp(A->name, "rwrist");
            if (A->length > 0 && !dropped)
                fail_msg("%s has a zero offset but %s is %g long", bk->name, A->name, A->length);
        }
    }
    assert_int_equal(nsame, 17);
    assert_int_equal(nlen, 10); /* elbows, wrists, fingers, thumbs' ends, both sides */
}

static double dist3(const double *p, const double *q)
{
    return sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                (p[2] - q[2]) * (p[2] - q[2]));
}

static void test_zero_pose_agrees(void **state)
{
    fixture *f = *state;
    const mr_skel *b = f->bvh, *a = f->asf;
    double *zb = calloc((size_t)b->ndof, sizeof(double)), *za = calloc((size_t)a->ndof, sizeof(double));
    double *pb = malloc(sizeof(double) * 3 * (size_t)b->nbones);
    double *pa = malloc(sizeof(double) * 3 * (size_t)a->nbones);
    skel_fk(b, zb, pb);
    skel_fk(a, za, pa);
    int n = 0;
    for (int k = 0; k < b->nbones; k++) {
        if (!in_list(b->bones[k].name, same_pos, sizeof same_pos / sizeof same_pos[0]))
            continue;
        /* a BVH joint sits at the end of the ASF bone its parent carries */
        int ab = k == 0 ? 0 : f->map[b->bones[k].parent];
        double d = dist3(pb + 3 * k, pa + 3 * ab);
        if (d > 0.1)
            fail_msg("zero pose: %s is %g cm from %s", b->bones[k].name, d, a->bones[ab].name);
        n++;
    }
    assert_int_equal(n, 16);
    /* above Chest2 the BVH is shifted by exactly the dropped thorax vector */
    int neck = skel_find_bone(b, "Neck"), un = skel_find_bone(a, "lowerneck");
    int th = skel_find_bone(a, "thorax");
    double shift[3];
    for (int i = 0; i < 3; i++)
        shift[i] = pa[3 * un + i] - pb[3 * neck + i];
    for (int i = 0; i < 3; i++)
        assert_true(fabs(shift[i] - a->bones[th].dir[i] * a->bones[th].length * a->cm_per_unit) < 0.01);
    free(zb);
    free(za);
    free(pb);
    free(pa);
}

/* ---- constructive equivalence --------------------------------------------- */

static void mat_mul(const double *a, const double *b, double *c)
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            c[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
}

static void mat_tmul(const double *a, const double *b, double *c) /* a^T b */
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            c[3 * i + j] = a[i] * b[j] + a[3 + i] * b[3 + j] + a[6 + i] * b[6 + j];
}

/* Smallest rotation taking unit u to unit d (row-major). */
static void rot_between(const double *u, const double *d, double *R)
{
    double v[3] = {u[1] * d[2] - u[2] * d[1], u[2] * d[0] - u[0] * d[2], u[0] * d[1] - u[1] * d[0]};
    double c = u[0] * d[0] + u[1] * d[1] + u[2] * d[2];
    double K[9] = {0, -v[2], v[1], v[2], 0, -v[0], -v[1], v[0], 0}, K2[9];
    mat_mul(K, K, K2);
    assert_true(c > -0.999); /* not needed for this skeleton */
    for (int i = 0; i < 9; i++)
        R[i] = (i % 4 == 0 ? 1.0 : 0.0) + K[i] + K2[i] / (1 + c);
}

/* Angles (degrees) for M = R(o0) R(o1) R(o2), BVH channel convention. */
static void euler_of(const double *M, const int o[3], double deg[3])
{
    int i = o[0], j = o[1], k = o[2];
    double s = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0; /* even permutation: +1 */
    double x = s * M[3 * i + k];
    if (x > 1)
        x = 1;
    if (x < -1)
        x = -1;
    double r2d = 180 / M_PI;
    deg[1] = asin(x) * r2d;
    deg[0] = atan2(-s * M[3 * j + k], M[3 * k + k]) * r2d;
    deg[2] = atan2(-s * M[3 * i + j], M[3 * i + i]) * r2d;
}

static void test_constructive_equivalence(void **state)
{
    fixture *f = *state;
    const mr_skel *b = f->bvh, *a = f->asf;
    int nb = b->nbones, na = a->nbones;
    double *P = malloc(sizeof(double) * 9 * (size_t)nb);  /* rest rotation per BVH joint */
    double *Wa = malloc(sizeof(double) * 9 * (size_t)na);
    double *pa = malloc(sizeof(double) * 3 * (size_t)na);
    double *pb = malloc(sizeof(double) * 3 * (size_t)nb);
    double *Wb = malloc(sizeof(double) * 9 * (size_t)nb);
    double *fb = calloc((size_t)b->ndof, sizeof(double));

    /* P_J turns J's child offset direction onto the carried ASF direction
     * (identity where they already agree or the child offset is zero). */
    for (int j = 0; j < nb; j++) {
        double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
        memcpy(P + 9 * j, I, sizeof I);
        if (f->map[j] < 0)
            continue;
        for (int k = 0; k < nb; k++)
            if (b->bones[k].parent == j && b->bones[k].length > 0) {
                const double *d = a->bones[f->map[j]].dir;
                double dn = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                double du[3] = {d[0] / dn, d[1] / dn, d[2] / dn};
                rot_between(b->bones[k].dir, du, P + 9 * j);
            }
    }
    double worst_pos = 0, worst_vec = 0;
    int checked = 0;
    for (int fr = 0; fr < f->am.nframes; fr++) {
        const double *fa = f->am.data + (size_t)fr * a->ndof;
        skel_fk_rot(a, fa, pa, Wa);
        /* BVH channels: Q_J = (W_parent P_parent)^T (W_carried P_J) */
        for (int j = 0; j < nb; j++) {
            const mr_bone *J = &b->bones[j];
            if (J->ndof == 0)
                continue;
            double T[9], Tp[9], Q[9];
            mat_mul(Wa + 9 * f->map[j], P + 9 * j, T);
            if (J->parent >= 0) {
                mat_mul(Wa + 9 * f->map[J->parent], P + 9 * J->parent, Tp);
                mat_tmul(Tp, T, Q);
            } else {
                memcpy(Q, T, sizeof Q);
            }
            int o[3], no = 0, idx[3];
            for (int c = 0; c < J->ndof; c++) {
                if (J->dof[c] <= MR_RZ) {
                    o[no] = (int)J->dof[c];
                    idx[no++] = J->dof_offset + c;
                } else {
                    /* root position channels = the AMC root translation */
                    fb[J->dof_offset + c] = fa[skel_dof_index(a, 0, J->dof[c])];
                }
            }
            assert_int_equal(no, 3);
            double deg[3];
            euler_of(Q, o, deg);
            for (int c = 0; c < 3; c++)
                fb[idx[c]] = deg[c];
        }
        skel_fk_rot(b, fb, pb, Wb);
        for (int k = 0; k < nb; k++) {
            const mr_bone *K = &b->bones[k];
            int ab = k == 0 ? 0 : f->map[K->parent];
            if (in_list(K->name, same_pos, sizeof same_pos / sizeof same_pos[0])) {
                double d = dist3(pb + 3 * k, pa + 3 * ab);
                if (d > worst_pos)
                    worst_pos = d;
            }
            if (k > 0 && K->length > 0) {
                /* bone vector: BVH joint minus its parent vs the ASF bone */
                const double *q = pb + 3 * K->parent;
                int par = a->bones[ab].parent;
                const double *e = pa + 3 * ab, *s0 = par >= 0 ? pa + 3 * par : pa;
                double vb[3], va[3];
                for (int i = 0; i < 3; i++) {
                    vb[i] = pb[3 * k + i] - q[i];
                    va[i] = e[i] - s0[i];
                }
                double d = dist3(vb, va);
                if (d > worst_vec)
                    worst_vec = d;
                checked++;
            }
        }
    }
    /* offsets are printed with 5 decimals: agreement to ~1e-3 cm */
    if (worst_pos > 0.1 || worst_vec > 0.1)
        fail_msg("BVH FK vs ASF FK over 131_04: positions off by %g cm, bone vectors by %g cm",
                 worst_pos, worst_vec);
    assert_int_equal(checked, f->am.nframes * 27);
    print_message("constructive 131_04 -> cgspeed BVH: worst position %.2e cm, worst bone vector %.2e cm\n",
                  worst_pos, worst_vec);
    free(P);
    free(Wa);
    free(pa);
    free(pb);
    free(Wb);
    free(fb);
}

/* ---- malformed inputs from the real file ---------------------------------- */

static void test_malformed(void **state)
{
    (void)state;
    mr_err err = {0};
    char *buf = NULL;
    size_t len = 0;
    assert_int_equal(fio_read_file("data/cmu/bvh/131_01.bvh", &buf, &len, &err), 0);
    /* keep the hierarchy and three frames; lines keep their own endings */
    char *motion = strstr(buf, "MOTION");
    assert_non_null(motion);
    const char *p = motion;
    for (int nl = 0; nl < 6; p++)
        nl += *p == '\n';
    size_t keep = (size_t)(p - buf);
    char *t = malloc(keep + 64);
    memcpy(t, buf, keep);
    /* "Frames: 994" -> "Frames: 3" (same width kept with spaces) */
    char *fr = strstr(t, "Frames: 994");
    memcpy(fr, "Frames: 3  ", 11);
    mr_skel *s = NULL;
    mr_motion m;
    assert_int_equal(bvh_parse(t, keep, "131_01.bvh", &s, &m, &err), 0);
    assert_int_equal(m.nframes, 3);
    motion_free(&m);
    skel_destroy(s);

    struct {
        const char *what;
        int code, line;
        const char *msg;
    } T[] = {
        {"truncated", MR_ETRUNC, 190, "input ends inside frame 3"},
        {"short line", MR_ECOUNT, 189, "frame 2 has 95 values, the hierarchy declares 96 channels"},
        {"nan", MR_ENONFINITE, 188, "frame 1: value 2 is not finite"},
        {"letters", MR_ENUMBER, 190, "frame 3: 'x"},
        {"fewer frames", MR_ETRUNC, 191, "Frames: declares 4 frames, the file has 3"},
        {"more frames", MR_ECOUNT, 190, "more motion lines than the 2 frames declared"},
        {"bad channel", MR_ESYNTAX, 5, "unknown channel 'Wrotation'"},
        {"binary", MR_EBINARY, 12, "binary data"},
    };
    for (size_t i = 0; i < sizeof T / sizeof T[0]; i++) {
        char *c = malloc(keep + 64);
        memcpy(c, t, keep);
        size_t n = keep;
        char *f1 = strstr(c, "Frame Time:");
        char *l1 = strchr(f1, '\n') + 1, *l2 = strchr(l1, '\n') + 1, *l3 = strchr(l2, '\n') + 1;
        if (!strcmp(T[i].what, "truncated"))
            n = (size_t)(l3 - c) + 20;
        else if (!strcmp(T[i].what, "short line")) {
            char *last = l3 - 2;
            while (*last != ' ')
                last--;
            memmove(last, l3 - 1, n - (size_t)(l3 - 1 - c));
            n -= (size_t)(l3 - 1 - last);
        } else if (!strcmp(T[i].what, "nan")) {
            char *v2 = strchr(l1, ' ') + 1;
            memcpy(v2, "nan    ", 7);
        } else if (!strcmp(T[i].what, "letters")) {
            l3[0] = 'x';
        } else if (!strcmp(T[i].what, "fewer frames")) {
            memcpy(strstr(c, "Frames: 3"), "Frames: 4", 9);
        } else if (!strcmp(T[i].what, "more frames")) {
            memcpy(strstr(c, "Frames: 3"), "Frames: 2", 9);
        } else if (!strcmp(T[i].what, "bad channel")) {
            memcpy(strstr(c, "Zrotation"), "Wrotation", 9);
        } else if (!strcmp(T[i].what, "binary")) {
            memcpy(strstr(c, "OFFSET 1.24777"), "OFF\0", 4);
        }
        int rc = bvh_parse(c, n, "131_01.bvh", &s, &m, &err);
        if (rc != T[i].code || err.line != T[i].line || !strstr(err.msg, T[i].msg))
            fail_msg("%s: got %s line %d '%s'", T[i].what, mr_err_name(rc), err.line, err.msg);
        assert_null(s);
        assert_null(m.data);
        free(c);
    }
    assert_int_equal(bvh_parse("", 0, "e.bvh", &s, &m, &err), MR_EEMPTY);
    const char *noh = "ROOT x\n";
    assert_int_equal(bvh_parse(noh, strlen(noh), "e.bvh", &s, &m, &err), MR_ESYNTAX);
    assert_int_equal(err.line, 1);
    const char *cut = "HIERARCHY\nROOT x\n{\n OFFSET 0 0 0\n";
    assert_int_equal(bvh_parse(cut, strlen(cut), "e.bvh", &s, &m, &err), MR_ETRUNC);
    free(t);
    free(buf);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_both_files_parse),
        cmocka_unit_test(test_offsets_equal_asf),
        cmocka_unit_test(test_zero_pose_agrees),
        cmocka_unit_test(test_constructive_equivalence),
        cmocka_unit_test(test_malformed),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
