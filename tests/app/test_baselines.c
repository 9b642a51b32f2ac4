/* The baselines of the single run: every held-out run (test motions, or
 * leave_one_out) has a mean_pose, an nn_feature and an nn_position row per
 * held-out motion in errors.csv, errors.json and the table on stdout, and
 * the mean pose's errors equal a direct computation: FK of a motion whose
 * every frame is the mean training frame vector (Euler features, the root's
 * TX and TZ the held-out motion's own, as the encoding carries them),
 * against FK of the held-out motion. An in-sample run (no held-out motion)
 * has none.
 *
 * The binary is $MR_TEST_BIN (the Makefile sets it); scratch files go under
 * $MR_TEST_TMP/baselines. Runs from the repository root. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "analysis/metrics.h"
#include "model/amc.h"
#include "model/asf.h"
#include "model/motion.h"
#include "model/skel.h"
#include "tests/common/testutil.h"

static char tmp[400];
static char bin[512];
static char root[512];

#define SUBJ "data/cmu/subjects/07/"

/* <tmp>/name.ini training on 07_02 and 07_03 with `data` added to [data]
 * (test motions, leave_one_out), PCA at 2, no video; output <tmp>/name_out
 * (its path into outd). Runs it with -q; stdout into *table. Returns the
 * exit status. */
static int run_cfg(const char *name, const char *data, char *outd, char **table)
{
    char cfgp[700], text[4096], outp[700];
    snprintf(cfgp, sizeof cfgp, "%s/%s.ini", tmp, name);
    snprintf(outd, 700, "%s/%s_out", tmp, name);
    snprintf(outp, sizeof outp, "%s/%s.stdout", tmp, name);
    snprintf(text, sizeof text,
             "[data]\nskeleton = %s/" SUBJ "07.asf\n"
             "train = %s/" SUBJ "07_02.amc %s/" SUBJ "07_03.amc\n%sfps = 30\n"
             "[pca]\ndims = 2\n[output]\ndir = %s\namc = false\n[video]\nenabled = false\n",
             root, root, root, data, outd);
    write_file(cfgp, text);
    const char *args[] = { "-q", cfgp, NULL };
    int st = spawn_wait(&(spawn_desc){ .prog = bin, .args = args, .out = outp }, 300);
    *table = slurp(outp, NULL);
    assert_non_null(*table);
    return st;
}

/* The CSV row of (method, motion): its fields split at commas into f
 * (nf of them, pointing into a copy in *buf, caller frees); 0 when there is
 * none. */
static int csv_row(const char *csv, const char *method, const char *motion, char **f, int nf,
                   char **buf)
{
    char key[64];
    snprintf(key, sizeof key, "\n%s,", method);
    for (const char *p = strstr(csv, key); p; p = strstr(p + 1, key)) {
        const char *e = strchr(p + 1, '\n');
        *buf = strndup(p + 1, e ? (size_t)(e - p - 1) : strlen(p + 1));
        int n = 0;
        for (char *s = *buf; n < nf; n++) {
            f[n] = s;
            char *c = strchr(s, ',');
            if (!c) {
                n++;
                break;
            }
            *c = 0;
            s = c + 1;
        }
        if (n == nf && !strcmp(f[5], motion))
            return 1;
        free(*buf);
        *buf = NULL;
    }
    return 0;
}

/* The motion at 30 fps. */
static void load30(mr_skel *s, const char *file, mr_motion *m)
{
    char path[700];
    mr_motion raw = {0};
    mr_err err = {0};
    snprintf(path, sizeof path, "%s/" SUBJ "%s", root, file);
    if (amc_load(path, s, 120, &raw, &err) < 0 || motion_resample(&raw, 30, m, &err) < 0)
        fail_msg("%s", err.msg);
    motion_free(&raw);
}

/* The mean pose's position RMS and angle RMS for held-out `test`, trained
 * on 07_02 and 07_03, computed here: the mean frame vector over every
 * training frame, TX and TZ from the held-out motion (motion_fk's path). The
 * Euler encoding unwraps angles; the walks need none of it (checked). */
