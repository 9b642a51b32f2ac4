/* Every motion on its own skeleton, through the real binary: a space
 * learned from walks of three CMU subjects (07, 02, 08) reconstructs a
 * fourth subject's walk (10_04, an excerpt that keeps CMU's frame numbers
 * 98-549), and the position errors the run reports equal forward kinematics
 * on subject 10's own ASF, computed here by an Acclaim FK of the test's own
 * (the model's parsers read the files; the FK is not the model's). The same
 * FK on subject 07's ASF gives a clearly different error, so the test fails
 * when the run measures on the wrong body. Also: the written AMC is read
 * back on its own ASF; the `skeleton = auto` rule and `file.amc@file.asf`;
 * the messages for a missing skeleton, a missing ASF (which rule gave its
 * path) and ASF skeletons of different DOF layouts.
 *
 * Scratch files: $MR_TEST_TMP/subjects/<case>/. Runs from the repository
 * root; the binary is $MR_TEST_BIN. */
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
#include "model/motion.h"
#include "model/skel.h"
#include "tests/app/data_cases.h"
#include "tests/common/testutil.h"

static void case_dir(const char *name, char *dir)
{
    case_dir_in("subjects", name, dir);
}

/* ---- the test's own Acclaim FK (model/skel.h's header states it) --------- */

static void rot_axis(int a, double deg, double r[9])
{
    double t = deg * M_PI / 180, c = cos(t), s = sin(t);
    static const int next[3][2] = { { 1, 2 }, { 2, 0 }, { 0, 1 } };
    for (int i = 0; i < 9; i++)
        r[i] = i % 4 == 0;
    int u = next[a][0], v = next[a][1];
    r[3 * u + u] = c;
    r[3 * u + v] = -s;
    r[3 * v + u] = s;
    r[3 * v + v] = c;
}

