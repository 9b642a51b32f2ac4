/* Test-only fault injection for the mocaprender-fault binary (the
 * Makefile links it from the same objects as mocaprender, with
 * -Wl,--wrap=... for every function below, so no production source knows
 * about it). Driven by the environment:
 *
 *   MR_FAULT_ALLOC=n     the n-th allocation made by mocaprender's own code
 *                        (malloc, calloc, realloc, strdup, strndup,
 *                        aligned_alloc) fails with ENOMEM; counted from 1
 *   MR_FAULT_COUNT=path  at exit, write the number of allocations made
 *   MR_FAULT_NAN=recon   every reconstruction gets a NaN in its first value
 *   MR_FAULT_NAN=error   every position error comes out NaN
 *   MR_FAULT_TRACE=1     print a backtrace of the allocation made to fail
 *   MR_FAULT_SITES=path  at exit, write one line per allocation made (up to
 *                        SITES_MAX): "n site stack", site the caller's
 *                        address and stack a hash of the whole call stack,
 *                        both as offsets in their module (module+0xoffset,
 *                        for addr2line), so two runs of one binary compare:
 *                        which call sites, and which paths to them, a sweep
 *                        along this run reaches (tests/fault/sites.sh)
 *   MR_FAULT_SWEEP=lo:hi:step:dir  or  MR_FAULT_SWEEP=@file:dir
 *                        a sweep: the process forks one run of the program
 *                        per n in lo, lo + step, ... <= hi (or per n listed
 *                        in file, whitespace-separated; up to SWEEP_MAX
 *                        runs) (two at a time), each with
 *                        MR_FAULT_ALLOC=n, in the folder dir/n (made here;
 *                        stdout and stderr to dir/n/log, the allocation
 *                        count to dir/n/count), and writes "n status cpu"
 *                        lines to dir/sweep.txt (status: the exit code, or
 *                        1000 + 128 + the signal; cpu: the run's user +
 *                        system seconds); it never runs main itself. The
 *                        fork comes after the shared libraries are loaded,
 *                        which is most of a small run's start-up time.
 *
 * Libraries (libc internals, OpenBLAS, Mesa, FFmpeg, cJSON, inih) allocate
 * through their own references to malloc, which --wrap does not touch.
 * The counter is atomic: the video's render and encode threads allocate
 * too. */
#define _GNU_SOURCE /* dladdr */
#include <dlfcn.h>
#include <errno.h>
#include <stdint.h>
#include <execinfo.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "analysis/metrics.h"
#include "analysis/reducer.h"

/* The linker's names for each wrapped function: __real_x is the original,
 * __wrap_x (below) what the program calls instead. */
#define DECLARE_WRAP(ret, name, params) ret __real_##name params; ret __wrap_##name params;
DECLARE_WRAP(void *, malloc, (size_t n))
DECLARE_WRAP(void *, calloc, (size_t n, size_t m))
DECLARE_WRAP(void *, realloc, (void *p, size_t n))
DECLARE_WRAP(char *, strdup, (const char *s))
DECLARE_WRAP(char *, strndup, (const char *s, size_t n))
DECLARE_WRAP(void *, aligned_alloc, (size_t a, size_t n))
DECLARE_WRAP(void, metrics_positions, (const double *P, const double *Q, int nframes, int njoints,
                                       double *rms, double *mean))
DECLARE_WRAP(int, reducer_reconstruct, (const reducer *r, int rr, const double *Y, int ldy, int n,
                                        double *Xhat, int ldxh, mr_err *err))
#undef DECLARE_WRAP

static long fail_at = -1;
static long count;
static const char *count_path;
static const char *nan_mode;

/* MR_FAULT_SITES: the caller and a hash of the call stack of allocation
 * n at sites[n - 1] (the counter hands each thread its own n). */
#define SITES_MAX 65536
static const char *sites_path;
static struct site { void *caller; uint64_t stack; } sites[SITES_MAX];

/* An address as "module+0xoffset" (the module's base subtracted, so it
 * is the same in every run of the binary). */
static void print_addr(FILE *f, void *a)
{
    Dl_info di;
    if (dladdr(a, &di) && di.dli_fname)
        fprintf(f, "%s+0x%lx", di.dli_fname, (unsigned long)((char *)a - (char *)di.dli_fbase));
    else
        fprintf(f, "?+%p", a);
}

/* The call stack's frames as module offsets, hashed (FNV-1a). */
__attribute__((noinline)) static uint64_t stack_hash(void)
{
    void *bt[48];
    int n = backtrace(bt, 48);
    uint64_t h = 1469598103934665603u;
    for (int i = 2; i < n; i++) { /* past stack_hash and fail_now */
        Dl_info di;
        uintptr_t off = (uintptr_t)bt[i];
        if (dladdr(bt[i], &di))
            off -= (uintptr_t)di.dli_fbase;
        for (int b = 0; b < 8; b++)
            h = (h ^ ((off >> (8 * b)) & 0xff)) * 1099511628211u;
    }
    return h;
}

static void report(void)
{
    long made = __atomic_load_n(&count, __ATOMIC_SEQ_CST);
    if (count_path) {
        FILE *f = fopen(count_path, "w");
        if (f) {
            fprintf(f, "%ld\n", made);
            fclose(f);
        }
    }
    FILE *f = sites_path ? fopen(sites_path, "w") : NULL;
    if (!f)
        return;
    for (long i = 0; i < made && i < SITES_MAX; i++) {
        fprintf(f, "%ld ", i + 1);
        print_addr(f, sites[i].caller);
        fprintf(f, " %016llx\n", (unsigned long long)sites[i].stack);
    }
    fclose(f);
}

