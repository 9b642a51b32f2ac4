/* Runs under an address-space limit (RLIMIT_AS, `ulimit -v`) through the
 * real binary. This is the allocation-failure sweep of test_faults.c
 * extended to failures inside the libraries: mocaprender-fault fails the
 * allocations of mocaprender's own code, while here the kernel refuses
 * mappings to OpenBLAS, OSMesa/llvmpipe, libx264 and glibc alike, at limits
 * from below what the libraries need to load up to a generous one. Whatever
 * the limit, a run must end by itself (each child has a deadline) with
 * exit status 0 and complete outputs, or 1 with an error message, never by
 * a signal (llvmpipe used to crash in glCompileShader, LLVM to abort on
 * std::bad_alloc) and never hang (OpenBLAS 0.3.21 retries a buffer whose
 * mmap fails forever, and waits for its threads at exit), and leave no
 * staging folder behind. Below about 300 MB the dynamic loader itself
 * cannot map the libraries (exit 127, "error while loading shared
 * libraries", before any of the program runs): that one outcome is
 * accepted too.
 *
 * Also: a second SIGTERM / SIGINT ends a run at once and still removes its
 * staging folder.
 *
 * Sanitizer builds cannot run under any address-space limit (ASan reserves
 * terabytes of shadow memory): the tests skip, saying so.
 *
 * $MR_TEST_BIN: the binary; scratch files under $MR_TEST_TMP/ulimit. Runs
 * from the repository root. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

#include "tests/common/testutil.h"

static char root[512];
static char tmp[sizeof root + 200];
static char bin[sizeof root + 200];

/* Long enough for a loaded 2-core machine; a hang is what it catches. */
#define DEADLINE_S 180

/* Starts bin with args (NULL-terminated, argv[0] excluded) under an
 * address-space limit of limit_mb MB (soft and hard), stdout and stderr
 * into log. */
static pid_t start_limited(long limit_mb, const char *const *args, const char *log)
{
    const char *argv[16] = { bin };
    int n = 1;
    for (; args[n - 1] && n < 15; n++) argv[n] = args[n - 1];
    argv[n] = NULL;
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        int fd = open(log, O_WRONLY | O_CREAT | O_TRUNC, 0666);
        if (fd < 0 || dup2(fd, 1) < 0 || dup2(fd, 2) < 0) _exit(126);
        struct rlimit rl = { (rlim_t)limit_mb << 20, (rlim_t)limit_mb << 20 };
        if (setrlimit(RLIMIT_AS, &rl) != 0) _exit(126);
        execv(bin, (char *const *)argv);
        _exit(127);
    }
    return pid;
}

/* 1 when the binary runs under an address-space limit at all. */
static int limits_work(void)
{
    char log[sizeof tmp + 32];
    snprintf(log, sizeof log, "%s/version.log", tmp);
    const char *args[] = { "--version", NULL };
    return wait_exit(start_limited(8192, args, log), DEADLINE_S) == 0;
}

#define SKIP_UNLESS_LIMITS_WORK()                                                       \
    do {                                                                                \
        if (!limits_work()) {                                                           \
            print_message("SKIPPED: the binary does not run under an address-space "    \
                          "limit (a sanitizer build?)\n");                              \
            skip();                                                                     \
        }                                                                               \
    } while (0)

/* A config of the 07 walks (train 07_02, test 07_01 at 30 fps) with the
 * method sections given and [video] settings (NULL: none). */
static void write_config(const char *path, const char *methods, const char *video)
{
    char text[4096];
    snprintf(text, sizeof text,
             "[data]\nskeleton = %s/data/cmu/subjects/07/07.asf\n"
             "train = %s/data/cmu/subjects/07/07_02.amc\n"
             "test = %s/data/cmu/subjects/07/07_01.amc\nfps = 30\n%s\n"
             "[output]\namc = false\n[video]\n%s\n",
             root, root, root, methods, video ? video : "enabled = false");
    write_file(path, text);
}

/* Runs config cfg into a fresh folder under each limit of limits (MB, 0
 * ends), checks every outcome as the file's comment says, and that the
 * last limit succeeds. expect: the outputs of a successful run, as
 * list_dir shows them. Returns how many runs failed cleanly (exit 1). */
static int sweep(const char *name, const char *cfg, const long *limits, const char *expect)
{
    char out[sizeof tmp + 64], log[sizeof tmp + 64];
    int failed = 0, st = -1;
    for (int i = 0; limits[i]; i++) {
        snprintf(out, sizeof out, "%s/%s-%ld", tmp, name, limits[i]);
        snprintf(log, sizeof log, "%s/%s-%ld.log", tmp, name, limits[i]);
        remove_tree(out);
        const char *args[] = { "-q", "-o", out, cfg, NULL };
        st = wait_exit(start_limited(limits[i], args, log), DEADLINE_S);
        /* the staging folder would be beside the output folder (stage.h) */
        char *text = slurp(log, NULL), *list = list_dir(out), *beside = list_dir(tmp);
        assert_non_null(text);
        if (!(st == 0 || st == 1 || st == 127) || strstr(beside, ".mocaprender.tmp-"))
            fprintf(stderr, "%s at %ld MB: status %d (%s), outputs \"%s\", output:\n%s\n", name,
                    limits[i], st, st == WAIT_TIMEOUT ? "hang" : st >= WAIT_SIGNALED ? "signal" : "exit",
                    list, text);
        assert_true(st != WAIT_TIMEOUT);
        assert_true(st < WAIT_SIGNALED);
        assert_null(strstr(beside, ".mocaprender.tmp-"));
        free(beside);
        if (st == 0) {
            assert_string_equal(list, expect);
        } else if (st == 1) {
            assert_non_null(strstr(text, "error: "));
            failed++;
        } else {
            assert_int_equal(st, 127);   /* the dynamic loader, before main */
            assert_non_null(strstr(text, "error while loading shared libraries"));
            assert_true(limits[i] <= 400);
        }
        free(text);
        free(list);
    }
    assert_int_equal(st, 0);   /* the generous limit */
    return failed;
}

