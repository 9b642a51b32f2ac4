/* Faults and numerical trouble through the real binary: whatever goes
 * wrong, the run reports it, exits with its status and leaves nothing behind
 * (no output, no temporary file) while earlier outputs stay untouched.
 *
 *   - numerical trouble: a kernel with no usable spectrum, an unusable
 *     sigma, a fixed-point pre-image that does not converge, a disconnected
 *     Isomap graph, NaN in a reconstruction or an error (injected by the
 *     test-only mocaprender-fault binary): each names its config section and
 *     says what to change;
 *   - disk full: a 256 KiB tmpfs mounted for the test (root only; skipped
 *     with the reason otherwise);
 *   - the output folder removed while the video is written;
 *   - SIGINT and SIGTERM while the video is written: exit 130 / 143;
 *   - allocation failure: mocaprender-fault fails the n-th allocation of
 *     mocaprender's own code, for every n along a small run without video
 *     and, along a tiny video, for every n whose call stack the run without
 *     video never makes (the video's own allocations). Under `make check` the
 *     binaries carry ASan + LSan, so a crash, invalid access or leak on any
 *     of those paths fails the test.
 *
 * $MR_TEST_BIN, $MR_TEST_FAULT_BIN: the binaries; scratch files under
 * $MR_TEST_TMP/faults. Runs from the repository root. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "tests/common/testutil.h"

static char root[512];
static char tmp[sizeof root + 200];
static char bin[sizeof root + 200];
static char fbin[sizeof root + 200];

/* Runs prog with args (NULL-terminated) and the environment variable env
 * ("NAME=value" or NULL) to the end, stdout and stderr into log: the exit
 * status, or WAIT_SIGNALED + the signal when killed (a crash shows as
 * 1134, 1139, ...). */
static int run_envv(const char *prog, const char *const *args, const char *const *envv,
                    const char *log)
{
    return spawn_wait(&(spawn_desc){ .prog = prog, .args = args, .env = envv, .out = log,
                                     .err = log }, 0);
}

static int run(const char *prog, const char *const *args, const char *env, const char *log)
{
    const char *envv[] = {env, NULL};
    return run_envv(prog, args, envv, log);
}

/* Starts bin with args, stdout and stderr into log, without waiting. */
static pid_t start(const char *const *args, const char *log)
{
    return spawn(&(spawn_desc){ .prog = bin, .args = args, .out = log, .err = log });
}

/* A config of the 07 walks: train 07_02, test 07_01 at fps, the method
 * sections given, output into out_dir (plus `output` keys, may be ""),
 * video settings given (NULL: no video). */
static void write_config_out(const char *path, int fps, const char *methods, const char *out_dir,
                             const char *output, const char *video)
{
    char text[4096];
    snprintf(text, sizeof text,
             "[data]\nskeleton = %s/data/cmu/subjects/07/07.asf\n"
             "train = %s/data/cmu/subjects/07/07_02.amc\n"
             "test = %s/data/cmu/subjects/07/07_01.amc\nfps = %d\n%s\n"
             "[output]\ndir = %s\n%s\n[video]\n%s\n",
             root, root, root, fps, methods, out_dir, output, video ? video : "enabled = false");
    write_file(path, text);
}

static void write_config(const char *path, int fps, const char *methods, const char *out_dir,
                         const char *video)
{
    write_config_out(path, fps, methods, out_dir, "", video);
}

/* The staging folder of a running process, if it exists yet. */
static int staging_exists(const char *out_dir, pid_t pid)
{
    char p[sizeof tmp + 300];
    snprintf(p, sizeof p, "%.*s.%s.mocaprender.tmp-%ld", (int)(strrchr(out_dir, '/') + 1 - out_dir),
             out_dir, strrchr(out_dir, '/') + 1, (long)pid); /* beside out_dir */
    return file_exists(p);
}

/* Whether the folder dir holds the video's temporary file. */
static int has_video_part(void *dir)
{
    char *l = list_dir(dir);
    int found = strstr(l, ".mp4.tmp-") != NULL;
    free(l);
    return found;
}

