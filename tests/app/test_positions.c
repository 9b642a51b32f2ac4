/* [output] positions through the real binary: a small AMC run (07_02
 * trains, 07_01 is reconstructed by PCA at r = 2 and 5, 30 fps) and a BVH
 * run (131_01 -> 131_03) with positions on. positions/ holds exactly the
 * original's <motion>.npy, one <motion>_<method>_r<dim>.npy per
 * reconstruction and joints.json. Each .npy is parsed here: the 1.0 header
 * (magic, version, length making a multiple of 64, the dict with '<f8', C
 * order and shape (frames, joints, 3)) and the data: the original's equal
 * the model's motion_fk of the original at the analysis rate, and a
 * reconstruction's equal motion_fk of the reconstruction as written
 * (amc/ or bvh/, read back on the skeleton) with the original's root path,
 * within what the written file's digits allow (AMC: 6 significant digits
 * per angle, 3e-4 cm at most here; BVH: 8, 1e-5 cm). joints.json
 * names every file with its motion, method, dim, fps and frames, and the
 * skeleton's joint names and parent indices.
 *
 * Scratch files: $MR_TEST_TMP/positions/. Runs from the repository root;
 * the binary is $MR_TEST_BIN. */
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

#include "model/amc.h"
#include "model/asf.h"
#include "model/bvh.h"
#include "tests/common/testutil.h"

static char root[512];
static char tmp[600];
static char bin[1100];

/* Runs the binary -q on dir/c.ini with data section `data`, the methods,
 * [output] positions = true into dir/out; checks exit 0. */
static void run_config(const char *dir, const char *data, const char *methods)
{
    char ini[800], text[3200], logp[800];
    snprintf(ini, sizeof ini, "%s/c.ini", dir);
    snprintf(text, sizeof text,
             "[data]\n%sfps = 30\n%s\n[output]\ndir = out\nplot = false\npositions = true\n"
             "[video]\nenabled = false\n", data, methods);
    write_file(ini, text);
    snprintf(logp, sizeof logp, "%s/c.log", dir);
    const char *args[] = {"-q", ini, NULL};
    int st = spawn_wait(&(spawn_desc){ .prog = bin, .args = args, .out = logp, .err = logp }, 0);
    if (st != 0) {
        char *log = slurp(logp, NULL);
        fail_msg("exit %d: %s", st, log ? log : "");
    }
}

/* dir/out/positions/name parsed: checks the header; the data (frames x
 * joints x 3 doubles) in a new array. */
static double *read_npy(const char *dir, const char *name, int frames, int joints)
{
    char p[900];
    snprintf(p, sizeof p, "%s/out/positions/%s", dir, name);
    size_t n = 0;
    unsigned char *b = slurp(p, &n);
    assert_non_null(b);
    assert_memory_equal(b, "\x93NUMPY\x01\x00", 8);
    size_t hlen = (size_t)b[8] | (size_t)b[9] << 8;
    assert_int_equal((10 + hlen) % 64, 0);
    char want[200];
    snprintf(want, sizeof want, "{'descr': '<f8', 'fortran_order': False, 'shape': (%d, %d, 3), }",
             frames, joints);
    assert_memory_equal(b + 10, want, strlen(want));
    assert_int_equal(b[10 + hlen - 1], '\n');
    size_t count = (size_t)frames * joints * 3;
    assert_int_equal(n, 10 + hlen + 8 * count);
    double *v = malloc(8 * count);
    assert_non_null(v);
    for (size_t i = 0; i < count; i++) {
        uint64_t u = 0;
        for (int k = 7; k >= 0; k--)
            u = u << 8 | b[10 + hlen + 8 * i + (size_t)k];
        memcpy(&v[i], &u, 8);
    }
    free(b);
    return v;
}

/* The largest |a - b| over n values. */
static double max_diff(const double *a, const double *b, size_t n)
{
    double w = 0;
    for (size_t i = 0; i < n; i++)
        w = fmax(w, fabs(a[i] - b[i]));
    return w;
}

