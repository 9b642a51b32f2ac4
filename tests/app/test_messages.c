/* Error messages through the real binary: every error a user can meet says
 * which input or output it is about, by the name the user knows.
 *
 *   - a video grid the frame cannot hold (found by the renderer, which
 *     knows no file): the message names the config and its [video] section;
 *   - a write that fails under a file size limit (RLIMIT_FSIZE, `ulimit -f`):
 *     the message names the output by its final name (<out>/amc/x.amc),
 *     never the staging folder the run wrote into (gone by then).
 *
 * $MR_TEST_BIN: the binary; scratch files under $MR_TEST_TMP/messages. Runs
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
    snprintf(want, sizeof want, "%s: error: [video] frame 64x64 is too small for a 9 x 1 grid", cfg);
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

int main(void)
{
    if (!getcwd(root, sizeof root) ||
        !env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin) ||
        !scratch_dir("messages", tmp, sizeof tmp))
        return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_grid_names_config),
        cmocka_unit_test(test_write_error_final_name),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