/* Waits (up to 60 s) until the video's temporary file appears in the
 * staging folder: the run is then in the middle of its video. */
static int wait_for_video_part(const char *out_dir, pid_t pid)
{
    char d[sizeof tmp + 300];
    snprintf(d, sizeof d, "%.*s.%s.mocaprender.tmp-%ld", (int)(strrchr(out_dir, '/') + 1 - out_dir),
             out_dir, strrchr(out_dir, '/') + 1, (long)pid); /* beside out_dir */
    return wait_until(has_video_part, d, 60);
}

/* ---- numerical trouble ---------------------------------------------------- */

typedef struct numcase {
    const char *name;
    const char *methods;  /* method sections (lines 6 ff. of the config) */
    int status;
    int line;             /* config line of the method's section */
    const char *want;     /* part of the message: the problem and the advice */
    const char *env;      /* MR_FAULT_NAN=... for the fault binary, or NULL */
    const char *also;     /* another part of the same message (the advice,
                             when want holds only the problem), or NULL */
} numcase;

static const numcase numcases[] = {
    {"no_usable_spectrum", "[kpca]\ndims = 5\nsigma = 0.5", 1, 6,
     "[kpca] kpca_fit: the kernel has no usable spectrum: with sigma = 0.5", NULL,
     "use sigma = median or a larger sigma"},
    {"sigma_unusable", "[kpca]\ndims = 5\nsigma = 1e-200", 1, 6,
     "sigma = 1e-200 cannot be used (1/(2 sigma^2) is inf); use sigma = median", NULL, NULL},
    {"sigma_too_large", "[kpca]\ndims = 5\nsigma = 1e150", 1, 6,
     "the centred kernel has no positive eigenvalue", NULL, NULL},
    {"fixed_point_no_convergence", "[pca]\ndims = 2\n[kpca.fp]\ndims = 5\npreimage = fixed_point\nmax_iter = 2",
     1, 8, "[kpca.fp] kpca: the fixed-point pre-image did not converge in max_iter = 2 "
           "iterations (tol = 1e-06); raise max_iter or tol, or use preimage = kwok_tsang", NULL, NULL},
    {"isomap_disconnected", "[isomap]\ndims = 2\nneighbors = 1", 2, 6,
     "[isomap] isomap: the 1-nearest-neighbour graph of the 28 training poses has", NULL,
     "would connect it"},
    {"nan_reconstruction", "[pca]\ndims = 2", 1, 6,
     "[pca] the reconstruction at r = 2 is not finite (NaN or infinite); check the input motions",
     "MR_FAULT_NAN=recon", NULL},
    {"nan_reconstruction_kpca", "[kpca]\ndims = 2", 1, 6,
     "[kpca] the reconstruction at r = 2 is not finite (NaN or infinite); try sigma = median, "
     "a smaller r, or preimage = kwok_tsang", "MR_FAULT_NAN=recon", NULL},
    {"nan_error", "[isomap]\ndims = 2\nneighbors = 8", 1, 6,
     "[isomap] the error of '07_01' at r = 2 is not finite (NaN or infinite); try more neighbors "
     "or a smaller r", "MR_FAULT_NAN=error", NULL},
};

static void test_numerical_trouble(void **state)
{
    (void)state;
    int failed = 0;
    for (size_t i = 0; i < sizeof numcases / sizeof numcases[0]; i++) {
        const numcase *nc = &numcases[i];
        char cfgp[sizeof tmp + 100], outd[sizeof tmp + 100], log[sizeof tmp + 100];
        snprintf(cfgp, sizeof cfgp, "%s/num_%s.ini", tmp, nc->name);
        snprintf(outd, sizeof outd, "%s/num_%s_out", tmp, nc->name);
        snprintf(log, sizeof log, "%s/num_%s.log", tmp, nc->name);
        write_config(cfgp, 10, nc->methods, outd, NULL);
        const char *args[] = {"-q", cfgp, NULL};
        int st = run(nc->env ? fbin : bin, args, nc->env, log);
        char *out = slurp(log, NULL);
        char want[sizeof cfgp + 64];
        snprintf(want, sizeof want, "%s:%d: error: ", cfgp, nc->line);
        int ok = st == nc->status && out && strstr(out, want) && strstr(out, nc->want) &&
                 (!nc->also || strstr(out, nc->also)) && !file_exists(outd);
        if (!ok) {
            fprintf(stderr, "case %s: status %d (want %d), output dir %s; want '%s' ... '%s'%s%s%s; "
                    "got:\n%s\n", nc->name, st, nc->status, file_exists(outd) ? "exists" : "absent",
                    want, nc->want, nc->also ? " and '" : "", nc->also ? nc->also : "",
                    nc->also ? "'" : "", out ? out : "(none)");
            failed++;
        }
        free(out);
    }
    assert_int_equal(failed, 0);
}

