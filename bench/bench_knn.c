/* bench_knn: k nearest neighbours of real poses, brute force against the
 * FLANN indexes (analysis/knn.h), at d = 60 (the Euler features: every DOF
 * but root TX and TZ).
 *
 * Poses: every AMC of out/cmu-large/ (tools/cmu_large.sh unpacks it), each
 * with its subject's ASF, at 30 fps (every fourth 120 fps frame): about
 * 70,000 poses. N = 5,000 and 20,000 are evenly strided subsets of them
 * (bench_knn full: also all of them). For each N, the k = 10 graph (every
 * pose's 10 nearest other poses) by brute force (KNN_EXACT), by one kd-tree
 * searched exhaustively (KNN_TREE, exact) and by the kd-tree forest
 * (KNN_FOREST, 4 trees) at several checks; for each, its wall and CPU
 * seconds, its recall (the fraction of brute force's 10 neighbours it
 * found: below 1 for an exact search only where poses tie at the 10th
 * place) and the fraction of its neighbour distances equal to brute
 * force's bit for bit (1 for an exact search, ties or not). Wall-clock on a
 * shared machine: the load average is printed. Without out/cmu-large it
 * says so and exits 0. Run from the repository root (make bench).
 */
#include <glob.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "analysis/knn.h"
#include "core/clock.h"
#include "model/amc.h"
#include "model/asf.h"
#include "model/motion.h"
#include "model/skel.h"

#define DIM 60
#define K 10

typedef struct poses {
    double *rows; /* row-major, n x DIM */
    int n, cap;
} poses;

/* Appends every fourth frame of m (120 -> 30 fps), root TX and TZ left out. */
static int add_motion(poses *P, const mr_skel *s, const mr_motion *m)
{
    int root = skel_find_bone(s, "root");
    int tx = skel_dof_index(s, root, MR_TX), tz = skel_dof_index(s, root, MR_TZ);
    if (s->ndof - 2 != DIM)
        return -1;
    for (int f = 0; f < m->nframes; f += 4) {
        if (P->n == P->cap) {
            int cap = P->cap ? 2 * P->cap : 4096;
            double *r = realloc(P->rows, (size_t)cap * DIM * sizeof *r);
            if (!r)
                return -1;
            P->rows = r;
            P->cap = cap;
        }
        double *row = P->rows + (size_t)P->n++ * DIM;
        for (int c = 0, o = 0; c < s->ndof; c++)
            if (c != tx && c != tz)
                row[o++] = m->data[(size_t)f * s->ndof + c];
    }
    return 0;
}

/* Every subject folder's ASF and its AMCs, in glob (sorted) order. */
static int load_all(poses *P, mr_err *err)
{
    glob_t ga;
    if (glob("out/cmu-large/subjects/*/*.asf", 0, NULL, &ga) != 0)
        return 1;
    glob("out/cmu-large/excerpts/subjects/*/*.asf", GLOB_APPEND, NULL, &ga);
    int ret = 0;
    for (size_t a = 0; a < ga.gl_pathc && ret == 0; a++) {
        mr_skel *s = NULL;
        char pat[1024];
        snprintf(pat, sizeof pat, "%.*s*.amc",
                 (int)(strrchr(ga.gl_pathv[a], '/') - ga.gl_pathv[a] + 1), ga.gl_pathv[a]);
        glob_t gm;
        if (asf_load(ga.gl_pathv[a], &s, err) < 0 || glob(pat, 0, NULL, &gm) != 0) {
            skel_destroy(s);
            ret = -1;
            break;
        }
        for (size_t i = 0; i < gm.gl_pathc && ret == 0; i++) {
            mr_motion m = {0};
            ret = amc_load(gm.gl_pathv[i], s, 120, &m, err) < 0 ? -1 : add_motion(P, s, &m);
            motion_free(&m);
        }
        globfree(&gm);
        skel_destroy(s);
    }
    globfree(&ga);
    return ret;
}

/* Column-major n x DIM of rows 0, step, 2 step, ... of P. */
static double *subset(const poses *P, int n)
{
    double *X = malloc((size_t)n * DIM * sizeof *X);
    if (!X)
        return NULL;
    for (int i = 0; i < n; i++) {
        const double *row = P->rows + (size_t)((long long)i * P->n / n) * DIM;
        for (int c = 0; c < DIM; c++)
            X[i + (size_t)c * n] = row[c];
    }
    return X;
}

