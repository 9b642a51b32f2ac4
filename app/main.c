/* mocaprender: the program. Parses the command line, loads the config and
 * hands both to the pipeline; decides the exit status (0 success, 1 runtime
 * failure, 2 bad usage, config or input, 128 + signal number when stopped by
 * SIGHUP (129), SIGINT (130) or SIGTERM (143)). */
#include <errno.h>
#include <fcntl.h>
#include <malloc.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/syscall.h>
#include <unistd.h>

#include "app/cfg.h"
#include "app/cli.h"
#include "core/err.h"
#include "app/pipeline.h"
#include "app/units.h"
#include "analysis/la.h"

/* The signal number of SIGINT, SIGTERM or SIGHUP (a closed terminal or a
 * dropped ssh connection), 0 until one arrives: the pipeline stops at the
 * next frame or step and removes its temporary files, so an interrupted run
 * leaves nothing half-written behind; the exit status is then 128 + the
 * signal number, as a shell reports a process the signal killed. A second
 * signal, when the run did not stop (stuck in a library), removes the
 * staging folder and kills at once (second_signal). */
static volatile sig_atomic_t interrupted;

/* The run's staging folder (stage.h), for second_signal: "" until the
 * pipeline has made it and copied its path here. */
static char staging[4096];

/* Removes what the folder open as fd holds, with async-signal-safe calls
 * only (no opendir: it allocates): getdents64, unlinkat, openat. Entries
 * are read again until a pass removes nothing, as removing while reading
 * may skip some. depth bounds the recursion. */
static void clear_dir(int fd, int depth)
{
    char buf[4096];
    for (int pass = 0, removed = 1; removed && pass < 64; pass++) {
        removed = 0;
        lseek(fd, 0, SEEK_SET);
        long n;
        while ((n = syscall(SYS_getdents64, fd, buf, sizeof buf)) > 0) {
            for (long off = 0; off < n;) {
                const char *e = buf + off;   /* ino 8, off 8, reclen 2, type 1, name */
                unsigned short reclen;
                memcpy(&reclen, e + 16, sizeof reclen);
                off += reclen;
                const char *name = e + 19;
                if (name[0] == '.' && (!name[1] || (name[1] == '.' && !name[2]))) continue;
                int sub = unlinkat(fd, name, 0) == 0 || depth > 16 ? -1
                          : openat(fd, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW);
                if (sub >= 0) {
                    clear_dir(sub, depth + 1);
                    close(sub);
                    unlinkat(fd, name, AT_REMOVEDIR);
                }
                removed = 1;
            }
        }
    }
}

/* A second SIGINT / SIGTERM / SIGHUP: the first only asked the run to stop at its
 * next frame or step, and it has not (a library call that does not return,
 * or the user insists). Removes the staging folder, then dies of the signal
 * (default action, raised again: pending until this handler returns). */
static void second_signal(int sig)
{
    /* The folder is first renamed: the run's threads, still going, make
     * their files by path, so from here on they cannot add one to it (a
     * file already open has no name once removed). Then it is cleared,
     * again should a file have been added all the same. */
    static char gone[sizeof staging + 8];
    const char *dir = staging;
    size_t n = strlen(staging);
    if (n && n + sizeof ".gone" <= sizeof gone) {
        memcpy(gone, staging, n);
        memcpy(gone + n, ".gone", sizeof ".gone");
        if (rename(staging, gone) == 0)
            dir = gone;
    }
    for (int i = 0; dir[0] && i < 4 && rmdir(dir) != 0; i++) {
        int fd = open(dir, O_RDONLY | O_DIRECTORY | O_NOFOLLOW);
        if (fd < 0) break;
        clear_dir(fd, 0);
        close(fd);
    }
    signal(sig, SIG_DFL);
    raise(sig);
}

/* Signals handled so far: lock-free, so of two arriving at once on two
 * threads exactly one is the second. */
static atomic_int nsignals;

static void on_signal(int sig)
{
    if (atomic_fetch_add(&nsignals, 1) > 0) {
        second_signal(sig);
        return;
    }
    interrupted = sig;
}

/* An exit handler, run before the libraries' own (on_exit: glibc; it sees
 * the exit status). Under an address-space limit too tight for OpenBLAS, its
 * thread may be retrying its buffer forever, and OpenBLAS's exit handler
 * would wait for that thread: then leave without the libraries' handlers. */
static void leave(int status, void *arg)
{
    (void)arg;
    if (la_exit_would_hang()) {
        fflush(NULL);
        _exit(status);
    }
}

