/* The [study] mode on a small subset (four subject-07 walks at 30 fps, two
 * dims), through the library (cfg_parse + pipeline_run): the tables'
 * structure, mean and standard deviation against the per-fold rows, the
 * baselines against a direct computation, and that a fold's inner
 * cross-validation never sees its held-out motion (perturbing that motion
 * leaves the fold's chosen parameters unchanged).
 *
 * Runs from the repository root; scratch files under $MR_TEST_TMP/study. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <cjson/cJSON.h>

#include "analysis/metrics.h"
#include "model/amc.h"
#include "model/asf.h"
#include "app/cfg.h"
#include "model/mmat.h"
#include "model/motion.h"
#include "core/fileio.h"
#include "app/pipeline.h"
#include "model/skel.h"
#include "core/angle.h"
#include "tests/common/testutil.h"

static char tmp[400];

/* The study config over walks 07_01..07_04; `first` replaces 07_01's path. */
static void make_config(char *buf, size_t cap, const char *first, const char *out)
{
    snprintf(buf, cap,
             "[data]\n"
             "skeleton = data/cmu/subjects/07/07.asf\n"
             "train = %s\n"
             "train = data/cmu/subjects/07/07_02.amc data/cmu/subjects/07/07_03.amc\n"
             "train = data/cmu/subjects/07/07_04.amc\n"
             "fps = 30\n"
             "leave_one_out = true\n"
             "[features]\nroot_y = false\n"
             "[study]\n"
             "inner_folds = 3\n"
             "sigma_grid = 1 2\n"
             "neighbors_grid = 8 12\n"
             "preimage_k_grid = 5 10\n"
             "ridge_grid = 1e-3 1e-2\n"
             "root_joint = false\n"
             "[pca]\ndims = 2 5\n"
             "[kpca]\ndims = 2 5\nsigma = auto\npreimage_k = auto\n"
             "[isomap]\ndims = 2 5\nneighbors = auto\npreimage_k = auto\nridge = auto\n"
             "[output]\ndir = %s\namc = false\n"
             "[video]\nenabled = false\n",
             first, out);
}

static cJSON *run_study(const char *first, const char *out)
{
    char text[4096];
    make_config(text, sizeof text, first, out);
    cfg c;
    mr_err err = {0};
    if (cfg_parse(text, strlen(text), "study_test.ini", ".", &c, &err) < 0)
        fail_msg("%s", err.msg);
    pipeline_opts o = { .verbosity = -1 };
    if (pipeline_run(&c, &o, &err) < 0)
        fail_msg("%s", err.msg);
    cfg_free(&c);
    char path[600];
    snprintf(path, sizeof path, "%s/study.json", out);
    char *js = NULL;
    size_t len = 0;
    assert_int_equal(fio_read_file(path, &js, &len, NULL), 0);
    cJSON *root = cJSON_Parse(js);
    free(js);
    assert_non_null(root);
    return root;
}

static double num(const cJSON *o, const char *k)
{
    const cJSON *v = cJSON_GetObjectItem(o, k);
    if (!cJSON_IsNumber(v))
        fail_msg("no number '%s'", k);
    return v->valuedouble;
}

static const char *str(const cJSON *o, const char *k)
{
    const cJSON *v = cJSON_GetObjectItem(o, k);
    if (!cJSON_IsString(v))
        fail_msg("no string '%s'", k);
    return v->valuestring;
}

static const cJSON *fold_row(const cJSON *root, const char *method, int dim, int fold)
{
    const cJSON *r;
    cJSON_ArrayForEach(r, cJSON_GetObjectItem(root, "folds_rows"))
        if (!strcmp(str(r, "method"), method) && num(r, "dim") == dim && num(r, "fold") == fold)
            return r;
    fail_msg("no fold row %s r=%d fold %d", method, dim, fold);
    return NULL;
}

static cJSON *g_first; /* the unperturbed run, shared by the tests */

static int setup(void **state)
{
    (void)state;
    if (!scratch_dir("study", tmp, sizeof tmp))
        return -1;
    char out[500];
    snprintf(out, sizeof out, "%s/a", tmp);
    g_first = run_study("data/cmu/subjects/07/07_01.amc", out);
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    cJSON_Delete(g_first);
    return 0;
}

