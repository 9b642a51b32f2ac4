/* bench_gplvm: the GP-LVM (analysis/gplvm.h) against the anchors of issue 18.
 *
 * One objective-and-gradient evaluation (gplvm_obj_eval), median of a few,
 * on real poses (every DOF but root TX and TZ, degrees):
 *   exact, q = 2, N = 2,000 (subject 07's eleven walks at 120 fps)  < 244 ms
 *   exact, q = 2, N = 4,000 (the same)                              < 1.62 s
 *   variational DTC, q = 2, N = 10,000, M = 200 (subject 14 of
 *   ../shared/data/cmu-large at 30 fps, unpacked into out/cmu-large
 *   if it is not there yet)                                         < 121 ms
 * (the published C++ figures; GPy's are 301 ms, 1.79 s and FITC 161 ms), and
 * one whole fit through the binary on configs/gplvm.ini's data (the ten
 * walks at 30 fps, N = 953, 07_01 held out) at q = 2 with the default
 * inducing inputs and iterations: its fit time, L-BFGS iterations and the
 * held-out position RMS, against the goal of 3.5 cm (a study
 * mean over folds there; one motion here). The figures are wall-clock on a
 * shared machine, so the 1-minute load average is printed with them. Run
 * from the repository root (make bench); MR_BIN names the binary,
 * MR_BENCH_TMP the scratch folder, MR_SHARED the shared folder (default
 * ../shared). Exit status 1 only when something fails
 * to load or run.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "analysis/gplvm.h"
#include "analysis/la.h"
#include "core/clock.h"
#include "model/amc.h"
#include "model/asf.h"
#include "model/motion.h"
#include "model/skel.h"

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* CPU seconds of the process so far, every thread. */
static double cpu_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static void report(const char *what, double value, const char *unit, double target)
{
    printf("  %-52s %10.4f %-3s  target < %-8g %s\n", what, value, unit, target,
           value < target ? "PASS" : "MISS");
}

/* Appends the frames of motion files paths[0..np) (every stride-th frame)
 * to the growing pose list *rows (row-major, *d features: every DOF but root
 * TX, TZ) until it holds nmax poses. */
static int add_motions(const char *asf, const char *const *paths, int np, int stride, int nmax,
                       double **rows, int *n, int *d, mr_err *err)
{
    mr_skel *skel = NULL;
    if (asf_load(asf, &skel, err) < 0)
        return -1;
    int root = skel_find_bone(skel, "root");
    int tx = skel_dof_index(skel, root, MR_TX), tz = skel_dof_index(skel, root, MR_TZ), ret = 0;
    *d = skel->ndof - 2;
    for (int p = 0; p < np && *n < nmax && ret == 0; p++) {
        mr_motion mo = {0};
        if ((ret = amc_load(paths[p], skel, 120, &mo, err)) < 0)
            break;
        double *r = realloc(*rows, sizeof *r * ((size_t)*n + (size_t)mo.nframes) * *d);
        if (!r) {
            motion_free(&mo);
            ret = -1;
            break;
        }
        *rows = r;
        for (int f = 0; f < mo.nframes && *n < nmax; f += stride, (*n)++)
            for (int c = 0, o = 0; c < skel->ndof; c++)
                if (c != tx && c != tz)
                    r[(size_t)*n * *d + o++] = mo.data[(size_t)f * skel->ndof + c];
        motion_free(&mo);
    }
    skel_destroy(skel);
    return ret;
}

/* The first n of the rows (row-major, d wide) as a centred n x d column-major
 * matrix. */
static double *columns(const double *rows, int n, int d)
{
    double *Y = malloc(sizeof *Y * (size_t)n * d);
    for (int j = 0; Y && j < d; j++) {
        double s = 0.0;
        for (int i = 0; i < n; i++)
            s += rows[(size_t)i * d + j];
        for (int i = 0; i < n; i++)
            Y[i + (size_t)j * n] = rows[(size_t)i * d + j] - s / n;
    }
    return Y;
}

/* Median seconds of `reps` evaluations of the q = 2 objective on the first
 * n rows, m inducing inputs (0: exact), from a seeded start; the median CPU
 * seconds (both BLAS threads) into *cpu. */
