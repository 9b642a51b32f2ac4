/* Tests for app/cfg: the example configs, defaults, every key type, path
 * resolution, and a table of bad configs asserting code, line and message. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <glob.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "app/cfg.h"
#include "app/cfg_table.h"
#include "tests/common/testutil.h"

#define MINIMAL \
    "[data]\n" \
    "skeleton = subjects/07/07.asf\n" \
    "train = subjects/07/07_02.amc\n" \
    "test = subjects/07/07_01.amc\n" \
    "[pca]\n" \
    "dims = 2\n"

static int parse(const char *text, cfg *c, mr_err *err)
{
    return cfg_parse(text, strlen(text), "t.ini", "cfgdir", c, err);
}

/* The video settings that are the defaults, and that walk_study.ini spells
 * out: 1280x720 at 30 fps, x264 superfast crf 23 on 2 threads, antialiased. */
static void check_default_video(const cfg *c)
{
    assert_int_equal(c->video.width, 1280);
    assert_int_equal(c->video.height, 720);
    assert_true(c->video.fps == 30);
    assert_int_equal(c->video.crf, 23);
    assert_string_equal(c->video.preset, "superfast");
    assert_int_equal(c->video.threads, 2);
    assert_int_equal(c->video.antialias, 1);
}

/* ---- the example configs ------------------------------------------------ */

static void test_walk_study(void **state)
{
    (void)state;
    cfg c;
    mr_err err = {0};
    int rc = cfg_load("configs/walk_study.ini", &c, &err);
    if (rc)
        fail_msg("%s", err.msg);
    assert_string_equal(c.path, "configs/walk_study.ini");
    assert_string_equal(c.base_dir, "configs");
    assert_string_equal(c.skeleton, "data/cmu/subjects/07/07.asf");
    assert_int_equal(c.skeleton_line, 7);
    assert_int_equal(c.ntrain, 10);
    for (int i = 0; i < 10; i++) {
        char want[64];
        snprintf(want, sizeof want, "data/cmu/subjects/07/07_%02d.amc", i + 2);
        assert_string_equal(c.train[i].path, want);
        snprintf(want, sizeof want, "07_%02d", i + 2);
        assert_string_equal(c.train[i].stem, want);
        assert_int_equal(c.train[i].is_bvh, 0);
        assert_int_equal(c.train[i].line, 8 + i / 2);
    }
    assert_int_equal(c.ntest, 1);
    assert_string_equal(c.test[0].path, "data/cmu/subjects/07/07_01.amc");
    assert_string_equal(c.test[0].stem, "07_01");
    assert_true(c.fps == 30);
    assert_int_equal(c.leave_one_out, 0);
    assert_int_equal(c.root_xz, 0);
    assert_int_equal(c.encoding, CFG_ENC_EULER);

    assert_int_equal(c.nmethods, 3);
    assert_string_equal(c.methods[0].id, "pca");
    assert_int_equal(c.methods[0].type, CFG_PCA);
    assert_int_equal(c.methods[0].ndims, 3);
    assert_int_equal(c.methods[0].dims[0], 2);
    assert_int_equal(c.methods[0].dims[1], 5);
    assert_int_equal(c.methods[0].dims[2], 10);
    assert_int_equal(c.methods[0].uncentered, 0);
    assert_string_equal(c.methods[1].id, "kpca");
    assert_int_equal(c.methods[1].type, CFG_KPCA);
    assert_int_equal(c.methods[1].ndims, 2);
    assert_int_equal(c.methods[1].dims[1], 20);
    assert_true(c.methods[1].sigma == 0 && c.methods[1].sigma_scale == 1);
    assert_int_equal(c.methods[1].preimage, CFG_PRE_KWOK_TSANG);
    assert_int_equal(c.methods[1].kernel_linear, 0);
    assert_string_equal(c.methods[2].id, "isomap");
    assert_int_equal(c.methods[2].neighbors, 10);
    assert_int_equal(c.methods[2].preimage, CFG_PRE_BARYCENTRIC);

    assert_string_equal(c.out_dir, "out/walk_study");
    assert_int_equal(c.write_amc + c.write_table + c.write_plot, 3);

    assert_int_equal(c.video.enabled, 1);
    assert_string_equal(c.video.file, "comparison.mp4");
    assert_string_equal(c.video.motion, "07_01");
    assert_int_equal(c.video.motion_test, 0);
    assert_int_equal(c.video.motion_train, -1);
    assert_int_equal(c.video.npanels, 6);
    const int pm[6] = { -1, 0, 0, 0, 1, 2 }, pd[6] = { 0, 2, 5, 10, 20, 10 };
    for (int i = 0; i < 6; i++) {
        assert_int_equal(c.video.panels[i].method, pm[i]);
        assert_int_equal(c.video.panels[i].dim, pd[i]);
    }
    check_default_video(&c);
    assert_int_equal(c.video.overlay, 0);
    assert_int_equal(c.video.camera_fixed, 0);
    assert_true(c.video.azimuth == 90 && c.video.elevation == 12);
    assert_true(c.video.distance == 0 && c.video.fov == 35);
    assert_int_equal(c.video.nstills, 2);
    assert_int_equal(c.video.stills[0], 1);
    assert_int_equal(c.video.stills[1], 40);
    cfg_free(&c);
    assert_null(c.path);
    cfg_free(&c); /* twice is harmless */
    cfg_free(NULL);
}

