/* A config with motions and a [video] section but no method section renders
 * the motions as they are, through the real binary: one panel per motion,
 * each on its own skeleton, the video as long as the longest motion, and
 * nothing but the video (and stills) written. The MP4 is decoded back: its
 * frame count and size, and the figures' heights in pixels: the same AMC
 * angles (10_04) on subject 10's ASF and on subject 08's (a copy of the
 * file named with '@08.asf') stand as tall as those bodies are, so the
 * figures' proportions visibly differ by subject. Also the panel forms
 * without a method and the rules (leave_one_out, [study], no [video]).
 *
 * Scratch files: $MR_TEST_TMP/render_only/<case>/. Runs from the repository
 * root; the binary is $MR_TEST_BIN. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/cfg.h"
#include "tests/app/data_cases.h"
#include "tests/common/testutil.h"
#include "tests/render/helpers.h"

static void case_dir(const char *name, char *dir)
{
    case_dir_in("render_only", name, dir);
}

/* The original's slate blue (tests/render/test_video.c's test). */
static int is_figure(const uint8_t *p)
{
    return p[2] > p[0] + 40 && p[2] > p[1] + 15;
}

/* The figure's height in pixels in columns [x0, x1) of frame rgb (w wide,
 * h high): the rows from its topmost to its lowest figure pixel. */
static int figure_height(const uint8_t *rgb, int w, int h, int x0, int x1)
{
    int top = -1, bottom = -1;
    for (int y = 0; y < h; y++)
        for (int x = x0; x < x1; x++)
            if (is_figure(rgb + ((size_t)y * w + x) * 3)) {
                if (top < 0)
                    top = y;
                bottom = y;
                break;
            }
    return top < 0 ? 0 : bottom - top + 1;
}

static const char *twins_cfg =
    "; the same angles on two bodies, and a shorter motion\n"
    "[data]\n"
    "skeleton = auto\n"
    "train = @D/10/10_04.amc twin_01.amc@@D/08/08.asf\n"
    "test = @D/08/08_01.amc\n"
    "fps = 30\n"
    "[output]\n"
    "dir = out\n"
    "[video]\n"
    "width = 720\n"
    "height = 240\n"
    "fps = 30\n"
    "rows = 1\n"
    "cols = 3\n"
    "preset = ultrafast\n"
    "crf = 8\n"
    "camera = follow\n"
    "azimuth = 90\n"
    "elevation = 0\n"
    "distance = 450\n"
    "stills = 113\n";

static void test_twins(void **state)
{
    (void)state;
    char dir[700], path[800], *out;
    case_dir("twins", dir);
    char *amc = read_data("10/10_04.amc");
    snprintf(path, sizeof path, "%s/twin_01.amc", dir);
    write_file(path, amc);
    free(amc);
    write_config(dir, twins_cfg);
    int code = run_in(dir, "config.ini", &out);
    if (code != 0)
        fail_msg("exit %d:\n%s", code, out);
    free(out);
    /* nothing but the video and its still */
    snprintf(path, sizeof path, "%s/out", dir);
    char *names = list_dir(path);
    assert_string_equal(names, "./../comparison.mp4/manifest.json/stills/");
    free(names);
    /* 10_04: 452 frames at 120 fps, 113 at 30; 08_01 (70 at 30) holds its last frame */
    dec_info info;
    uint8_t *rgb = NULL;
    snprintf(path, sizeof path, "%s/out/comparison.mp4", dir);
    int W = 720, H = 240, pw = W / 3;
    for (int k = 0; k < 113; k += 37) {
        assert_int_equal(dec_video(path, &info, k, &rgb), 0);
        assert_int_equal(info.nframes, 113);
        assert_int_equal(info.width, W);
        assert_int_equal(info.height, H);
        int h10 = figure_height(rgb, W, H, 2, pw - 2);
        int h08 = figure_height(rgb, W, H, pw + 2, 2 * pw - 2);
        int hshort = figure_height(rgb, W, H, 2 * pw + 2, W - 2);
        free(rgb);
        rgb = NULL;
        /* the bodies: 145.6 cm and 135.8 cm from foot to head top in the ASFs */
        double ratio = (double)h10 / h08;
        if (h08 < 40 || hshort < 40 || ratio < 1.03 || ratio > 1.12)
            fail_msg("frame %d: figure heights %d (10.asf), %d (08.asf), %d (08_01) px, "
                     "ratio %.3f", k, h10, h08, hshort, ratio);
    }
}