static char child_count[4096];

/* The n of a sweep, from its spec: "lo:hi:step:dir" or "@file:dir". */
#define SWEEP_MAX 65536
static long sweep_ns[SWEEP_MAX];

static int sweep_list(const char *spec, char *dir)
{
    long lo, hi, step;
    int n = 0;
    char file[3000];
    if (spec[0] == '@') {
        if (sscanf(spec, "@%2999[^:]:%2999s", file, dir) != 2)
            _exit(97);
        FILE *f = fopen(file, "r");
        if (!f)
            _exit(97);
        while (n < SWEEP_MAX && fscanf(f, "%ld", &sweep_ns[n]) == 1)
            n++;
        fclose(f);
        return n;
    }
    if (sscanf(spec, "%ld:%ld:%ld:%2999s", &lo, &hi, &step, dir) != 4 || step < 1 ||
        (hi - lo) / step >= SWEEP_MAX)
        _exit(97);
    for (long v = lo; v <= hi; v += step)
        sweep_ns[n++] = v;
    return n;
}

/* Returns in a child (set up for its n); the parent exits when done. */
static void sweep(const char *spec)
{
    char dir[3000];
    int nns = sweep_list(spec, dir), at = 0;
    char res[3100];
    snprintf(res, sizeof res, "%s/sweep.txt", dir);
    FILE *out = fopen(res, "w");
    if (!out)
        _exit(96);
    pid_t pids[2] = {0, 0};
    long ns[2] = {0, 0};
    for (;;) {
        for (int j = 0; j < 2 && at < nns; j++) {
            if (pids[j])
                continue;
            long next = sweep_ns[at++];
            char d[3100];
            snprintf(d, sizeof d, "%s/%ld", dir, next);
            mkdir(d, 0777);
            fflush(out);
            pid_t pid = fork();
            if (pid < 0)
                _exit(95);
            if (pid == 0) {
                fclose(out);
                char log[3200];
                snprintf(log, sizeof log, "%s/log", d);
                snprintf(child_count, sizeof child_count, "%s/count", d);
                if (chdir(d) != 0 || !freopen(log, "w", stderr) || dup2(2, 1) < 0)
                    _exit(94);
                fail_at = next;
                count = 0;
                count_path = child_count;
                return;
            }
            pids[j] = pid;
            ns[j] = next;
        }
        if (!pids[0] && !pids[1])
            break;
        int st;
        struct rusage ru;
        pid_t w = wait4(-1, &st, 0, &ru);
        double cpu = (double)(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
                     1e-6 * (double)(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
        for (int j = 0; j < 2; j++)
            if (pids[j] && pids[j] == w) {
                fprintf(out, "%ld %d %.3f\n", ns[j],
                        WIFEXITED(st) ? WEXITSTATUS(st) : 1128 + WTERMSIG(st), cpu);
                pids[j] = 0;
            }
    }
    fclose(out);
    _exit(0);
}

__attribute__((constructor)) static void fault_init(void)
{
    const char *s = getenv("MR_FAULT_ALLOC");
    fail_at = s ? atol(s) : -1;
    count_path = getenv("MR_FAULT_COUNT");
    nan_mode = getenv("MR_FAULT_NAN");
    sites_path = getenv("MR_FAULT_SITES");
    const char *sw = getenv("MR_FAULT_SWEEP");
    if (sw)
        sweep(sw);
    atexit(report);
}

/* 1 when this allocation, made by caller, is the one to fail. */
__attribute__((noinline)) static int fail_now(void *caller)
{
    long n = __atomic_add_fetch(&count, 1, __ATOMIC_SEQ_CST);
    if (sites_path && n <= SITES_MAX)
        sites[n - 1] = (struct site){caller, stack_hash()};
    if (n == fail_at) {
        if (getenv("MR_FAULT_TRACE")) {
            void *bt[32];
            backtrace_symbols_fd(bt, backtrace(bt, 32), 2);
        }
        errno = ENOMEM;
        return 1;
    }
    return 0;
}

/* The wrapper's caller: the allocation site in mocaprender's code. */
#define CALLER __builtin_return_address(0)

void *__wrap_malloc(size_t n) { return fail_now(CALLER) ? NULL : __real_malloc(n); }
void *__wrap_calloc(size_t n, size_t m) { return fail_now(CALLER) ? NULL : __real_calloc(n, m); }
void *__wrap_realloc(void *p, size_t n) { return fail_now(CALLER) ? NULL : __real_realloc(p, n); }
char *__wrap_strdup(const char *s) { return fail_now(CALLER) ? NULL : __real_strdup(s); }
char *__wrap_strndup(const char *s, size_t n)
{
    return fail_now(CALLER) ? NULL : __real_strndup(s, n);
}
void *__wrap_aligned_alloc(size_t a, size_t n)
{
    return fail_now(CALLER) ? NULL : __real_aligned_alloc(a, n);
}

void __wrap_metrics_positions(const double *P, const double *Q, int nframes, int njoints,
                              double *rms, double *mean)
{
    __real_metrics_positions(P, Q, nframes, njoints, rms, mean);
    if (nan_mode && !strcmp(nan_mode, "error"))
        *rms = NAN;
}

int __wrap_reducer_reconstruct(const reducer *r, int rr, const double *Y, int ldy, int n,
                               double *Xhat, int ldxh, mr_err *err)
{
    int ret = __real_reducer_reconstruct(r, rr, Y, ldy, n, Xhat, ldxh, err);
    if (ret == 0 && n > 0 && nan_mode && !strcmp(nan_mode, "recon"))
        Xhat[0] = NAN;
    return ret;
}
