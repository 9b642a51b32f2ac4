/* [data] bvh_units through the real binary. The test makes a centimetre
 * version of the real cgspeed file 131_01.bvh (every OFFSET and position
 * channel times 2.54/0.45, written with 17 digits and parsed back to check
 * that it is the same figure in centimetres), then runs one config on the
 * cgspeed file with `bvh_units = cgspeed` and on the centimetre file with
 * `bvh_units = cm`: errors.csv gives the same angle and position errors to
 * the printed digits. The centimetre file without the key is refused (exit
 * 2, by a dry run too) with the height under each unit and the key to set,
 * at the file and naming the config line of the motion; the cgspeed file
 * without it runs; a millimetre file is refused, and runs when declared.
 *
 * Both with angle-only features (`root_y = false`) and with the whole root
 * translation as features (`root_xz = true`): length features are in one
 * unit whatever the file's (model/mmat.h), so the fit does not depend on
 * the file's unit either.
 *
 * Scratch files: $MR_TEST_TMP/bvh_units/. Runs from the repository root;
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

#include "model/bvh.h"
#include "tests/common/testutil.h"

#define BVH131 "data/cmu/bvh/131_01.bvh"
#define K_CGSPEED (2.54 / 0.45)

static char tmp[600];
static char bin[1100];

/* Writes src scaled by k into dst: each OFFSET line's three numbers and
 * each frame's position channels (found by parsing src), 17 digits. */
static void scale_bvh(const char *src, const char *dst, double k)
{
    mr_skel *s = NULL;
    mr_motion m = {0};
    mr_err err = {0};
    assert_int_equal(bvh_load(src, &s, &m, &err), 0);
    char *text = slurp(src, NULL);
    assert_non_null(text);
    FILE *f = fopen(dst, "wb");
    assert_non_null(f);
    char *p = text, *ft = strstr(text, "Frame Time:");
    assert_non_null(ft);
    while (p < ft) { /* the hierarchy, line by line */
        char *e = strchr(p, '\n');
        assert_non_null(e);
        const char *w = p + strspn(p, " \t");
        double o[3];
        if (!strncmp(w, "OFFSET", 6) && sscanf(w + 6, "%lf %lf %lf", &o[0], &o[1], &o[2]) == 3)
            fprintf(f, "%.*sOFFSET %.17g %.17g %.17g\n", (int)(w - p), p, o[0] * k, o[1] * k,
                    o[2] * k);
        else
            fprintf(f, "%.*s\n", (int)(e - p), p);
        p = e + 1;
    }
    fprintf(f, "Frame Time: %.17g\n", 1.0 / m.fps);
    for (int fr = 0; fr < m.nframes; fr++) {
        const double *v = m.data + (size_t)fr * s->ndof;
        for (int b = 0; b < s->nbones; b++)
            for (int d = 0; d < s->bones[b].ndof; d++) {
                int i = s->bones[b].dof_offset + d;
                double x = skel_dof_is_rotation(s->bones[b].dof[d]) ? v[i] : v[i] * k;
                fprintf(f, "%s%.17g", i ? " " : "", x);
            }
        fprintf(f, "\n");
    }
    assert_int_equal(fclose(f), 0);
    free(text);
    motion_free(&m);
    skel_destroy(s);
}

/* The scaled file read in centimetres is the original read in cgspeed
 * units: the same joint positions (cm) in every frame, the same rate. */