static double eval_time(const double *rows, int n, int d, int m, int reps, double *cpu,
                        mr_err *err)
{
    double *Y = columns(rows, n, d), t[9], c[9], res = -1, f;
    gplvm_obj *o = NULL;
    double *th = NULL, *g = NULL;
    if (!Y || gplvm_obj_new(Y, n, n, d, 2, m, &o, err) < 0)
        goto done;
    int np = gplvm_obj_nparams(o);
    th = malloc(sizeof *th * (size_t)np);
    g = malloc(sizeof *g * (size_t)np);
    if (!th || !g)
        goto done;
    unsigned long long seed = 5;
    la_randn(&seed, th, (size_t)(n + m) * 2);
    double var = 0.0;
    for (size_t i = 0; i < (size_t)n * d; i++)
        var += Y[i] * Y[i] / ((double)n * d);
    double *hp = th + (size_t)(n + m) * 2;
    hp[0] = log(var);
    hp[1] = hp[2] = 0.0;
    hp[3] = -log(0.1 * var);
    for (int r = 0; r < reps; r++) {
        double t0 = mr_now_s(), c0 = cpu_s();
        if (gplvm_obj_eval(o, th, &f, g, err) < 0)
            goto done;
        t[r] = mr_now_s() - t0;
        c[r] = cpu_s() - c0;
    }
    qsort(t, (size_t)reps, sizeof *t, cmp_d);
    qsort(c, (size_t)reps, sizeof *c, cmp_d);
    res = t[reps / 2];
    *cpu = c[reps / 2];
done:
    free(Y);
    free(th);
    free(g);
    gplvm_obj_free(o);
    return res;
}

/* The whole fit through the binary: configs/gplvm.ini's data, [gplvm] dims
 * = 2 only, defaults otherwise; prints its figures. */
static int whole_fit(void)
{
    const char *bin = getenv("MR_BIN") ? getenv("MR_BIN") : "out/bin/mocaprender";
    const char *tmp = getenv("MR_BENCH_TMP") ? getenv("MR_BENCH_TMP") : "out/bench-tmp";
    char cfgp[512], cmd[2048], line[512], root[512];
    if (!realpath(".", root))
        return -1;
    snprintf(cfgp, sizeof cfgp, "%s/gplvm_fit.ini", tmp);
    FILE *f = fopen(cfgp, "w");
    if (!f)
        return -1;
    fprintf(f, "[data]\nskeleton = %s/data/cmu/subjects/07/07.asf\n", root);
    for (int t = 2; t <= 11; t++)
        fprintf(f, "train = %s/data/cmu/subjects/07/07_%02d.amc\n", root, t);
    fprintf(f, "test = %s/data/cmu/subjects/07/07_01.amc\nfps = 30\n[gplvm]\ndims = 2\n"
               "[output]\ndir = %s/gplvm_fit\namc = false\nplot = false\n[video]\nenabled = false\n",
            root, tmp);
    fclose(f);
    snprintf(cmd, sizeof cmd, "%s -v %s 2>&1", bin, cfgp);
    double t0 = mr_now_s();
    FILE *p = popen(cmd, "r");
    if (!p)
        return -1;
    double fit = -1, rms = -1, obj = 0;
    int iters = -1, m = -1;
    while (fgets(line, sizeof line, p)) {
        char *s;
        if ((s = strstr(line, "gplvm: r = 2 fitted in ")))
            sscanf(s, "gplvm: r = 2 fitted in %lf s (%d inducing inputs, %d L-BFGS iterations, "
                      "objective %lf", &fit, &m, &iters, &obj);
        if (!strncmp(line, "gplvm ", 6))
            sscanf(line, "gplvm %*d %*s %*f %lf", &rms);
    }
    int st = pclose(p);
    double wall = mr_now_s() - t0;
    if (st != 0 || fit < 0 || rms < 0) {
        fprintf(stderr, "bench_gplvm: '%s' failed (status %d)\n", cmd, st);
        return -1;
    }
    printf("whole fit, q = 2, N = 953 (ten walks at 30 fps), %d inducing inputs:\n", m);
    printf("  %-52s %10.4f s\n", "fit", fit);
    printf("  %-52s %10d\n", "L-BFGS iterations", iters);
    printf("  %-52s %10.6g\n", "final objective", obj);
    printf("  %-52s %10.4f s\n", "the binary's whole run (load, fit, project, measure)", wall);
    report("held-out 07_01 position RMS", rms, "cm", 3.5);
    return 0;
}

