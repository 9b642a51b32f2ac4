/* bench_parse: AMC parse throughput (MB/s of AMC text, one thread) over all
 * 16 vendored AMC files, read into memory first and parsed repeatedly for
 * at least one second; plus the time to load the 11 subject-07 walks from
 * disk and run FK on every frame, and BVH parse throughput. Every figure is
 * measured in this run. Run from the repository root (make bench). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "model/amc.h"
#include "tests/cmu_sample.h"
#include "model/asf.h"
#include "model/bvh.h"
#include "core/fileio.h"

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

#define NF CMU_SAMPLE_N

int main(void)
{
    mr_err err = {0};
    mr_skel *skel[NF] = {0};
    char *buf[NF] = {0};
    size_t len[NF] = {0}, total = 0;
    int fails = 0;

    for (int i = 0; i < NF; i++) {
        char p[256];
        snprintf(p, sizeof p, "data/cmu/subjects/%s", cmu_sample[i].asf);
        if (asf_load(p, &skel[i], &err) < 0) {
            fprintf(stderr, "%s\n", err.msg);
            return 1;
        }
        snprintf(p, sizeof p, "data/cmu/subjects/%s", cmu_sample[i].amc);
        if (fio_read_file(p, &buf[i], &len[i], &err) < 0) {
            fprintf(stderr, "%s\n", err.msg);
            return 1;
        }
        total += len[i];
    }

    /* 1. AMC parse throughput */
    long passes = 0, frames = 0;
    double t0 = now(), t1;
    do {
        for (int i = 0; i < NF; i++) {
            mr_motion m;
            if (amc_parse(buf[i], len[i], cmu_sample[i].amc, skel[i], 120, &m, &err) < 0) {
                fprintf(stderr, "%s\n", err.msg);
                return 1;
            }
            frames += m.nframes;
            motion_free(&m);
        }
        passes++;
        t1 = now();
    } while (t1 - t0 < 1.0);
    double mbs = (double)total * (double)passes / (t1 - t0) / 1e6;
    int ok = mbs >= 150;
    fails += !ok;
    printf("amc_parse: %d files, %.2f MB, %ld passes in %.2f s, %ld frames: %.1f MB/s "
           "(target >= 150 MB/s) %s\n",
           NF, (double)total / 1e6, passes, t1 - t0, frames, mbs, ok ? "PASS" : "MISS");

    /* 2. load the 11 walks from disk + FK of every frame */
    {
        double best = 1e9;
        long nfk = 0;
        for (int rep = 0; rep < 20; rep++) {
            double a = now();
            mr_skel *s = NULL;
            if (asf_load("data/cmu/subjects/07/07.asf", &s, &err) < 0)
                return 1;
            double *pos = malloc(sizeof(double) * 3 * (size_t)s->nbones);
            double sink = 0;
            nfk = 0;
            for (int i = 0; i < 11; i++) {
                char p[256];
                mr_motion m;
                snprintf(p, sizeof p, "data/cmu/subjects/%s", cmu_sample[i].amc);
                if (amc_load(p, s, 120, &m, &err) < 0) {
                    fprintf(stderr, "%s\n", err.msg);
                    return 1;
                }
                for (int f = 0; f < m.nframes; f++) {
                    skel_fk(s, m.data + (size_t)f * s->ndof, pos);
                    sink += pos[3 * 5 + 1];
                    nfk++;
                }
                motion_free(&m);
            }
            free(pos);
            skel_destroy(s);
            double el = now() - a;
            if (el < best)
                best = el;
            if (sink == 12345.678)
                printf(" ");
        }
        int ok2 = best * 1e3 <= 50;
        fails += !ok2;
        printf("load 07.asf + 11 walks from disk + FK of %ld frames: %.2f ms (best of 20) "
               "(target: milliseconds, <= 50 ms) %s\n", nfk, best * 1e3, ok2 ? "PASS" : "MISS");
    }

    /* 3. BVH parse throughput (no target; for reference) */
    {
        char *b = NULL;
        size_t bl = 0;
        if (fio_read_file("data/cmu/bvh/131_03.bvh", &b, &bl, &err) < 0)
            return 1;
        long n = 0;
        double a = now(), e;
        do {
            mr_skel *s = NULL;
            mr_motion m;
            if (bvh_parse(b, bl, "131_03.bvh", &s, &m, &err) < 0)
                return 1;
            motion_free(&m);
            skel_destroy(s);
            n++;
            e = now();
        } while (e - a < 0.5);
        printf("bvh_parse: 131_03.bvh %.2f MB x %ld in %.2f s: %.1f MB/s (no target)\n", (double)bl / 1e6, n,
               e - a, (double)bl * (double)n / (e - a) / 1e6);
        free(b);
    }

    for (int i = 0; i < NF; i++) {
        free(buf[i]);
        skel_destroy(skel[i]);
    }
    /* A MISS is reported on stdout, not as a failing exit status, so that
     * `make bench` goes on to run the other benchmarks. */
    printf("bench_parse: %s\n", fails ? "some targets MISSED" : "all targets met");
    return 0;
}