/* 3 baselines + 3 methods x 2 dims, each over 4 folds; every file written. */
static void test_structure(void **state)
{
    (void)state;
    const cJSON *sum = cJSON_GetObjectItem(g_first, "summary");
    const cJSON *rows = cJSON_GetObjectItem(g_first, "folds_rows");
    assert_int_equal(cJSON_GetArraySize(sum), 3 + 3 * 2);
    assert_int_equal(cJSON_GetArraySize(rows), (3 + 3 * 2) * 4);
    assert_int_equal((int)num(g_first, "folds"), 4);
    static const char *const ids[] = { "mean_pose", "nn_feature", "nn_position", "pca", "kpca",
                                       "isomap" };
    const cJSON *s;
    int i = 0;
    cJSON_ArrayForEach(s, sum) {
        int want = i < 3 ? i : 3 + (i - 3) / 2;
        assert_string_equal(str(s, "method"), ids[want]);
        assert_string_equal(str(s, "encoding"), "euler");
        assert_int_equal((int)num(s, "dim"), i < 3 ? 0 : (i - 3) % 2 ? 5 : 2);
        assert_int_equal((int)num(s, "folds"), 4);
        assert_non_null(strstr(str(s, "label"), i < 3 ? "pose" : ""));
        i++;
    }
    /* chosen values are reported for every auto parameter */
    const cJSON *r = fold_row(g_first, "kpca", 2, 1);
    assert_true(num(r, "sigma_scale") == 1 || num(r, "sigma_scale") == 2);
    assert_true(num(r, "sigma") > 0);
    assert_true(num(r, "preimage_k") == 5 || num(r, "preimage_k") == 10);
    r = fold_row(g_first, "isomap", 5, 3);
    assert_true(num(r, "neighbors") == 8 || num(r, "neighbors") == 12);
    assert_true(num(r, "ridge") == 1e-3 || num(r, "ridge") == 1e-2);
    const char *files[] = { "study.csv", "study_folds.csv", "study_euler.png" };
    for (int f = 0; f < 3; f++) {
        char p[600];
        struct stat st;
        snprintf(p, sizeof p, "%s/a/%s", tmp, files[f]);
        assert_int_equal(stat(p, &st), 0);
        assert_true(st.st_size > 100);
    }
}

/* Summary mean and sample standard deviation equal those of the fold rows. */
static void test_mean_std(void **state)
{
    (void)state;
    const cJSON *s;
    cJSON_ArrayForEach(s, cJSON_GetObjectItem(g_first, "summary")) {
        double v[4], a[4];
        for (int f = 1; f <= 4; f++) {
            const cJSON *r = fold_row(g_first, str(s, "method"), (int)num(s, "dim"), f);
            v[f - 1] = num(r, "pos_rms_cm");
            a[f - 1] = num(r, "angle_rms_deg");
        }
        double m = (v[0] + v[1] + v[2] + v[3]) / 4, ma = (a[0] + a[1] + a[2] + a[3]) / 4;
        double sv = 0, sa = 0;
        for (int f = 0; f < 4; f++) {
            sv += (v[f] - m) * (v[f] - m);
            sa += (a[f] - ma) * (a[f] - ma);
        }
        assert_float_equal(num(s, "pos_rms_mean_cm"), m, 1e-9);
        assert_float_equal(num(s, "pos_rms_std_cm"), sqrt(sv / 3), 1e-9);
        assert_float_equal(num(s, "angle_rms_mean_deg"), ma, 1e-9);
        assert_float_equal(num(s, "angle_rms_std_deg"), sqrt(sa / 3), 1e-9);
    }
}

static void load30(const mr_skel *sk, const char *path, mr_motion *out)
{
    mr_motion raw = {0};
    mr_err err = {0};
    if (amc_load(path, sk, 120, &raw, &err) < 0 || motion_resample(&raw, 30, out, &err) < 0)
        fail_msg("%s", err.msg);
    motion_free(&raw);
}

/* The feature-space nearest training pose, computed here by brute force for
 * fold 1 (07_01 held out): every reconstructed frame is exactly a training
 * frame (its angles equal, modulo 360), and its error is the study's. The
 * joint-position nearest pose is never worse, fold by fold. */