static void test_other_examples(void **state)
{
    (void)state;
    cfg c;
    mr_err err = {0};

    if (cfg_load("configs/sweep.ini", &c, &err))
        fail_msg("%s", err.msg);
    assert_int_equal(c.nmethods, 10);
    assert_string_equal(c.methods[1].id, "pca.var95");
    assert_int_equal(c.methods[1].ndims, 0);
    assert_true(c.methods[1].var_fraction == 0.95);
    assert_int_equal(c.methods[2].uncentered, 1);
    assert_true(c.methods[3].sigma == 0 && c.methods[3].sigma_scale == 1.5);
    assert_string_equal(c.methods[4].id, "kpca.fixed");
    assert_int_equal(c.methods[4].type, CFG_KPCA);
    assert_int_equal(c.methods[4].preimage, CFG_PRE_FIXED_POINT);
    assert_int_equal(c.methods[4].max_iter, 200);
    assert_true(c.methods[4].tol == 1e-7);
    assert_int_equal(c.methods[5].kernel_linear, 1);
    assert_int_equal(c.methods[5].preimage, CFG_PRE_LEARNED);
    assert_true(c.methods[5].ridge == 1e-4);
    assert_string_equal(c.methods[7].id, "isomap.learned");
    assert_int_equal(c.methods[7].type, CFG_ISOMAP);
    assert_int_equal(c.methods[7].preimage, CFG_PRE_LEARNED);
    assert_int_equal(c.methods[7].preimage_k, 8);
    assert_int_equal(c.methods[7].neighbors, 12);
    assert_string_equal(c.methods[8].id, "kpca.learned");
    assert_int_equal(c.methods[8].preimage, CFG_PRE_LEARNED);
    assert_true(c.methods[9].sigma == 10);
    assert_int_equal(c.methods[7].ndims, 8);
    assert_int_equal(c.methods[7].dims[7], 20);
    assert_int_equal(c.video.enabled, 0);
    assert_int_equal(c.write_amc, 0);
    assert_int_equal(c.ntest, 2);
    assert_string_equal(c.test[1].stem, "09_06");
    cfg_free(&c);

    if (cfg_load("configs/loo.ini", &c, &err))
        fail_msg("%s", err.msg);
    assert_int_equal(c.leave_one_out, 1);
    assert_int_equal(c.ntrain, 11);
    assert_int_equal(c.ntest, 0);
    assert_string_equal(c.video.motion, "07_05");
    assert_int_equal(c.video.motion_test, -1);
    assert_int_equal(c.video.motion_train, 4);
    assert_int_equal(c.video.rows, 1);
    assert_int_equal(c.video.cols, 4);
    assert_int_equal(c.video.camera_fixed, 1);
    assert_true(c.video.azimuth == 0);
    assert_int_equal(c.video.antialias, 0);
    assert_string_equal(c.video.preset, "ultrafast");
    cfg_free(&c);

    if (cfg_load("configs/hop_sincos.ini", &c, &err))
        fail_msg("%s", err.msg);
    assert_int_equal(c.encoding, CFG_ENC_SINCOS);
    assert_int_equal(c.video.npanels, 6); /* two `panels =` lines append */
    assert_int_equal(c.video.panels[4].method, 1);
    assert_int_equal(c.video.panels[4].dim, 15);
    assert_int_equal(c.video.overlay, 1);
    assert_int_equal(c.video.stills[1], 200);
    cfg_free(&c);

    if (cfg_load("configs/bvh.ini", &c, &err))
        fail_msg("%s", err.msg);
    assert_null(c.skeleton);
    assert_int_equal(c.train[0].is_bvh, 1);
    assert_string_equal(c.train[0].path, "data/cmu/bvh/131_01.bvh");
    assert_string_equal(c.test[0].stem, "131_03");
    assert_int_equal(c.root_xz, 1);
    assert_int_equal(c.allow_mixed_skeletons, 1);
    assert_int_equal(c.video.width, 960);
    cfg_free(&c);
}