static void direct_mean_pose(const char *test, double *pos_rms, double *ang_rms)
{
    mr_skel *s = NULL;
    mr_err err = {0};
    char path[700];
    snprintf(path, sizeof path, "%s/" SUBJ "07.asf", root);
    assert_int_equal(asf_load(path, &s, &err), 0);
    mr_motion tr[2] = {{0}}, held = {0}, mean = {0};
    load30(s, "07_02.amc", &tr[0]);
    load30(s, "07_03.amc", &tr[1]);
    load30(s, test, &held);
    int nv = s->ndof;
    double *mv = calloc((size_t)nv, sizeof *mv), *m0 = calloc((size_t)nv, sizeof *m0);
    assert_non_null(mv);
    assert_non_null(m0);
    int nf = 0;
    for (int k = 0; k < 2; k++) {
        for (int f = 0; f < tr[k].nframes; f++)
            for (int j = 0; j < nv; j++) {
                double v = tr[k].data[(size_t)f * nv + j];
                mv[j] += v;
                if (k == 0)
                    m0[j] += v / tr[0].nframes;
                if (f > 0)
                    assert_true(fabs(v - tr[k].data[(size_t)(f - 1) * nv + j]) < 180);
            }
        nf += tr[k].nframes;
    }
    for (int j = 0; j < nv; j++) { /* no motion's mean a turn away from the first's */
        double mk = (mv[j] - m0[j] * tr[0].nframes) / tr[1].nframes;
        assert_true(fabs(mk - m0[j]) < 180);
        mv[j] /= nf;
    }
    assert_int_equal(motion_alloc(&mean, s, "mean", held.nframes, held.fps, &err), 0);
    for (int f = 0; f < held.nframes; f++)
        memcpy(mean.data + (size_t)f * nv, mv, sizeof(double) * (size_t)nv);
    double *po = motion_fk(&held, NULL), *pm = motion_fk(&mean, &held), mpjpe;
    assert_non_null(po);
    assert_non_null(pm);
    metrics_positions(po, pm, held.nframes, s->nbones, pos_rms, &mpjpe);
    *ang_rms = motion_angle_rms(&held, &mean);
    free(po);
    free(pm);
    free(mv);
    free(m0);
    motion_free(&mean);
    motion_free(&held);
    motion_free(&tr[0]);
    motion_free(&tr[1]);
    skel_destroy(s);
}

static const char *const base[] = { "mean_pose", "nn_feature", "nn_position" };

/* The baseline rows of the run in outd and its stdout table for each
 * held-out motion of held (n of them): in errors.csv (type baseline, no
 * dim, pre-image or fit time), errors.json (no dim key) and the table; the
 * mean pose's errors as direct_mean_pose computes them (only_first: for
 * held[0] only, its training set being 07_02 and 07_03). */