static void mul(const double a[9], const double b[9], double o[9])
{
    double t[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            t[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
    memcpy(o, t, sizeof t);
}

/* R(a) applied after m: m = R(a) * m. */
static void premul(int a, double deg, double m[9])
{
    double r[9];
    rot_axis(a, deg, r);
    mul(r, m, m);
}

static void transpose(const double a[9], double o[9])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            o[3 * j + i] = a[3 * i + j];
}

/* The axis matrix C of a bone: "axis ax ay az XYZ" is Rz*Ry*Rx (CMU's ASF
 * files all use XYZ; asserted). */
static void axis_matrix(const mr_bone *b, double C[9])
{
    assert_true(b->axis_order[0] == 0 && b->axis_order[1] == 1 && b->axis_order[2] == 2);
    for (int i = 0; i < 9; i++)
        C[i] = i % 4 == 0;
    for (int a = 0; a < 3; a++)
        premul(a, b->axis[a], C);
}

/* Joint positions (cm) of one frame: nbones x 3 into pos. */
static void own_fk(const mr_skel *s, const double *frame, double *pos)
{
    double *W = malloc(sizeof(double) * 9 * (size_t)s->nbones);
    assert_non_null(W);
    /* CMU: 1 length unit = 1/0.45 inch */
    const double cm = 2.54 / 0.45;
    assert_true(fabs(s->cm_per_unit - cm) < 1e-12);
    for (int i = 0; i < s->nbones; i++) {
        const mr_bone *b = &s->bones[i];
        double C[9], Ci[9], M[9], t[3] = { 0, 0, 0 };
        axis_matrix(b, C);
        transpose(C, Ci);
        for (int k = 0; k < 9; k++)
            M[k] = k % 4 == 0;
        for (int k = 0; k < b->ndof; k++) { /* the first listed applied first */
            double v = frame[b->dof_offset + k];
            if (b->dof[k] <= MR_RZ)
                premul((int)b->dof[k], v, M);
            else if (b->dof[k] <= MR_TZ)
                t[b->dof[k] - MR_TX] = v;
            assert_true(b->dof[k] != MR_L);
        }
        double L[9];
        mul(C, M, L);
        mul(L, Ci, L);
        double *w = W + 9 * i, *p = pos + 3 * i;
        if (b->parent < 0) { /* the root: its translation, CMU's roots have all three */
            assert_int_equal(i, 0);
            memcpy(w, L, sizeof L);
            for (int a = 0; a < 3; a++)
                p[a] = t[a] * cm;
            continue;
        }
        assert_true(t[0] == 0 && t[1] == 0 && t[2] == 0);
        mul(W + 9 * b->parent, L, w);
        const double *q = pos + 3 * b->parent;
        for (int a = 0; a < 3; a++) {
            double d = 0;
            for (int k = 0; k < 3; k++)
                d += w[3 * a + k] * b->dir[k] * b->length;
            p[a] = q[a] + d * cm;
        }
    }
    free(W);
}

/* RMS and mean over every frame and joint of the distance between the FK
 * of a and b (same frame count) on skeleton s. */
static void own_errors(const mr_skel *s, const mr_motion *a, const mr_motion *b, double *rms,
                       double *mean)
{
    assert_int_equal(a->nframes, b->nframes);
    double *pa = malloc(sizeof(double) * 3 * (size_t)s->nbones);
    double *pb = malloc(sizeof(double) * 3 * (size_t)s->nbones);
    assert_true(pa && pb);
    double s2 = 0, s1 = 0;
    long n = 0;
    for (int f = 0; f < a->nframes; f++) {
        own_fk(s, a->data + (size_t)f * s->ndof, pa);
        own_fk(s, b->data + (size_t)f * s->ndof, pb);
        for (int j = 0; j < s->nbones; j++) {
            double e2 = 0;
            for (int k = 0; k < 3; k++)
                e2 += (pa[3 * j + k] - pb[3 * j + k]) * (pa[3 * j + k] - pb[3 * j + k]);
            s2 += e2;
            s1 += sqrt(e2);
            n++;
        }
    }
    *rms = sqrt(s2 / (double)n);
    *mean = s1 / (double)n;
    free(pa);
    free(pb);
}

/* errors.csv's pos_rms_cm and mpjpe_cm of method pca at dim for motion. */
static void csv_errors(const char *csv, int dim, const char *motion, double *rms, double *mean)
{
    char key[64];
    snprintf(key, sizeof key, "pca,pca,linear,%d,0,%s,", dim, motion);
    const char *p = strstr(csv, key);
    if (!p)
        fail_msg("no row '%s' in errors.csv:\n%s", key, csv);
    double ang;
    assert_int_equal(sscanf(p + strlen(key), "%lf,%lf,%lf", &ang, rms, mean), 3);
}

static void load_skel(const char *rel, mr_skel **s)
{
    char path[800];
    mr_err err = {0};
    snprintf(path, sizeof path, "%s/%s", data, rel);
    if (asf_load(path, s, &err) < 0)
        fail_msg("%s", err.msg);
}

static void load_motion(const char *path, const mr_skel *s, mr_motion *m)
{
    mr_err err = {0};
    if (amc_load(path, s, 120, m, &err) < 0)
        fail_msg("%s", err.msg);
}

/* ---- the cross-subject run --------------------------------------------- */

static const char *cross_cfg =
    "; learned on three subjects, reconstructing a fourth\n"
    "[data]\n"
    "skeleton = auto\n"
    "train = @D/07/07_01.amc @D/02/02_01.amc\n"
    "train = @D/08/08_01.amc\n"
    "test = @D/10/10_04.amc@@D/10/10.asf\n"
    "[pca]\n"
    "dims = 2 5\n"
    "[output]\n"
    "dir = out\n"
    "amc = true\n"
    "plot = false\n"
    "[video]\n"
    "enabled = false\n";

static void test_cross_subject(void **state)
{
    (void)state;
    char dir[700], path[900], *out;
    case_dir("cross", dir);
    write_config(dir, cross_cfg);
    int code = run_in(dir, "config.ini", &out);
    if (code != 0)
        fail_msg("exit %d:\n%s", code, out);
    free(out);
    snprintf(path, sizeof path, "%s/out/errors.csv", dir);
    char *csv = slurp(path, NULL);
    assert_non_null(csv);

    mr_skel *s10 = NULL, *s07 = NULL;
    load_skel("10/10.asf", &s10);
    load_skel("07/07.asf", &s07);
    char amc10[800];
    snprintf(amc10, sizeof amc10, "%s/10/10_04.amc", data);
    mr_motion o10 = {0}, o07 = {0};
    load_motion(amc10, s10, &o10);
    load_motion(amc10, s07, &o07); /* the same angles on subject 07's body */
    assert_int_equal(o10.nframes, 452);
    assert_int_equal(o10.first_frame, 98);
    for (int di = 0; di < 2; di++) {
        int dim = di ? 5 : 2;
        snprintf(path, sizeof path, "%s/out/amc/10_04_pca_r%d.amc", dir, dim);
        /* the written AMC: read back on its own ASF, every frame */
        char *text = slurp(path, NULL);
        assert_non_null(text);
        assert_non_null(strstr(text, "skeleton 10\n"));
        free(text);
        mr_motion r10 = {0}, r07 = {0};
        load_motion(path, s10, &r10);
        load_motion(path, s07, &r07);
        assert_int_equal(r10.nframes, o10.nframes);
        double rms, mean, rms10, mean10, rms07, mean07;
        csv_errors(csv, dim, "10_04", &rms, &mean);
        own_errors(s10, &o10, &r10, &rms10, &mean10);
        own_errors(s07, &o07, &r07, &rms07, &mean07);
        /* the AMC holds 6 significant digits, the table 6 decimals */
        if (fabs(rms - rms10) > 2e-3 || fabs(mean - mean10) > 2e-3)
            fail_msg("r = %d: errors.csv %.6f / %.6f cm, FK on 10.asf %.6f / %.6f cm", dim, rms,
                     mean, rms10, mean10);
        /* on subject 07's body the numbers are clearly different */
        if (fabs(rms - rms07) < 0.01 * rms10 || fabs(mean - mean07) < 0.01 * mean10)
            fail_msg("r = %d: FK on 07.asf %.6f / %.6f cm is not clearly different from "
                     "errors.csv %.6f / %.6f cm", dim, rms07, mean07, rms, mean);
        motion_free(&r10);
        motion_free(&r07);
    }
    motion_free(&o10);
    motion_free(&o07);
    skel_destroy(s10);
    skel_destroy(s07);
    free(csv);
}


/* ---- the skeleton rules and their messages -------------------------------- */


/* Runs dir/config.ini with args; expects exit 2 and every want string in
 * the output. */
static void expect_refused(const char *dir, const char *args, const char *const *want)
{
    char *out;
    int code = run_in(dir, args, &out);
    if (code != 2)
        fail_msg("exit %d, want 2:\n%s", code, out);
    for (int i = 0; want[i]; i++)
        if (!strstr(out, want[i]))
            fail_msg("'%s' not in:\n%s", want[i], out);
    free(out);
}

static void test_no_skeleton(void **state)
{
    (void)state;
    char dir[700];
    case_dir("none", dir);
    write_config(dir, "[data]\ntrain = @D/07/07_01.amc\n[pca]\ndims = 2\n");
    expect_refused(dir, "--dry-run config.ini", (const char *const[]){
        "config.ini:2: error: [data] train:", "is an AMC motion", "[data] skeleton = auto",
        "<file.amc>@<file.asf>", NULL });
}

/* auto takes NN.asf beside NN_MM.amc; where there is none the message says
 * which rule gave the path, at the motion's line. */
static void test_auto_missing(void **state)
{
    (void)state;
    char dir[700], path[800];
    case_dir("auto_missing", dir);
    char *amc = read_data("07/07_01.amc");
    snprintf(path, sizeof path, "%s/35_01.amc", dir);
    write_file(path, amc);
    free(amc);
    write_config(dir, "[data]\nskeleton = auto\ntrain = @D/07/07_01.amc\n"
                      "train = 35_01.amc\n[pca]\ndims = 2\n");
    expect_refused(dir, "--dry-run config.ini", (const char *const[]){
        "config.ini:4: error: [data] train: the skeleton of '35_01': cannot read '35.asf'",
        "from [data] skeleton = auto", "NN.asf beside NN_MM.amc", "<file.amc>@<file.asf>",
        NULL });
    /* named after the '@' instead: found, and the run goes through */
    write_config(dir, "[data]\nskeleton = auto\ntrain = @D/07/07_01.amc\n"
                      "train = 35_01.amc@@D/07/07.asf\n[pca]\ndims = 2\n[video]\n"
                      "enabled = false\n");
    char *out;
    int code = run_in(dir, "--dry-run config.ini", &out);
    if (code != 0)
        fail_msg("exit %d:\n%s", code, out);
    free(out);
    /* a named ASF that is not there */
    write_config(dir, "[data]\ntrain = @D/07/07_01.amc@nothere/07.asf\n[pca]\ndims = 2\n");
    expect_refused(dir, "--dry-run config.ini", (const char *const[]){
        "config.ini:2: error: [data] train: the skeleton of '07_01': cannot read "
        "'nothere/07.asf'", "named after the '@'", NULL });
    /* a BVH file carries its own */
    write_config(dir, "[data]\ntrain = @D/../bvh/131_01.bvh@@D/07/07.asf\n[pca]\ndims = 2\n");
    expect_refused(dir, "--dry-run config.ini", (const char *const[]){
        "config.ini:2: error: [data] train:", "a BVH file carries its own skeleton", NULL });
}

/* dir/name: subject 10's ASF with one bone more (a "hat" on the head, no
 * DOFs): the AMC files still read on it, but its DOF layout differs. */
static void hat_asf(const char *dir, const char *name)
{
    char path[800];
    char *asf = read_data("10/10.asf");
    char *bd = strstr(asf, ":bonedata\n"), *hier = strstr(asf, ":hierarchy\n  begin\n");
    assert_true(bd && hier);
    size_t nb = (size_t)(bd - asf) + strlen(":bonedata\n");
    size_t nh = (size_t)(hier - asf) + strlen(":hierarchy\n  begin\n");
    char *text = malloc(strlen(asf) + 400);
    assert_non_null(text);
    snprintf(text, strlen(asf) + 400, "%.*s  begin\n     id 99\n     name hat\n"
             "     direction 0 1 0\n     length 1\n     axis 0 0 0 XYZ\n  end\n%.*s"
             "    head hat\n%s", (int)nb, asf, (int)(nh - nb), asf + nb, asf + nh);
    snprintf(path, sizeof path, "%s/%s", dir, name);
    write_file(path, text);
    free(text);
    free(asf);
}

/* Subjects' ASFs mix when their DOF layouts match; an ASF with another
 * layout (one bone more) is refused at the motion's line. */
static void test_other_layout(void **state)
{
    (void)state;
    char dir[700];
    case_dir("layout", dir);
    hat_asf(dir, "10hat.asf");
    write_config(dir, "[data]\nskeleton = auto\ntrain = @D/07/07_01.amc @D/08/08_01.amc\n"
                      "test = @D/10/10_04.amc@10hat.asf\n[pca]\ndims = 2\n");
    expect_refused(dir, "--dry-run config.ini", (const char *const[]){
        "config.ini:4: error: [data] test: motion '10_04'", "different DOF layouts",
        "cannot share one motion matrix", NULL });
}

/* ---- --dry-run catches what would stop the run after the analysis ---------- */

/* A still past the video's last frame (09_06 at 30 fps makes 36 frames) and
 * an `amc:` panel shown beside a BVH motion: refused by the dry run, at the
 * key's line, before anything is written. */
static void test_dryrun_video(void **state)
{
    (void)state;
    char dir[700], path[800];
    case_dir("dryrun", dir);
    write_config(dir, "[data]\nskeleton = auto\ntrain = @D/07/07_01.amc @D/07/07_02.amc\n"
                      "test = @D/09/09_06.amc\nfps = 30\n[pca]\ndims = 2\n[output]\ndir = out\n"
                      "[video]\nfps = 30\nwidth = 160\nstills = 1 36 40\n");
    expect_refused(dir, "--dry-run config.ini", (const char *const[]){
        "config.ini:13: error: [video] stills: frame 40 is past the video's last frame (36)",
        NULL });
    snprintf(path, sizeof path, "%s/out", dir);
    assert_false(file_exists(path));
    write_config(dir, "[data]\nskeleton = auto\ntrain = @D/../bvh/131_01.bvh\nfps = 30\n"
                      "[pca]\ndims = 2\n[output]\ndir = out\n[video]\n"
                      "panels = original\npanels = amc:@D/07/07_01.amc\n");
    expect_refused(dir, "--dry-run config.ini", (const char *const[]){
        "config.ini:11: error: [video] panels: panel 2", "07_01.amc' is an AMC motion, but the "
        "shown motion '131_01' is a BVH motion", NULL });
    assert_false(file_exists(path));
    /* the same config without --dry-run stops at the same place, before the analysis */
    expect_refused(dir, "config.ini", (const char *const[]){ "config.ini:11: error:", NULL });
    assert_false(file_exists(path));
}

/* `amc:<file>.amc@<file>.asf`: an AMC panel on its own ASF, which must have
 * the shown motion's bones (the same DOFs and parents). */
static void test_amc_panel_asf(void **state)
{
    (void)state;
    char dir[700], path[800], *out;
    case_dir("amc_panel", dir);
    write_config(dir, "[data]\nskeleton = auto\ntrain = @D/07/07_01.amc @D/08/08_01.amc\n"
                      "test = @D/10/10_04.amc\n[pca]\ndims = 2\n[output]\ndir = out\n"
                      "amc = false\nplot = false\n[video]\nwidth = 160\nheight = 120\n"
                      "preset = ultrafast\npanels = original pca:2\n"
                      "panels = amc:@D/10/10_04.amc@@D/08/08.asf\n");
    int code = run_in(dir, "config.ini", &out);
    if (code != 0)
        fail_msg("exit %d:\n%s", code, out);
    free(out);
    snprintf(path, sizeof path, "%s/out/comparison.mp4", dir);
    assert_true(file_exists(path));
    /* an ASF with one bone more */
    hat_asf(dir, "other.asf");
    write_config(dir, "[data]\nskeleton = auto\ntrain = @D/07/07_01.amc\n"
                      "test = @D/10/10_04.amc\nfps = 30\n[pca]\ndims = 2\n[video]\n"
                      "panels = original amc:@D/10/10_04.amc@other.asf\n");
    expect_refused(dir, "--dry-run config.ini", (const char *const[]){
        "config.ini:9: error: panel 2: skeleton 'other.asf' does not have the bones of the "
        "shown motion's skeleton '10'", NULL });
}

int main(void)
{
    data_cases_init();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_cross_subject),
        cmocka_unit_test(test_no_skeleton),
        cmocka_unit_test(test_auto_missing),
        cmocka_unit_test(test_other_layout),
        cmocka_unit_test(test_dryrun_video),
        cmocka_unit_test(test_amc_panel_asf),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