/* joints.json's entry for file name: motion, method (NULL: null), dim,
 * frames, 30 fps, and the joints and parents of s. */
static void check_entry(const cJSON *files, const char *name, const char *motion,
                        const char *method, int dim, int frames, const mr_skel *s)
{
    const cJSON *e = NULL, *it;
    cJSON_ArrayForEach(it, files)
        if (!strcmp(cJSON_GetObjectItem(it, "file")->valuestring, name))
            e = it;
    assert_non_null(e);
    assert_string_equal(cJSON_GetObjectItem(e, "motion")->valuestring, motion);
    const cJSON *m = cJSON_GetObjectItem(e, "method"), *d = cJSON_GetObjectItem(e, "dim");
    if (method) {
        assert_string_equal(m->valuestring, method);
        assert_int_equal(d->valueint, dim);
    } else {
        assert_true(cJSON_IsNull(m) && cJSON_IsNull(d));
    }
    assert_true(cJSON_GetObjectItem(e, "fps")->valuedouble == 30);
    assert_int_equal(cJSON_GetObjectItem(e, "frames")->valueint, frames);
    const cJSON *j = cJSON_GetObjectItem(e, "joints"), *p = cJSON_GetObjectItem(e, "parents");
    assert_int_equal(cJSON_GetArraySize(j), s->nbones);
    assert_int_equal(cJSON_GetArraySize(p), s->nbones);
    for (int i = 0; i < s->nbones; i++) {
        assert_string_equal(cJSON_GetArrayItem(j, i)->valuestring, s->bones[i].name);
        assert_int_equal(cJSON_GetArrayItem(p, i)->valueint, s->bones[i].parent);
    }
}

static cJSON *read_index(const char *dir)
{
    char p[900];
    snprintf(p, sizeof p, "%s/out/positions/joints.json", dir);
    char *t = slurp(p, NULL);
    assert_non_null(t);
    cJSON *doc = cJSON_Parse(t);
    free(t);
    assert_non_null(doc);
    assert_string_equal(cJSON_GetObjectItem(doc, "units")->valuestring, "cm");
    return doc;
}

/* A fresh folder tmp/name in dir (700 bytes). */
static void case_dir(const char *name, char *dir)
{
    snprintf(dir, 700, "%s/%s", tmp, name);
    assert_int_equal(remove_tree(dir), 0);
    assert_int_equal(make_dirs(dir), 0);
}

/* The reconstruction's .npy against motion_fk of the file written beside
 * it, read back on s (orig: the original at 30 fps, its path). */
static void check_recon(const char *dir, const char *file, const mr_skel *s,
                        const mr_motion *orig, double tol)
{
    char p[900];
    snprintf(p, sizeof p, "%s/out/%s", dir, file);
    mr_motion m = {0};
    mr_skel *own = NULL;
    mr_err err = {0};
    if (s->bvh) {
        assert_int_equal(bvh_load(p, &own, &m, &err), 0);
        m.skel = s; /* the same layout, measured on the original's skeleton */
    } else {
        assert_int_equal(amc_load(p, s, 30, &m, &err), 0);
    }
    assert_int_equal(m.nframes, orig->nframes);
    const char *base = strrchr(file, '/') + 1;
    char npy[300];
    snprintf(npy, sizeof npy, "%.*s.npy", (int)(strrchr(base, '.') - base), base);
    double *v = read_npy(dir, npy, m.nframes, s->nbones), *fk = motion_fk(&m, orig);
    assert_non_null(fk);
    double d = max_diff(v, fk, (size_t)m.nframes * s->nbones * 3);
    if (!(d <= tol))
        fail_msg("%s: %.3g cm from FK of %s", npy, d, file);
    free(v);
    free(fk);
    motion_free(&m);
    skel_destroy(own);
}

