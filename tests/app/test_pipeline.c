/* End-to-end tests of the mocaprender binary: exit codes, error messages
 * with file:line, dry runs that write nothing, and the outputs of a small
 * real run (AMC files that parse back, a CSV whose numbers are reproduced
 * from those files, JSON, plot, video), atomicity on failure.
 *
 * The binary is $MR_TEST_BIN (the Makefile sets it); scratch files go under
 * $MR_TEST_TMP/pipeline. Runs from the repository root. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "analysis/metrics.h"
#include "model/amc.h"
#include "model/asf.h"
#include "model/motion.h"
#include "core/fileio.h"
#include "model/skel.h"
#include "tests/common/testutil.h"

static char tmp[400];
static char bin[512];
static char repo_root[512]; /* the repository root (cwd), for the generated configs */

/* Runs the binary with args (split at spaces), stdout+stderr captured into
 * *out (caller frees); returns the exit status. */
static int run_bin(const char *args, char **out)
{
    char log[600];
    snprintf(log, sizeof log, "%s/last.log", tmp);
    int st = spawn_wait(&(spawn_desc){ .prog = bin, .argline = args, .out = log, .err = log }, 0);
    if (out)
        *out = slurp(log, NULL);
    return st;
}

/* Writes text to path, with every "@/" replaced by the repository root, so
 * generated configs find data/ wherever MR_TEST_TMP is. */
static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    for (const char *p = text; *p; p++) {
        if (p[0] == '@' && p[1] == '/')
            fprintf(f, "%s", repo_root);
        else
            fputc(*p, f);
    }
    fclose(f);
}

/* A small real study: two training walks, one held-out walk, PCA at two
 * dimensions and Isomap, a 2-panel 320x180 video. Paths relative to tmp/. */
static void write_small_config(const char *path, const char *out_dir, const char *extra_video)
{
    char text[4096];
    snprintf(text, sizeof text,
             "[data]\n"
             "skeleton = @/data/cmu/subjects/07/07.asf\n"
             "train = @/data/cmu/subjects/07/07_02.amc @/data/cmu/subjects/07/07_03.amc\n"
             "train = @/data/cmu/subjects/07/07_06.amc\n"
             "test = @/data/cmu/subjects/07/07_01.amc\n"
             "fps = 30\n"
             "[pca]\n"
             "dims = 2 10\n"
             "[isomap]\n"
             "dims = 4\n"
             "neighbors = 8\n"
             "[output]\n"
             "dir = %s\n"
             "[video]\n"
             "panels = original pca:10\n"
             "width = 320\n"
             "height = 180\n"
             "%s",
             out_dir, extra_video ? extra_video : "");
    write_text(path, text);
}

/* write_small_config to <tmp>/name, whose path goes to cfgp (600 bytes). */
static void small_config(char *cfgp, const char *name, const char *out_dir, const char *extra_video)
{
    snprintf(cfgp, 600, "%s/%s", tmp, name);
    write_small_config(cfgp, out_dir, extra_video);
}

/* Runs the binary with the options opts ("" for none) and then the config
 * cfgp (NULL for none), output captured as run_bin does; returns the exit
 * status. */
static int run_cfg(const char *opts, const char *cfgp, char **out)
{
    char args[1600];
    snprintf(args, sizeof args, "%s%s%s", opts, *opts && cfgp ? " " : "", cfgp ? cfgp : "");
    return run_bin(args, out);
}

/* run_cfg(opts, cfgp) must exit with code and print each of the strings
 * that follow code (a NULL ends them). */
static void expect_run(const char *opts, const char *cfgp, int code, ...)
{
    char *out = NULL;
    assert_int_equal(run_cfg(opts, cfgp, &out), code);
    assert_non_null(out);
    va_list ap;
    va_start(ap, code);
    for (const char *want; (want = va_arg(ap, const char *));)
        if (!strstr(out, want))
            fail_msg("'%s%s%s' printed no '%s':\n%s", opts, cfgp ? " " : "", cfgp ? cfgp : "",
                     want, out);
    va_end(ap);
    free(out);
}