/* ---- disk full ---------------------------------------------------------- */

static void test_disk_full(void **state)
{
    (void)state;
    char mnt[sizeof tmp + 32], cfg1[sizeof tmp + 32], cfg2[sizeof tmp + 32], log[sizeof tmp + 32];
    snprintf(mnt, sizeof mnt, "%s/full", tmp);
    snprintf(cfg1, sizeof cfg1, "%s/full1.ini", tmp);
    snprintf(cfg2, sizeof cfg2, "%s/full2.ini", tmp);
    snprintf(log, sizeof log, "%s/full.log", tmp);
    mkdir(mnt, 0777);
    if (mount("tmpfs", mnt, "tmpfs", 0, "size=256k") != 0) {
        print_message("SKIPPED test_disk_full: cannot mount a tmpfs (%s; needs root and "
                      "CAP_SYS_ADMIN)\n", strerror(errno));
        skip();
    }
    /* run 1: the table and the plot fit; the output folder inside the
     * mount point (a mount point itself cannot be swapped as a whole) */
    char od[sizeof mnt + 8];
    snprintf(od, sizeof od, "%s/o", mnt);
    write_config_out(cfg1, 30, "[pca]\ndims = 2 5", od, "amc = false", NULL);
    const char *a1[] = {"-q", cfg1, NULL};
    int st = run(bin, a1, NULL, log);
    char csv[sizeof mnt + 32];
    snprintf(csv, sizeof csv, "%s/errors.csv", od);
    char *before = slurp(csv, NULL);
    char *list_before = list_dir(od);
    /* run 2: nine reconstructed motions (about 80 KB each) do not */
    write_config(cfg2, 30, "[pca]\ndims = 1 2 3\n[kpca]\ndims = 2 3 4\n[isomap]\ndims = 2 3 4",
                 od, NULL);
    const char *a2[] = {"-q", cfg2, NULL};
    int st2 = run(bin, a2, NULL, log);
    char *out = slurp(log, NULL);
    char *after = slurp(csv, NULL);
    char *list_after = list_dir(od);
    umount2(mnt, MNT_DETACH);
    assert_int_equal(st, 0);
    assert_non_null(before);
    if (st2 != 1 || !strstr(out, "No space left on device"))
        fprintf(stderr, "disk full run: status %d, output:\n%s\n", st2, out);
    assert_int_equal(st2, 1);
    assert_non_null(strstr(out, "error: "));
    assert_non_null(strstr(out, "No space left on device"));
    /* earlier outputs untouched, nothing new, no temporary file */
    assert_non_null(after);
    assert_string_equal(before, after);
    assert_string_equal(list_before, list_after);
    assert_string_equal(list_after, "./../errors.csv/errors.json/errors.png/errors.svg/"
                                    "errors_angle.png/errors_angle.svg/manifest.json/report.html/results.xml/");
    free(before);
    free(after);
    free(out);
    free(list_before);
    free(list_after);
}

/* ---- the output folder disappears; signals ------------------------------ */

/* A run whose video takes seconds: 1280x720, 2 panels, 79 frames. */
static void write_long_config(const char *path, const char *out_dir)
{
    write_config(path, 30, "[pca]\ndims = 2", out_dir,
                 "enabled = true\npanels = original pca:2\nwidth = 1280\nheight = 720\n");
}