/* Every example config in configs/ (whatever is there) loads. */
static void test_every_example_loads(void **state)
{
    (void)state;
    glob_t g;
    assert_int_equal(glob("configs/*.ini", 0, NULL, &g), 0);
    assert_true(g.gl_pathc >= 6);
    for (size_t i = 0; i < g.gl_pathc; i++) {
        cfg c;
        mr_err err = {0};
        if (strstr(g.gl_pathv[i], "cmu_large") && access("out/cmu-large", F_OK) != 0)
            continue; /* its motions are unpacked by make cmu-large */
        if (cfg_load(g.gl_pathv[i], &c, &err))
            fail_msg("%s", err.msg);
        assert_true(c.ntrain >= 1 && (c.nmethods >= 1 || c.render_only));
        cfg_free(&c);
    }
    globfree(&g);
}

/* Every key of the schema (the table, app/cfg_table.c) appears in at least
 * one example config and has a row in the reference, README.md. */
static void test_examples_cover_every_key(void **state)
{
    (void)state;
    static const char *const files[] = { "configs/walk_study.ini", "configs/sweep.ini",
                                         "configs/loo.ini", "configs/hop_sincos.ini",
                                         "configs/bvh.ini", "configs/study.ini",
                                         "configs/landmarks.ini", "configs/gplvm.ini",
                                         "configs/study_gplvm.ini" };
    char *all = calloc(1, 1);
    size_t n = 0;
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        FILE *f = fopen(files[i], "rb");
        assert_non_null(f);
        char buf[4096];
        size_t got;
        while ((got = fread(buf, 1, sizeof buf, f)) > 0) {
            all = realloc(all, n + got + 1);
            memcpy(all + n, buf, got);
            n += got;
            all[n] = 0;
        }
        fclose(f);
    }
    for (int k = 0; k < cfg_nkeys; k++) {
        char pat[64];
        snprintf(pat, sizeof pat, "\n%s ", cfg_keys[k].name);
        if (!strstr(all, pat))
            fail_msg("key '%s' appears in no example config", cfg_keys[k].name);
    }
    free(all);

    FILE *f = fopen("README.md", "rb");
    assert_non_null(f);
    static char doc[262144];
    size_t len = fread(doc, 1, sizeof doc - 1, f);
    fclose(f);
    doc[len] = 0;
    for (int k = 0; k < cfg_nkeys; k++) {
        char pat[64];
        snprintf(pat, sizeof pat, "\n| `%s` |", cfg_keys[k].name);
        if (!strstr(doc, pat))
            fail_msg("key '%s' has no row in README.md", cfg_keys[k].name);
    }
}

/* ---- defaults and value forms ------------------------------------------- */