static double recall(const int *got, const int *exact, int n)
{
    long long hit = 0;
    for (int i = 0; i < n; i++)
        for (int a = 0; a < K; a++)
            for (int b = 0; b < K; b++)
                if (got[(size_t)i * K + a] == exact[(size_t)i * K + b]) {
                    hit++;
                    break;
                }
    return (double)hit / ((double)n * K);
}

/* CPU seconds of the process, every thread (OpenBLAS's and FLANN's). */
static double cpu_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* Fraction of the n x K distances equal bit for bit to the exact ones: 1
 * when a search returns the exact neighbours up to ties. */
static double same_dist(const double *got, const double *exact, int n)
{
    long long same = 0;
    for (size_t i = 0; i < (size_t)n * K; i++)
        same += got[i] == exact[i];
    return (double)same / ((double)n * K);
}

/* One graph search of X (n poses) into idx, dist; exact, exd: brute force's
 * result to compare with (NULL: this is it). */
static int run(const char *what, const knn_desc *d, const double *X, int n, const int *exact,
               const double *exd, int *idx, double *dist, mr_err *err)
{
    double t0 = mr_now_s(), c0 = cpu_s();
    if (knn_graph_desc(d, X, n, n, DIM, K, idx, dist, err) < 0)
        return -1;
    double t = mr_now_s() - t0, c = cpu_s() - c0;
    printf("  N %6d  %-34s %8.3f s wall %8.3f s CPU  recall %.4f  same distances %.4f\n", n,
           what, t, c, exact ? recall(idx, exact, n) : 1.0, exd ? same_dist(dist, exd, n) : 1.0);
    fflush(stdout);
    return 0;
}

static int bench_n(const poses *P, int n, mr_err *err)
{
    int ret = -1;
    double *X = subset(P, n);
    int *ex = malloc((size_t)n * K * sizeof *ex), *idx = malloc((size_t)n * K * sizeof *idx);
    double *exd = malloc((size_t)n * K * sizeof *exd), *dist = malloc((size_t)n * K * sizeof *dist);
    if (!X || !ex || !idx || !exd || !dist)
        goto fail;
    if (run("brute force (exact)", &(knn_desc){.mode = KNN_EXACT}, X, n, NULL, NULL, ex, exd, err) < 0 ||
        run("kd-tree, searched to the end", &(knn_desc){.mode = KNN_TREE}, X, n, ex, exd, idx, dist,
            err) < 0)
        goto fail;
    static const int checks[] = {32, 128, 512};
    for (int c = 0; c < 3; c++) {
        char what[64];
        snprintf(what, sizeof what, "kd forest, 4 trees, checks %d", checks[c]);
        if (run(what, &(knn_desc){.mode = KNN_FOREST, .checks = checks[c]}, X, n, ex, exd, idx,
                dist, err) < 0)
            goto fail;
    }
    if (run("auto (knn_graph)", NULL, X, n, ex, exd, idx, dist, err) < 0)
        goto fail;
    ret = 0;
fail:
    free(X);
    free(ex);
    free(idx);
    free(exd);
    free(dist);
    return ret;
}

int main(int argc, char **argv)
{
    mr_err err = {0};
    poses P = {0};
    int full = argc > 1 && strcmp(argv[1], "full") == 0;
    double t0 = mr_now_s();
    int r = load_all(&P, &err);
    if (r > 0) {
        printf("bench_knn: out/cmu-large/ not found (sh tools/cmu_large.sh): skipped\n");
        return 0;
    }
    if (r < 0) {
        fprintf(stderr, "bench_knn: %s\n", err.msg[0] ? err.msg : "loading failed");
        free(P.rows);
        return 1;
    }
    printf("bench_knn: %d poses of out/cmu-large/ at 30 fps, d = %d, k = %d (loaded in %.1f s)\n",
           P.n, DIM, K, mr_now_s() - t0);
    double la[3];
    if (getloadavg(la, 3) == 3)
        printf("(1-minute load average at start: %.2f)\n", la[0]);
    static const int sizes[] = {5000, 20000};
    for (int s = 0; s < 2 + full; s++)
        if (bench_n(&P, s < 2 ? sizes[s] : P.n, &err) < 0) {
            fprintf(stderr, "bench_knn: %s\n", err.msg);
            free(P.rows);
            return 1;
        }
    free(P.rows);
    return 0;
}
