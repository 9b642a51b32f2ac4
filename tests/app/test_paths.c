/* Where a run's outputs go, through the real binary: every output stays
 * inside the output folder ([video] file with a ".." segment, a symbolic
 * link in the folder that leads out), no output replaces an input of the
 * same run (an `amc:` panel or a training file where an AMC output goes,
 * the config), and output names that must simply work: the same
 * reconstruction in two panels, a video in a subfolder, a '%' in the
 * video's or the folder's name with stills, UTF-8 motion names. A motion
 * name that is not UTF-8 is refused. Every refusal is exit 2 with the
 * config's file:line, found by --dry-run too, and leaves nothing written.
 *
 * Small runs on the vendored subject 07 at 10 fps, PCA at dim 2, and when
 * there is a video a 160x96 one at 5 fps. Scratch files:
 * $MR_TEST_TMP/paths/<test>/. Runs from the repository root; the binary is
 * $MR_TEST_BIN. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "tests/common/testutil.h"

#define SUBJ "data/cmu/subjects/07/"

static char root[512];        /* the repository root: the data's folder */
static char bin[sizeof root + 64];

/* A test's scratch folder (fresh) into dir. */
static void fresh(const char *name, char *dir, size_t cap)
{
    char rel[128];
    snprintf(rel, sizeof rel, "paths/%s", name);
    assert_non_null(scratch_dir(rel, dir, cap));
}

/* dir/name into buf. */
static const char *in(const char *dir, const char *name, char *buf, size_t cap)
{
    assert_true((size_t)snprintf(buf, cap, "%s/%s", dir, name) < cap);
    return buf;
}

/* The config dir/<name>: [data] with the skeleton, the training motions
 * `train` (line 3) and the test motions `test` (line 4; NULL: none), at 10
 * fps; [pca] with the line `pca` (NULL: "dims = 2"); [output] with the
 * lines `output` (NULL: "dir = out", the [output] header on line 7 or 8);
 * then `tail`. Motion names without a '/' are the vendored files, the others
 * are relative to dir. Returns the line tail starts on. */
static int write_cfg(const char *dir, const char *name, const char *train, const char *test,
                     const char *pca, const char *output, const char *tail)
{
    char text[4096], path[1024], list[2][1200] = { "", "" };
    for (int s = 0; s < 2; s++) {
        const char *v = s ? test : train;
        for (const char *p = v; p && *p; p += strspn(p, " ")) {
            size_t n = strcspn(p, " "), o = strlen(list[s]);
            int vendored = memchr(p, '/', n) == NULL;
            snprintf(list[s] + o, sizeof list[s] - o, " %s%s%.*s", vendored ? root : "",
                     vendored ? "/" SUBJ : "", (int)n, p);
            p += n;
        }
    }
    int n = snprintf(text, sizeof text, "[data]\nskeleton = %s/" SUBJ "07.asf\ntrain =%s\n"
                     "%s%s%sfps = 10\n[pca]\n%s\n[output]\n%s\n", root, list[0],
                     test ? "test =" : "", test ? list[1] : "", test ? "\n" : "",
                     pca ? pca : "dims = 2", output ? output : "dir = out");
    int line = 1;
    for (int k = 0; k < n; k++)
        line += text[k] == '\n';
    snprintf(text + n, sizeof text - (size_t)n, "%s", tail);
    write_file(in(dir, name, path, sizeof path), text);
    return line;
}

/* The [video] section of a small, quick video, then `keys`. */
static const char *video(const char *keys, char *buf, size_t cap)
{
    snprintf(buf, cap, "[video]\nwidth = 160\nheight = 96\nfps = 5\n%s", keys);
    return buf;
}

#define NO_VIDEO "[video]\nenabled = false\n"

/* Runs the binary, quiet (dry: --dry-run), on the config dir/name in folder
 * dir; both streams into *out (caller frees). Returns the exit status. */