static void test_defaults(void **state)
{
    (void)state;
    cfg c;
    mr_err err = {0};
    if (parse(MINIMAL, &c, &err))
        fail_msg("%s", err.msg);
    assert_string_equal(c.skeleton, "cfgdir/subjects/07/07.asf");
    assert_true(c.fps == 0);
    assert_int_equal(c.leave_one_out, 0);
    assert_int_equal(c.allow_mixed_skeletons, 0);
    assert_int_equal(c.root_xz, 0);
    assert_int_equal(c.encoding, CFG_ENC_EULER);
    assert_int_equal(c.methods[0].preimage, CFG_PRE_DEFAULT);
    assert_int_equal(c.methods[0].line, 5);
    assert_string_equal(c.out_dir, "out/t");
    assert_int_equal(c.write_amc, 1);
    assert_int_equal(c.video.enabled, 1);
    assert_string_equal(c.video.file, "comparison.mp4");
    assert_string_equal(c.video.motion, "07_01");
    /* default panels: the original, then each method at its largest dim */
    assert_int_equal(c.video.npanels, 2);
    assert_int_equal(c.video.panels[0].method, -1);
    assert_int_equal(c.video.panels[1].method, 0);
    assert_int_equal(c.video.panels[1].dim, 2);
    check_default_video(&c);
    assert_true(c.video.azimuth == 90 && c.video.elevation == 12 && c.video.fov == 35);
    assert_int_equal(c.video.nstills, 0);
    cfg_free(&c);

    /* kpca / isomap defaults */
    if (parse(MINIMAL "[kpca]\ndims = 3\n[isomap]\ndims = 4\n", &c, &err))
        fail_msg("%s", err.msg);
    assert_int_equal(c.methods[1].preimage, CFG_PRE_KWOK_TSANG);
    assert_int_equal(c.methods[1].preimage_k, 10);
    assert_int_equal(c.methods[1].max_iter, 100);
    assert_true(c.methods[1].tol == 1e-6 && c.methods[1].ridge == 0 && c.methods[2].ridge == 0);
    assert_true(c.methods[1].sigma == 0 && c.methods[1].sigma_scale == 1);
    assert_int_equal(c.methods[2].preimage, CFG_PRE_BARYCENTRIC);
    assert_int_equal(c.methods[2].neighbors, 10);
    assert_int_equal(c.video.npanels, 4);
    cfg_free(&c);
}

static void test_value_forms(void **state)
{
    (void)state;
    cfg c;
    mr_err err = {0};
    const char *text =
        "; leading comment\n"
        "# hash comment\n"
        "[data]\r\n"
        "skeleton = /abs/07.asf\r\n"
        "train = a/07_02.amc\tb/../b/07_03.AMC ; two files, tab-separated\n"
        "train = ./c//07_04.amc\n"
        "    d/07_05.amc\n" /* an indented continuation line appends too */
        "leave_one_out = YES\n"
        "allow_mixed_skeletons = off\n"
        "fps = 2.5e1\n"
        "[features]\n"
        "root_xz = 1\n"
        "encoding = sincos\n"
        "[pca]\n"
        "dims = 10 2 5\n" /* sorted */
        "center = no\n"
        "[kpca.a]\n"
        "dims = 7\n"
        "sigma = 12.5\n"
        "[kpca.b]\n"
        "dims = 8\n"
        "sigma = 0.5 median\n"
        "kernel = linear\n"
        "[video]\n"
        "motion = 07_03\n"
        "panels = original kpca.a:7 pca kpca.b\n"
        "stills = 40 1 7\n"
        "enabled = on\n"
        "camera = fixed\n"
        "[output]\n"
        "dir = results\n";
    if (cfg_parse(text, strlen(text), "t.ini", "configs", &c, &err))
        fail_msg("%s", err.msg);
    assert_string_equal(c.skeleton, "/abs/07.asf");
    assert_int_equal(c.ntrain, 4);
    assert_string_equal(c.train[0].path, "configs/a/07_02.amc");
    assert_string_equal(c.train[1].path, "configs/b/07_03.AMC");
    assert_string_equal(c.train[1].stem, "07_03");
    assert_string_equal(c.train[2].path, "configs/c/07_04.amc");
    assert_string_equal(c.train[3].path, "configs/d/07_05.amc");
    assert_int_equal(c.train[3].line, 7);
    assert_int_equal(c.leave_one_out, 1);
    assert_true(c.fps == 25);
    assert_int_equal(c.root_xz, 1);
    assert_int_equal(c.encoding, CFG_ENC_SINCOS);
    assert_int_equal(c.methods[0].dims[0], 2);
    assert_int_equal(c.methods[0].dims[2], 10);
    assert_int_equal(c.methods[0].uncentered, 1);
    assert_true(c.methods[1].sigma == 12.5);
    assert_true(c.methods[2].sigma == 0 && c.methods[2].sigma_scale == 0.5);
    assert_int_equal(c.methods[2].kernel_linear, 1);
    /* leave_one_out: video.motion may name a training motion */
    assert_int_equal(c.video.motion_train, 1);
    assert_int_equal(c.video.npanels, 4);
    assert_int_equal(c.video.panels[1].method, 1);
    assert_int_equal(c.video.panels[2].method, 0);
    assert_int_equal(c.video.panels[2].dim, 10); /* no dim: the largest */
    assert_int_equal(c.video.panels[3].dim, 8);
    assert_int_equal(c.video.stills[0], 1);
    assert_int_equal(c.video.stills[2], 40);
    assert_int_equal(c.video.camera_fixed, 1);
    assert_string_equal(c.out_dir, "configs/results");
    cfg_free(&c);

    /* no base dir: paths as given, normalised */
    if (cfg_parse(MINIMAL, strlen(MINIMAL), "x.ini", NULL, &c, &err))
        fail_msg("%s", err.msg);
    assert_string_equal(c.train[0].path, "subjects/07/07_02.amc");
    cfg_free(&c);

    /* no test motions: the video shows a training motion (in-sample) */
    const char *notest = "[data]\nskeleton = s.asf\ntrain = a/07_02.amc b/07_03.amc\n"
                         "[pca]\ndims = 2\n[video]\nmotion = 07_03\n";
    if (parse(notest, &c, &err))
        fail_msg("%s", err.msg);
    assert_int_equal(c.video.motion_train, 1);
    assert_int_equal(c.video.motion_test, -1);
    cfg_free(&c);
    const char *notest2 = "[data]\nskeleton = s.asf\ntrain = a/07_02.amc\n[pca]\ndims = 2\n";
    if (parse(notest2, &c, &err))
        fail_msg("%s", err.msg);
    assert_string_equal(c.video.motion, "07_02");
    assert_int_equal(c.video.motion_train, 0);
    cfg_free(&c);

    /* bvh only: no skeleton needed; a UTF-8 BOM is fine */
    const char *bvh = "\xEF\xBB\xBF[data]\ntrain = x.bvh\n[pca]\ndims = 1\n[video]\nenabled = false\n";
    if (cfg_parse(bvh, strlen(bvh), "b.ini", "", &c, &err))
        fail_msg("%s", err.msg);
    assert_int_equal(c.train[0].is_bvh, 1);
    assert_int_equal(c.video.enabled, 0);
    cfg_free(&c);
}