static void test_help_version_usage(void **state)
{
    (void)state;
    expect_run("--help", NULL, 0, "--dry-run", NULL);
    expect_run("--version", NULL, 0, "mocaprender", NULL);
    expect_run("--no-such-option x.ini", NULL, 2, "mocaprender: error:", NULL);
    expect_run("", NULL, 2, NULL);
}

static void test_bad_config_reports_line(void **state)
{
    (void)state;
    char cfgp[600];
    snprintf(cfgp, sizeof cfgp, "%s/bad.ini", tmp);
    write_text(cfgp, "[data]\nskeleton = @/data/cmu/subjects/07/07.asf\n"
                     "train = @/data/cmu/subjects/07/07_02.amc\nfps = fast\n[pca]\ndims = 2\n");
    char want[700];
    snprintf(want, sizeof want, "%s:4: error:", cfgp);
    expect_run("", cfgp, 2, want, NULL);

    /* a missing motion file names the config line of its key */
    write_text(cfgp, "[data]\nskeleton = @/data/cmu/subjects/07/07.asf\n"
                     "train = nothere.amc\n[pca]\ndims = 2\n");
    snprintf(want, sizeof want, "%s:3: error:", cfgp);
    expect_run("", cfgp, 2, want, NULL);
}

/* A corrupted AMC (one value removed on a known line) stops the run with
 * the AMC's own file:line, exit 2, and leaves no output behind. */
static void test_bad_motion_reports_amc_line(void **state)
{
    (void)state;
    char *buf;
    size_t len;
    assert_int_equal(fio_read_file("data/cmu/subjects/07/07_02.amc", &buf, &len, NULL), 0);
    /* line 38 of 07_02.amc is frame 2's "thorax" line: cut it to 2 values */
    const char *p = buf;
    for (int line = 1; line < 38; line++)
        p = strchr(p, '\n') + 1;
    assert_memory_equal(p, "thorax ", 7);
    const char *eol = strchr(p, '\n');
    const char *last = eol;
    while (last[-1] != ' ')
        last--;
    char amc[600], cfgp[600], outd[600];
    snprintf(amc, sizeof amc, "%s/broken.amc", tmp);
    FILE *f = fopen(amc, "wb");
    fwrite(buf, 1, (size_t)(last - 1 - buf), f);
    fwrite(eol, 1, len - (size_t)(eol - buf), f);
    fclose(f);
    free(buf);
    snprintf(cfgp, sizeof cfgp, "%s/broken.ini", tmp);
    snprintf(outd, sizeof outd, "%s/broken_out", tmp);
    write_text(cfgp, "[data]\nskeleton = @/data/cmu/subjects/07/07.asf\n"
                     "train = broken.amc\n[pca]\ndims = 2\n[output]\ndir = broken_out\n"
                     "[video]\nenabled = false\n");
    char want[700];
    snprintf(want, sizeof want, "%s:38: error: bone 'thorax' has 2 values, its dof line declares 3", amc);
    expect_run("", cfgp, 2, want, NULL);
    assert_false(file_exists(outd));
}

static void test_dry_run_writes_nothing(void **state)
{
    (void)state;
    char cfgp[600], outd[600];
    small_config(cfgp, "dry.ini", "dry_out", NULL);
    snprintf(outd, sizeof outd, "%s/dry_out", tmp);
    expect_run("--dry-run", cfgp, 0, "would write", "comparison.mp4", NULL);
    assert_false(file_exists(outd));

    /* dims larger than the feature count are found by a dry run too */
    write_text(cfgp, "[data]\nskeleton = @/data/cmu/subjects/07/07.asf\n"
                     "train = @/data/cmu/subjects/07/07_02.amc\nfps = 30\n[pca]\ndims = 61\n"
                     "[video]\nenabled = false\n");
    expect_run("--dry-run", cfgp, 2, ":5: error: [pca] dims: 61 exceeds the 60 features", NULL);
}