static int run_cfg(const char *dir, const char *name, int dry, char **out)
{
    char log[1024];
    const char *args[] = { "-q", dry ? "--dry-run" : name, dry ? name : NULL, NULL };
    snprintf(log, sizeof log, "%s.log", dir); /* beside dir: refused() compares its listing */
    int st = spawn_wait(&(spawn_desc){ .prog = bin, .args = args, .out = log, .err = log,
                                       .cwd = dir }, 300);
    *out = slurp(log, NULL);
    assert_non_null(*out);
    return st;
}

/* A refusal of the config dir/name: exit 2 with "<name>:<line>: error:
 * <want>" (line 0: "<name>: error: ...") from a dry run and from a run;
 * dir/<out> holds what it held before (nothing, when it did not exist). */
static void refused(const char *dir, const char *name, int line, const char *want,
                    const char *out)
{
    char head[256], path[1024], *log;
    if (line)
        snprintf(head, sizeof head, "%s:%d: error: ", name, line);
    else
        snprintf(head, sizeof head, "%s: error: ", name);
    char *before = list_dir(in(dir, out, path, sizeof path));
    for (int dry = 1; dry >= 0; dry--) {
        int st = run_cfg(dir, name, dry, &log);
        if (st != 2 || !strstr(log, head) || !strstr(log, want))
            fail_msg("%s: exit %d, expected 2 and '%s%s'; output:\n%s", dry ? "dry run" : "run",
                     st, head, want, log);
        free(log);
    }
    char *after = list_dir(path);
    assert_string_equal(after, before);
    free(before);
    free(after);
}

/* A run of dir/c.ini that succeeds: exit 0 and each of the files
 * (NULL-terminated, relative to dir) exists. */
static void works(const char *dir, const char *const *files)
{
    char *log, path[1024];
    int st = run_cfg(dir, "c.ini", 0, &log);
    if (st != 0)
        fail_msg("exit %d, expected 0; output:\n%s", st, log);
    free(log);
    for (; *files; files++)
        if (!file_exists(in(dir, *files, path, sizeof path)))
            fail_msg("missing %s", path);
}

/* ---- outputs stay inside the output folder ------------------------------- */

#define TRAIN "07_02.amc 07_03.amc"

static void test_video_file_dotdot(void **state)
{
    (void)state;
    char dir[700], v[256], path[1024];
    fresh("dotdot", dir, sizeof dir);
    int line = write_cfg(dir, "c.ini", TRAIN, "07_01.amc", NULL, NULL,
                         video("file = ../../escaped.mp4\n", v, sizeof v));
    refused(dir, "c.ini", line + 4, "[video] file: '../../escaped.mp4' has a '..' segment",
            "out");
    assert_false(file_exists(in(dir, "escaped.mp4", path, sizeof path)));
    assert_false(file_exists(in(dir, "out", path, sizeof path)));
    /* a ".." anywhere, even one that would come back inside */
    write_cfg(dir, "c.ini", TRAIN, "07_01.amc", NULL, NULL, video("file = a/../x.mp4\n", v, sizeof v));
    refused(dir, "c.ini", line + 4, "'a/../x.mp4' has a '..' segment", "out");
}