static void test_positions_amc(void **state)
{
    (void)state;
    char dir[700], data[2400], p[900];
    case_dir("amc", dir);
    snprintf(data, sizeof data,
             "skeleton = %s/data/cmu/subjects/07/07.asf\n"
             "train = %s/data/cmu/subjects/07/07_02.amc\n"
             "test = %s/data/cmu/subjects/07/07_01.amc\n", root, root, root);
    run_config(dir, data, "[pca]\ndims = 2 5\n");
    snprintf(p, sizeof p, "%s/out/positions", dir);
    char *l = list_dir(p);
    assert_string_equal(l, "./../07_01.npy/07_01_pca_r2.npy/07_01_pca_r5.npy/joints.json/");
    free(l);

    mr_skel *s = NULL;
    mr_motion orig = {0};
    mr_err err = {0};
    assert_int_equal(asf_load("data/cmu/subjects/07/07.asf", &s, &err), 0);
    assert_int_equal(amc_load("data/cmu/subjects/07/07_01.amc", s, 120, &orig, &err), 0);
    mr_motion o30 = {0};
    assert_int_equal(motion_resample(&orig, 30, &o30, &err), 0);
    assert_int_equal(o30.nframes, 79);
    double *v = read_npy(dir, "07_01.npy", 79, s->nbones), *fk = motion_fk(&o30, NULL);
    assert_non_null(fk);
    assert_true(max_diff(v, fk, (size_t)79 * s->nbones * 3) < 1e-9);
    free(v);
    free(fk);
    check_recon(dir, "amc/07_01_pca_r2.amc", s, &o30, 2e-3);
    check_recon(dir, "amc/07_01_pca_r5.amc", s, &o30, 2e-3);

    cJSON *idx = read_index(dir);
    const cJSON *files = cJSON_GetObjectItem(idx, "files");
    assert_int_equal(cJSON_GetArraySize(files), 3);
    check_entry(files, "07_01.npy", "07_01", NULL, 0, 79, s);
    check_entry(files, "07_01_pca_r2.npy", "07_01", "pca", 2, 79, s);
    check_entry(files, "07_01_pca_r5.npy", "07_01", "pca", 5, 79, s);
    cJSON_Delete(idx);
    motion_free(&o30);
    motion_free(&orig);
    skel_destroy(s);
}

static void test_positions_bvh(void **state)
{
    (void)state;
    char dir[700], data[2400];
    case_dir("bvh", dir);
    snprintf(data, sizeof data,
             "train = %s/data/cmu/bvh/131_01.bvh\ntest = %s/data/cmu/bvh/131_03.bvh\n"
             "allow_mixed_skeletons = true\nbvh_units = cgspeed\n", root, root);
    run_config(dir, data, "[features]\nroot_xz = true\n[pca]\ndims = 5\n");
    mr_skel *s = NULL;
    mr_motion orig = {0}, o30 = {0};
    mr_err err = {0};
    assert_int_equal(bvh_load("data/cmu/bvh/131_03.bvh", &s, &orig, &err), 0);
    assert_int_equal(motion_resample(&orig, 30, &o30, &err), 0);
    double *v = read_npy(dir, "131_03.npy", o30.nframes, s->nbones), *fk = motion_fk(&o30, NULL);
    assert_non_null(fk);
    assert_true(max_diff(v, fk, (size_t)o30.nframes * s->nbones * 3) < 1e-9);
    free(v);
    free(fk);
    check_recon(dir, "bvh/131_03_pca_r5.bvh", s, &o30, 1e-4);
    cJSON *idx = read_index(dir);
    const cJSON *files = cJSON_GetObjectItem(idx, "files");
    assert_int_equal(cJSON_GetArraySize(files), 2);
    check_entry(files, "131_03.npy", "131_03", NULL, 0, o30.nframes, s);
    check_entry(files, "131_03_pca_r5.npy", "131_03", "pca", 5, o30.nframes, s);
    cJSON_Delete(idx);
    motion_free(&o30);
    motion_free(&orig);
    skel_destroy(s);
}

static int setup(void **state)
{
    (void)state;
    if (!getcwd(root, sizeof root) || !scratch_dir("positions", tmp, sizeof tmp) ||
        !env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin))
        return -1;
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_positions_amc),
        cmocka_unit_test(test_positions_bvh),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
