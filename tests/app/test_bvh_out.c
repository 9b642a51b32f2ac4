/* Reconstructions of BVH input written as BVH, through the real binary: a
 * configs/bvh.ini-like run (train 131_01, test 131_03, 30 fps, root_xz)
 * writes bvh/131_03_<method>_r<dim>.bvh for each method and dim and no
 * amc/ folder; the plan names them. Each file parses back with 131_03.bvh's
 * hierarchy and channel order, 276 frames at 30 fps, and measured here
 * (angle RMS, and the position RMS by FK with the original's root path
 * against the original resampled to 30 fps) it gives errors.csv's numbers.
 * `[output] amc = false` (the older name of `motions`) writes none.
 *
 * Scratch files: $MR_TEST_TMP/bvh_out/. Runs from the repository root; the
 * binary is $MR_TEST_BIN. */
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

#include "model/bvh.h"
#include "tests/common/testutil.h"

static char root[512];
static char tmp[600];
static char bin[1100];

/* Writes dir/c.ini (output keys `output`) and runs the binary with the
 * extra option opt ("-n" or "-q"); the exit status, the log in *log. */
static int run_config(const char *dir, const char *output, const char *opt, char **log)
{
    char ini[800], text[2048], logp[800];
    snprintf(ini, sizeof ini, "%s/c.ini", dir);
    snprintf(text, sizeof text,
             "[data]\ntrain = %s/data/cmu/bvh/131_01.bvh\ntest = %s/data/cmu/bvh/131_03.bvh\n"
             "fps = 30\nallow_mixed_skeletons = true\nbvh_units = cgspeed\n"
             "[features]\nroot_xz = true\n[pca]\ndims = 2 5\n[isomap]\ndims = 4\n"
             "[output]\ndir = out\nplot = false\n%s\n[video]\nenabled = false\n",
             root, root, output);
    write_file(ini, text);
    snprintf(logp, sizeof logp, "%s/c.log", dir);
    const char *args[] = {opt, ini, NULL};
    int st = spawn_wait(&(spawn_desc){ .prog = bin, .args = args, .out = logp, .err = logp }, 0);
    *log = slurp(logp, NULL);
    assert_non_null(*log);
    return st;
}

/* The angle and position RMS of errors.csv's row for method/dim. */
static void csv_row(const char *csv, const char *method, int dim, double *ang, double *pos)
{
    char key[64];
    snprintf(key, sizeof key, "\n%s,%s,", method, method);
    const char *p = strstr(csv, key);
    assert_non_null(p);
    char pre[32];
    int d = 0, fold = 0;
    assert_int_equal(sscanf(p + strlen(key), "%31[^,],%d,%d,131_03,%lf,%lf", pre, &d, &fold,
                            ang, pos), 5);
    if (d != dim)
        csv_row(p + 1, method, dim, ang, pos);
}

static void check_file(const char *dir, const char *csv, const char *method, int dim,
                       const mr_motion *orig)
{
    char path[900];
    snprintf(path, sizeof path, "%s/out/bvh/131_03_%s_r%d.bvh", dir, method, dim);
    mr_skel *s = NULL;
    mr_motion m = {0};
    mr_err err = {0};
    if (bvh_load(path, &s, &m, &err) != 0)
        fail_msg("%s", err.msg);
    const mr_skel *o = orig->skel;
    assert_int_equal(s->nbones, o->nbones);
    for (int i = 0; i < s->nbones; i++) {
        assert_string_equal(s->bones[i].name, o->bones[i].name);
        assert_int_equal(s->bones[i].parent, o->bones[i].parent);
        assert_int_equal(s->bones[i].ndof, o->bones[i].ndof);
        assert_memory_equal(s->bones[i].dof, o->bones[i].dof, sizeof s->bones[i].dof);
        assert_true(fabs(s->bones[i].length - o->bones[i].length) <= 1e-7 * o->bones[i].length);
    }
    assert_int_equal(m.nframes, 276);
    assert_int_equal(m.nframes, orig->nframes);
    assert_true(m.fps == 30);

    double ang = 0, pos = 0;
    csv_row(csv, method, dim, &ang, &pos);
    m.skel = o; /* the same layout: measure on the original's skeleton */
    double a = motion_angle_rms(orig, &m);
    double *po = motion_fk(orig, NULL), *pr = motion_fk(&m, orig);
    assert_non_null(po);
    assert_non_null(pr);
    double sum = 0;
    size_t nj = (size_t)m.nframes * o->nbones;
    for (size_t j = 0; j < nj; j++) {
        double d2 = 0;
        for (int k = 0; k < 3; k++)
            d2 += (po[3 * j + k] - pr[3 * j + k]) * (po[3 * j + k] - pr[3 * j + k]);
        sum += d2;
    }
    double p = sqrt(sum / (double)nj);
    /* errors.csv prints 6 decimals; the file holds 8 significant digits */
    if (fabs(a - ang) > 2e-6 || fabs(p - pos) > 2e-5)
        fail_msg("%s r%d: file gives %.6f deg %.6f cm, errors.csv %.6f %.6f", method, dim, a, p,
                 ang, pos);
    free(po);
    free(pr);
    motion_free(&m);
    skel_destroy(s);
}