/* The panels given: a motion's name or `original` (the [video] motion). */
static void test_given_panels(void **state)
{
    (void)state;
    char dir[700], *out;
    case_dir("given", dir);
    write_config(dir, "[data]\nskeleton = auto\ntrain = @D/08/08_01.amc @D/08/08_08.amc\n"
                      "fps = 30\n[video]\nmotion = 08_08\npanels = original 08_01\nwidth = 320\n"
                      "height = 180\npreset = ultrafast\n");
    int code = run_in(dir, "config.ini", &out);
    if (code != 0)
        fail_msg("exit %d:\n%s", code, out);
    free(out);
    char path[800];
    dec_info info;
    snprintf(path, sizeof path, "%s/out/config/comparison.mp4", dir);
    assert_int_equal(dec_video(path, &info, -1, NULL), 0);
    /* 08_08: 273 frames at 120 fps -> 69 at 30, 08_01: 277 -> 70; the longest */
    assert_int_equal(info.nframes, 70);
    write_config(dir, "[data]\nskeleton = auto\ntrain = @D/08/08_01.amc\n[video]\n"
                      "panels = 07_01\n");
    code = run_in(dir, "--dry-run config.ini", &out);
    assert_int_equal(code, 2);
    assert_non_null(strstr(out, "config.ini:5: error: [video] panels: '07_01' names no motion"));
    free(out);
}

/* Without a method: no holding out, no study; without a [video] section it
 * is the old error. */
static void test_rules(void **state)
{
    (void)state;
    static const struct { const char *text, *want; } cases[] = {
        { "[data]\nskeleton = auto\ntrain = @D/08/08_01.amc @D/08/08_08.amc\n"
          "leave_one_out = true\n[video]\n",
          "config.ini:4: error: [data] leave_one_out holds motions out" },
        { "[data]\nskeleton = auto\ntrain = @D/08/08_01.amc\n[video]\nenabled = false\n",
          "config.ini: error: no method sections" },
        { "[data]\nskeleton = auto\ntrain = @D/08/08_01.amc\n",
          "or a [video] section to render the motions" },
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char dir[700], *out;
        case_dir("rules", dir);
        write_config(dir, cases[i].text);
        int code = run_in(dir, "--dry-run config.ini", &out);
        if (code != 2 || !strstr(out, cases[i].want))
            fail_msg("case %zu: exit %d, want 2 and '%s':\n%s", i, code, cases[i].want, out);
        free(out);
    }
}

/* The default panels: one per motion, train then test, a test motion that
 * is also a training motion once, the first 12 of more. */
static void test_default_panels(void **state)
{
    (void)state;
    char text[2048];
    size_t o = (size_t)snprintf(text, sizeof text, "[data]\nskeleton = s.asf\n");
    for (int i = 1; i <= 13; i++)
        o += (size_t)snprintf(text + o, sizeof text - o, "train = m_%02d.amc\n", i);
    snprintf(text + o, sizeof text - o, "test = m_02.amc t_01.amc\n[video]\n");
    cfg c;
    mr_err err = {0};
    if (cfg_parse(text, strlen(text), "x.ini", NULL, &c, &err))
        fail_msg("%s", err.msg);
    assert_true(c.render_only);
    assert_int_equal(c.nmethods, 0);
    assert_int_equal(c.write_amc + c.write_table + c.write_plot, 0);
    assert_int_equal(c.video.npanels, 12);
    for (int p = 0; p < 12; p++) {
        assert_int_equal(c.video.panels[p].method, -1);
        assert_int_equal(c.video.panels[p].motion, p);
    }
    assert_string_equal(c.video.motion, "m_01");
    cfg_free(&c);
    /* two training motions and the same two as test motions, one new */
    const char *t2 = "[data]\nskeleton = s.asf\ntrain = a_1.amc b_1.amc\n"
                     "test = b_1.amc c_1.amc\n[video]\nmotion = c_1\n";
    if (cfg_parse(t2, strlen(t2), "x.ini", NULL, &c, &err))
        fail_msg("%s", err.msg);
    assert_int_equal(c.video.npanels, 3);
    assert_int_equal(c.video.panels[2].motion, 3); /* test[1], c_1 */
    assert_int_equal(c.video.motion_test, 1);
    assert_int_equal(c.video.motion_train, -1);
    cfg_free(&c);
}

int main(void)
{
    data_cases_init();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_twins),
        cmocka_unit_test(test_given_panels),
        cmocka_unit_test(test_rules),
        cmocka_unit_test(test_default_panels),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
