/* bench_render: the render wing's throughput at 1280x720 with 6 panels, the
 * default x264 preset (superfast, 2 threads) and antialiasing on, measured in
 * ONE run on the same frames:
 *
 *   render alone   video_renderer_draw: CPU floor, GL figures
 *                  (antialiased by their shader's coverage) + readback +
 *                  compositing + labels, into memory, no encoding
 *   encode alone   the pre-rendered frames through swscale + x264
 *                  + MP4 mux
 *   whole          video_render: render thread (drawing + the colour
 *                  conversion) + encode thread (x264 + mux), to an MP4
 *
 * and prints the ratios against their targets (whole >= 90 % of encode
 * alone; render alone faster than encode alone) with PASS/MISS. The motion
 * is real CMU data: subject 07's walks 07_01..07_04 (120 fps) through FK,
 * joined end to end (each walk moved to start where the last ended, so the
 * follow camera never jumps) and resampled to 30 fps output (~377 frames);
 * panel 1 is the original, panels 2-6 the same motion with a small
 * deterministic perturbation standing in for reconstructions, each with
 * its error strip, per-joint error colours and two-line label, every figure
 * in left/right shades. The camera
 * is the default example's (configs/walk_study.ini: azimuth 90, elevation
 * 12, fov 35, automatic distance), so the figures are as large on screen
 * as there: the cost of rendering grows with their area. AA-off figures
 * are printed for reference. Five rounds of all five runs, back to back;
 * the ratios are taken within each round, whose runs share the machine's
 * state, and the median round is judged, since the machine's speed drifts
 * by 10-20 % from minute to minute. Run from the repository root (make
 * bench); scratch files go to $MR_BENCH_TMP (default out/bench-tmp). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "render/encoder.h"
#include "render/gl.h"
#include "render/video.h"
#include "render/video_renderer.h"
#include "model/amc.h"
#include "model/asf.h"
#include "model/skel.h"

#define W 1280
#define H 720
#define NPANELS 6
/* the encoder settings of the config's defaults */
#define CRF 23
#define PRESET "superfast"
#define THREADS 2

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static double cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Renders every frame of d into frames (nout x W*H*4). Returns fps or -1. */
static double render_alone(const video_desc *d, unsigned char *frames, int nout, double *cpu_ms)
{
    mr_err err = {0};
    video_renderer *r = NULL;
    if (video_renderer_create(d, &r, &err) < 0) { fprintf(stderr, "%s\n", err.msg); return -1; }
    /* Warm-up: llvmpipe compiles shader variants on first use. */
    for (int k = 0; k < 24; k++)
        if (video_renderer_draw(r, k, frames, &err) < 0) { fprintf(stderr, "%s\n", err.msg); return -1; }
    double t0 = now(), c0 = cpu_now();
    for (int k = 0; k < nout; k++)
        if (video_renderer_draw(r, k, frames + (size_t)k * W * H * 4, &err) < 0) {
            fprintf(stderr, "%s\n", err.msg);
            video_renderer_destroy(r);
            return -1;
        }
    double t = now() - t0;
    *cpu_ms = (cpu_now() - c0) / nout * 1000;
    video_renderer_destroy(r);
    return nout / t;
}

static double encode_alone(const char *path, const unsigned char *frames, int nout, double *cpu_ms)
{
    mr_err err = {0};
    enc *e = NULL;
    size_t fsz = (size_t)W * H * 4;
    double t0 = now(), c0 = cpu_now();
    if (enc_open(&(enc_desc){ .path = path, .width = W, .height = H, .fps = 30, .crf = CRF,
                              .preset = PRESET, .threads = THREADS }, &e, &err) < 0) {
        fprintf(stderr, "%s\n", err.msg);
        return -1;
    }
    for (int k = 0; k < nout; k++)
        if (enc_write_bgra(e, frames + (size_t)k * fsz, &err) < 0) {
            fprintf(stderr, "%s\n", err.msg);
            enc_close(&e);
            return -1;
        }
    if (enc_finish(e, &err) < 0) { fprintf(stderr, "%s\n", err.msg); enc_close(&e); return -1; }
    enc_close(&e);
    *cpu_ms = (cpu_now() - c0) / nout * 1000;
    return nout / (now() - t0);
}

/* The median of n (odd, at most 15) values. */
static double median(const double *v, int n)
{
    double s[15];
    for (int i = 0; i < n; i++) {
        int j = i;
        for (; j > 0 && s[j - 1] > v[i]; j--) s[j] = s[j - 1];
        s[j] = v[i];
    }
    return s[n / 2];
}

static double whole(const video_desc *d, int nout, double *cpu_ms)
{
    mr_err err = {0};
    double t0 = now(), c0 = cpu_now();
    if (video_render(d, &err) < 0) { fprintf(stderr, "%s\n", err.msg); return -1; }
    *cpu_ms = (cpu_now() - c0) / nout * 1000;
    return nout / (now() - t0);
}

