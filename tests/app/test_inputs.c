/* Inputs that are not what they claim, through the real binary: a config
 * or motion that is a character device (/dev/zero, which a plain read
 * would follow until memory runs out) or a directory, files over the size
 * caps (sparse, so no disk is used), a BVH Frame Time of 1e300 with the
 * video on (a frame count that fits no int); and a UTF-8 byte order mark
 * at the start of a config and of an AMC file, which is accepted. And two
 * messages that used to contradict themselves (a video file named only
 * '.mp4', dims of at least the training poses).
 *
 * Every refused case asserts exit status 2, the message naming the file
 * (and line) and what is wrong, and that the case's folder holds exactly
 * what the test put there afterwards: no output folder, no temporary file.
 * Also the render side of the Frame Time case: video_output_frames and
 * video_check on rates whose frame count would overflow an int.
 *
 * Scratch files: $MR_TEST_TMP/inputs/<case>/. Runs from the repository
 * root; the binary is $MR_TEST_BIN. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/fileio.h"
#include "render/video_desc.h"
#include "tests/common/testutil.h"

static char root[512];
static char tmp[400];
static char bin[sizeof root + 512];

#define ASF07 "data/cmu/subjects/07/07.asf"
#define AMC0702 "data/cmu/subjects/07/07_02.amc"
#define BOM "\xEF\xBB\xBF"

/* A fresh folder for case name in dir (600 bytes). */
static void case_dir(const char *name, char *dir)
{
    assert_true(strlen(tmp) + strlen(name) + 2 <= 600);
    memcpy(dir, tmp, strlen(tmp));
    dir[strlen(tmp)] = '/';
    strcpy(dir + strlen(tmp) + 1, name);
    assert_int_equal(remove_tree(dir), 0);
    assert_int_equal(make_dirs(dir), 0);
}

/* Runs the binary on args in dir; returns the exit status, the output
 * (stdout and stderr) in *out (caller frees), and checks nothing appeared
 * in dir. */
static int run_in(const char *dir, const char *args, char **out)
{
    char log[700];
    snprintf(log, sizeof log, "%s.log", dir);
    char *before = list_dir(dir);
    int code = spawn_wait(&(spawn_desc){ .prog = bin, .argline = args, .cwd = dir, .out = log,
                                         .err = log }, 120);
    char *after = list_dir(dir);
    *out = slurp(log, NULL);
    assert_non_null(*out);
    if (strcmp(before, after) != 0)
        fail_msg("files before '%s', after '%s'; output:\n%s", before, after, *out);
    free(before);
    free(after);
    return code;
}

/* Runs and expects exit 2 with want in the output. */
static void expect_refused(const char *dir, const char *args, const char *want)
{
    char *out = NULL;
    int code = run_in(dir, args, &out);
    if (code != 2 || !strstr(out, want))
        fail_msg("exit %d, expected 2 and '%s'; output:\n%s", code, want, out);
    free(out);
}

/* A config in dir/name.ini training on train (and testing on test when not
 * NULL) over 07.asf, PCA at 2 dims, no video. */
static void write_config(const char *dir, const char *name, const char *train, const char *test)
{
    char path[700], text[4096];
    snprintf(path, sizeof path, "%s/%s.ini", dir, name);
    snprintf(text, sizeof text,
             "[data]\nskeleton = %s/" ASF07 "\ntrain = %s\n%s%s%s[pca]\ndims = 2\n"
             "[output]\ndir = out\n[video]\nenabled = false\n",
             root, train, test ? "test = " : "", test ? test : "", test ? "\n" : "");
    write_file(path, text);
}

/* path becomes a sparse file of size bytes (no disk blocks behind it). */
static void sparse_file(const char *path, off_t size)
{
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    assert_true(fd >= 0);
    assert_int_equal(ftruncate(fd, size), 0);
    close(fd);
}

static void test_dev_zero(void **state)
{
    (void)state;
    char dir[600], path[700];
    case_dir("dev_zero", dir);
    /* the config: refused before a byte is read */
    snprintf(path, sizeof path, "%s/z.ini", dir);
    assert_int_equal(symlink("/dev/zero", path), 0);
    expect_refused(dir, "z.ini", "z.ini: error: cannot read the configuration: it is a "
                                 "character device, not a file");
    /* a motion, at its line of the config */
    snprintf(path, sizeof path, "%s/z.amc", dir);
    assert_int_equal(symlink("/dev/zero", path), 0);
    write_config(dir, "run", "z.amc", NULL);
    expect_refused(dir, "run.ini", "run.ini:3: error: [data] train: 'z.amc' is not a file");
}

