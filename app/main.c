/* mocaprender: the program. Parses the command line, loads the config and
 * hands both to the pipeline; decides the exit status (0 success, 1 runtime
 * failure, 2 bad usage, config or input, 128 + signal number when stopped by
 * SIGINT (130) or SIGTERM (143)). */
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

/* The signal number of SIGINT/SIGTERM, 0 until one arrives: the pipeline
 * stops at the next frame or step and removes its temporary files, so an
 * interrupted run leaves nothing half-written behind; the exit status is then
 * 128 + the signal number, as a shell reports a process the signal killed. A
 * second signal kills at once (SA_RESETHAND). */
static volatile sig_atomic_t interrupted;

static void on_signal(int sig)
{
    interrupted = sig;
}

int main(int argc, char **argv)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sa.sa_flags = SA_RESETHAND;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);

    /* llvmpipe allocates and frees megabytes per frame; glibc's heap
     * trimming makes that 2-3.6x slower (see TOOLCHAIN.md) */
    mallopt(M_TRIM_THRESHOLD, 256 << 20);

    cli_opts o;
    mr_err err = {0};
    if (cli_parse(argc, argv, &o, &err) < 0) {
        fprintf(stderr, "%s\n", err.msg);
        return mr_err_exit_status(err.code);
    }
    if (o.action == CLI_HELP) {
        cli_usage(stdout);
        return 0;
    }
    if (o.action == CLI_VERSION) {
        cli_version(stdout);
        return 0;
    }
    if (o.action == CLI_CONFIG_REFERENCE) {
        if (cfg_write_reference(stdout) < 0) {
            mr_err_set(&err, MR_EIO, "mocaprender", 0,
                       "cannot write the configuration reference: %s", strerror(errno));
            fprintf(stderr, "%s\n", err.msg);
            return mr_err_exit_status(err.code);
        }
        return 0;
    }

    cfg c;
    if (cfg_load(o.config, &c, &err) < 0) {
        fprintf(stderr, "%s\n", err.msg);
        return mr_err_exit_status(err.code);
    }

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
    if (rc < 0) {
        fprintf(stderr, "%s\n", err.msg);
        return rc == MR_EINTR && interrupted ? 128 + interrupted : mr_err_exit_status(rc);
    }
    return 0;
}