static void expect_baselines(const char *outd, const char *table, const char *const *held, int n,
                             int only_first)
{
    char path[800], *buf = NULL, *f[11];
    snprintf(path, sizeof path, "%s/errors.csv", outd);
    char *csv = slurp(path, NULL);
    assert_non_null(csv);
    snprintf(path, sizeof path, "%s/errors.json", outd);
    char *js = slurp(path, NULL);
    assert_non_null(js);
    cJSON *root_js = cJSON_Parse(js);
    assert_non_null(root_js);
    int njs = 0;
    const cJSON *row;
    cJSON_ArrayForEach(row, cJSON_GetObjectItem(root_js, "results")) {
        const cJSON *ty = cJSON_GetObjectItem(row, "type");
        if (cJSON_IsString(ty) && !strcmp(ty->valuestring, "baseline")) {
            njs++;
            assert_null(cJSON_GetObjectItem(row, "dim"));
            assert_non_null(cJSON_GetObjectItem(row, "pos_rms_cm"));
        }
    }
    assert_int_equal(njs, 3 * n);
    for (int t = 0; t < n; t++)
        for (int b = 0; b < 3; b++) {
            if (!csv_row(csv, base[b], held[t], f, 11, &buf))
                fail_msg("errors.csv has no %s row for %s:\n%s", base[b], held[t], csv);
            assert_string_equal(f[1], "baseline");
            assert_string_equal(f[2], "");
            assert_string_equal(f[3], "");
            assert_string_equal(f[9], "");
            double pos = strtod(f[7], NULL), ang = strtod(f[6], NULL);
            assert_true(pos > 0 && isfinite(pos));
            if (b == 0 && t == 0 && only_first) {
                double want_pos, want_ang;
                char file[64];
                snprintf(file, sizeof file, "%s.amc", held[t]);
                direct_mean_pose(file, &want_pos, &want_ang);
                if (fabs(pos - want_pos) > 2e-6 || fabs(ang - want_ang) > 2e-6)
                    fail_msg("mean pose of %s: %s gives %.6f cm, %.6f deg; computed %.6f cm, "
                             "%.6f deg", held[t], outd, pos, ang, want_pos, want_ang);
            }
            free(buf);
            buf = NULL;
            char line[128];
            snprintf(line, sizeof line, "\n%-14s %4s  %-8s ", base[b], "-", held[t]);
            if (!strstr(table, line))
                fail_msg("the table has no %s row for %s:\n%s", base[b], held[t], table);
        }
    cJSON_Delete(root_js);
    free(js);
    free(csv);
}

/* A test motion: three baseline rows for it, the mean pose's errors as
 * computed here; the plot still has the one PCA line (not checked here:
 * the baselines have no dim). */
static void test_held_out_baselines(void **state)
{
    (void)state;
    char outd[700], data[1600], *table;
    snprintf(data, sizeof data, "test = %s/" SUBJ "07_01.amc\n", root);
    assert_int_equal(run_cfg("held", data, outd, &table), 0);
    const char *held[] = { "07_01" };
    expect_baselines(outd, table, held, 1, 1);
    free(table);
}

/* Two test motions: rows for each. */
static void test_two_test_motions(void **state)
{
    (void)state;
    char outd[700], data[1600], *table;
    snprintf(data, sizeof data, "test = %s/" SUBJ "07_01.amc %s/" SUBJ "07_06.amc\n", root,
             root);
    assert_int_equal(run_cfg("two", data, outd, &table), 0);
    const char *held[] = { "07_01", "07_06" };
    expect_baselines(outd, table, held, 2, 1);
    free(table);
}

/* leave_one_out: rows for every held-out training motion. */
static void test_leave_one_out(void **state)
{
    (void)state;
    char outd[700], data[1600], *table;
    snprintf(data, sizeof data, "train = %s/" SUBJ "07_06.amc\nleave_one_out = true\n", root);
    assert_int_equal(run_cfg("loo", data, outd, &table), 0);
    const char *held[] = { "07_02", "07_03", "07_06" };
    expect_baselines(outd, table, held, 3, 0);
    free(table);
}

/* In-sample (no test motions, no leave_one_out): no baseline rows. */
static void test_in_sample_none(void **state)
{
    (void)state;
    char outd[700], path[800], *table;
    assert_int_equal(run_cfg("insample", "", outd, &table), 0);
    snprintf(path, sizeof path, "%s/errors.csv", outd);
    char *csv = slurp(path, NULL);
    assert_non_null(csv);
    assert_null(strstr(csv, "baseline"));
    assert_non_null(strstr(csv, "\npca,"));
    for (int b = 0; b < 3; b++)
        assert_null(strstr(table, base[b]));
    free(csv);
    free(table);
}

int main(void)
{
    if (!getcwd(root, sizeof root) || !scratch_dir("baselines", tmp, sizeof tmp) ||
        !env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin))
        return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_held_out_baselines),
        cmocka_unit_test(test_two_test_motions),
        cmocka_unit_test(test_leave_one_out),
        cmocka_unit_test(test_in_sample_none),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