static void check_same_figure(const char *orig, const char *cm)
{
    mr_skel *a = NULL, *b = NULL;
    mr_motion ma = {0}, mb = {0};
    mr_err err = {0};
    assert_int_equal(bvh_load_ex(orig, bvh_unit_cm(BVH_UNIT_CGSPEED), &a, &ma, &err), 0);
    assert_int_equal(bvh_load_ex(cm, bvh_unit_cm(BVH_UNIT_CM), &b, &mb, &err), 0);
    assert_int_equal(ma.nframes, mb.nframes);
    assert_int_equal(a->ndof, b->ndof);
    assert_true(ma.fps == mb.fps);
    double *pa = motion_fk(&ma, NULL), *pb = motion_fk(&mb, NULL);
    assert_non_null(pa);
    assert_non_null(pb);
    double worst = 0;
    for (size_t i = 0; i < (size_t)ma.nframes * a->nbones * 3; i++)
        worst = fmax(worst, fabs(pa[i] - pb[i]));
    assert_true(worst < 1e-9);
    double ha = 0, hb = 0;
    assert_int_equal(bvh_rest_height(a, &ha), 0);
    assert_int_equal(bvh_rest_height(b, &hb), 0);
    assert_true(fabs(hb / ha - K_CGSPEED) < 1e-12);
    free(pa);
    free(pb);
    motion_free(&ma);
    motion_free(&mb);
    skel_destroy(a);
    skel_destroy(b);
}

/* The [features] lines of run_config's configs. */
static const char *features = "root_y = false";

/* Runs the binary on dir/name.ini (train = bvh, bvh_units line `units`,
 * "" for none) into dir/out_<name>; the exit status, the log in *log. */
static int run_config(const char *dir, const char *name, const char *bvh, const char *units,
                      char **log)
{
    char ini[800], text[1024], logp[800];
    snprintf(ini, sizeof ini, "%s/%s.ini", dir, name);
    snprintf(text, sizeof text,
             "[data]\ntrain = %s\nfps = 30\n%s\n[features]\n%s\n"
             "[pca]\ndims = 2 5\n[kpca]\ndims = 5\n"
             "[output]\ndir = out_%s\namc = false\nplot = false\n[video]\nenabled = false\n",
             bvh, units, features, name);
    write_file(ini, text);
    snprintf(logp, sizeof logp, "%s/%s.log", dir, name);
    const char *args[] = {"-q", ini, NULL};
    int st = spawn_wait(&(spawn_desc){ .prog = bin, .args = args, .out = logp, .err = logp }, 0);
    *log = slurp(logp, NULL);
    assert_non_null(*log);
    return st;
}

/* errors.csv of run `name` without its fit_s column (a wall time). */
static char *errors_without_time(const char *dir, const char *name)
{
    char p[800];
    snprintf(p, sizeof p, "%s/out_%s/errors.csv", dir, name);
    char *t = slurp(p, NULL);
    assert_non_null(t);
    char *out = calloc(strlen(t) + 1, 1);
    assert_non_null(out);
    size_t n = 0;
    int col = 0;
    for (const char *c = t; *c; c++) {
        if (*c == ',' || *c == '\n') {
            if (col != 9 || *c == '\n')
                out[n++] = *c;
            col = *c == '\n' ? 0 : col + 1;
        } else if (col != 9) {
            out[n++] = *c;
        }
    }
    free(t);
    return out;
}

/* A fresh folder tmp/name in dir (700 bytes), with the centimetre
 * version of 131_01.bvh in it, its path in cm (800 bytes). */
static void case_dir(const char *name, char *dir, char *cm)
{
    snprintf(dir, 700, "%s/%s", tmp, name);
    assert_int_equal(remove_tree(dir), 0);
    assert_int_equal(make_dirs(dir), 0);
    snprintf(cm, 800, "%s/131_01cm.bvh", dir);
    scale_bvh(BVH131, cm, K_CGSPEED);
}