/* ---- bad configs -------------------------------------------------------- */

typedef struct bad_case {
    const char *what;
    const char *text;
    int code;
    int line;
    const char *msg; /* substring of err.msg */
} bad_case;

static void test_bad_configs(void **state)
{
    (void)state;
    static const bad_case cases[] = {
        { "unknown section", MINIMAL "[pcaa]\ndims = 2\n", MR_ECONFIG, 7,
          "t.ini:7: error: unknown section '[pcaa]' (expected [data], [features], [study], "
          "[output], [video] or a method: [pca], [kpca], [isomap], [gplvm], optionally with a "
          "'.name' suffix)" },
        { "method suffix missing", MINIMAL "[kpca.]\ndims = 2\n", MR_ECONFIG, 7,
          "unknown section '[kpca.]'" },
        { "unknown key", MINIMAL "[video]\nwidht = 640\n", MR_ECONFIG, 8,
          "t.ini:8: error: unknown key 'widht' in [video]" },
        { "key for another method type", MINIMAL "neighbors = 5\n", MR_ECONFIG, 7,
          "unknown key 'neighbors' in [pca]" },
        { "key before any section", "fps = 3\n" MINIMAL, MR_ECONFIG, 1,
          "key 'fps' comes before any [section]" },
        { "bad type: number", MINIMAL "[data]\nfps = fast\n", MR_ECONFIG, 8,
          "t.ini:8: error: [data] fps: 'fast' is not a number" },
        { "bad type: trailing junk", MINIMAL "[data]\nfps = 30fps\n", MR_ECONFIG, 8,
          "'30fps' is not a number" },
        { "bad type: nan", MINIMAL "[data]\nfps = nan\n", MR_ECONFIG, 8, "is not a number" },
        { "bad type: boolean", MINIMAL "[output]\namc = maybe\n", MR_ECONFIG, 8,
          "[output] amc: 'maybe' is not a boolean" },
        { "bad type: integer", MINIMAL "[video]\ncrf = 23.5\n", MR_ECONFIG, 8,
          "[video] crf: '23.5' is not a whole number" },
        { "bad choice", MINIMAL "[features]\nencoding = quaternion\n", MR_ECONFIG, 8,
          "[features] encoding: 'quaternion' is not one of euler, sincos" },
        { "bad preimage for isomap", MINIMAL "[isomap]\ndims = 2\npreimage = kwok_tsang\n",
          MR_ECONFIG, 9, "is not one of barycentric, learned" },
        { "bad sigma", MINIMAL "[kpca]\ndims = 2\nsigma = wide\n", MR_ECONFIG, 9,
          "[kpca] sigma: 'wide' is not a number, 'median' or '<number> median'" },
        { "negative sigma", MINIMAL "[kpca]\ndims = 2\nsigma = -1\n", MR_ERANGE, 9,
          "must be positive" },
        { "out of range: crf", MINIMAL "[video]\ncrf = 0\n", MR_ERANGE, 8,
          "t.ini:8: error: [video] crf = 0 is out of range (1 .. 51)" },
        { "out of range: fps", MINIMAL "[data]\nfps = -30\n", MR_ERANGE, 8,
          "[data] fps = -30 is out of range [0 .. 1000]" },
        { "out of range: threads", MINIMAL "[video]\nthreads = 17\n", MR_ERANGE, 8,
          "(1 .. 16)" },
        { "out of range: dims", "[pca]\ndims = 2 0\n" MINIMAL, MR_ERANGE, 2,
          "[pca] dims: 0 is out of range" },
        { "odd width", MINIMAL "[video]\nwidth = 641\n", MR_ERANGE, 8,
          "t.ini:8: error: [video] width = 641 must be even" },
        { "height too small", MINIMAL "[video]\nheight = 32\n", MR_ERANGE, 8,
          "[video] height = 32 is out of range (64 .. 4320)" },
        { "duplicate scalar key", MINIMAL "[data]\nfps = 30\n\nfps = 60\n", MR_ECONFIG, 10,
          "t.ini:10: error: [data] fps given twice (first on line 8); only list keys (train, "
          "test, panels) may repeat" },
        { "duplicate dims", MINIMAL "dims = 3\n", MR_ECONFIG, 7, "[pca] dims given twice" },
        { "indented line continues a scalar key", "[kpca]\ndims = 10 20\n  kernel = linear\n"
          MINIMAL, MR_ECONFIG, 3, "[kpca] dims given twice (first on line 2); an indented line "
          "continues the key above it: remove the indentation" },
        { "dims repeated value", "[pca]\ndims = 2 5 2\n" MINIMAL, MR_ECONFIG, 2,
          "[pca] dims: 2 is given twice" },
        { "duplicate method section", MINIMAL "[pca]\n", MR_ECONFIG, 7,
          "method section '[pca]' given twice (first on line 5)" },
        { "method without dims", MINIMAL "[isomap]\nneighbors = 4\n", MR_ECONFIG, 7,
          "[isomap] needs dims" },
        { "empty method section", MINIMAL "[kpca]\n; nothing\n", MR_ECONFIG, 7,
          "[kpca] needs dims" },
        { "dims and var_fraction", "[pca]\ndims = 2\nvar_fraction = 0.9\n[data]\n"
          "skeleton = s.asf\ntrain = a.amc\ntest = b.amc\n", MR_ECONFIG, 3,
          "give either dims (line 2) or var_fraction, not both" },
        { "panel: unknown method", MINIMAL "[video]\npanels = original pca:2\n"
          "panels = kpca:10\n", MR_ECONFIG, 9,
          "t.ini:9: error: [video] panels: 'kpca:10' names no configured method" },
        { "panel: dim not configured", MINIMAL "[video]\npanels = original pca:5\n",
          MR_ECONFIG, 8, "[video] panels: 'pca:5': 5 is not one of [pca] dims" },
        { "panel: bad dim", MINIMAL "[video]\npanels = pca:two\n", MR_ECONFIG, 8,
          "'two' is not a whole number" },
        { "too many panels", MINIMAL "[video]\npanels = original original original "
          "original original original\npanels = pca pca pca pca pca pca pca\n", MR_ERANGE, 9,
          "more than 12 panels" },
        { "grid too small", MINIMAL "[pca.b]\ndims = 3\n[video]\nrows = 1\ncols = 2\n",
          MR_ERANGE, 10, "rows x cols = 1 x 2 holds fewer than the 3 panels" },
        { "video motion unknown", MINIMAL "[video]\nmotion = 07_09\n", MR_ECONFIG, 8,
          "t.ini:8: error: [video] motion: '07_09' is not a test motion (give a file stem "
          "such as '07_01')" },
        { "video motion is a training motion", MINIMAL "[video]\nmotion = 07_02\n", MR_ECONFIG,
          8, "'07_02' is not a test motion" },
        { "leave_one_out: video motion is a test motion", MINIMAL "[data]\ntrain = x/07_03.amc\n"
          "leave_one_out = true\n[video]\nmotion = 07_01\n", MR_ECONFIG, 11,
          "[video] motion: '07_01' is not a training motion (with leave_one_out" },
        { "video file not mp4", MINIMAL "[video]\nfile = out.avi\n", MR_ECONFIG, 8,
          "must end in .mp4" },
        { "no training motions", "[pca]\ndims = 2\n", MR_ECONFIG, 0,
          "no training motions" },
        { "no methods", "[data]\nskeleton = s.asf\ntrain = a.amc\ntest = b.amc\n", MR_ECONFIG,
          0, "no method sections" },
        { "amc without skeleton", "[data]\ntrain = x.bvh\ntest = a/07_01.amc\n[pca]\ndims = 1\n",
          MR_ECONFIG, 3, "[data] test: 'cfgdir/a/07_01.amc' is an AMC motion; give [data] "
          "skeleton" },
        { "not a motion file", MINIMAL "[data]\ntrain = notes.txt\n", MR_ECONFIG, 8,
          "'notes.txt' is neither an .amc nor a .bvh file" },
        { "leave_one_out with one motion", MINIMAL "[data]\nleave_one_out = true\n",
          MR_ECONFIG, 3, "leave_one_out needs at least 2 training motions" },
        { "same stem twice", MINIMAL "[data]\ntrain = other/07_02.amc\n", MR_ECONFIG, 8,
          "have the same name '07_02'" },
        { "same file twice", MINIMAL "[data]\ntrain = subjects/07/07_02.amc\n", MR_ECONFIG, 8,
          "is listed twice (first on line 3)" },
        { "syntax: no '='", MINIMAL "[video]\nwidth 640\n", MR_ECONFIG, 8,
          "t.ini:8: error: syntax error" },
        { "syntax: unterminated section", MINIMAL "[video\n", MR_ECONFIG, 7, "syntax error" },
        { "syntax error before a key error", "[data]\nnonsense\nfps = fast\n" MINIMAL,
          MR_ECONFIG, 2, "syntax error" },
        { "first of two errors", MINIMAL "[video]\ncrf = 99\nwidth = 3\n", MR_ERANGE, 8,
          "crf = 99" },
        { "NUL byte", NULL, MR_ECONFIG, 2, "NUL byte" },
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const bad_case *b = &cases[i];
        cfg c;
        mr_err err = {0};
        int rc;
        if (b->text) {
            rc = parse(b->text, &c, &err);
        } else {
            static const char nul[] = "[data]\nfps = 3\0 0\n";
            rc = cfg_parse(nul, sizeof nul - 1, "t.ini", NULL, &c, &err);
        }
        if (rc != b->code || err.code != b->code || err.line != b->line ||
            !strstr(err.msg, b->msg))
            fail_msg("case '%s': want %s line %d '%s', got %s line %d '%s'", b->what,
                     mr_err_name(b->code), b->line, b->msg, mr_err_name(rc), err.line, err.msg);
        /* the cfg is zeroed on failure */
        assert_null(c.path);
        assert_null(c.train);
        assert_int_equal(c.nmethods, 0);
        assert_int_equal(mr_err_exit_status(rc), 2);
    }
}