static void test_symlink_in_output(void **state)
{
    (void)state;
    char dir[700], v[256], path[1024], link[1024];
    fresh("symlink", dir, sizeof dir);
    assert_int_equal(make_dirs(in(dir, "elsewhere", path, sizeof path)), 0);
    assert_int_equal(make_dirs(in(dir, "out", path, sizeof path)), 0);
    /* where the AMC files' folder goes: at [output] dir's line */
    assert_int_equal(symlink("../elsewhere", in(dir, "out/amc", link, sizeof link)), 0);
    int line = write_cfg(dir, "c.ini", TRAIN, "07_01.amc", NULL, NULL, NO_VIDEO);
    refused(dir, "c.ini", line - 1, "[output] dir: 'out/amc' is a symbolic link (to "
            "'../elsewhere') where the run writes", "elsewhere");
    unlink(link);
    /* where the video's subfolder goes: at [video] file's line */
    assert_int_equal(symlink("../elsewhere", in(dir, "out/sub", link, sizeof link)), 0);
    write_cfg(dir, "c.ini", TRAIN, "07_01.amc", NULL, NULL,
              video("file = sub/x.mp4\n", v, sizeof v));
    refused(dir, "c.ini", line + 4, "[video] file: 'out/sub' is a symbolic link (to "
            "'../elsewhere')", "elsewhere");
    unlink(link);
    /* where the file itself goes, a link that leads nowhere */
    assert_int_equal(symlink("../elsewhere/x.mp4", in(dir, "out/x.mp4", link, sizeof link)), 0);
    write_cfg(dir, "c.ini", TRAIN, "07_01.amc", NULL, NULL, video("file = x.mp4\n", v, sizeof v));
    refused(dir, "c.ini", line + 4, "'out/x.mp4' is a symbolic link (to '../elsewhere/x.mp4') "
            "where the run writes", "elsewhere");
    unlink(link);
    /* a link that stays inside the output folder is refused too: the folder
     * is replaced as a whole, nothing is written through a link in it */
    assert_int_equal(make_dirs(in(dir, "out/amc_real", path, sizeof path)), 0);
    assert_int_equal(symlink("amc_real", in(dir, "out/amc", link, sizeof link)), 0);
    write_cfg(dir, "c.ini", TRAIN, "07_01.amc", NULL, NULL, NO_VIDEO);
    refused(dir, "c.ini", line - 1, "[output] dir: 'out/amc' is a symbolic link (to "
            "'amc_real') where the run writes", "out");
}

/* ---- outputs do not replace the run's inputs ----------------------------- */

/* The vendored file name into buf. */
static const char *vendored(const char *name, char *buf, size_t cap)
{
    assert_true((size_t)snprintf(buf, cap, "%s/" SUBJ "%s", root, name) < cap);
    return buf;
}

/* A copy of the file src at dst (its folders made). */
static void copy_file(const char *src, const char *dst)
{
    char dir[1024];
    size_t len;
    char *text = slurp(src, &len);
    assert_non_null(text);
    snprintf(dir, sizeof dir, "%s", dst);
    *strrchr(dir, '/') = 0;
    assert_int_equal(make_dirs(dir), 0);
    FILE *f = fopen(dst, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(text, 1, len, f), len);
    assert_int_equal(fclose(f), 0);
    free(text);
}

/* The vendored AMC amc copied to dir/name. */
static void copy_amc(const char *amc, const char *dir, const char *name)
{
    char a[1024], b[1024];
    copy_file(vendored(amc, a, sizeof a), in(dir, name, b, sizeof b));
}

/* The files a and b hold the same bytes. */
static void same_files(const char *a, const char *b)
{
    size_t na, nb;
    char *x = slurp(a, &na), *y = slurp(b, &nb);
    assert_non_null(x);
    assert_non_null(y);
    if (na != nb || memcmp(x, y, na))
        fail_msg("'%s' and '%s' differ", a, b);
    free(x);
    free(y);
}

/* dir/name still holds the vendored AMC amc's bytes. */
static void same_as(const char *dir, const char *name, const char *amc)
{
    char a[1024], b[1024];
    same_files(in(dir, name, a, sizeof a), vendored(amc, b, sizeof b));
}

static void test_amc_panel_is_own_output(void **state)
{
    (void)state;
    char dir[700], v[256], a[1024], b[1024];
    fresh("panel", dir, sizeof dir);
    /* an earlier run's reconstruction, shown in a panel (README's example) */
    write_cfg(dir, "c.ini", TRAIN, "07_01.amc", NULL, NULL, NO_VIDEO);
    works(dir, (const char *const[]){ "out/amc/07_01_pca_r2.amc", NULL });
    copy_file(in(dir, "out/amc/07_01_pca_r2.amc", a, sizeof a), in(dir, "saved.amc", b, sizeof b));
    const char *panels = "panels = original amc:out/amc/07_01_pca_r2.amc\n";
    int line = write_cfg(dir, "c.ini", TRAIN, "07_01.amc", NULL, NULL, video(panels, v, sizeof v));
    refused(dir, "c.ini", line + 4, "[video] panels: 'out/amc/07_01_pca_r2.amc' would be "
            "replaced by this run's output 'out/amc/07_01_pca_r2.amc'", "out");
    same_files(a, b);
    /* with amc = false the run writes no AMC: the panel is shown */
    write_cfg(dir, "c.ini", TRAIN, "07_01.amc", NULL, "dir = out\namc = false",
              video(panels, v, sizeof v));
    works(dir, (const char *const[]){ "out/comparison.mp4", NULL });
    same_files(a, b);
}

