/* report.html's poster frame, through the real binary:
 *
 *   - a config whose [video] asks for no stills gets <video stem>_poster.png
 *     beside the MP4 (the video's middle frame, at the video's size), named
 *     by the report's <video poster=...> and listed in manifest.json;
 *   - with stills the first still is the poster and no poster file is made;
 *   - without a report (report = false) there is no poster file either.
 *
 * $MR_TEST_BIN: the binary; scratch files under $MR_TEST_TMP/poster. Runs
 * from the repository root. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "tests/common/testutil.h"

#define CAP 2048
#define S07 "data/cmu/subjects/07/"

static char root[512], tmp[768], bin[1024];

/* Runs a config training on 07_02, testing 07_01, with a 320x180 video and
 * the extra [video] and [output] lines given; returns the output folder's
 * path in out. */
static void run_case(const char *name, const char *video, const char *output, char *out)
{
    char cfg[CAP], log[CAP + 8], body[4 * CAP];
    snprintf(cfg, sizeof cfg, "%s/%s.ini", tmp, name);
    snprintf(out, CAP, "%s/%s_out", tmp, name);
    snprintf(log, sizeof log, "%s.log", out);
    snprintf(body, sizeof body,
             "[data]\nskeleton = %s/" S07 "07.asf\ntrain = %s/" S07 "07_02.amc\n"
             "test = %s/" S07 "07_01.amc\nfps = 30\n[pca]\ndims = 2\n"
             "[video]\nenabled = true\npanels = original pca:2\nwidth = 320\nheight = 180\n"
             "fps = 10\n%s\n[output]\ndir = %s\nmotions = false\n%s\n",
             root, root, root, video, out, output);
    write_file(cfg, body);
    const char *args[] = {"-q", cfg, NULL};
    int st = spawn_wait(&(spawn_desc){.prog = bin, .args = args, .out = log, .err = log}, 120);
    if (st != 0) {
        char *text = slurp(log, NULL);
        fail_msg("%s: exit %d:\n%s", name, st, text ? text : "");
    }
}

/* 1 when out/name exists. */
static int has(const char *out, const char *name)
{
    char p[CAP + 64];
    snprintf(p, sizeof p, "%s/%s", out, name);
    return file_exists(p);
}

static char *read_in(const char *out, const char *name)
{
    char p[CAP + 64];
    snprintf(p, sizeof p, "%s/%s", out, name);
    char *text = slurp(p, NULL);
    if (!text)
        fail_msg("%s is missing", p);
    return text;
}

/* Width and height of the PNG at path (its IHDR). */
static void png_size(const char *path, unsigned *w, unsigned *h)
{
    size_t n = 0;
    unsigned char *b = slurp(path, &n);
    assert_non_null(b);
    assert_true(n > 24 && !memcmp(b, "\x89PNG\r\n\x1a\n", 8) && !memcmp(b + 12, "IHDR", 4));
    *w = (unsigned)b[16] << 24 | (unsigned)b[17] << 16 | (unsigned)b[18] << 8 | b[19];
    *h = (unsigned)b[20] << 24 | (unsigned)b[21] << 16 | (unsigned)b[22] << 8 | b[23];
    free(b);
}

static void test_poster_without_stills(void **state)
{
    (void)state;
    char out[CAP], p[CAP + 32];
    run_case("nostills", "", "report = true", out);
    snprintf(p, sizeof p, "%s/comparison_poster.png", out);
    unsigned w = 0, h = 0;
    png_size(p, &w, &h);
    assert_int_equal(w, 320);
    assert_int_equal(h, 180);
    char *html = read_in(out, "report.html");
    assert_non_null(strstr(html, " poster=\"comparison_poster.png\""));
    free(html);
    char *m = read_in(out, "manifest.json");
    assert_non_null(strstr(m, "\"comparison_poster.png\""));
    free(m);
}

static void test_first_still_is_the_poster(void **state)
{
    (void)state;
    char out[CAP];
    run_case("stills", "stills = 3 5", "report = true", out);
    assert_false(has(out, "comparison_poster.png"));
    char *html = read_in(out, "report.html");
    assert_non_null(strstr(html, " poster=\"stills/comparison_3.png\""));
    free(html);
}

static void test_no_report_no_poster(void **state)
{
    (void)state;
    char out[CAP];
    run_case("noreport", "", "report = false", out);
    assert_false(has(out, "comparison_poster.png"));
    assert_true(has(out, "comparison.mp4"));
}

static int setup(void **state)
{
    (void)state;
    return getcwd(root, sizeof root) && scratch_dir("poster", tmp, sizeof tmp) &&
                   env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin)
               ? 0
               : -1;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_poster_without_stills),
        cmocka_unit_test(test_first_still_is_the_poster),
        cmocka_unit_test(test_no_report_no_poster),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