static void test_line_too_long(void **state)
{
    (void)state;
    /* a train list longer than inih's 200-character line buffer */
    char text[2048];
    size_t o = (size_t)snprintf(text, sizeof text, "[data]\nskeleton = s.asf\ntrain =");
    for (int i = 2; i <= 11; i++)
        o += (size_t)snprintf(text + o, sizeof text - o,
                              " ../data/cmu/subjects/07/07_%02d.amc", i);
    snprintf(text + o, sizeof text - o, "\ntest = a.amc\n[pca]\ndims = 2\n");
    cfg c;
    mr_err err = {0};
    int rc = parse(text, &c, &err);
    assert_int_equal(rc, MR_ECONFIG);
    assert_int_equal(err.line, 3);
    assert_non_null(strstr(err.msg, "t.ini:3: error: line too long"));
    assert_non_null(strstr(err.msg, "inih's limit is 198 plus the line end"));
    assert_non_null(strstr(err.msg, "split the list over several 'train =' lines"));

    /* a 150-character value is fine */
    char ok[512];
    char pad[151];
    memset(pad, 'x', 150);
    pad[150] = 0;
    snprintf(ok, sizeof ok, MINIMAL "[output]\ndir = %s\n", pad);
    if (parse(ok, &c, &err))
        fail_msg("%s", err.msg);
    assert_int_equal((int)strlen(c.out_dir), (int)strlen("cfgdir/") + 150);
    cfg_free(&c);

    /* a long comment line is reported too (inih would cut it in two) */
    char cm[512];
    memset(pad, ';', 150);
    snprintf(cm, sizeof cm, MINIMAL "%s%s\n", pad, pad);
    rc = parse(cm, &c, &err);
    assert_int_equal(rc, MR_ECONFIG);
    assert_int_equal(err.line, 7);
    assert_non_null(strstr(err.msg, "line too long: 300 characters"));
}

