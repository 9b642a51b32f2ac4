/* bench_study: the whole study, `mocaprender -q -o DIR configs/study.ini`
 * (11 folds, both encodings, baselines, PCA, kernel PCA with three
 * pre-images and sigma = 10, Isomap, the inner-CV parameter search), run
 * once as a child process: wall-clock time against the target of three
 * minutes, and the child's CPU time (user + system, from wait4), which the
 * other jobs on a shared machine disturb less. Also prints the load average
 * at the start. Run from the repository root (make bench); the binary is
 * $MR_BIN, scratch output goes to $MR_BENCH_TMP/study. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int main(void)
{
    const char *bin = getenv("MR_BIN");
    const char *tmp = getenv("MR_BENCH_TMP");
    if (!bin || !*bin)
        bin = "out/bin/mocaprender";
    if (!tmp || !*tmp)
        tmp = "out/bench-tmp";
    char out[512];
    snprintf(out, sizeof out, "%s/study", tmp);
    double load[3] = {0};
    if (getloadavg(load, 3) < 0)
        load[0] = -1;
    double t0 = now();
    pid_t pid = fork();
    if (pid < 0) {
        perror("fork");
        return 1;
    }
    if (pid == 0) {
        execl(bin, bin, "-q", "-o", out, "configs/study.ini", (char *)NULL);
        perror(bin);
        _exit(127);
    }
    int st = 0;
    struct rusage ru;
    if (wait4(pid, &st, 0, &ru) < 0) {
        perror("wait4");
        return 1;
    }
    double wall = now() - t0;
    if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) {
        fprintf(stderr, "bench_study: %s configs/study.ini failed (status %d)\n", bin,
                WIFEXITED(st) ? WEXITSTATUS(st) : -1);
        return 1;
    }
    double cpu = (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec +
                 (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec;
    printf("study (configs/study.ini: 11 folds x 2 encodings, 3 baselines + 6 methods x 5 dims, "
           "inner-CV search)\n");
    printf("  load average at start     %.2f\n", load[0]);
    printf("  wall clock                %8.1f s   target < 180 s: %s\n", wall,
           wall < 180 ? "PASS" : "MISS");
    printf("  CPU (user + system)       %8.1f s   (%.2f cores busy on average)\n", cpu,
           cpu / wall);
    printf("  tables in %s/study.csv\n", out);
    return 0;
}