/* Finds the CSV row for (method, dim) and returns its pos_rms_cm. */
static double csv_pos_rms(const char *csv, const char *method, int dim, double *angle)
{
    char key[64];
    snprintf(key, sizeof key, "\n%s,", method);
    for (const char *p = strstr(csv, key); p; p = strstr(p + 1, key)) {
        char id[32], type[32], pre[32], motion[32];
        int d, fold;
        double a, rms, mpjpe;
        if (sscanf(p + 1, "%31[^,],%31[^,],%31[^,],%d,%d,%31[^,],%lf,%lf,%lf", id, type, pre, &d,
                   &fold, motion, &a, &rms, &mpjpe) == 9 && d == dim) {
            *angle = a;
            return rms;
        }
    }
    fail_msg("no CSV row for %s r=%d", method, dim);
    return NAN;
}

static void test_full_run_outputs(void **state)
{
    (void)state;
    char cfgp[600], outd[600], path[800], *out = NULL;
    small_config(cfgp, "small.ini", "small_out", "stills = 2\n");
    snprintf(outd, sizeof outd, "%s/small_out", tmp);
    assert_int_equal(run_cfg("-q", cfgp, &out), 0);
    /* quiet and not a terminal: the table (stdout) only */
    assert_int_equal(strncmp(out, "method ", 7), 0);
    assert_null(strstr(out, "writing into"));
    free(out);

    const char *files[] = { "errors.csv", "errors.json", "errors.png", "comparison.mp4",
                            "stills/comparison_2.png", "amc/07_01_pca_r2.amc",
                            "amc/07_01_pca_r10.amc", "amc/07_01_isomap_r4.amc" };
    for (size_t i = 0; i < sizeof files / sizeof *files; i++) {
        snprintf(path, sizeof path, "%s/%s", outd, files[i]);
        if (!file_exists(path))
            fail_msg("missing output %s", path);
    }
    /* no temporary file left anywhere in the output folder */
    DIR *d = opendir(outd);
    assert_non_null(d);
    for (struct dirent *e; (e = readdir(d));)
        assert_null(strstr(e->d_name, ".tmp"));
    closedir(d);

    /* the CSV: one row per (method, dim, motion) and per baseline, errors
     * fall with r */
    char *csv;
    size_t len;
    snprintf(path, sizeof path, "%s/errors.csv", outd);
    assert_int_equal(fio_read_file(path, &csv, &len, NULL), 0);
    int rows = 0;
    for (const char *p = csv; (p = strchr(p, '\n')); p++)
        rows++;
    assert_int_equal(rows, 1 + 3 + 3);
    double a2, a10, ai;
    double e2 = csv_pos_rms(csv, "pca", 2, &a2);
    double e10 = csv_pos_rms(csv, "pca", 10, &a10);
    double ei = csv_pos_rms(csv, "isomap", 4, &ai);
    assert_true(e10 < e2);
    assert_true(a10 < a2);
    assert_true(ei > 0 && isfinite(ei));

    /* the numbers are reproduced from the written AMC: FK of the original
     * and of the reconstruction (root path put back), then metrics */
    mr_skel *s = NULL;
    mr_motion orig = {0}, orig30 = {0}, rec = {0};
    assert_int_equal(asf_load("data/cmu/subjects/07/07.asf", &s, NULL), 0);
    assert_int_equal(amc_load("data/cmu/subjects/07/07_01.amc", s, 120, &orig, NULL), 0);
    assert_int_equal(motion_resample(&orig, 30, &orig30, NULL), 0);
    snprintf(path, sizeof path, "%s/amc/07_01_pca_r10.amc", outd);
    assert_int_equal(amc_load(path, s, 30, &rec, NULL), 0);
    assert_int_equal(rec.nframes, orig30.nframes);
    size_t nj = (size_t)s->nbones;
    double *P = malloc(sizeof(double) * 3 * nj * (size_t)rec.nframes);
    double *Q = malloc(sizeof(double) * 3 * nj * (size_t)rec.nframes);
    for (int f = 0; f < rec.nframes; f++) {
        skel_fk(s, orig30.data + (size_t)f * s->ndof, P + (size_t)f * 3 * nj);
        skel_fk(s, rec.data + (size_t)f * s->ndof, Q + (size_t)f * 3 * nj);
    }
    double rms, mean;
    metrics_positions(P, Q, rec.nframes, s->nbones, &rms, &mean);
    /* AMC values carry 6 significant digits: agreement to ~1e-3 cm */
    assert_true(fabs(rms - e10) < 2e-3);
    free(P);
    free(Q);
    motion_free(&rec);
    motion_free(&orig30);
    motion_free(&orig);
    skel_destroy(s);

    /* the JSON parses and agrees with the CSV */
    char *js;
    snprintf(path, sizeof path, "%s/errors.json", outd);
    assert_int_equal(fio_read_file(path, &js, &len, NULL), 0);
    cJSON *root = cJSON_Parse(js);
    assert_non_null(root);
    cJSON *res = cJSON_GetObjectItem(root, "results");
    assert_int_equal(cJSON_GetArraySize(res), 3 + 3);
    cJSON *r0 = cJSON_GetArrayItem(res, 3); /* after the baselines */
    assert_string_equal(cJSON_GetObjectItem(r0, "method")->valuestring, "pca");
    assert_true(fabs(cJSON_GetObjectItem(r0, "pos_rms_cm")->valuedouble - e2) < 1e-5);
    double ev = cJSON_GetObjectItem(r0, "explained_variance")->valuedouble;
    assert_true(ev > 0 && ev < 1);
    cJSON_Delete(root);
    free(js);
    free(csv);
}