static void test_load_files(void **state)
{
    (void)state;
    const char *t = tmpdir();
    char dir[512], path[600], amc[700], asf[700];
    snprintf(dir, sizeof dir, "%s/cfg", t);
    mkdir(dir, 0777);
    snprintf(asf, sizeof asf, "%s/s.asf", dir);
    snprintf(amc, sizeof amc, "%s/m1.amc", dir);
    write_file(asf, "x\n");
    write_file(amc, "x\n");
    snprintf(path, sizeof path, "%s/ok.ini", dir);
    write_file(path, "[data]\nskeleton = s.asf\ntrain = m1.amc\ntest = m1.amc\n[pca]\ndims = 1\n");
    cfg c;
    mr_err err = {0};
    if (cfg_load(path, &c, &err))
        fail_msg("%s", err.msg);
    assert_string_equal(c.skeleton, asf);
    assert_string_equal(c.train[0].path, amc);
    cfg_free(&c);

    /* a missing training file: MR_ENOENT at its key's line, config path as given */
    snprintf(path, sizeof path, "%s/missing.ini", dir);
    write_file(path, "[data]\nskeleton = s.asf\ntrain = m1.amc\n"
                     "train = m2.amc\ntest = m1.amc\n[pca]\ndims = 1\n");
    int rc = cfg_load(path, &c, &err);
    assert_int_equal(rc, MR_ENOENT);
    assert_int_equal(err.line, 4);
    char want[2048];
    snprintf(want, sizeof want, "%s:4: error: [data] train: cannot read '%s/m2.amc'", path, dir);
    if (!strstr(err.msg, want))
        fail_msg("got '%s', want '%s'", err.msg, want);
    assert_null(c.path);

    /* a missing skeleton */
    snprintf(path, sizeof path, "%s/noskel.ini", dir);
    write_file(path, "[data]\nskeleton = nope.asf\ntrain = m1.amc\ntest = m1.amc\n"
                     "[pca]\ndims = 1\n");
    rc = cfg_load(path, &c, &err);
    assert_int_equal(rc, MR_ENOENT);
    assert_int_equal(err.line, 2);
    assert_non_null(strstr(err.msg, "[data] skeleton: cannot read"));

    /* a directory is not a motion file */
    snprintf(path, sizeof path, "%s/dir.ini", dir);
    write_file(path, "[data]\nskeleton = s.asf\ntrain = m1.amc\ntest = ../cfg.amc\n"
                     "[pca]\ndims = 1\n");
    char d2[700];
    snprintf(d2, sizeof d2, "%s/cfg.amc", t);
    mkdir(d2, 0777);
    rc = cfg_load(path, &c, &err);
    assert_int_equal(rc, MR_ENOENT);
    assert_int_equal(err.line, 4);
    assert_non_null(strstr(err.msg, "is not a file"));

    /* the config itself missing */
    rc = cfg_load("configs/no_such.ini", &c, &err);
    assert_int_equal(rc, MR_ENOENT);
    assert_string_equal(err.msg, "configs/no_such.ini: error: cannot open the configuration: "
                                 "No such file or directory");
}

static void test_names(void **state)
{
    (void)state;
    assert_string_equal(cfg_method_type_name(CFG_KPCA), "kpca");
    assert_string_equal(cfg_preimage_name(CFG_PRE_FIXED_POINT), "fixed_point");
    assert_string_equal(cfg_preimage_name(CFG_PRE_BARYCENTRIC), "barycentric");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_walk_study),
        cmocka_unit_test(test_other_examples),
        cmocka_unit_test(test_every_example_loads),
        cmocka_unit_test(test_examples_cover_every_key),
        cmocka_unit_test(test_defaults),
        cmocka_unit_test(test_value_forms),
        cmocka_unit_test(test_bad_configs),
        cmocka_unit_test(test_line_too_long),
        cmocka_unit_test(test_load_files),
        cmocka_unit_test(test_names),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
