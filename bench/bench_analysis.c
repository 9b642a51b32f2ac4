/* bench_analysis: the analysis wing on the eleven subject-07 walks at 120 fps.
 *
 * Loads data/cmu/subjects/07/07.asf and 07_01..07_11.amc through the model API,
 * builds the motion matrix (every DOF except root TX and TZ; frames in rows),
 * and times each stage, printing the figure, its target and PASS/MISS:
 *   PCA fit + reconstruction (r = 20)          < 20 ms
 *   kernel PCA fit (r = 20, sigma = median)    < 0.5 s   (kernel build, eigen-solve shown)
 *   Kwok-Tsang pre-image of a 300-frame motion < 50 ms   (projection shown apart)
 *   Isomap fit (k = 10, r = 10)                < 1.5 s   (graph + Dijkstra, eigen-solve shown)
 *   peak memory (ru_maxrss)                    < 3 x N^2 x 8 bytes
 * and, for reference, the block Krylov eigen-solver against LAPACK dsyevr
 * (index range) on the same centred kernel. Medians over a few repetitions
 * where cheap. The figures are wall-clock on a shared machine, so the
 * 1-minute load average is printed with them. Run from the repository root
 * (make bench). Exit status 1 only when something fails to load or fit.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

#include "analysis/la.h"
#include "analysis/la_eig.h"
#include "analysis/metrics.h"
#include "analysis/reducer.h"
#include "core/angle.h"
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

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_d);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

static void report(const char *what, double value, const char *unit, double target)
{
    printf("  %-44s %10.4f %-3s  target < %-8g %s\n", what, value, unit, target,
           value < target ? "PASS" : "MISS");
}

static void info(const char *what, double value, const char *unit)
{
    printf("  %-44s %10.4f %s\n", what, value, unit);
}

/* Fits d on X three times, recording each fit's total, build and eigen
 * times; *rd keeps the last fit (for projections), *st its stats. */
static int fit3(const reducer_desc *d, const double *X, int n, int dim, reducer **rd,
                reducer_stats *st, double fit[3], double bld[3], double eig[3], mr_err *err)
{
    for (int rep = 0; rep < 3; rep++) {
        reducer_destroy(*rd);
        *rd = NULL;
        if (reducer_fit(d, X, n, n, dim, rd, err) < 0)
            return -1;
        reducer_get_stats(*rd, st);
        fit[rep] = st->total_fit_s;
        bld[rep] = st->build_s;
        eig[rep] = st->eig_s;
    }
    return 0;
}

