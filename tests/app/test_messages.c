/* Error messages through the real binary: every error a user can meet says
 * which input or output it is about, by the name the user knows.
 *
 *   - a video grid the frame cannot hold (found before the analysis, with
 *     the renderer's layout): the message names the config line and its
 *     [video] section;
 *   - a write that fails under a file size limit (RLIMIT_FSIZE, `ulimit -f`):
 *     the message names the output by its final name (<out>/amc/x.amc),
 *     never the staging folder the run wrote into (gone by then);
 *   - a still that cannot be written under the same limit: one message, the
 *     errno's reason at the still's final name, nothing from libpng before it;
 *   - running out of memory in kernel PCA's pre-image (mocaprender-fault,
 *     the n-th allocation failing): the message names the config's [kpca].
 *
 * $MR_TEST_BIN, $MR_TEST_FAULT_BIN: the binaries; scratch files under $MR_TEST_TMP/messages. Runs
 * from the repository root. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

#include "tests/common/testutil.h"

static char root[512];
static char tmp[sizeof root + 200];
static char bin[sizeof root + 200];
static char fbin[sizeof root + 200];

#define S07 "data/cmu/subjects/07/"

/* A config at <tmp>/<name>.ini training and testing on 07_01, writing into
 * <tmp>/<name>_out, with the extra sections text; its path in cfg, the
 * output folder in out. */
static void make_case(const char *name, const char *text, char *cfg, char *out, size_t cap)
{
    char body[2048];
    snprintf(cfg, cap, "%s/%s.ini", tmp, name);
    snprintf(out, cap, "%s/%s_out", tmp, name);
    remove_tree(out);
    snprintf(body, sizeof body,
             "[data]\nskeleton = %s/" S07 "07.asf\ntrain = %s/" S07 "07_01.amc\n"
             "test = %s/" S07 "07_01.amc\n%s\n[output]\ndir = %s\n",
             root, root, root, text, out);
    write_file(cfg, body);
}

/* Runs bin -q cfg with stdout and stderr into log, under a file size limit
 * of fsize bytes when fsize > 0 (spawn cannot set one). Returns the exit
 * status (wait_exit's result). */
static int run(const char *cfg, const char *log, long fsize)
{
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        int fd = open(log, O_WRONLY | O_CREAT | O_TRUNC, 0666);
        struct rlimit rl = { .rlim_cur = (rlim_t)fsize, .rlim_max = (rlim_t)fsize };
        if (fd < 0 || dup2(fd, 1) < 0 || dup2(fd, 2) < 0 ||
            (fsize > 0 && setrlimit(RLIMIT_FSIZE, &rl) < 0))
            _exit(126);
        execl(bin, bin, "-q", cfg, (char *)NULL);
        _exit(127);
    }
    return wait_exit(pid, 120);
}

/* Asserts that log holds want (and prints it when it does not). */
static void expect_in_log(const char *log, const char *want)
{
    char *out = slurp(log, NULL);
    assert_non_null(out);
    if (!strstr(out, want))
        fprintf(stderr, "wanted \"%s\" in:\n%s\n", want, out);
    assert_non_null(strstr(out, want));
    free(out);
}

static void test_grid_names_config(void **state)
{
    (void)state;
    char cfg[1024], out[1024], log[1100], want[1200];
    /* nine panels stacked in one column of a 64x64 frame: 8 px rows do not fit */
    make_case("grid", "[pca]\ndims = 1 2 3 4 5 6 7 8\n[video]\nwidth = 64\nheight = 64\nrows = 9\n"
              "panels = original pca:1 pca:2 pca:3 pca:4 pca:5 pca:6 pca:7 pca:8\n",
              cfg, out, sizeof cfg);
    snprintf(log, sizeof log, "%s/grid.log", tmp);
    assert_int_equal(run(cfg, log, 0), 2);
    snprintf(want, sizeof want, "%s:10: error: [video] frame 64x64 is too small for a 9 x 1 grid",
             cfg);
    expect_in_log(log, want);
    assert_false(file_exists(out));
}