static void test_training_file_is_output(void **state)
{
    (void)state;
    char dir[700];
    fresh("train", dir, sizeof dir);
    /* 07_01 is reconstructed into amc/07_01_pca_r2.amc: a training file there */
    copy_amc("07_02.amc", dir, "out/amc/07_01_pca_r2.amc");
    write_cfg(dir, "c.ini", "out/amc/07_01_pca_r2.amc 07_03.amc", "07_01.amc", NULL, NULL,
              NO_VIDEO);
    refused(dir, "c.ini", 3, "[data] train: 'out/amc/07_01_pca_r2.amc' would be replaced by "
            "this run's output 'out/amc/07_01_pca_r2.amc'", "out/amc");
    same_as(dir, "out/amc/07_01_pca_r2.amc", "07_02.amc");
    /* a var_fraction PCA chooses its dim in the fit: any amc/07_01_pca_r<n>.amc */
    copy_amc("07_02.amc", dir, "out/amc/07_01_pca_r7.amc");
    write_cfg(dir, "c.ini", "07_03.amc out/amc/07_01_pca_r7.amc", "07_01.amc",
              "var_fraction = 0.9", NULL, NO_VIDEO);
    refused(dir, "c.ini", 3, "pca_r7.amc' would be replaced by this run's output", "out/amc");
    same_as(dir, "out/amc/07_01_pca_r7.amc", "07_02.amc");
}

static void test_config_is_output(void **state)
{
    (void)state;
    char dir[700];
    fresh("config", dir, sizeof dir);
    /* the config where errors.csv goes */
    write_cfg(dir, "errors.csv", TRAIN, "07_01.amc", NULL, "dir = .", NO_VIDEO);
    refused(dir, "errors.csv", 0, "the config 'errors.csv' would be replaced by this run's "
            "output './errors.csv'", ".");
}

/* ---- names that must simply work ----------------------------------------- */

static void test_same_panel_twice(void **state)
{
    (void)state;
    char dir[700], v[256];
    fresh("twice", dir, sizeof dir);
    write_cfg(dir, "c.ini", TRAIN, "07_01.amc", NULL, NULL,
              video("panels = pca:2 pca:2 pca\nstills = 1\n", v, sizeof v));
    works(dir, (const char *const[]){ "out/comparison.mp4", "out/stills/comparison_1.png", NULL });
}

static void test_video_in_subfolder(void **state)
{
    (void)state;
    char dir[700], v[256];
    fresh("subfolder", dir, sizeof dir);
    write_cfg(dir, "c.ini", TRAIN, "07_01.amc", NULL, NULL,
              video("file = sub/deeper/x.mp4\nstills = 1 3\n", v, sizeof v));
    works(dir, (const char *const[]){ "out/sub/deeper/x.mp4", "out/stills/x_1.png",
                                      "out/stills/x_3.png", NULL });
    /* refused: a folder for the video where another output is a file */
    int line = write_cfg(dir, "c.ini", TRAIN, "07_01.amc", NULL, NULL,
                         video("file = errors.csv/x.mp4\n", v, sizeof v));
    refused(dir, "c.ini", line + 4, "[video] file: 'errors.csv/x.mp4' puts the video into a "
            "folder 'errors.csv', but that is also one of this run's files", "out");
}

static void test_percent_in_names(void **state)
{
    (void)state;
    char dir[700], v[256];
    fresh("percent", dir, sizeof dir);
    write_cfg(dir, "c.ini", TRAIN, "07_01.amc", NULL, NULL,
              video("file = 100%.mp4\nstills = 2\n", v, sizeof v));
    works(dir, (const char *const[]){ "out/100%.mp4", "out/stills/100%_2.png", NULL });
    /* and in the output folder's name */
    write_cfg(dir, "c.ini", TRAIN, "07_01.amc", NULL, "dir = out%d%s",
              video("file = a%n.mp4\nstills = 1\n", v, sizeof v));
    works(dir, (const char *const[]){ "out%d%s/a%n.mp4", "out%d%s/stills/a%n_1.png", NULL });
}