int main(void)
{
    int ret = 1;
    mr_err err = {0};
    mr_skel *skel = NULL;
    mr_motion mo[11];
    memset(mo, 0, sizeof mo);
    double *X = NULL, *Y = NULL, *Xh = NULL;
    reducer *rd = NULL;

    if (asf_load("data/cmu/subjects/07/07.asf", &skel, &err) < 0)
        goto fail;
    int total = 0;
    for (int t = 0; t < 11; t++) {
        char path[64];
        snprintf(path, sizeof path, "data/cmu/subjects/07/07_%02d.amc", t + 1);
        if (amc_load(path, skel, 120, &mo[t], &err) < 0)
            goto fail;
        total += mo[t].nframes;
    }
    int root = skel_find_bone(skel, "root");
    int tx = skel_dof_index(skel, root, MR_TX), tz = skel_dof_index(skel, root, MR_TZ);
    int ndof = skel->ndof, dim = 0;
    int *cols = malloc((size_t)ndof * sizeof *cols);
    for (int c = 0; c < ndof; c++)
        if (c != tx && c != tz)
            cols[dim++] = c;
    int n = total;
    X = malloc((size_t)n * dim * sizeof *X);
    int first300 = 0; /* rows of 07_01 start at 0 */
    for (int t = 0, row = 0; t < 11; t++)
        for (int f = 0; f < mo[t].nframes; f++, row++)
            for (int c = 0; c < dim; c++)
                X[row + (size_t)c * n] = mo[t].data[(size_t)f * ndof + cols[c]];
    free(cols);
    printf("bench_analysis: subject 07, 11 walks at 120 fps: N = %d frames x %d features\n", n, dim);
    double la[3];
    if (getloadavg(la, 3) == 3) /* the figures below are wall-clock: say how busy the machine was */
        printf("(1-minute load average at start: %.2f)\n", la[0]);
    int m = mo[0].nframes < 300 ? mo[0].nframes : 300;
    const double *Q = X + first300; /* 300 frames of 07_01, ld n */
    Y = malloc((size_t)n * 20 * sizeof *Y);
    Xh = malloc((size_t)n * dim * sizeof *Xh);
    if (!X || !Y || !Xh)
        goto fail;

    /* PCA: fit + project + reconstruct all N frames. */
    {
        double tt[7];
        double rms = 0;
        for (int rep = 0; rep < 7; rep++) {
            double t0 = mr_now_s();
            if (reducer_fit(&(reducer_desc){.method = REDUCER_PCA, .r = 20}, X, n, n, dim, &rd, &err) < 0 ||
                reducer_project(rd, X, n, n, Y, n, &err) < 0 ||
                reducer_reconstruct(rd, 20, Y, n, n, Xh, n, &err) < 0)
                goto fail;
            tt[rep] = mr_now_s() - t0;
            reducer_destroy(rd);
            rd = NULL;
        }
        rms = metrics_angle_rms_deg(X, Xh, (size_t)n * dim);
        printf("PCA (r = 20), median of 7:\n");
        report("fit + project + reconstruct (N frames)", 1e3 * median(tt, 7), "ms", 20);
        info("reconstruction RMS (r = 20)", rms, "deg");
    }

    /* Kernel PCA. */
    {
        double fit[3], bld[3], eig[3];
        reducer_stats st = {0};
        if (fit3(&(reducer_desc){.method = REDUCER_KPCA, .r = 20}, X, n, dim, &rd, &st, fit, bld, eig,
                 &err) < 0)
            goto fail;
        printf("kernel PCA (r = 20, sigma = median distance = %.3f), median of 3:\n", st.sigma);
        info("kernel build (Gram, median, exp, centring)", median(bld, 3), "s");
        info("eigen-solve (block Krylov)", median(eig, 3), "s");
        report("fit total", median(fit, 3), "s", 0.5);
        double pj[5], kt[5];
        for (int rep = 0; rep < 5; rep++) {
            double t0 = mr_now_s();
            if (reducer_project(rd, Q, n, m, Y, m, &err) < 0)
                goto fail;
            double t1 = mr_now_s();
            if (reducer_reconstruct(rd, 20, Y, m, m, Xh, m, &err) < 0)
                goto fail;
            pj[rep] = t1 - t0;
            kt[rep] = mr_now_s() - t1;
        }
        double rms = 0;
        for (int c = 0; c < dim; c++)
            for (int i = 0; i < m; i++) {
                double d = angle_wrap_deg(Q[i + (size_t)c * n] - Xh[i + (size_t)c * m]);
                rms += d * d;
            }
        rms = sqrt(rms / ((double)m * dim));
        char what[64];
        snprintf(what, sizeof what, "projection of %d frames", m);
        info(what, 1e3 * median(pj, 5), "ms");
        snprintf(what, sizeof what, "Kwok-Tsang pre-image of %d frames", m);
        report(what, 1e3 * median(kt, 5), "ms", 50);
        info("Kwok-Tsang reconstruction RMS (r = 20)", rms, "deg");
        reducer_destroy(rd);
        rd = NULL;
    }

    /* The eigen-solver against LAPACK dsyevr with an index range, on the
     * centred Gaussian kernel of the same data (built here: N^2 doubles). */
    {
        double sigma = 0.0;
        reducer_stats st = {0};
        if (reducer_fit(&(reducer_desc){.method = REDUCER_KPCA, .r = 1}, X, n, n, dim, &rd, &err) < 0)
            goto fail;
        reducer_get_stats(rd, &st);
        sigma = st.sigma;
        reducer_destroy(rd);
        rd = NULL;
        double *K = la_big_alloc((size_t)n * n * sizeof *K), *xx = malloc((size_t)n * sizeof *xx);
        double *cm = calloc((size_t)n, sizeof *cm), *V = malloc((size_t)n * 20 * sizeof *V);
        double w1[20], w2[20];
        if (!K || !xx || !cm || !V) {
            la_big_free(K);
            free(xx);
            free(cm);
            free(V);
            goto fail;
        }
        la_row_sqnorms(X, n, n, dim, xx);
        la_syrk_upper('N', n, dim, 1.0, X, n, 0.0, K, n);
        for (int j = 0; j < n; j++)
            for (int i = 0; i <= j; i++) {
                double d2 = xx[i] + xx[j] - 2.0 * K[i + (size_t)j * n];
                K[i + (size_t)j * n] = exp(-(d2 > 0 ? d2 : 0) / (2.0 * sigma * sigma));
            }
        la_mirror_upper(n, K, n);
        double all = 0;
        for (int j = 0; j < n; j++) {
            for (int i = 0; i < n; i++)
                cm[j] += K[i + (size_t)j * n];
            cm[j] /= n;
            all += cm[j] / n;
        }
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++)
                K[i + (size_t)j * n] -= cm[i] + cm[j] - all;
        la_eig_info inf;
        double t0 = mr_now_s();
        int rc1 = la_eig_top(n, K, n, 20, NULL, w1, V, n, &inf, &err);
        double t1 = mr_now_s();
        int rc2 = la_eig_top_dsyevr(n, K, n, 20, w2, V, n, &err);
        double t2 = mr_now_s();
        la_big_free(K);
        free(xx);
        free(cm);
        free(V);
        if (rc1 < 0 || rc2 < 0)
            goto fail;
        double dw = 0;
        for (int j = 0; j < 20; j++)
            if (fabs(w1[j] - w2[j]) > dw)
                dw = fabs(w1[j] - w2[j]);
        printf("eigen-solver on the centred kernel (top 20 of %d):\n", n);
        info("block Krylov (la_eig_top)", t1 - t0, "s");
        printf("  %-44s %10d     relative residual %.1e%s\n", "  block products", inf.iterations,
               inf.max_resid, inf.fell_back ? " (fell back to dsyevr)" : "");
        info("LAPACK dsyevr, index range (reference)", t2 - t1, "s");
        printf("  %-44s %10.1e     (largest eigenvalue %.4g)\n", "max |eigenvalue difference|", dw, w2[0]);
    }

    /* Isomap. */
    {
        double fit[3], bld[3], eig[3];
        reducer_stats st = {0};
        if (fit3(&(reducer_desc){.method = REDUCER_ISOMAP, .r = 10, .neighbors = 10}, X, n, dim, &rd,
                 &st, fit, bld, eig, &err) < 0)
            goto fail;
        printf("Isomap (k = 10, r = 10), median of 3:\n");
        info("graph build (k-NN, Dijkstra x N, centring)", median(bld, 3), "s");
        info("eigen-solve (block Krylov)", median(eig, 3), "s");
        report("fit total", median(fit, 3), "s", 1.5);
        double t0 = mr_now_s();
        if (reducer_project(rd, Q, n, m, Y, m, &err) < 0)
            goto fail;
        double t1 = mr_now_s();
        if (reducer_reconstruct(rd, 10, Y, m, m, Xh, m, &err) < 0)
            goto fail;
        double t2 = mr_now_s();
        char what[64];
        snprintf(what, sizeof what, "out-of-sample projection of %d frames", m);
        info(what, 1e3 * (t1 - t0), "ms");
        snprintf(what, sizeof what, "barycentric pre-image of %d frames", m);
        info(what, 1e3 * (t2 - t1), "ms");
        reducer_destroy(rd);
        rd = NULL;
    }

    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    double peak = (double)ru.ru_maxrss * 1024.0; /* Linux: kilobytes */
    double limit = 3.0 * (double)n * n * 8.0;
    if (getloadavg(la, 3) == 3)
        printf("(1-minute load average at end: %.2f)\n", la[0]);
    printf("memory:\n");
    printf("  %-44s %10.1f MB   target < %.1f MB (3 x N^2 x 8) %s\n", "peak resident (ru_maxrss)",
           peak / 1e6, limit / 1e6, peak < limit ? "PASS" : "MISS");
    ret = 0;
fail:
    if (ret)
        fprintf(stderr, "bench_analysis: %s\n", err.msg[0] ? err.msg : "out of memory");
    reducer_destroy(rd);
    for (int t = 0; t < 11; t++)
        motion_free(&mo[t]);
    skel_destroy(skel);
    free(X);
    free(Y);
    free(Xh);
    return ret;
}