static void test_folder_disappears(void **state)
{
    (void)state;
    char cfgp[sizeof tmp + 32], outd[sizeof tmp + 32], log[sizeof tmp + 32];
    snprintf(cfgp, sizeof cfgp, "%s/gone.ini", tmp);
    snprintf(outd, sizeof outd, "%s/gone_out", tmp);
    snprintf(log, sizeof log, "%s/gone.log", tmp);
    write_long_config(cfgp, outd);
    mkdir(outd, 0777); /* an output folder that exists, then disappears */
    const char *args[] = {"-q", cfgp, NULL};
    pid_t pid = start(args, log);
    int mid = wait_for_video_part(outd, pid);
    assert_int_equal(remove_tree(outd), 0);
    int st = wait_exit(pid, 60);
    char *out = slurp(log, NULL);
    if (!mid || st != 1)
        fprintf(stderr, "folder removed mid-run (%s): status %d, output:\n%s\n",
                mid ? "during the video" : "never saw the video start", st, out);
    assert_true(mid);
    assert_int_equal(st, 1);
    assert_non_null(strstr(out, "error: "));
    assert_non_null(strstr(out, "No such file or directory"));
    assert_false(file_exists(outd)); /* not recreated, nothing left */
    free(out);
}

/* An interrupted run: exit 128 + sig, the message says so, a user's file
 * untouched, no temporary file or half-written video. */
static void interrupt_case(int sig, int want_status)
{
    char cfgp[sizeof tmp + 32], outd[sizeof tmp + 32], log[sizeof tmp + 32];
    snprintf(cfgp, sizeof cfgp, "%s/sig%d.ini", tmp, sig);
    snprintf(outd, sizeof outd, "%s/sig%d_out", tmp, sig);
    snprintf(log, sizeof log, "%s/sig%d.log", tmp, sig);
    /* a user's file in the folder */
    mkdir(outd, 0777);
    char keep[sizeof outd + 32];
    snprintf(keep, sizeof keep, "%s/notes.txt", outd);
    write_file(keep, "a user's file\n");
    write_long_config(cfgp, outd);
    const char *args[] = {"-q", cfgp, NULL};
    pid_t pid = start(args, log);
    int mid = wait_for_video_part(outd, pid);
    kill(pid, sig);
    int st = wait_exit(pid, 60);
    char *out = slurp(log, NULL);
    char *list = list_dir(outd);
    char *kept = slurp(keep, NULL);
    if (!mid || st != want_status)
        fprintf(stderr, "signal %d: status %d (want %d), output:\n%s\n", sig, st, want_status, out);
    assert_true(mid);
    assert_int_equal(st, want_status);
    assert_non_null(strstr(out, "error: interrupted"));
    assert_string_equal(list, "./../notes.txt/");
    assert_string_equal(kept, "a user's file\n");
    assert_false(staging_exists(outd, pid));
    free(out);
    free(list);
    free(kept);
}

static void test_sigint(void **state)
{
    (void)state;
    interrupt_case(SIGINT, 130);
}

static void test_sigterm(void **state)
{
    (void)state;
    interrupt_case(SIGTERM, 143);
}

/* ---- allocation failure ------------------------------------------------- */

/* The files of an output folder: "<top>|<amc/>|<stills/>". */
static void out_listing(const char *od, char *buf, size_t cap)
{
    char amc[sizeof tmp + 200], stills[sizeof tmp + 200];
    snprintf(amc, sizeof amc, "%s/amc", od);
    snprintf(stills, sizeof stills, "%s/stills", od);
    char *l = list_dir(od), *la = list_dir(amc), *ls = list_dir(stills);
    snprintf(buf, cap, "%s|%s|%s", l, la, ls);
    free(l);
    free(la);
    free(ls);
}