static void test_baselines(void **state)
{
    (void)state;
    mr_skel *sk = NULL;
    mr_err err = {0};
    assert_int_equal(asf_load("data/cmu/subjects/07/07.asf", &sk, &err), 0);
    mr_motion m[4] = {{0}};
    for (int i = 0; i < 4; i++) {
        char p[64];
        snprintf(p, sizeof p, "data/cmu/subjects/07/07_%02d.amc", i + 1);
        load30(sk, p, &m[i]);
    }
    const mr_motion *tr[3] = { &m[1], &m[2], &m[3] };
    const mr_motion *te[1] = { &m[0] };
    mmat A = {0}, B = {0};
    mmat_desc md = { .carry_ty = 1 };
    assert_int_equal(mmat_build(tr, 3, &md, NULL, &A, &err), 0);
    assert_int_equal(mmat_build(te, 1, &md, &A, &B, &err), 0);
    int nd = sk->ndof, nj = sk->nbones;
    int tx = skel_dof_index(sk, 0, MR_TX), ty = skel_dof_index(sk, 0, MR_TY),
        tz = skel_dof_index(sk, 0, MR_TZ);
    double *frame = malloc(sizeof *frame * nd), *p = malloc(sizeof *p * 3 * nj),
           *q = malloc(sizeof *q * 3 * nj);
    /* each held-out frame's nearest training frame in feature space */
    int *nearest = malloc(sizeof *nearest * (size_t)B.n);
    for (int f = 0; f < B.n; f++) {
        int best = -1;
        double bd = INFINITY;
        for (int i = 0; i < A.n; i++) {
            double d = 0;
            for (int j = 0; j < A.d; j++) {
                double e = A.X[i + (size_t)j * A.n] - B.X[f + (size_t)j * B.n];
                d += e * e;
            }
            if (d < bd) {
                bd = d;
                best = i;
            }
        }
        nearest[f] = best;
    }
    double s2 = 0;
    long cnt = 0;
    for (int f = 0; f < B.n; f++) {
        int best = nearest[f];
        /* the training frame `best`, as loaded, with the held-out root path */
        int k = 0, row = best;
        while (row >= tr[k]->nframes)
            row -= tr[k++]->nframes;
        memcpy(frame, tr[k]->data + (size_t)row * nd, sizeof *frame * nd);
        const double *orig = m[0].data + (size_t)f * nd;
        frame[tx] = orig[tx];
        frame[ty] = orig[ty];
        frame[tz] = orig[tz];
        skel_fk(sk, orig, p);
        skel_fk(sk, frame, q);
        for (int j = 1; j < nj; j++) { /* root_joint = false */
            double e = 0;
            for (int c = 0; c < 3; c++)
                e += (p[3 * j + c] - q[3 * j + c]) * (p[3 * j + c] - q[3 * j + c]);
            s2 += e;
            cnt++;
        }
    }
    double direct = sqrt(s2 / cnt);
    const cJSON *r = fold_row(g_first, "nn_feature", 0, 1);
    assert_float_equal(num(r, "pos_rms_cm"), direct, 1e-9 * direct);
    /* and through the decoder: a training frame exactly (angles modulo 360) */
    mr_motion rec = {0};
    double *Xh = malloc(sizeof *Xh * (size_t)B.n * A.d);
    for (int f = 0; f < B.n; f++)
        for (int j = 0; j < A.d; j++)
            Xh[f + (size_t)j * B.n] = A.X[nearest[f] + (size_t)j * A.n];
    assert_int_equal(mmat_decode(&B, 0, Xh, B.n, NULL, &rec, &err), 0);
    for (int f = 0; f < B.n; f++) {
        /* find which training frame row f reproduces, by its features */
        const double *dec = rec.data + (size_t)f * nd;
        int found = 0;
        for (int k = 0; k < 3 && !found; k++)
            for (int g = 0; g < tr[k]->nframes && !found; g++) {
                const double *src = tr[k]->data + (size_t)g * nd;
                int same = 1;
                for (int j = 0; j < nd && same; j++) {
                    if (j == tx || j == ty || j == tz)
                        continue;
                    same = fabs(angle_wrap_deg(dec[j] - src[j])) < 1e-9;
                }
                found = same;
            }
        assert_true(found);
    }
    for (int f = 1; f <= 4; f++)
        assert_true(num(fold_row(g_first, "nn_position", 0, f), "pos_rms_cm") <=
                    num(fold_row(g_first, "nn_feature", 0, f), "pos_rms_cm") + 1e-12);
    motion_free(&rec);
    free(Xh);
    free(nearest);
    free(frame);
    free(p);
    free(q);
    mmat_free(&A);
    mmat_free(&B);
    for (int i = 0; i < 4; i++)
        motion_free(&m[i]);
    skel_destroy(sk);
}

/* Writes a copy of 07_01.amc with 25 degrees added to every rtibia value. */
static void write_perturbed(const char *path)
{
    char *text = NULL;
    size_t len = 0;
    assert_int_equal(fio_read_file("data/cmu/subjects/07/07_01.amc", &text, &len, NULL), 0);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    char *line = text, *end = text + len;
    int changed = 0;
    while (line < end) {
        char *nl = memchr(line, '\n', (size_t)(end - line));
        size_t n = nl ? (size_t)(nl - line) + 1 : (size_t)(end - line);
        if (n > 7 && !strncmp(line, "rtibia ", 7)) {
            fprintf(f, "rtibia %.6f\n", strtod(line + 7, NULL) + 25.0);
            changed++;
        } else {
            fwrite(line, 1, n, f);
        }
        line += n;
    }
    fclose(f);
    free(text);
    assert_true(changed > 100);
}