static void test_write_error_final_name(void **state)
{
    (void)state;
    char cfg[1024], out[1024], log[1100], want[1200];
    /* each reconstructed AMC is about 80 KB; the limit allows 20 KiB */
    make_case("fsize", "[pca]\ndims = 2\n", cfg, out, sizeof cfg);
    snprintf(log, sizeof log, "%s/fsize.log", tmp);
    assert_int_equal(run(cfg, log, 20 * 1024), 1);
    snprintf(want, sizeof want, "%s/amc/07_01_pca_r2.amc: error: write error: File too large", out);
    expect_in_log(log, want);
    char *text = slurp(log, NULL);
    assert_null(strstr(text, ".mocaprender.tmp-")); /* no staging path anywhere */
    free(text);
    assert_false(file_exists(out));
}

static void test_png_write_error(void **state)
{
    (void)state;
    char cfg[1024], out[1024], log[1100], want[1200];
    /* a 640x360 still is larger than 16 KiB; the MP4 is still tiny at frame 1 */
    make_case("pngfsize", "[pca]\ndims = 2\n[video]\nwidth = 640\nheight = 360\nstills = 1\n"
              "[output]\namc = false\ntable = false\nplot = false\n", cfg, out, sizeof cfg);
    snprintf(log, sizeof log, "%s/pngfsize.log", tmp);
    assert_int_equal(run(cfg, log, 16 * 1024), 1);
    snprintf(want, sizeof want,
             "%s/stills/comparison_1.png: error: cannot write the PNG: File too large", out);
    expect_in_log(log, want);
    char *text = slurp(log, NULL);
    assert_null(strstr(text, "libpng")); /* libpng's own line is not printed */
    free(text);
    assert_false(file_exists(out));
}

static void test_oom_names_method(void **state)
{
    (void)state;
    char cfg[1024], out[1024], dir[1100], env[1400], cnt[1200], log[1300], want[1200];
    /* no video: a run whose failure comes after the analysis would render
     * a 1280x720 one first (seconds each), and the message is the analysis' */
    make_case("oom", "[kpca]\nsigma = median\ndims = 2\n[video]\nenabled = false\n", cfg, out,
              sizeof cfg);
    snprintf(dir, sizeof dir, "%s/oom_sweep", tmp);
    snprintf(cnt, sizeof cnt, "%s/oom.count", tmp);
    remove_tree(dir);
    /* how many allocations a whole run makes */
    snprintf(env, sizeof env, "MR_FAULT_COUNT=%s", cnt);
    const char *args[] = {"-q", cfg, NULL};
    const char *env1[] = {env, NULL};
    assert_int_equal(spawn_wait(&(spawn_desc){ .prog = fbin, .args = args, .env = env1,
                                               .out = "/dev/null", .err = "/dev/null" }, 120), 0);
    char *c = slurp(cnt, NULL);
    long total = c ? atol(c) : 0;
    free(c);
    assert_true(total > 100);
    /* most allocations of such a run are the pre-image's: 40 runs across
     * them all, each failing one allocation */
    long stride = total / 40 + 1;
    assert_int_equal(make_dirs(dir), 0);
    const char *sargs[] = {"-q", "-o", "out", cfg, NULL}; /* each into its own dir/<n>/out */
    snprintf(env, sizeof env, "MR_FAULT_SWEEP=1:%ld:%ld:%s", total, stride, dir);
    assert_int_equal(spawn_wait(&(spawn_desc){ .prog = fbin, .args = sargs, .env = env1,
                                               .out = "/dev/null", .err = "/dev/null" }, 600), 0);
    snprintf(want, sizeof want, "%s:5: error: [kpca] preimage_local_linear: out of memory", cfg);
    int hits = 0;
    for (long n = 1; n <= total; n += stride) {
        snprintf(log, sizeof log, "%s/%ld/log", dir, n);
        char *text = slurp(log, NULL);
        assert_non_null(text);
        if (strstr(text, "preimage_local_linear: out of memory")) {
            if (!strstr(text, want))
                fprintf(stderr, "allocation %ld: wanted \"%s\" in:\n%s\n", n, want, text);
            assert_non_null(strstr(text, want));
            hits++;
        }
        free(text);
    }
    assert_true(hits > 0);
}

int main(void)
{
    if (!getcwd(root, sizeof root) ||
        !env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin) ||
        !env_path("MR_TEST_FAULT_BIN", "out/bin/mocaprender-fault", fbin, sizeof fbin) ||
        !scratch_dir("messages", tmp, sizeof tmp))
        return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_grid_names_config),
        cmocka_unit_test(test_write_error_final_name),
        cmocka_unit_test(test_png_write_error),
        cmocka_unit_test(test_oom_names_method),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