/* One sweep of the fault binary over MR_FAULT_ALLOC = each of ns[0 .. nn)
 * on cfg (see tests/fault/fault_hooks.c: one forked run per n, each in
 * dir/n with `-o out`). Every run must end cleanly: exit 1 or 2 with an
 * error message (out of memory, or the error the failure caused) and no
 * output folder; or exit 0 with the full outputs when the failure was
 * harmless (a shrinking realloc keeps the larger block) or never met (the
 * video's threads make the count vary by a few); never a crash or a
 * sanitizer report. Under the sanitizers the runs do not symbolize
 * (LSAN_OPTIONS symbolize=0): matching the libraries' suppressed leaks
 * against tests/lsan.supp's module names needs no symbols, and loading
 * them cost each run that got as far as the plots half a second; a
 * report then shows module+offset frames (rerun that n alone with
 * MR_FAULT_ALLOC=n for names). Returns the number of runs that said "out
 * of memory". */
static int alloc_sweep(const char *cfgp, const char *name, const long *ns, int nn,
                       const char *ref_list, int *nfail, int *nok)
{
    char dir[sizeof tmp + 64], log[sizeof dir + 16], list[sizeof dir + 16], env[2 * sizeof dir + 64];
    snprintf(dir, sizeof dir, "%s/%s", tmp, name);
    assert_int_equal(remove_tree(dir), 0);
    assert_int_equal(make_dirs(dir), 0);
    snprintf(list, sizeof list, "%s.ns", dir);
    FILE *lf = fopen(list, "w");
    assert_non_null(lf);
    for (int i = 0; i < nn; i++)
        fprintf(lf, "%ld\n", ns[i]);
    assert_int_equal(fclose(lf), 0);
    snprintf(env, sizeof env, "MR_FAULT_SWEEP=@%s:%s", list, dir);
    snprintf(log, sizeof log, "%s.log", dir);
    const char *lsan = getenv("LSAN_OPTIONS");
    char lenv[4096];
    snprintf(lenv, sizeof lenv, "LSAN_OPTIONS=%s%ssymbolize=0", lsan ? lsan : "",
             lsan && *lsan ? ":" : "");
    const char *a[] = {"-q", "-o", "out", cfgp, NULL};
    const char *envv[] = {env, lenv, NULL};
    assert_int_equal(run_envv(fbin, a, envv, log), 0);
    char res[sizeof dir + 16];
    snprintf(res, sizeof res, "%s/sweep.txt", dir);
    FILE *f = fopen(res, "r");
    assert_non_null(f);
    int oom = 0, nres = 0;
    long n;
    int st;
    double cpu;
    while (fscanf(f, "%ld %d %lf", &n, &st, &cpu) == 3) {
        nres++;
        char p[sizeof dir + 64], od[sizeof dir + 64];
        snprintf(p, sizeof p, "%s/%ld/log", dir, n);
        char *out = slurp(p, NULL);
        snprintf(p, sizeof p, "%s/%ld/count", dir, n);
        char *c = slurp(p, NULL);
        long made = c ? atol(c) : -1;
        free(c);
        snprintf(od, sizeof od, "%s/%ld/out", dir, n);
        int sane = out && !strstr(out, "Sanitizer") && !strstr(out, "runtime error");
        int ok = sane && (st == 1 || st == 2) && strstr(out, "error: ") && !file_exists(od);
        if (ok && strstr(out, "out of memory"))
            oom++;
        if (sane && st == 0) {
            char both[8192];
            out_listing(od, both, sizeof both);
            ok = !strcmp(both, ref_list);
            if (ok)
                (*nok)++;
        }
        if (!ok) {
            fprintf(stderr, "MR_FAULT_ALLOC=%ld: status %d (%ld allocations), output folder %s, "
                    "output (a sanitizer's frames unsymbolized: run `MR_FAULT_ALLOC=%ld %s -q -o "
                    "out %s` for names):\n%.3000s\n", n, st, made,
                    file_exists(od) ? "exists" : "absent", n, fbin, cfgp, out ? out : "(none)");
            (*nfail)++;
        }
        free(out);
    }
    fclose(f);
    assert_int_equal(nres, nn);
    return oom;
}

/* A counting run's allocations: the hash of each one's call stack
 * (MR_FAULT_SITES, tests/fault/fault_hooks.c), allocation n at [n - 1]. */
typedef struct allocs {
    long n;
    unsigned long long *stack;
} allocs;

/* The number of allocations of one run of cfg, their call stacks in *al,
 * and its output listing ("<files>|<amc files>|<stills>") in *ref. */