static void test_directory(void **state)
{
    (void)state;
    char dir[600], path[700];
    case_dir("directory", dir);
    snprintf(path, sizeof path, "%s/sub.ini", dir);
    assert_int_equal(make_dirs(path), 0);
    expect_refused(dir, "sub.ini", "sub.ini: error: cannot read the configuration: it is a "
                                   "directory, not a file");
}

static void test_over_the_caps(void **state)
{
    (void)state;
    char dir[600], path[700];
    case_dir("over_caps", dir);
    snprintf(path, sizeof path, "%s/big.ini", dir);
    sparse_file(path, (off_t)FIO_MAX_CONFIG + 1);
    expect_refused(dir, "big.ini", "big.ini: error: cannot read the configuration: it is 16777217 "
                                   "bytes (16.0 MiB), over the 16 MiB limit");
    snprintf(path, sizeof path, "%s/big.amc", dir);
    sparse_file(path, (off_t)FIO_MAX_INPUT + 1);
    write_config(dir, "run", "big.amc", NULL);
    expect_refused(dir, "run.ini", "big.amc: error: cannot read: it is 1073741825 bytes "
                                   "(1024.0 MiB), over the 1 GiB limit");
}

/* src with its "Frame Time:" line replaced, into dst. */
static void with_frame_time(const char *src, const char *dst, const char *ft)
{
    size_t len = 0;
    char *t = slurp(src, &len);
    assert_non_null(t);
    char *l = strstr(t, "Frame Time:");
    assert_non_null(l);
    char *e = strchr(l, '\n');
    assert_non_null(e);
    FILE *f = fopen(dst, "wb");
    assert_non_null(f);
    fprintf(f, "%.*sFrame Time: %s%s", (int)(l - t), t, ft, e);
    fclose(f);
    free(t);
}

static void test_bvh_frame_time(void **state)
{
    (void)state;
    char dir[600], a[700], b[700], cfgp[700], text[2048];
    case_dir("bvh_frame_time", dir);
    snprintf(a, sizeof a, "%s/a.bvh", dir);
    snprintf(b, sizeof b, "%s/b.bvh", dir);
    with_frame_time("data/cmu/bvh/131_01.bvh", a, "1e300");
    with_frame_time("data/cmu/bvh/131_03.bvh", b, "1e300");
    snprintf(cfgp, sizeof cfgp, "%s/run.ini", dir);
    snprintf(text, sizeof text,
             "[data]\ntrain = a.bvh\ntest = b.bvh\nallow_mixed_skeletons = true\n"
             "[pca]\ndims = 2\n[output]\ndir = out\namc = false\n[video]\npanels = original pca:2\nwidth = 160\nheight = 90\n");
    write_file(cfgp, text);
    expect_refused(dir, "run.ini", "a.bvh:187: error: Frame Time 1e+300 s is outside 0.0001 to "
                                   "10 s per frame (10000 to 0.1 fps)");
}

/* The frame count of a duration that fits no int is 0 and an error, not
 * undefined behaviour. */
static void test_video_frame_count_range(void **state)
{
    (void)state;
    assert_int_equal(video_output_frames(2, 1e-300, 30), 0);
    assert_int_equal(video_output_frames(1000, 1e-3, 240), 0);
    assert_int_equal(video_output_frames(2, 1.0 / 1e300, 30), 0);
    assert_int_equal(video_output_frames(121, 120, 30), 31);
    assert_int_equal(video_output_frames(VIDEO_MAX_FRAMES, 30, 30), VIDEO_MAX_FRAMES);
    assert_int_equal(video_output_frames(VIDEO_MAX_FRAMES + 1, 30, 30), 0);
    const int parent[1] = {-1};
    const double joints[6] = {0};
    const video_panel panel = {.joints = joints};
    mr_err err = {0};
    video_desc d = {.path = "v.mp4", .width = 160, .height = 90, .fps = 30, .src_fps = 1e-300,
                    .nframes = 2, .njoints = 1, .parent = parent, .head_joint = -1,
                    .panels = &panel, .npanels = 1, .fov_deg = 40, .crf = 23,
                    .preset = "veryfast", .threads = 1};
    assert_int_equal(video_check(&d, &err), MR_ERANGE);
    assert_non_null(strstr(err.msg, "v.mp4: error: 2 source frames at 1e-300 fps last 1e+300 s: "
                                    "at 30 fps that is over the 8388608 output frames"));
    d.src_fps = 120;
    assert_int_equal(video_check(&d, &err), 0);
}

