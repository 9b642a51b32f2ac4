/* mocaprender: the program. Parses the command line, loads the config and
 * hands both to the pipeline; decides the exit status (0 success, 1 runtime
 * failure, 2 bad usage, config or input, 128 + signal number when stopped by
 * SIGHUP (129), SIGINT (130) or SIGTERM (143)). */
#include <errno.h>
#include <malloc.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "app/cfg.h"
#include "app/cli.h"
#include "core/err.h"
#include "app/pipeline.h"

/* The signal number of SIGINT, SIGTERM or SIGHUP (a closed terminal or a
 * dropped ssh connection), 0 until one arrives: the pipeline stops at the
 * next frame or step and removes its temporary files, so an interrupted run
 * leaves nothing half-written behind; the exit status is then 128 + the
 * signal number, as a shell reports a process the signal killed. A second
 * signal kills at once (SA_RESETHAND). */
static volatile sig_atomic_t interrupted;

static void on_signal(int sig)
{
    interrupted = sig;
}

static void catch_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    /* no SA_RESTART: an open() or read() blocked on a FIFO or a terminal
     * returns (EINTR), so the signal is acted on */
    sa.sa_flags = SA_RESETHAND;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
    /* A file over the size limit (ulimit -f): the write then fails with
     * EFBIG ("File too large") and is reported like a full disk, the
     * staging folder removed, instead of SIGXFSZ killing the run. */
    signal(SIGXFSZ, SIG_IGN);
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

    pipeline_opts po = {
        .out_dir = o.out_dir,
        .dry_run = o.dry_run,
        .verbosity = o.verbosity,
        .progress = isatty(2) && o.verbosity >= 0,
        .log = stderr,
        .cancel = &interrupted,
    };
    int rc = pipeline_run(&c, &po, &err);
    cfg_free(&c);
    return rc < 0 ? fail(rc, &err) : 0;
}