static long alloc_count(const char *cfgp, const char *name, allocs *al, char *ref, size_t refcap)
{
    char dir[sizeof tmp + 64], cnt[sizeof dir + 16], env[sizeof cnt + 32], log[sizeof dir + 16];
    char sites[sizeof dir + 16], senv[sizeof sites + 32];
    snprintf(dir, sizeof dir, "%s/%s_count", tmp, name);
    assert_int_equal(remove_tree(dir), 0);
    assert_int_equal(make_dirs(dir), 0);
    snprintf(cnt, sizeof cnt, "%s/count", dir);
    snprintf(env, sizeof env, "MR_FAULT_COUNT=%s", cnt);
    snprintf(sites, sizeof sites, "%s/sites", dir);
    snprintf(senv, sizeof senv, "MR_FAULT_SITES=%s", sites);
    snprintf(log, sizeof log, "%s/log", dir);
    char od[sizeof dir + 8];
    snprintf(od, sizeof od, "%s/out", dir);
    /* `-o out` in its own folder, as the sweep's runs do (a longer path
     * makes more allocations) */
    const char *a[] = {"-q", "-o", "out", cfgp, NULL};
    const char *envv[] = {env, senv, NULL};
    int st = spawn_wait(&(spawn_desc){ .prog = fbin, .args = a, .env = envv, .cwd = dir,
                                       .out = log, .err = log }, 0);
    if (st != 0) {
        char *out = slurp(log, NULL);
        fprintf(stderr, "the counting run failed (%d):\n%s\n", st, out);
        free(out);
    }
    assert_int_equal(st, 0);
    char *c = slurp(cnt, NULL);
    assert_non_null(c);
    long n = atol(c);
    free(c);
    al->stack = calloc((size_t)n + 1, sizeof *al->stack);
    assert_non_null(al->stack);
    FILE *f = fopen(sites, "r");
    assert_non_null(f);
    long i;
    unsigned long long h;
    for (al->n = 0; fscanf(f, "%ld %*s %llx", &i, &h) == 2 && i == al->n + 1 && i <= n; al->n++)
        al->stack[al->n] = h;
    fclose(f);
    assert_int_equal(al->n, n);
    out_listing(od, ref, refcap);
    return n;
}

static int has_stack(const allocs *al, unsigned long long h)
{
    for (long i = 0; i < al->n; i++)
        if (al->stack[i] == h)
            return 1;
    return 0;
}

/* The n of the video run to fail: each allocation whose call stack the run
 * without video never makes (the video's own: configuration, renderer,
 * encoder, stills, their report and manifest entries), with the PAD
 * allocations either side (the video's threads shift the count by a few),
 * every stride-th of them; at most cap. Returns how many, and the number
 * of new stacks' allocations in *nnew. */
#define PAD 4
static int video_ns(const allocs *plain, const allocs *video, long stride, long *ns, int cap,
                    int *nnew)
{
    long top = video->n + 2 * PAD;
    char *want = calloc((size_t)top + 1, 1);
    assert_non_null(want);
    *nnew = 0;
    for (long i = 0; i < video->n; i++)
        if (!has_stack(plain, video->stack[i])) {
            (*nnew)++;
            for (long n = i + 1 - PAD; n <= i + 1 + PAD; n++)
                if (n >= 1 && n <= top)
                    want[n] = 1;
        }
    int nn = 0;
    long k = 0;
    for (long n = 1; n <= top; n++)
        if (want[n] && k++ % stride == 0) {
            assert_true(nn < cap);
            ns[nn++] = n;
        }
    free(want);
    return nn;
}