/* Same config twice: identical MP4 and AMC bytes (the CSV holds fit
 * times, which differ from run to run). */
static void test_reproducible(void **state)
{
    (void)state;
    char cfgp[600], a[800], b[800];
    small_config(cfgp, "rep.ini", "rep_out", NULL);
    const char *names[] = { "comparison.mp4", "amc/07_01_isomap_r4.amc" };
    char *first[2];
    size_t flen[2];
    assert_int_equal(run_cfg("-q", cfgp, NULL), 0);
    for (int i = 0; i < 2; i++) {
        snprintf(a, sizeof a, "%s/rep_out/%s", tmp, names[i]);
        assert_int_equal(fio_read_file(a, &first[i], &flen[i], NULL), 0);
    }
    assert_int_equal(run_cfg("-q", cfgp, NULL), 0);
    for (int i = 0; i < 2; i++) {
        char *second;
        size_t slen;
        snprintf(b, sizeof b, "%s/rep_out/%s", tmp, names[i]);
        assert_int_equal(fio_read_file(b, &second, &slen, NULL), 0);
        assert_int_equal(slen, flen[i]);
        assert_memory_equal(first[i], second, slen);
        free(second);
        free(first[i]);
    }
}

/* `amc:<file>` panels show a motion read back from an AMC file: an earlier
 * run's reconstruction plays beside the original without refitting, and a
 * file with another frame count is refused with the panel's config line. */
static void test_amc_panel(void **state)
{
    (void)state;
    char cfgp[600], path[800];
    /* needs small_out/ from test_full_run_outputs */
    small_config(cfgp, "amcpanel.ini", "amcpanel_out",
                 "panels = amc:small_out/amc/07_01_pca_r10.amc\nstills = 5\n");
    expect_run("-q", cfgp, 0, NULL);
    snprintf(path, sizeof path, "%s/amcpanel_out/stills/comparison_5.png", tmp);
    assert_true(file_exists(path));

    /* the 120 fps capture itself has 316 frames, the shown motion 79 */
    write_small_config(cfgp, "amcpanel_out",
                       "panels = amc:@/data/cmu/subjects/07/07_01.amc\n");
    expect_run("-q", cfgp, 2, "amcpanel.ini:18: error: panel 3: ",
               "has 316 frames, the shown motion '07_01' has 79 at 30 fps", NULL);
}

