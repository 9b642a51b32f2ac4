/* Signals, limits and degenerate input through the real binary: whatever
 * stops a run, it ends with the documented exit status and leaves nothing
 * behind.
 *
 *   - SIGXFSZ: a file size limit (RLIMIT_FSIZE, `ulimit -f`) the outputs
 *     exceed: exit 1, "File too large" naming the file, no output folder;
 *   - SIGHUP in the middle of a run: exit 129, earlier outputs untouched,
 *     no staging folder;
 *   - a dry run signalled while it blocks opening its config (a FIFO no one
 *     writes): exit 143; a dry run signalled at any point before it ends
 *     (its stderr a full pipe, so it cannot end before the test lets it):
 *     exit 143;
 *   - --help, --version and --config-reference into /dev/full: exit 1 and
 *     a message;
 *   - a training motion whose frames are all one pose: exit 2 and the same
 *     message for pca, kpca, kpca with the linear kernel and isomap.
 *
 * Nothing waits a fixed time: the tests poll (with a deadline) for what the
 * child shows in /proc, or hold it on a full pipe until they let it go.
 *
 * $MR_TEST_BIN: the binary; scratch files under $MR_TEST_TMP/signals. Runs
 * from the repository root; Linux (/proc). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include "tests/common/testutil.h"

static char root[512];
static char tmp[sizeof root + 200];
static char bin[sizeof root + 200];

/* ---- running the binary --------------------------------------------------- */

/* What launch starts: bin with args; stdout and stderr both into the file
 * log, or onto the descriptor fd when log is NULL; with a file size limit
 * of fsize bytes when fsize > 0. */
typedef struct child {
    const char *const *args;  /* NULL-terminated */
    const char *log;
    int fd;
    long fsize;
} child;

/* fork and exec by hand: spawn (tests/common) cannot set a resource limit
 * or hand the child a pipe. The child exits 126 when its set-up fails, 127
 * when exec does. */
static pid_t launch(const child *c)
{
    const char *argv[16] = {bin};
    int n = 1;
    for (; c->args[n - 1] && n < 15; n++)
        argv[n] = c->args[n - 1];
    argv[n] = NULL;
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid > 0)
        return pid;
    int fd = c->log ? open(c->log, O_WRONLY | O_CREAT | O_TRUNC, 0666) : c->fd;
    struct rlimit rl = { .rlim_cur = (rlim_t)c->fsize, .rlim_max = (rlim_t)c->fsize };
    if (fd < 0 || dup2(fd, 1) < 0 || dup2(fd, 2) < 0 ||
        (c->fsize > 0 && setrlimit(RLIMIT_FSIZE, &rl) < 0))
        _exit(126);
    execv(bin, (char *const *)argv);
    _exit(127);
}

/* 1 when the process pid has its handler for signal sig installed (its
 * SigCgt mask in /proc). */
typedef struct probe {
    pid_t pid;
    int sig;
} probe;

static int caught(void *arg)
{
    const probe *p = arg;
    char path[64], line[256];
    snprintf(path, sizeof path, "/proc/%ld/status", (long)p->pid);
    FILE *f = fopen(path, "r");
    if (!f)
        return 0;
    int has = 0;
    while (fgets(line, sizeof line, f)) {
        unsigned long long mask;
        if (sscanf(line, "SigCgt: %llx", &mask) == 1)
            has = (int)((mask >> (p->sig - 1)) & 1);
    }
    fclose(f);
    return has;
}

/* A pipe with its buffer full: whoever writes to fds[1] blocks until the
 * other end is read. */
static void full_pipe(int fds[2])
{
    assert_int_equal(pipe(fds), 0);
    int fl = fcntl(fds[1], F_GETFL);
    assert_int_equal(fcntl(fds[1], F_SETFL, fl | O_NONBLOCK), 0);
    char junk[4096];
    memset(junk, '#', sizeof junk);
    while (write(fds[1], junk, sizeof junk) > 0 || errno == EINTR)
        ;
    assert_int_equal(errno, EAGAIN);
    /* one byte at a time until not even that fits */
    while (write(fds[1], junk, 1) == 1)
        ;
    assert_int_equal(fcntl(fds[1], F_SETFL, fl), 0);
}

/* Everything left to read on fd until every writer closed it, the filler
 * of full_pipe skipped, as a new string. */
static char *drain(int fd)
{
    size_t len = 0, cap = 1 << 16;
    char *s = malloc(cap);
    assert_non_null(s);
    for (;;) {
        if (len + 4096 + 1 > cap)
            assert_non_null(s = realloc(s, cap *= 2));
        ssize_t got = read(fd, s + len, 4096);
        if (got < 0 && errno == EINTR)
            continue;
        if (got <= 0)
            break;
        len += (size_t)got;
    }
    s[len] = 0;
    size_t skip = strspn(s, "#");
    memmove(s, s + skip, len - skip + 1);
    return s;
}

/* Runs bin with args, its stderr a full pipe; once it has its handler for
 * sig (and, when stage_of names a folder, its staging folder exists in
 * there) sends sig, then lets it go on. Returns the exit status; its output
 * in *out (caller frees). */