static void test_alloc_failure(void **state)
{
    (void)state;
    char cfgp[sizeof tmp + 32], cfgv[sizeof tmp + 32];
    snprintf(cfgp, sizeof cfgp, "%s/alloc.ini", tmp);
    snprintf(cfgv, sizeof cfgv, "%s/allocv.ini", tmp);
    /* all three methods, the table, the plot and the AMC files; then the
     * same with a tiny video of 14 frames and a still. At fps = 4 (11
     * training poses, 10 test frames) the run reaches the same allocation
     * sites by the same call stacks as at fps = 10, in 669 allocations
     * instead of 768 (tests/fault/sites.sh lists them) */
    const char *methods = "[pca]\ndims = 2\n[kpca]\ndims = 2\n[isomap]\ndims = 2\nneighbors = 8";
    write_config(cfgp, 4, methods, "unused", NULL);
    write_config(cfgv, 4, methods, "unused",
                 "enabled = true\npanels = original pca:2\nwidth = 128\nheight = 64\nfps = 5\n"
                 "stills = 2\n");
    char ref[8192], refv[8192];
    allocs plain, video;
    long n_plain = alloc_count(cfgp, "alloc", &plain, ref, sizeof ref);
    long n_video = alloc_count(cfgv, "allocv", &video, refv, sizeof refv);
    assert_true(n_plain > 100);
    assert_true(n_video > n_plain);
    int nfail = 0, nok = 0;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    /* MR_TEST_ALLOC_VIDEO_ONLY=1: the part without video is left to the
     * sanitizer run that follows (CI=1 make test runs make check next,
     * which sweeps it under LeakSanitizer) */
    const char *vo = getenv("MR_TEST_ALLOC_VIDEO_ONLY");
    int video_only = vo && *vo == '1';
    long *ns = malloc(((size_t)n_video + 2 * PAD + 1) * sizeof *ns);
    assert_non_null(ns);
    for (long n = 1; n <= n_plain; n++)
        ns[n - 1] = n;
    int oom1 = video_only ? 0 : alloc_sweep(cfgp, "alloc", ns, (int)n_plain, ref, &nfail, &nok);
    /* the video run: the allocations the run without video does not make.
     * Each of these runs starts a renderer and an encoder; under the
     * sanitizers (slow) `make check` asks for every 4th only
     * (MR_TEST_VIDEO_STRIDE) */
    const char *vs = getenv("MR_TEST_VIDEO_STRIDE");
    long stride = vs && atol(vs) > 0 ? atol(vs) : 1;
    int nnew;
    int nv = video_ns(&plain, &video, stride, ns, (int)n_video + 2 * PAD + 1, &nnew);
    /* the video's own allocations are there: renderer, encoder, stills */
    assert_true(nnew >= 20);
    int oom2 = alloc_sweep(cfgv, "allocv", ns, nv, refv, &nfail, &nok);
    long nruns = (video_only ? 0 : n_plain) + nv;
    clock_gettime(CLOCK_MONOTONIC, &t1);
    print_message("allocation failure: %s the %ld allocations without video; of the %ld of the "
                  "tiny video, the %d whose call stack the run without video never makes, "
                  "+-%d, every %ld.: %ld runs, %d said 'out of memory', %d succeeded with "
                  "complete outputs (failure harmless or not reached), %d bad (%.1f s)\n",
                  video_only ? "none of (left to make check)" : "every n of", n_plain, n_video,
                  nnew, PAD, stride, nruns, oom1 + oom2, nok, nfail,
                  (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec));
    free(ns);
    free(plain.stack);
    free(video.stack);
    assert_int_equal(nfail, 0);
    /* nearly every failure is reported as such (a few surface as the
     * error they caused) */
    assert_true(oom1 + oom2 > 9 * (nruns - nok) / 10);
}

int main(void)
{
    if (!getcwd(root, sizeof root) ||
        !env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin) ||
        !env_path("MR_TEST_FAULT_BIN", "out/bin/mocaprender-fault", fbin, sizeof fbin))
        return 1;
    /* a tmpfs an interrupted earlier run left mounted */
    char full[sizeof tmp + 64];
    snprintf(full, sizeof full, "%s/faults/full", tmpdir());
    umount2(full, MNT_DETACH);
    if (!scratch_dir("faults", tmp, sizeof tmp))
        return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_numerical_trouble),
        cmocka_unit_test(test_disk_full),
        cmocka_unit_test(test_folder_disappears),
        cmocka_unit_test(test_sigint),
        cmocka_unit_test(test_sigterm),
        cmocka_unit_test(test_alloc_failure),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
