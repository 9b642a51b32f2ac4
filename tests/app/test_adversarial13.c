/* Issue 14's adversarial thinking over what issue 13 added (manifest.json,
 * `file.amc@file.asf`, `skeleton = auto`, `[data] bvh_units`, `[output]
 * positions`, the BVH writer, render-only configs), and the out-of-memory
 * messages that named no file. Each test is a case that went wrong before
 * its fix; the cases that were fine are listed in the branch's report.
 *
 *   - a section name longer than inih keeps (49 characters) was cut short
 *     by inih and reported as "unknown section '[pca.sss…]'" at the line of
 *     its first key; now "section name too long" at the section's line;
 *   - two motions whose skeletons differ only by a bone at the end of one
 *     (an ASF of another layout after an '@') were said to differ "from
 *     bone '(end)' on"; now the message names that bone;
 *   - a BVH joint name with a byte that is not UTF-8 (Latin-1 'é') was
 *     written into positions/joints.json, which is then not JSON text
 *     (exit 0); now an input error (exit 2) when [output] positions is on,
 *     found by the dry run;
 *   - a motion matrix too large for memory said "out of memory for a N x D
 *     motion matrix" with no file; now at the config's [data] train (or
 *     test) line, the key whose motions (or fps) make it.
 *
 * Scratch files: $MR_TEST_TMP/adversarial13/. Runs from the repository
 * root; the binary is $MR_TEST_BIN. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

#include "app/cfg.h"
#include "app/fold.h"
#include "core/err.h"
#include "model/asf.h"
#include "model/motion.h"
#include "model/skel.h"
#include "tests/common/testutil.h"

static char root[512];
static char tmp[sizeof root + 400];
static char bin[sizeof root + 512];

/* Runs bin with args (split at spaces) in tmp; its output in *out (caller
 * frees). Returns the exit status. */
static int run(const char *args, char **out)
{
    char log[sizeof tmp + 16];
    snprintf(log, sizeof log, "%s/run.log", tmp);
    int st = spawn_wait(&(spawn_desc){ .prog = bin, .argline = args, .cwd = tmp, .out = log,
                                       .err = log }, 120);
    *out = slurp(log, NULL);
    assert_non_null(*out);
    return st;
}

/* Asserts exit 2, want in the output and no output folder out_dir (in tmp). */
static void expect_config_error(const char *args, const char *want, const char *out_dir)
{
    char *out = NULL;
    int st = run(args, &out);
    if (st != 2 || !strstr(out, want))
        fprintf(stderr, "%s: status %d, wanted 2 and \"%s\" in:\n%s\n", args, st, want, out);
    assert_int_equal(st, 2);
    assert_non_null(strstr(out, want));
    free(out);
    char od[sizeof tmp + 64];
    snprintf(od, sizeof od, "%s/%s", tmp, out_dir);
    assert_false(file_exists(od));
}

/* A method section name of 50 to 63 characters: inih keeps 49. */
static void test_long_section_name(void **state)
{
    (void)state;
    char sx[64], text[2048], cfgp[sizeof tmp + 16];
    memset(sx, 's', 56);
    sx[56] = 0;
    snprintf(text, sizeof text,
             "[data]\nskeleton = %s/data/cmu/subjects/07/07.asf\n"
             "train = %s/data/cmu/subjects/07/07_02.amc\nfps = 10\n"
             "[pca.%s]\ndims = 2\n[output]\ndir = out_long\n[video]\nenabled = false\n",
             root, root, sx);
    snprintf(cfgp, sizeof cfgp, "%s/long.ini", tmp);
    write_file(cfgp, text);
    expect_config_error("-q long.ini", "long.ini:5: error: section name too long", "out_long");
    /* 49 characters are fine: a dry run accepts the section */
    sx[45] = 0;
    snprintf(text, sizeof text,
             "[data]\nskeleton = %s/data/cmu/subjects/07/07.asf\n"
             "train = %s/data/cmu/subjects/07/07_02.amc\nfps = 10\n"
             "[pca.%s]\ndims = 2\n[output]\ndir = out_long\n[video]\nenabled = false\n",
             root, root, sx);
    write_file(cfgp, text);
    char *out = NULL;
    int st = run("-q --dry-run long.ini", &out);
    if (st != 0)
        fprintf(stderr, "49 characters: status %d:\n%s\n", st, out);
    assert_int_equal(st, 0);
    free(out);
}