static void test_motion_names_utf8(void **state)
{
    (void)state;
    char dir[700], v[256], p[1024];
    fresh("latin1", dir, sizeof dir);
    /* Latin-1 "caf\xe9" is not UTF-8: refused at its key's line */
    copy_amc("07_01.amc", dir, "m/caf\xe9.amc");
    write_cfg(dir, "c.ini", TRAIN, "m/caf\xe9.amc", NULL, NULL, video("", v, sizeof v));
    refused(dir, "c.ini", 4, "[data] test: the motion name 'caf\\xE9' is not UTF-8 text", "out");
    write_cfg(dir, "c.ini", TRAIN, "m/caf\xe9.amc", NULL, "dir = out\nplot = false", NO_VIDEO);
    refused(dir, "c.ini", 4, "the motion name 'caf\\xE9' is not UTF-8", "out");
    write_cfg(dir, "c.ini", "07_02.amc m/caf\xe9.amc", NULL, NULL, NULL, NO_VIDEO);
    refused(dir, "c.ini", 3, "[data] train: the motion name 'caf\\xE9' is not UTF-8", "out");
    /* UTF-8 "caf\xc3\xa9" works: plot, video and a JSON that names it */
    copy_amc("07_01.amc", dir, "m/caf\xc3\xa9.amc");
    write_cfg(dir, "c.ini", TRAIN, "m/caf\xc3\xa9.amc", NULL, NULL, video("", v, sizeof v));
    works(dir, (const char *const[]){ "out/errors.png", "out/comparison.mp4",
                                      "out/amc/caf\xc3\xa9_pca_r2.amc", NULL });
    char *json = slurp(in(dir, "out/errors.json", p, sizeof p), NULL);
    cJSON *j = cJSON_Parse(json);
    assert_non_null(j);
    cJSON *row = cJSON_GetArrayItem(cJSON_GetObjectItem(j, "results"), 0);
    assert_string_equal(cJSON_GetStringValue(cJSON_GetObjectItem(row, "motion")), "caf\xc3\xa9");
    cJSON_Delete(j);
    free(json);
}

/* ---- the dry run finds what the video would refuse ------------------------ */

static void test_video_checks_in_dry_run(void **state)
{
    (void)state;
    char dir[700], v[256];
    fresh("dryvideo", dir, sizeof dir);
    /* an amc: panel with another frame count (07_01 as recorded, 120 fps) */
    copy_amc("07_01.amc", dir, "old/raw.amc");
    int line = write_cfg(dir, "c.ini", TRAIN, "07_01.amc", NULL, NULL,
                         video("panels = original amc:old/raw.amc\n", v, sizeof v));
    refused(dir, "c.ini", line + 4, "panel 2: 'old/raw.amc' has 316 frames, the shown motion "
            "'07_01' has 27 at 10 fps", "out");
    /* a still past the video's last frame */
    write_cfg(dir, "c.ini", TRAIN, "07_01.amc", NULL, NULL, video("stills = 1 500\n", v, sizeof v));
    refused(dir, "c.ini", line + 4, "[video] stills: frame 500 is past the video's last frame",
            "out");
}

int main(void)
{
    if (!getcwd(root, sizeof root) ||
        !env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin))
        return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_video_file_dotdot),
        cmocka_unit_test(test_symlink_in_output),
        cmocka_unit_test(test_amc_panel_is_own_output),
        cmocka_unit_test(test_training_file_is_output),
        cmocka_unit_test(test_config_is_output),
        cmocka_unit_test(test_same_panel_twice),
        cmocka_unit_test(test_video_in_subfolder),
        cmocka_unit_test(test_percent_in_names),
        cmocka_unit_test(test_motion_names_utf8),
        cmocka_unit_test(test_video_checks_in_dry_run),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