int main(void)
{
    const char *tmp = getenv("MR_BENCH_TMP");
    if (!tmp || !tmp[0]) tmp = "out/bench-tmp";
    mr_err err = {0};
    mr_skel *s = NULL;
    if (asf_load("data/cmu/subjects/07/07.asf", &s, &err) < 0) { fprintf(stderr, "%s\n", err.msg); return 1; }
    const char *trials[] = { "07_01", "07_02", "07_03", "07_04" };
    int nj = s->nbones, nsrc = 0;
    double *joints = NULL;
    for (int t = 0; t < 4; t++) {
        char path[256];
        snprintf(path, sizeof path, "data/cmu/subjects/07/%s.amc", trials[t]);
        mr_motion m = {0};
        if (amc_load(path, s, 120, &m, &err) < 0) { fprintf(stderr, "%s\n", err.msg); return 1; }
        double *nj2 = realloc(joints, sizeof(double) * 3 * (size_t)nj * (size_t)(nsrc + m.nframes));
        if (!nj2) return 1;
        joints = nj2;
        double *seg = joints + (size_t)nsrc * nj * 3;
        for (int f = 0; f < m.nframes; f++)
            skel_fk(s, m.data + (size_t)f * s->ndof, seg + (size_t)f * nj * 3);
        if (nsrc > 0) {
            /* Each walk starts where the one before ended (root x, z), so
             * the follow camera never jumps and the automatic framing is a
             * single walk's, as in the default example. */
            const double *last = seg - (size_t)nj * 3;
            double dx = last[0] - seg[0], dz = last[2] - seg[2];
            for (size_t i = 0; i < (size_t)m.nframes * nj; i++) {
                seg[3 * i] += dx;
                seg[3 * i + 2] += dz;
            }
        }
        nsrc += m.nframes;
        motion_free(&m);
    }
    int *parent = malloc(sizeof(int) * (size_t)nj);
    signed char *side = malloc((size_t)nj);   /* the left/right shades, as the program draws them */
    for (int j = 0; j < nj; j++) {
        parent[j] = s->bones[j].parent;
        side[j] = (signed char)video_joint_side(s->bones[j].name);
    }

    /* Panels 2-6: the walk with a smooth per-panel wobble of a few cm. */
    video_panel panels[NPANELS];
    double *rec[NPANELS] = {0}, *ferr[NPANELS] = {0}, *jerr[NPANELS] = {0};
    char labels[NPANELS][96];
    panels[0] = (video_panel){ .label = "original 07_01-04", .role = VIDEO_ROLE_ORIGINAL, .joints = joints };
    size_t nv = (size_t)nsrc * nj * 3;
    for (int p = 1; p < NPANELS; p++) {
        rec[p] = malloc(sizeof(double) * nv);
        ferr[p] = calloc((size_t)nsrc, sizeof(double));   /* the strip: per-frame error */
        jerr[p] = calloc((size_t)nsrc * nj, sizeof(double));   /* per-joint error colours */
        double ss = 0;
        for (size_t i = 0; i < nv; i++) {
            double dv = (6.0 - p) * 0.8 * sin(0.013 * (double)i + p);
            rec[p][i] = joints[i] + dv;
            ss += dv * dv;
            ferr[p][i / 3 / nj] += dv * dv / nj;
            jerr[p][i / 3] += fabs(dv);
        }
        for (int f = 0; f < nsrc; f++) ferr[p][f] = sqrt(ferr[p][f]);
        snprintf(labels[p], sizeof labels[p], "perturbed %d\npos RMS %.2f cm \u00b7 angle 1.0\u00b0", p,
                 sqrt(ss / (nv / 3)));
        panels[p] = (video_panel){ .label = labels[p], .role = VIDEO_ROLE_RECON, .joints = rec[p],
                                   .frame_err = ferr[p], .joint_err = jerr[p] };
    }
    char mp4[512];
    snprintf(mp4, sizeof mp4, "%s/bench_render.mp4", tmp);
    video_desc d = { .path = mp4, .width = W, .height = H, .fps = 30, .src_fps = 120,
                     .nframes = nsrc, .njoints = nj, .parent = parent, .root_joint = 0,
                     .head_joint = skel_find_bone(s, "head"), .panels = panels, .npanels = NPANELS,
                     .title = "bench: 07 walks, 6 panels",
                     .side = side,
                     /* the camera of configs/walk_study.ini */
                     .camera_set = 1, .azimuth_deg = 90, .elevation_deg = 12, .fov_deg = 35,
                     .crf = CRF, .preset = PRESET, .threads = THREADS };
    int nout = video_output_frames(nsrc, 120, 30);
    size_t fsz = (size_t)W * H * 4;
    unsigned char *frames = malloc(fsz * (size_t)nout);
    if (!frames) { fprintf(stderr, "bench_render: cannot hold %d frames\n", nout); return 1; }
    /* Fault the pages in before timing. Not with zeros: the compiler may
     * turn malloc + memset(0) into calloc, whose fresh pages are never
     * touched. */
    memset(frames, 1, fsz * (size_t)nout);

    double la0[3] = {0};
    if (getloadavg(la0, 3) < 0) la0[0] = -1;
    printf("bench_render: load average at the start %.2f\n", la0[0]);
    printf("bench_render: %dx%d, %d panels, %d output frames (30 fps) from %d CMU frames, "
           "x264 %s crf %d, %d threads, %ld CPUs online\n",
           W, H, NPANELS, nout, nsrc, PRESET, CRF, THREADS, sysconf(_SC_NPROCESSORS_ONLN));

    video_desc dn = d;
    dn.no_antialias = 1;
    char ep[512], np[512];
    snprintf(ep, sizeof ep, "%s/bench_encode.mp4", tmp);
    snprintf(np, sizeof np, "%s/bench_render_noaa.mp4", tmp);
    dn.path = np;

    /* ROUNDS rounds, each: render alone (AA off, then on: the frames it
     * leaves are the encoder's), encode alone, whole (AA on, then off),
     * back to back. The ratios are taken within a round, whose runs share
     * the machine's state of those ~20 s (its speed drifts by 10-20 % from
     * minute to minute here), and the median of the rounds is judged. */
    enum { ROUNDS = 5 };
    double rn[ROUNDS], rnc[ROUNDS], ra[ROUNDS], rac[ROUNDS], en[ROUNDS], enc_[ROUNDS];
    double wa[ROUNDS], wac[ROUNDS], wn[ROUNDS], wnc[ROUNDS];
    for (int k = 0; k < ROUNDS; k++) {
        if ((rn[k] = render_alone(&dn, frames, nout, &rnc[k])) < 0) return 1;
        if ((ra[k] = render_alone(&d, frames, nout, &rac[k])) < 0) return 1;
        if ((en[k] = encode_alone(ep, frames, nout, &enc_[k])) < 0) return 1;
        if ((wa[k] = whole(&d, nout, &wac[k])) < 0) return 1;
        if ((wn[k] = whole(&dn, nout, &wnc[k])) < 0) return 1;
    }

    double la[3] = {0};
    if (getloadavg(la, 3) < 0) la[0] = la[1] = la[2] = -1;
    printf("  load average at the end: %.2f %.2f %.2f (this benchmark itself keeps 2-3 threads busy on\n"
           "  a shared machine; clearly more means other processes took CPU from these runs)\n",
           la[0], la[1], la[2]);
    printf("  fps (ms CPU per frame)  render AA on    render AA off   encode alone    whole AA on     whole AA off\n");
    double q1[ROUNDS], q2[ROUNDS], q3[ROUNDS];
    for (int k = 0; k < ROUNDS; k++) {
        printf("  round %d             %6.1f (%4.1f)  %6.1f (%4.1f)  %6.1f (%4.1f)  %6.1f (%4.1f)  %6.1f (%4.1f)\n", k + 1,
               ra[k], rac[k], rn[k], rnc[k], en[k], enc_[k], wa[k], wac[k], wn[k], wnc[k]);
        q1[k] = wa[k] / en[k];
        q2[k] = ra[k] / en[k];
        q3[k] = wn[k] / en[k];
    }
    printf("  whole / encode alone, AA on, per round:");
    for (int k = 0; k < ROUNDS; k++) printf(" %.1f %%", 100 * q1[k]);
    printf("  (AA off:");
    for (int k = 0; k < ROUNDS; k++) printf(" %.1f %%", 100 * q3[k]);
    printf(")\n");
    double m1 = median(q1, ROUNDS), m2 = median(q2, ROUNDS);
    printf("  whole / encode alone  = %5.1f %% (median of the rounds)   target >= 90 %%   %s\n", 100 * m1,
           m1 >= 0.90 ? "PASS" : "MISS");
    printf("  render / encode alone = %5.2f x (median of the rounds)   target >  1 x    %s\n", m2,
           m2 > 1 ? "PASS" : "MISS");
    int mk = 0;   /* the median round of q1, for the CPU bound */
    for (int k = 0; k < ROUNDS; k++) if (q1[k] == m1) mk = k;
    double rcpu = rac[mk], ecpu = enc_[mk];
    /* With 2 cores the whole cannot beat 2 / (render CPU + encode CPU). */
    printf("  CPU bound for the whole on %ld CPUs: %.1f fps (render + encode CPU per frame, median round)\n",
           sysconf(_SC_NPROCESSORS_ONLN), sysconf(_SC_NPROCESSORS_ONLN) * 1000.0 / (rcpu + ecpu));

    free(frames);
    for (int p = 1; p < NPANELS; p++) {
        free(rec[p]);
        free(ferr[p]);
        free(jerr[p]);
    }
    free(side);
    free(parent);
    free(joints);
    skel_destroy(s);
    gl_shutdown();
    return 0;
}