/* A fresh folder tmp/name in dir (700 bytes). */
static void case_dir(const char *name, char *dir)
{
    snprintf(dir, 700, "%s/%s", tmp, name);
    assert_int_equal(remove_tree(dir), 0);
    assert_int_equal(make_dirs(dir), 0);
}

/* The names in dir/sub are want (list_dir's form). */
static void listing(const char *dir, const char *sub, const char *want)
{
    char p[900];
    snprintf(p, sizeof p, "%s/%s", dir, sub);
    char *l = list_dir(p);
    assert_string_equal(l, want);
    free(l);
}

static void test_bvh_written(void **state)
{
    (void)state;
    char dir[700], p[900];
    case_dir("written", dir);
    char *log = NULL;
    assert_int_equal(run_config(dir, "", "-n", &log), 0);
    assert_non_null(strstr(log, "\n  bvh/<motion>_<method>_r<dim>.bvh (reconstructed motions)\n"));
    assert_null(strstr(log, "  amc/<motion>"));
    free(log);
    assert_int_equal(run_config(dir, "", "-q", &log), 0);
    free(log);
    listing(dir, "out", "./../bvh/errors.csv/errors.json/manifest.json/report.html/results.xml/");
    listing(dir, "out/bvh", "./../131_03_isomap_r4.bvh/131_03_pca_r2.bvh/131_03_pca_r5.bvh/");

    snprintf(p, sizeof p, "%s/out/errors.csv", dir);
    char *csv = slurp(p, NULL);
    assert_non_null(csv);
    mr_skel *s = NULL;
    mr_motion raw = {0}, orig = {0};
    mr_err err = {0};
    assert_int_equal(bvh_load("data/cmu/bvh/131_03.bvh", &s, &raw, &err), 0);
    assert_int_equal(motion_resample(&raw, 30, &orig, &err), 0);
    check_file(dir, csv, "pca", 2, &orig);
    check_file(dir, csv, "pca", 5, &orig);
    check_file(dir, csv, "isomap", 4, &orig);
    free(csv);
    motion_free(&orig);
    motion_free(&raw);
    skel_destroy(s);
}

static void test_bvh_off(void **state)
{
    (void)state;
    char dir[700];
    case_dir("off", dir);
    char *log = NULL;
    assert_int_equal(run_config(dir, "amc = false", "-n", &log), 0);
    assert_null(strstr(log, "  bvh/<motion>"));
    free(log);
    assert_int_equal(run_config(dir, "motions = false", "-q", &log), 0);
    free(log);
    listing(dir, "out", "./../errors.csv/errors.json/manifest.json/report.html/results.xml/");
}

static int setup(void **state)
{
    (void)state;
    if (!getcwd(root, sizeof root) || !scratch_dir("bvh_out", tmp, sizeof tmp) ||
        !env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin))
        return -1;
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bvh_written),
        cmocka_unit_test(test_bvh_off),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