static void test_sweep_without_video(void **state)
{
    (void)state;
    SKIP_UNLESS_LIMITS_WORK();
    char cfg[sizeof tmp + 32];
    snprintf(cfg, sizeof cfg, "%s/pca.ini", tmp);
    write_config(cfg, "[pca]\ndims = 2 5\n[kpca]\ndims = 5\n", NULL);
    static const long limits[] = { 300, 350, 400, 450, 500, 550, 600, 650, 700, 750, 800, 900,
                                   4096, 0 };
    int failed = sweep("pca", cfg, limits, "./../errors.csv/errors.json/errors.png/errors.svg/"
                                           "errors_angle.png/errors_angle.svg/manifest.json/report.html/results.xml/");
    assert_true(failed > 0);   /* the sweep did reach limits too small */
}

static void test_sweep_with_video(void **state)
{
    (void)state;
    SKIP_UNLESS_LIMITS_WORK();
    char cfg[sizeof tmp + 32];
    snprintf(cfg, sizeof cfg, "%s/video.ini", tmp);
    write_config(cfg, "[pca]\ndims = 2 5\n",
                 "enabled = true\npanels = original pca:2 pca:5\nwidth = 320\nheight = 180\n"
                 "fps = 10\n");
    static const long limits[] = { 400, 600, 700, 750, 800, 850, 900, 950, 1000, 1100, 1200,
                                   4096, 0 };
    int failed = sweep("video", cfg, limits,
                       "./../comparison.mp4/comparison_poster.png/errors.csv/errors.json/errors.png/errors.svg/"
                       "errors_angle.png/errors_angle.svg/manifest.json/report.html/results.xml/");
    assert_true(failed > 0);
}

/* Under a limit too small for OpenBLAS's own thread to map its buffer, even
 * --version must end: the library's exit handler would wait for that
 * thread forever. */
static void test_version_under_tight_limit(void **state)
{
    (void)state;
    SKIP_UNLESS_LIMITS_WORK();
    char log[sizeof tmp + 32];
    snprintf(log, sizeof log, "%s/tight-version.log", tmp);
    const char *args[] = { "--version", NULL };
    for (long mb = 400; mb <= 500; mb += 50) {
        int st = wait_exit(start_limited(mb, args, log), DEADLINE_S);
        char *text = slurp(log, NULL);
        assert_non_null(text);
        if (st != 0) fprintf(stderr, "--version at %ld MB: status %d, output:\n%s\n", mb, st, text);
        assert_int_equal(st, 0);
        assert_non_null(strstr(text, "mocaprender"));
        free(text);
    }
}

/* The staging folder of test_second_signal's run, and whether it holds
 * anything yet (its list has more than "./../"). */
static char staging[sizeof tmp + 128];
static int staging_has_files(void *arg)
{
    (void)arg;
    char *l = list_dir(staging);
    int n = 0;
    for (const char *p = l; *p; p++) n += *p == '/';
    free(l);
    return n > 2;
}

/* Two signals at once, before the run can react to the first: the process
 * is stopped, gets SIGTERM and SIGINT, and continues. It dies of the second
 * signal right away, and the staging folder is gone. */
static void test_second_signal(void **state)
{
    (void)state;
    char out[sizeof tmp + 32], cfg[sizeof out + 8], log[sizeof out + 8];
    snprintf(out, sizeof out, "%s/signal", tmp);
    snprintf(cfg, sizeof cfg, "%s.ini", out);
    snprintf(log, sizeof log, "%s.log", out);
    /* a video that takes seconds: 1280x720, 79 frames */
    write_config(cfg, "[pca]\ndims = 2\n",
                 "enabled = true\npanels = original pca:2\nwidth = 1280\nheight = 720\n");
    remove_tree(out);
    const char *args[] = { "-q", "-o", out, cfg, NULL };
    pid_t pid = spawn(&(spawn_desc){ .prog = bin, .args = args, .out = log, .err = log });
    snprintf(staging, sizeof staging, "%s/.signal.mocaprender.tmp-%ld", tmp, (long)pid);
    assert_true(wait_until(staging_has_files, NULL, DEADLINE_S));
    assert_int_equal(kill(pid, SIGSTOP), 0);
    assert_int_equal(kill(pid, SIGTERM), 0);
    assert_int_equal(kill(pid, SIGINT), 0);
    assert_int_equal(kill(pid, SIGCONT), 0);
    int st = wait_exit(pid, DEADLINE_S);
    /* killed by whichever of the two was handled second */
    assert_true(st == WAIT_SIGNALED + SIGINT || st == WAIT_SIGNALED + SIGTERM);
    assert_false(file_exists(staging));
    assert_false(file_exists(out)); /* never committed: no output folder */
}

int main(void)
{
    if (!getcwd(root, sizeof root) ||
        !env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin) ||
        !scratch_dir("ulimit", tmp, sizeof tmp))
        return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_version_under_tight_limit),
        cmocka_unit_test(test_sweep_without_video),
        cmocka_unit_test(test_sweep_with_video),
        cmocka_unit_test(test_second_signal),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