static void test_units_declared_same_errors(void **state)
{
    (void)state;
    char dir[700], src[800], cm[800];
    case_dir("declared", dir, cm);
    snprintf(src, sizeof src, "%s/131_01.bvh", dir);
    char *orig = slurp(BVH131, NULL);
    assert_non_null(orig);
    write_file(src, orig);
    free(orig);
    check_same_figure(BVH131, cm);

    char *log = NULL, *a, *b;
    static const char *const feats[] = { "root_y = false", "root_xz = true" };
    for (int k = 0; k < 2; k++) {
        features = feats[k];
        assert_int_equal(run_config(dir, "cgspeed", "131_01.bvh", "bvh_units = cgspeed", &log), 0);
        free(log);
        assert_int_equal(run_config(dir, "cm", "131_01cm.bvh", "bvh_units = cm", &log), 0);
        free(log);
        a = errors_without_time(dir, "cgspeed");
        b = errors_without_time(dir, "cm");
        /* the motion's name differs: compare the rows with it blanked */
        for (char *q; (q = strstr(b, "131_01cm"));)
            memmove(q + 6, q + 8, strlen(q + 8) + 1);
        assert_string_equal(a, b);
        assert_non_null(strstr(a, "\npca,pca,linear,2,0,131_01,"));
        assert_non_null(strstr(a, "\nkpca,kpca,kwok_tsang,5,0,131_01,"));
        free(a);
        free(b);
        /* the cgspeed file needs no key: it is 137.0 cm tall in cgspeed units */
        assert_int_equal(run_config(dir, "nokey", "131_01.bvh", "", &log), 0);
        free(log);
        a = errors_without_time(dir, "cgspeed");
        b = errors_without_time(dir, "nokey");
        assert_string_equal(a, b);
        free(a);
        free(b);
    }
    features = feats[0];
}

static void test_units_undeclared_refused(void **state)
{
    (void)state;
    char dir[700], cm[800], outd[800];
    case_dir("undeclared", dir, cm);
    char *log = NULL;
    assert_int_equal(run_config(dir, "cm", "131_01cm.bvh", "", &log), 2);
    char want[2600];
    snprintf(want, sizeof want,
             "%s: error: the skeleton is 773.1 cm tall if its units are cgspeed (137.0 cm if "
             "cm, 13.7 cm if mm, 13697.4 cm if m, 347.9 cm if inch), not the 100 to 230 cm of "
             "a person: set [data] bvh_units (%s/cm.ini:2 names the motion)\n",
             cm, dir);
    assert_string_equal(log, want);
    free(log);
    snprintf(outd, sizeof outd, "%s/out_cm", dir);
    assert_false(file_exists(outd));
    /* a dry run stops there too */
    char ini[800], logp[800];
    snprintf(ini, sizeof ini, "%s/cm.ini", dir);
    snprintf(logp, sizeof logp, "%s/dry.log", dir);
    const char *args[] = {"-n", ini, NULL};
    assert_int_equal(spawn_wait(&(spawn_desc){ .prog = bin, .args = args, .out = logp,
                                               .err = logp }, 0), 2);
    log = slurp(logp, NULL);
    assert_non_null(log);
    assert_string_equal(log, want);
    free(log);

    /* a millimetre file: 1370 mm, 7731.4 cm if cgspeed */
    char mm[800];
    snprintf(mm, sizeof mm, "%s/131_01mm.bvh", dir);
    scale_bvh(BVH131, mm, K_CGSPEED * 10);
    assert_int_equal(run_config(dir, "mm", "131_01mm.bvh", "", &log), 2);
    assert_non_null(strstr(log, "131_01mm.bvh: error: the skeleton is 7731.4 cm tall if its "
                                "units are cgspeed (1369.7 cm if cm, 137.0 cm if mm,"));
    free(log);
    assert_int_equal(run_config(dir, "mm_declared", "131_01mm.bvh", "bvh_units = mm", &log), 0);
    free(log);

    /* an unknown unit is a config error at its line */
    assert_int_equal(run_config(dir, "feet", "131_01cm.bvh", "bvh_units = feet", &log), 2);
    assert_non_null(strstr(log, "feet.ini:4: error: [data] bvh_units: "));
    free(log);
}

static int setup(void **state)
{
    (void)state;
    if (!scratch_dir("bvh_units", tmp, sizeof tmp) ||
        !env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin))
        return -1;
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_units_declared_same_errors),
        cmocka_unit_test(test_units_undeclared_refused),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