static void test_bom_accepted(void **state)
{
    (void)state;
    char dir[600], path[700], amc[700];
    case_dir("bom", dir);
    size_t len = 0;
    char *t = slurp("data/cmu/subjects/07/07_02.amc", &len);
    assert_non_null(t);
    snprintf(amc, sizeof amc, "%s/bom.amc", dir);
    FILE *f = fopen(amc, "wb");
    assert_non_null(f);
    fputs(BOM, f);
    fwrite(t, 1, len, f);
    fclose(f);
    free(t);
    /* a config with a BOM, naming an AMC file with one: a dry run accepts both */
    snprintf(path, sizeof path, "%s/bom.ini", dir);
    char text[2048];
    snprintf(text, sizeof text, BOM "[data]\nskeleton = %s/" ASF07 "\ntrain = bom.amc\n"
             "test = %s/data/cmu/subjects/07/07_01.amc\n[pca]\ndims = 2\n[output]\ndir = out\n"
             "[video]\nenabled = false\n", root, root);
    write_file(path, text);
    char *out = NULL;
    int code = run_in(dir, "--dry-run bom.ini", &out);
    if (code != 0)
        fail_msg("exit %d; output:\n%s", code, out);
    free(out);
    /* and counts lines from the first: a mistake on line 2 is on line 2,
     * and the message holds no BOM */
    snprintf(text, sizeof text, BOM "[data]\nbogus = 1\n");
    write_file(path, text);
    code = run_in(dir, "bom.ini", &out);
    assert_int_equal(code, 2);
    assert_non_null(strstr(out, "bom.ini:2: error: unknown key 'bogus' in [data]"));
    assert_null(strstr(out, BOM));
    free(out);
}

/* Messages that contradicted themselves now say which rule is broken. */
static void test_messages(void **state)
{
    (void)state;
    char dir[600], path[700], text[2048];
    case_dir("messages", dir);
    /* a video file that is only the extension */
    snprintf(path, sizeof path, "%s/mp4.ini", dir);
    snprintf(text, sizeof text, "[data]\nskeleton = %s/" ASF07 "\ntrain = %s/" AMC0702 "\n"
             "[pca]\ndims = 2\n[video]\nfile = .mp4\n", root, root);
    write_file(path, text);
    expect_refused(dir, "mp4.ini", "mp4.ini:7: error: [video] file: '.mp4' has no name before .mp4");
    /* dims within the features but not below the training poses: 3 frames */
    size_t len = 0;
    char *t = slurp(AMC0702, &len);
    assert_non_null(t);
    char *f4 = strstr(t, "\n4\n");
    assert_non_null(f4);
    snprintf(path, sizeof path, "%s/three.amc", dir);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    fwrite(t, 1, (size_t)(f4 + 1 - t), f);
    fclose(f);
    free(t);
    snprintf(path, sizeof path, "%s/dims.ini", dir);
    snprintf(text, sizeof text, "[data]\nskeleton = %s/" ASF07 "\ntrain = three.amc\n"
             "[pca]\ndims = 3\n[output]\ndir = out\n[video]\nenabled = false\n", root);
    write_file(path, text);
    expect_refused(dir, "dims.ini", "dims.ini:4: error: [pca] dims: 3 needs more than 3 training "
                                    "poses (at most 2 dims)");
}

int main(void)
{
    /* absolute: each case runs in its own folder */
    if (!getcwd(root, sizeof root) || !scratch_dir("inputs", tmp, sizeof tmp) ||
        !env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin))
        return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_dev_zero),
        cmocka_unit_test(test_directory),
        cmocka_unit_test(test_over_the_caps),
        cmocka_unit_test(test_bvh_frame_time),
        cmocka_unit_test(test_video_frame_count_range),
        cmocka_unit_test(test_bom_accepted),
        cmocka_unit_test(test_messages),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