int main(void)
{
    int ret = 1, n = 0, d = 0, n14 = 0, d14 = 0;
    mr_err err = {0};
    double *rows = NULL, *rows14 = NULL, la[3];
    char paths[11][64];
    const char *pp[40];
    for (int t = 0; t < 11; t++) {
        snprintf(paths[t], sizeof paths[t], "data/cmu/subjects/07/07_%02d.amc", t + 1);
        pp[t] = paths[t];
    }
    if (add_motions("data/cmu/subjects/07/07.asf", pp, 11, 1, 4000, &rows, &n, &d, &err) < 0)
        goto fail;
    printf("bench_gplvm: one objective + gradient evaluation, q = 2, on real poses (%d features)\n",
           d);
    if (getloadavg(la, 3) == 3)
        printf("(1-minute load average at start: %.2f)\n", la[0]);
    double c2, c4, cs;
    double t2 = eval_time(rows, 2000, d, 0, 5, &c2, &err), t4 = eval_time(rows, n, d, 0, 3, &c4, &err);
    if (t2 < 0 || t4 < 0)
        goto fail;
    report("exact, N = 2,000 (subject 07, 120 fps), median of 5", 1e3 * t2, "ms", 244);
    printf("  %-52s %10.4f ms\n", "  its CPU time (every thread)", 1e3 * c2);
    char what[96];
    snprintf(what, sizeof what, "exact, N = %d (subject 07, 120 fps), median of 3", n);
    report(what, 1e3 * t4, "ms", 1620);
    printf("  %-52s %10.4f ms\n", "  its CPU time (every thread)", 1e3 * c4);

    /* subject 14 at 30 fps for N = 10,000 */
    struct stat sb;
    const char *shared = getenv("MR_SHARED") ? getenv("MR_SHARED") : "../shared";
    char unpack[1024];
    snprintf(unpack, sizeof unpack, "mkdir -p out/cmu-large && tar xJf "
             "%s/data/cmu-large/cmu-large.tar.xz -C out/cmu-large", shared);
    if (stat("out/cmu-large/subjects/14/14.asf", &sb) != 0 && system(unpack) != 0) {
        fprintf(stderr, "bench_gplvm: cannot unpack %s/data/cmu-large into out/cmu-large "
                "(MR_SHARED names the shared folder)\n", shared);
        goto fail;
    }
    static char p14[40][64];
    int np14 = 0;
    for (int t = 0; t < 40; t++) { /* the trials there are (14_01 is not) */
        snprintf(p14[np14], sizeof p14[np14], "out/cmu-large/subjects/14/14_%02d.amc", t + 1);
        if (stat(p14[np14], &sb) == 0)
            pp[np14] = p14[np14], np14++;
    }
    if (add_motions("out/cmu-large/subjects/14/14.asf", pp, np14, 4, 10000, &rows14, &n14, &d14,
                    &err) < 0 || n14 < 10000) {
        fprintf(stderr, "bench_gplvm: subject 14 gave %d poses (10,000 needed)\n", n14);
        goto fail;
    }
    double ts = eval_time(rows14, n14, d14, 200, 5, &cs, &err);
    if (ts < 0)
        goto fail;
    report("DTC, N = 10,000, M = 200 (subject 14, 30 fps), median of 5", 1e3 * ts, "ms", 121);
    printf("  %-52s %10.4f ms\n", "  its CPU time (every thread)", 1e3 * cs);
    if (whole_fit() < 0)
        goto fail;
    ret = 0;
fail:
    if (ret && err.msg[0])
        fprintf(stderr, "bench_gplvm: %s\n", err.msg);
    free(rows);
    free(rows14);
    return ret;
}