/* A still past the end of the video is a config error found before any
 * rendering (the small study's video has 79 frames). */
static void test_still_out_of_range(void **state)
{
    (void)state;
    char cfgp[600], outd[600];
    small_config(cfgp, "still.ini", "still_out", "stills = 80\n");
    snprintf(outd, sizeof outd, "%s/still_out/comparison.mp4", tmp);
    expect_run("-q", cfgp, 2, "stills: frame 80 is past the video's last frame (79)", NULL);
    assert_false(file_exists(outd));
}

/* SIGINT mid-run: exit status 130 (128 + SIGINT), the message says so, and neither the MP4
 * nor any temporary file is left in the output folder. The signal comes
 * once the run's staging folder <tmp>/.intr_out.mocaprender.tmp-<pid> exists: after
 * start-up and long before a 1280x720 video of 79 frames is done. */
static void test_interrupt_leaves_nothing(void **state)
{
    (void)state;
    char cfgp[600], outd[600], logp[700];
    small_config(cfgp, "intr.ini", "intr_out", "width = 1280\nheight = 720\n");
    snprintf(outd, sizeof outd, "%s/intr_out", tmp);
    snprintf(logp, sizeof logp, "%s/intr.log", tmp);
    /* the later width/height lines would be duplicates: rewrite the size */
    char *text;
    size_t len;
    assert_int_equal(fio_read_file(cfgp, &text, &len, NULL), 0);
    char *w = strstr(text, "width = 320\nheight = 180\n");
    assert_non_null(w);
    memmove(w, w + 25, strlen(w + 25) + 1);
    write_file(cfgp, text);
    free(text);

    const char *args[] = {"-q", cfgp, NULL};
    pid_t pid = spawn(&(spawn_desc){ .prog = bin, .args = args, .err = logp });
    char staging[800];
    snprintf(staging, sizeof staging, "%s/.intr_out.mocaprender.tmp-%ld", tmp, (long)pid);
    assert_true(wait_for_path(staging, 60));
    kill(pid, SIGINT);
    assert_int_equal(wait_exit(pid, 60), 130);
    char *log;
    assert_int_equal(fio_read_file(logp, &log, &len, NULL), 0);
    assert_non_null(strstr(log, "error: interrupted"));
    free(log);
    char mp4[700];
    snprintf(mp4, sizeof mp4, "%s/comparison.mp4", outd);
    assert_false(file_exists(mp4));
    DIR *d = opendir(outd);
    if (d) {
        for (struct dirent *e; (e = readdir(d));) {
            assert_null(strstr(e->d_name, ".part"));
            assert_null(strstr(e->d_name, ".tmp"));
        }
        closedir(d);
    }
}

/* An output folder that cannot be created: a usage error (exit 2) found
 * before any work, and -o overrides the config's folder. */
static void test_unwritable_output(void **state)
{
    (void)state;
    char cfgp[600], blocker[600], opts[700];
    snprintf(blocker, sizeof blocker, "%s/blocker", tmp);
    write_text(blocker, "a file, not a folder\n");
    small_config(cfgp, "unw.ini", "unused", NULL);
    snprintf(opts, sizeof opts, "-o %s/sub", blocker);
    expect_run(opts, cfgp, 2, "error: -o: cannot create the output folder", NULL);
}

int main(void)
{
    if (!getcwd(repo_root, sizeof repo_root) || !scratch_dir("pipeline", tmp, sizeof tmp) ||
        !env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin))
        return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_help_version_usage),
        cmocka_unit_test(test_bad_config_reports_line),
        cmocka_unit_test(test_bad_motion_reports_amc_line),
        cmocka_unit_test(test_dry_run_writes_nothing),
        cmocka_unit_test(test_full_run_outputs),
        cmocka_unit_test(test_reproducible),
        cmocka_unit_test(test_amc_panel),
        cmocka_unit_test(test_still_out_of_range),
        cmocka_unit_test(test_interrupt_leaves_nothing),
        cmocka_unit_test(test_unwritable_output),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