/* 1 when line l is the word w between blanks. */
static int is_word(const char *l, const char *w)
{
    char t[32];
    return sscanf(l, " %31s", t) == 1 && !strcmp(t, w) && strlen(l) < 32;
}

/* Writes dst: the ASF (or AMC) src without the lines of bone `bone` (an
 * ASF: its begin..end block and its name in :hierarchy; an AMC: its lines). */
static void drop_bone(const char *src, const char *dst, const char *bone, int is_asf)
{
    char *text = slurp(src, NULL);
    assert_non_null(text);
    FILE *f = fopen(dst, "w");
    assert_non_null(f);
    char *save = NULL, name[80], skip = 0, in_hier = 0;
    snprintf(name, sizeof name, "name %s", bone);
    char *block[32];
    int nb = 0;
    for (char *l = strtok_r(text, "\n", &save); l; l = strtok_r(NULL, "\n", &save)) {
        if (!is_asf) {
            if (strncmp(l, bone, strlen(bone)) || l[strlen(bone)] != ' ')
                fprintf(f, "%s\n", l);
            continue;
        }
        /* an ASF bone block is held back until its name is known */
        if (!strcmp(l, ":hierarchy"))
            in_hier = 1;
        if (!in_hier && is_word(l, "begin")) {
            nb = 0;
            skip = 0;
        }
        if (!in_hier && nb < 32 && (nb > 0 || is_word(l, "begin"))) {
            block[nb++] = l;
            if (strstr(l, name))
                skip = 1;
            if (is_word(l, "end")) {
                for (int i = 0; i < nb && !skip; i++)
                    fprintf(f, "%s\n", block[i]);
                nb = 0;
            }
            continue;
        }
        char *h = strstr(l, bone);
        if (h && h > l && h[-1] == ' ' && !h[strlen(bone)])
            h[-1] = 0; /* the bone at the end of a :hierarchy line */
        fprintf(f, "%s\n", l);
    }
    fclose(f);
    free(text);
}

/* A test motion on an ASF (after its '@') that lacks the last bone of the
 * training motion's: the message names that bone. */
static void test_layout_names_missing_bone(void **state)
{
    (void)state;
    char src[sizeof root + 64], asf[sizeof tmp + 32], amc[sizeof tmp + 32];
    snprintf(src, sizeof src, "%s/data/cmu/subjects/07/07.asf", root);
    snprintf(asf, sizeof asf, "%s/nothumb.asf", tmp);
    drop_bone(src, asf, "rthumb", 1);
    snprintf(src, sizeof src, "%s/data/cmu/subjects/07/07_01.amc", root);
    snprintf(amc, sizeof amc, "%s/07_01_nothumb.amc", tmp);
    drop_bone(src, amc, "rthumb", 0);
    char text[2048], cfgp[sizeof tmp + 16];
    snprintf(text, sizeof text,
             "[data]\ntrain = %s/data/cmu/subjects/07/07_02.amc@%s/data/cmu/subjects/07/07.asf\n"
             "test = 07_01_nothumb.amc@nothumb.asf\nfps = 10\n"
             "[pca]\ndims = 2\n[output]\ndir = out_layout\n[video]\nenabled = false\n",
             root, root);
    snprintf(cfgp, sizeof cfgp, "%s/layout.ini", tmp);
    write_file(cfgp, text);
    expect_config_error("-q layout.ini",
                        "layout.ini:3: error: [data] test: motion '07_01_nothumb' (skeleton "
                        "'nothumb') and '07_02' (skeleton '07') have different DOF layouts "
                        "(from bone 'rthumb' on)", "out_layout");
}

/* Under AddressSanitizer (make check) an allocation that fails returns
 * NULL, as it does without: these tests make one fail on purpose. */
const char *__asan_default_options(void);
const char *__asan_default_options(void) { return "allocator_may_return_null=1"; }

/* The process' address space limited to what it maps now plus 4 GiB, so an
 * allocation of a terabyte fails whatever the kernel's overcommit policy. */
static int limit_address_space(void)
{
    FILE *f = fopen("/proc/self/statm", "r");
    unsigned long pages = 0;
    if (!f || fscanf(f, "%lu", &pages) != 1)
        return -1;
    fclose(f);
    rlim_t lim = (rlim_t)pages * (rlim_t)sysconf(_SC_PAGESIZE) + ((rlim_t)4 << 30);
    struct rlimit rl = { lim, lim };
    return setrlimit(RLIMIT_AS, &rl);
}