static int signal_held(const char *const *args, int sig, const char *stage_of, char **out)
{
    int fds[2];
    full_pipe(fds);
    pid_t pid = launch(&(child){ .args = args, .fd = fds[1] });
    close(fds[1]);
    probe p = { .pid = pid, .sig = sig };
    int ready = wait_until(caught, &p, 60);
    if (ready && stage_of) {
        char st[sizeof tmp + 300];
        snprintf(st, sizeof st, "%s/.%s.mocaprender.tmp-%ld", tmp, strrchr(stage_of, '/') + 1,
                 (long)pid);
        ready = wait_for_path(st, 60);
    }
    if (ready)
        kill(pid, sig);
    *out = drain(fds[0]);
    close(fds[0]);
    int status = wait_exit(pid, 60);
    if (!ready)
        fprintf(stderr, "the run never got ready for signal %d (status %d):\n%s\n", sig,
                status, *out);
    assert_true(ready);
    return status;
}

/* The run ended with status want and said it was interrupted. */
static void assert_interrupted(const char *what, int st, int want, const char *out)
{
    if (st != want || !strstr(out, "error: interrupted"))
        fprintf(stderr, "%s: status %d (want %d), output:\n%s\n", what, st, want, out);
    assert_int_equal(st, want);
    assert_non_null(strstr(out, "error: interrupted"));
}

/* ---- configs ---------------------------------------------------------------- */

/* A config training on train (absolute, or relative to the repository
 * root), testing on 07_01 at 30 fps, with the method sections methods and
 * output into out_dir, no video. The [data] train key is on line 3. */
static void write_config(const char *path, const char *train, const char *methods,
                         const char *out_dir)
{
    char text[4096];
    snprintf(text, sizeof text,
             "[data]\nskeleton = %s/data/cmu/subjects/07/07.asf\ntrain = %s%s%s\n"
             "test = %s/data/cmu/subjects/07/07_01.amc\nfps = 30\n%s\n"
             "[output]\ndir = %s\n[video]\nenabled = false\n",
             root, train[0] == '/' ? "" : root, train[0] == '/' ? "" : "/", train, root, methods,
             out_dir);
    write_file(path, text);
}

/* A case's scratch files: <tmp>/<name>.ini, <name>_out/, <name>.log. */
typedef struct scratch {
    char cfg[sizeof tmp + 64], out[sizeof tmp + 64], log[sizeof tmp + 64];
} scratch;

static scratch scratch_of(const char *name)
{
    scratch s;
    snprintf(s.cfg, sizeof s.cfg, "%s/%s.ini", tmp, name);
    snprintf(s.out, sizeof s.out, "%s/%s_out", tmp, name);
    snprintf(s.log, sizeof s.log, "%s/%s.log", tmp, name);
    return s;
}

/* The case's config: PCA at r = 2, 3 trained on 07_02. */
static scratch walk_case(const char *name)
{
    scratch s = scratch_of(name);
    write_config(s.cfg, "data/cmu/subjects/07/07_02.amc", "[pca]\ndims = 2 3", s.out);
    return s;
}

/* ---- SIGXFSZ ---------------------------------------------------------------- */

static void test_file_size_limit(void **state)
{
    (void)state;
    /* each reconstructed AMC is about 80 KB; `ulimit -f 50` allows 50 KiB */
    scratch s = walk_case("fsize");
    const char *args[] = {"-q", s.cfg, NULL};
    int st = wait_exit(launch(&(child){ .args = args, .log = s.log, .fsize = 50 * 1024 }), 60);
    char *out = slurp(s.log, NULL);
    if (st != 1)
        fprintf(stderr, "file size limit: status %d, output:\n%s\n", st, out);
    assert_int_equal(st, 1);
    assert_non_null(strstr(out, ".amc: error: "));
    assert_non_null(strstr(out, "File too large"));
    assert_false(file_exists(s.out)); /* the run made it, and removed it */
    free(out);
}

/* ---- SIGHUP ------------------------------------------------------------------ */

static void test_sighup(void **state)
{
    (void)state;
    scratch s = walk_case("hup");
    char keep[sizeof s.out + 16];
    snprintf(keep, sizeof keep, "%s/notes.txt", s.out);
    assert_int_equal(make_dirs(s.out), 0);
    write_file(keep, "a user's file\n");
    /* held on its first line of output (the plan, after the analysis,
     * before the table, the plot and the commit) */
    const char *args[] = {s.cfg, NULL};
    char *out;
    int st = signal_held(args, SIGHUP, s.out, &out);
    char *list = list_dir(s.out), *kept = slurp(keep, NULL);
    assert_interrupted("SIGHUP", st, 129, out);
    assert_string_equal(list, "./../notes.txt/");
    assert_string_equal(kept, "a user's file\n");
    char *beside = list_dir(tmp); /* the staging folder goes beside the output folder */
    assert_null(strstr(beside, ".hup_out.mocaprender.tmp-"));
    free(beside);
    free(out);
    free(list);
    free(kept);
}

/* ---- dry runs ---------------------------------------------------------------- */