static void catch_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    /* no SA_RESTART: an open() or read() blocked on a terminal returns
     * (EINTR), so the signal is acted on; no SA_RESETHAND: a second signal
     * comes here too (second_signal) */
    sa.sa_flags = 0;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
    /* A file over the size limit (ulimit -f): the write then fails with
     * EFBIG ("File too large") and is reported like a full disk, the
     * staging folder removed, instead of SIGXFSZ killing the run. */
    signal(SIGXFSZ, SIG_IGN);
    on_exit(leave, NULL);
}

/* A step's failure with code, its message printed; returns the exit
 * status: 128 + the signal when one arrived, whatever the step failed with
 * (a signal that interrupts the config's open() or read() makes it fail
 * with EINTR), else code's. */
static int fail(int code, mr_err *err)
{
    if (interrupted && code != MR_EINTR)
        mr_err_set(err, MR_EINTR, NULL, 0, "interrupted");
    fprintf(stderr, "%s\n", err->msg);
    return interrupted ? 128 + interrupted : mr_err_exit_status(code);
}

/* Exit status 0 only when stdout took the whole text of what (--help,
 * --version, --config-reference): a failed write (a full disk, /dev/full)
 * is a runtime failure (1) with a message, not a silent success. errno is
 * 0 before the text is printed, so a failed write's errno is still in it. */
static int close_stdout(const char *what, mr_err *err)
{
    int bad = ferror(stdout), e = errno;
    if (fclose(stdout) != 0) {
        if (!bad)
            e = errno;
        bad = 1;
    }
    if (!bad)
        return 0;
    mr_err_set(err, MR_EIO, "mocaprender", 0, "cannot write %s: %s", what,
               strerror(e ? e : EIO));
    return fail(MR_EIO, err);
}

int main(int argc, char **argv)
{
    catch_signals();

    /* llvmpipe allocates and frees megabytes per frame; glibc's heap
     * trimming makes that 2-3.6x slower (see TOOLCHAIN.md) */
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
    /* Setting the trim threshold freezes glibc's mmap threshold at 128 KB,
     * so every matrix above it was a fresh mmap, zeroed page by page, and
     * returned on free: a study fold's kernel and distance matrices faulted
     * in again and again (3.84 million minor faults, 26 s of system time in
     * the study; a kernel PCA unit with the learned pre-image 189,000 faults,
     * 4.0 s, against 8,000 and 2.3 s with this). Up to 32 MB (glibc's
     * largest) they now come from the heap and are reused; larger ones
     * (the big sets' blocks) are still mapped and returned. */
    mallopt(M_MMAP_THRESHOLD, 32 << 20);

    cli_opts o;
    mr_err err = {0};
    if (cli_parse(argc, argv, &o, &err) < 0)
        return fail(err.code, &err);
    errno = 0;
    if (o.action == CLI_HELP) {
        cli_usage(stdout);
        return close_stdout("the help text", &err);
    }
    if (o.action == CLI_VERSION) {
        cli_version(stdout);
        return close_stdout("the version", &err);
    }
    if (o.action == CLI_CONFIG_REFERENCE) {
        cfg_write_reference(stdout); /* its failure is in ferror(stdout) */
        return close_stdout("the configuration reference", &err);
    }

    cfg c;
    if (cfg_load(o.config, &c, &err) < 0)
        return fail(err.code, &err);
    if (o.action == CLI_LIST_UNITS) {
        units_print(&c, stdout);
        cfg_free(&c);
        return close_stdout("the units", &err);
    }

    pipeline_opts po = {
        .out_dir = o.out_dir,
        .dry_run = o.dry_run,
        .verbosity = o.verbosity,
        .progress = isatty(2) && o.verbosity >= 0,
        .out = stdout, /* the results table; everything else on stderr */
        .log = stderr,
        .cancel = &interrupted,
        .staging_path = staging,
        .staging_cap = sizeof staging,
        .baseline = o.baseline,
        .tol_set = o.tolerance,
        .tol_abs = o.tol_abs,
        .tol_rel = o.tol_rel,
        .shard_k = o.shard_k,
        .shard_n = o.shard_n,
        .parts = o.parts,
        .nparts = o.nparts,
    };
    /* Under an address-space limit: fail now, not hang in BLAS later. */
    int rc = o.dry_run || o.nparts ? 0 : la_prepare(c.study.enabled ? c.study.threads : 1, 0, &err);
    if (rc == 0)
        rc = pipeline_run(&c, &po, &err);
    cfg_free(&c);
    if (rc < 0 && (rc != MR_EREGRESS || interrupted))
        return fail(rc, &err);
    if (rc == MR_EREGRESS) /* the run succeeded, its outputs are in place: exit status 3 */
        fprintf(stderr, "%s\n", err.msg);
    errno = 0; /* a failed write of the table: in ferror(stdout), or fclose's errno */
    int st = close_stdout("the results table", &err);
    return st ? st : mr_err_exit_status(rc);
}