/* A joint named "Ch\xe9st" (Latin-1) with [output] positions = true. */
static void test_positions_joint_name_not_utf8(void **state)
{
    (void)state;
    char text[2048], p[sizeof tmp + 32];
    snprintf(p, sizeof p, "%s/latin.bvh", tmp);
    write_file(p, "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 0\n  JOINT Ch\xe9st\n"
                  "  {\n    OFFSET 0 50 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
                  "    End Site\n    {\n      OFFSET 0 50 0\n    }\n  }\n}\nMOTION\n"
                  "Frames: 3\nFrame Time: 0.0333333\n0 0 0\n10 0 0\n20 5 0\n");
    snprintf(text, sizeof text, "[data]\ntrain = latin.bvh\nbvh_units = cm\n[pca]\ndims = 1\n"
                                "[output]\ndir = out_latin\npositions = true\n"
                                "[video]\nenabled = false\n");
    snprintf(p, sizeof p, "%s/latin.ini", tmp);
    write_file(p, text);
    const char *want = "latin.bvh: error: joint 'Ch\\xE9st' has a name that is not UTF-8 text";
    expect_config_error("-q --dry-run latin.ini", want, "out_latin");
    expect_config_error("-q latin.ini", want, "out_latin");
}

/* fold_matrices with a motion whose frame count makes its matrix too large
 * for memory (its data is never read: the allocation fails first), in a
 * child process with a limited address space. */
static void oom_case(int test_is_huge, const char *want)
{
    char text[2048];
    snprintf(text, sizeof text,
             "[data]\nskeleton = %s/data/cmu/subjects/07/07.asf\n"
             "train = %s/data/cmu/subjects/07/07_02.amc\n"
             "test = %s/data/cmu/subjects/07/07_01.amc\n[pca]\ndims = 2\n",
             root, root, root);
    cfg c;
    mr_err err = {0};
    assert_int_equal(cfg_parse(text, strlen(text), "oom.ini", ".", &c, &err), 0);
    char asfp[sizeof root + 64];
    snprintf(asfp, sizeof asfp, "%s/data/cmu/subjects/07/07.asf", root);
    mr_skel *s = NULL;
    assert_int_equal(asf_load(asfp, &s, &err), 0);
    assert_true(s->ndof <= 64);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        double frame[64] = {0};
        mr_motion small = { .name = "07_02", .skel = s, .nframes = 1, .fps = 120, .data = frame };
        mr_motion huge = { .name = "07_01", .skel = s, .nframes = 2000000000, .fps = 120,
                           .data = frame };
        const mr_motion *tr[] = { test_is_huge ? &small : &huge };
        const mr_motion *te[] = { test_is_huge ? &huge : &small };
        fold_ctx x = { .c = &c, .encoding = CFG_ENC_EULER };
        mmat mtr, mte;
        memset(&mte, 0, sizeof mte);
        if (limit_address_space() != 0)
            _exit(3);
        int ret = fold_matrices(&x, tr, 1, te, 1, &mtr, &mte, &err);
        int ok = ret == MR_ENOMEM && strstr(err.msg, want);
        if (!ok)
            fprintf(stderr, "status %d, wanted MR_ENOMEM and \"%s\" in \"%s\"\n", ret, want,
                    err.msg);
        _exit(ok ? 0 : 1);
    }
    assert_int_equal(wait_exit(pid, 120), 0);
    skel_destroy(s);
    cfg_free(&c);
}

static void test_oom_matrix_names_data_key(void **state)
{
    (void)state;
    oom_case(0, "oom.ini:3: error: [data] train: out of memory for a 2000000000 x ");
    oom_case(1, "oom.ini:4: error: [data] test: out of memory for a 2000000000 x ");
}

int main(void)
{
    if (!getcwd(root, sizeof root) || !scratch_dir("adversarial13", tmp, sizeof tmp) ||
        !env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin))
        return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_long_section_name),
        cmocka_unit_test(test_layout_names_missing_bone),
        cmocka_unit_test(test_positions_joint_name_not_utf8),
        cmocka_unit_test(test_oom_matrix_names_data_key),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