/* Fold 1 holds out 07_01: with 07_01 perturbed, its chosen parameters stay
 * the same (the inner CV saw only 07_02..07_04) while its errors change;
 * the other folds, which train on 07_01, see the change. */
static void test_inner_cv_blind_to_held_out(void **state)
{
    (void)state;
    char dir[500], amc[600], out[500];
    snprintf(dir, sizeof dir, "%s/perturbed", tmp);
    assert_int_equal(make_dirs(dir), 0);
    snprintf(amc, sizeof amc, "%s/07_01.amc", dir);
    write_perturbed(amc);
    snprintf(out, sizeof out, "%s/b", tmp);
    cJSON *second = run_study(amc, out);
    static const char *const keys[] = { "sigma_scale", "preimage_k", "neighbors", "ridge" };
    static const char *const methods[] = { "kpca", "isomap" };
    int other_changed = 0;
    for (int mi = 0; mi < 2; mi++)
        for (int di = 0; di < 2; di++) {
            int dim = di ? 5 : 2;
            const cJSON *a = fold_row(g_first, methods[mi], dim, 1);
            const cJSON *b = fold_row(second, methods[mi], dim, 1);
            for (int k = 0; k < 4; k++) {
                const cJSON *va = cJSON_GetObjectItem(a, keys[k]);
                const cJSON *vb = cJSON_GetObjectItem(b, keys[k]);
                assert_true((va == NULL) == (vb == NULL));
                if (va)
                    assert_true(va->valuedouble == vb->valuedouble);
            }
            /* the held-out motion did change */
            assert_true(fabs(num(a, "pos_rms_cm") - num(b, "pos_rms_cm")) > 1e-6);
            for (int f = 2; f <= 4; f++)
                other_changed += fabs(num(fold_row(g_first, methods[mi], dim, f), "pos_rms_cm") -
                                      num(fold_row(second, methods[mi], dim, f), "pos_rms_cm")) >
                                 1e-9;
        }
    assert_true(other_changed > 0);
    cJSON_Delete(second);
}

/* `auto` needs [study]; [study] needs leave_one_out, no video, no AMC. */
static void test_config_rules(void **state)
{
    (void)state;
    static const struct { const char *text, *msg; } cases[] = {
        { "[data]\nskeleton = a.asf\ntrain = a/07_01.amc a/07_02.amc a/07_03.amc\n"
          "[kpca]\ndims = 2\nsigma = auto\n", "add a [study] section" },
        { "[data]\nskeleton = a.asf\ntrain = a/07_01.amc a/07_02.amc a/07_03.amc\n"
          "[study]\n[pca]\ndims = 2\n[output]\namc = false\n[video]\nenabled = false\n",
          "set [data] leave_one_out = true" },
        { "[data]\nskeleton = a.asf\ntrain = a/07_01.amc a/07_02.amc a/07_03.amc\n"
          "leave_one_out = true\n[study]\n[pca]\ndims = 2\n[output]\namc = false\n",
          "set [video] enabled = false" },
        { "[data]\nskeleton = a.asf\ntrain = a/07_01.amc a/07_02.amc a/07_03.amc\n"
          "leave_one_out = true\n[study]\nencodings = euler quaternion\n[pca]\ndims = 2\n",
          "'quaternion' is not one of euler, sincos" },
        { "[data]\nskeleton = a.asf\ntrain = a/07_01.amc a/07_02.amc a/07_03.amc\n"
          "leave_one_out = true\n[study]\nsigma_grid = 1 -2\n[pca]\ndims = 2\n",
          "sigma_grid: -2 is out of range" },
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        cfg c;
        mr_err err = {0};
        int rc = cfg_parse(cases[i].text, strlen(cases[i].text), "x.ini", NULL, &c, &err);
        assert_true(rc == MR_ECONFIG || rc == MR_ERANGE);
        if (!strstr(err.msg, cases[i].msg))
            fail_msg("case %zu: '%s' does not say '%s'", i, err.msg, cases[i].msg);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_structure),
        cmocka_unit_test(test_mean_std),
        cmocka_unit_test(test_baselines),
        cmocka_unit_test(test_inner_cv_blind_to_held_out),
        cmocka_unit_test(test_config_rules),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