/* A FIFO as the config (a dry run): refused at once as not a file, exit 2,
 * never blocked in open() waiting for a writer (nobody opens its write end:
 * a run that blocked would be killed by wait_exit's timeout instead). */
static void test_dry_run_fifo_config(void **state)
{
    (void)state;
    scratch s = scratch_of("fifo");
    unlink(s.cfg);
    assert_int_equal(mkfifo(s.cfg, 0666), 0);
    const char *args[] = {"-n", s.cfg, NULL};
    pid_t pid = launch(&(child){ .args = args, .log = s.log });
    int st = wait_exit(pid, 60);
    char *out = slurp(s.log, NULL);
    if (st != 2 || !strstr(out, "FIFO"))
        fprintf(stderr, "FIFO config: status %d (want 2), output:\n%s\n", st, out);
    assert_int_equal(st, 2);
    assert_non_null(strstr(out, "not a file"));
    free(out);
}

/* Signalled before its end (it cannot end: its plan goes to a full pipe):
 * exit 143, not 0. */
static void test_dry_run_signalled(void **state)
{
    (void)state;
    scratch s = walk_case("dry");
    const char *args[] = {"-n", s.cfg, NULL};
    char *out;
    int st = signal_held(args, SIGTERM, NULL, &out);
    assert_interrupted("dry run", st, 143, out);
    assert_false(file_exists(s.out));
    free(out);
}

/* ---- stdout that cannot be written ------------------------------------------ */

static void test_stdout_full(void **state)
{
    (void)state;
    if (access("/dev/full", W_OK) != 0)
        skip();
    static const struct { const char *arg, *what; } cases[] = {
        {"--help", "the help text"},
        {"--version", "the version"},
        {"--config-reference", "the configuration reference"},
    };
    scratch s = scratch_of("full");
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const char *args[] = {cases[i].arg, NULL};
        int st = spawn_wait(&(spawn_desc){ .prog = bin, .args = args, .out = "/dev/full",
                                           .err = s.log }, 60);
        char *out = slurp(s.log, NULL), want[200];
        snprintf(want, sizeof want, "mocaprender: error: cannot write %s: No space left on device",
                 cases[i].what);
        if (st != 1 || !strstr(out, want))
            fprintf(stderr, "%s > /dev/full: status %d, stderr:\n%s\n", cases[i].arg, st, out);
        assert_int_equal(st, 1);
        assert_non_null(strstr(out, want));
        free(out);
    }
}

/* ---- a training set of one pose ----------------------------------------------- */

/* 07_02.amc's header and first frame, the frame repeated as frames 1..n. */
static void write_still_amc(const char *path, int n)
{
    char src[sizeof root + 64];
    snprintf(src, sizeof src, "%s/data/cmu/subjects/07/07_02.amc", root);
    char *amc = slurp(src, NULL);
    assert_non_null(amc);
    char *f1 = strstr(amc, "\n1\n"), *f2 = strstr(amc, "\n2\n");
    assert_non_null(f1);
    assert_non_null(f2);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "%.*s\n", (int)(f1 - amc), amc);
    for (int i = 1; i <= n; i++)
        fprintf(f, "%d\n%.*s\n", i, (int)(f2 - (f1 + 3)), f1 + 3);
    assert_int_equal(fclose(f), 0);
    free(amc);
}

static void test_identical_training_poses(void **state)
{
    (void)state;
    static const char *const methods[] = {
        "[pca]\ndims = 2", "[kpca]\ndims = 2", "[kpca]\ndims = 2\nkernel = linear",
        "[isomap]\ndims = 2",
    };
    scratch s = scratch_of("still");
    char amc[sizeof tmp + 32];
    snprintf(amc, sizeof amc, "%s/still.amc", tmp);
    write_still_amc(amc, 60);
    for (size_t i = 0; i < sizeof methods / sizeof methods[0]; i++) {
        write_config(s.cfg, amc, methods[i], s.out);
        const char *args[] = {"-q", s.cfg, NULL};
        int st = spawn_wait(&(spawn_desc){ .prog = bin, .args = args, .out = s.log,
                                           .err = s.log }, 60);
        char *out = slurp(s.log, NULL), want[sizeof s.cfg + 200];
        /* 60 frames at 120 fps, resampled to 30 fps: 15 poses */
        snprintf(want, sizeof want, "%s:3: error: [data] train: the 15 training poses are all "
                 "identical", s.cfg);
        if (st != 2 || !strstr(out, want))
            fprintf(stderr, "%s on one pose: status %d, output:\n%s\n", methods[i], st, out);
        assert_int_equal(st, 2);
        assert_non_null(strstr(out, want));
        assert_false(file_exists(s.out));
        free(out);
    }
}

int main(void)
{
    if (!getcwd(root, sizeof root) ||
        !env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin) ||
        !scratch_dir("signals", tmp, sizeof tmp))
        return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_file_size_limit),
        cmocka_unit_test(test_sighup),
        cmocka_unit_test(test_dry_run_fifo_config),
        cmocka_unit_test(test_dry_run_signalled),
        cmocka_unit_test(test_stdout_full),
        cmocka_unit_test(test_identical_training_poses),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
