/* A run's manifest.json and what it owns, through the real binary
 * (app/manifest.c, app/stage.c, app/outputs.c, app/versions.c):
 *
 *   - the manifest lists every file the run wrote, with its size and a
 *     SHA-256 equal to sha256sum's, and nothing else; its inputs are the
 *     config, the skeleton and every motion, with their hashes; the study
 *     writes one too;
 *   - a re-run replaces exactly the files the earlier manifest lists: dims
 *     2 5 then 3 5 leaves r3 and r5, not r2, and no stills or video of the
 *     first run (their folder goes too);
 *   - a user's files (not listed) stay untouched: same inode, content and
 *     mtime, in the top folder and in amc/;
 *   - a run that would write over a user's file (with or without a
 *     manifest in the folder) is refused with exit 2, in a dry run too, and
 *     changes nothing;
 *   - a corrupt manifest is refused the same way, naming it;
 *   - `--version` names every library with a version.
 *
 * $MR_TEST_BIN: the binary; scratch files under $MR_TEST_TMP/manifest. Runs
 * from the repository root. */
#define _XOPEN_SOURCE 700 /* nftw */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <ftw.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cJSON.h>

#include "tests/common/testutil.h"

static char root[512];
static char tmp[sizeof root + 200];
static char bin[sizeof root + 200];

#define PATHCAP (sizeof tmp + 300)

/* A PCA-only config of the 07 walks (train 07_02, test 07_01) with the
 * given dims, writing AMC files, the table and the plot into tmp/<out>;
 * with stills (non-NULL, e.g. "2"), a small video too, with those stills. */
static void write_cfg(const char *path, const char *dims, const char *stills, const char *out)
{
    char text[4096], video[256];
    if (stills)
        snprintf(video, sizeof video, "enabled = true\npanels = original pca:%.*s\nwidth = 128\n"
                 "height = 64\nfps = 5\nstills = %s\n", (int)strcspn(dims, " "), dims, stills);
    else
        snprintf(video, sizeof video, "enabled = false\n");
    snprintf(text, sizeof text,
             "[data]\nskeleton = %s/data/cmu/subjects/07/07.asf\n"
             "train = %s/data/cmu/subjects/07/07_02.amc\n"
             "test = %s/data/cmu/subjects/07/07_01.amc\nfps = 30\n"
             "[pca]\ndims = %s\n[output]\ndir = %s/%s\n[video]\n%s",
             root, root, root, dims, tmp, out, video);
    write_file(path, text);
}

/* tmp/name into buf (PATHCAP). */
static char *in_tmp(char *buf, const char *name)
{
    snprintf(buf, PATHCAP, "%s/%s", tmp, name);
    return buf;
}

/* Runs the binary with args (one string, split at spaces), stdout and
 * stderr into log: its exit status. */
static int run(const char *args, const char *log)
{
    return spawn_wait(&(spawn_desc){ .prog = bin, .argline = args, .out = log, .err = log }, 180);
}

/* Runs the config quietly: its exit status. */
static int run_cfg(const char *cfgp, const char *log)
{
    char args[PATHCAP + 8];
    snprintf(args, sizeof args, "-q %s", cfgp);
    return run(args, log);
}

/* sha256sum's hex digest of path into hex (65 bytes). */
static void sha256sum(const char *path, char *hex)
{
    char cmd[PATHCAP + 64];
    snprintf(cmd, sizeof cmd, "sha256sum -b '%s'", path);
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    assert_int_equal(fscanf(p, "%64s", hex), 1);
    assert_int_equal(pclose(p), 0);
    assert_int_equal(strlen(hex), 64);
}

/* The output folder's manifest, parsed (caller deletes). */
static cJSON *read_manifest(const char *outd)
{
    char p[PATHCAP + 32];
    snprintf(p, sizeof p, "%s/manifest.json", outd);
    char *text = slurp(p, NULL);
    assert_non_null(text);
    cJSON *m = cJSON_Parse(text);
    free(text);
    assert_non_null(m);
    return m;
}

/* The entry's "path" (a string). */
static const char *entry_path(const cJSON *e)
{
    const cJSON *p = cJSON_GetObjectItemCaseSensitive(e, "path");
    assert_true(cJSON_IsString(p));
    return p->valuestring;
}

/* The entry's size and sha256 are those of the file at path. */
static void expect_hashed(const cJSON *e, const char *path)
{
    struct stat sb;
    char hex[65];
    assert_int_equal(stat(path, &sb), 0);
    sha256sum(path, hex);
    const cJSON *size = cJSON_GetObjectItemCaseSensitive(e, "size");
    const cJSON *sha = cJSON_GetObjectItemCaseSensitive(e, "sha256");
    assert_true(cJSON_IsNumber(size) && cJSON_IsString(sha));
    if (strcmp(sha->valuestring, hex) || size->valuedouble != (double)sb.st_size)
        fail_msg("%s: manifest says %s, %.0f bytes; sha256sum %s, stat %lld bytes", path,
                 sha->valuestring, size->valuedouble, hex, (long long)sb.st_size);
}

/* nftw's view of the tree being listed (nftw has no user pointer). */
static struct {
    FILE *f;
    size_t skip;  /* strlen of the top folder + 1: the relative name follows */
    int ids;      /* 1: every entry with its size, inode and mtime; 0: file names */
    char **lines; int n;
} tree;

static int tree_entry(const char *path, const struct stat *sb, int type, struct FTW *ftw)
{
    if (ftw->level == 0)
        return 0;
    char line[PATHCAP + 300];
    const char *rel = path + tree.skip;
    if (type == FTW_D || type == FTW_DP)
        snprintf(line, sizeof line, "%s d", rel);
    else if (tree.ids)
        snprintf(line, sizeof line, "%s f %lld %llu %lld.%09ld", rel, (long long)sb->st_size,
                 (unsigned long long)sb->st_ino, (long long)sb->st_mtim.tv_sec,
                 sb->st_mtim.tv_nsec);
    else
        snprintf(line, sizeof line, "%s", rel);
    if (!tree.ids && (type == FTW_D || type == FTW_DP))
        return 0;
    char **v = realloc(tree.lines, sizeof *v * (size_t)(tree.n + 1));
    assert_non_null(v);
    tree.lines = v;
    assert_non_null(tree.lines[tree.n++] = strdup(line));
    return 0;
}

static int cmp_line(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* The tree under dir, sorted, one entry a line, into buf (cap bytes): with
 * ids, "rel d" for a folder and "rel f size ino mtime" for anything else;
 * without, the relative names of the files only. */
static char *tree_of(const char *dir, int ids, char *buf, size_t cap)
{
    tree.skip = strlen(dir) + 1;
    tree.ids = ids;
    tree.n = 0;
    tree.lines = NULL;
    assert_int_equal(nftw(dir, tree_entry, 16, FTW_PHYS), 0);
    qsort(tree.lines, (size_t)tree.n, sizeof *tree.lines, cmp_line);
    FILE *f = fmemopen(buf, cap, "w");
    assert_non_null(f);
    for (int i = 0; i < tree.n; i++) {
        fprintf(f, "%s\n", tree.lines[i]);
        free(tree.lines[i]);
    }
    fclose(f);
    free(tree.lines);
    return buf;
}

/* Every file under dir, one a line, sorted, into buf. */
static char *files_of(const char *dir, char *buf, size_t cap)
{
    return tree_of(dir, 0, buf, cap);
}

/* The manifest's "files" paths, one a line, in its order. */
static char *listed(const cJSON *m)
{
    char *s = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&s, &len);
    assert_non_null(f);
    const cJSON *e;
    cJSON_ArrayForEach(e, cJSON_GetObjectItemCaseSensitive(m, "files"))
        fprintf(f, "%s\n", entry_path(e));
    fclose(f);
    return s;
}

/* ---- the manifest's content --------------------------------------------- */

static void test_hashes(void **state)
{
    (void)state;
    char c[PATHCAP], log[PATHCAP], outd[PATHCAP], p[PATHCAP + 300];
    write_cfg(in_tmp(c, "hash.ini"), "2 5", "2 3", "hash_out");
    assert_int_equal(run_cfg(c, in_tmp(log, "hash.log")), 0);
    cJSON *m = read_manifest(in_tmp(outd, "hash_out"));

    /* every file of the fresh folder but the manifest, sorted, and no other */
    char all[1 << 14], want_list[1 << 14], *names = listed(m);
    files_of(outd, all, sizeof all);
    const char *at = strstr(all, "manifest.json\n");
    assert_non_null(at);
    size_t before = (size_t)(at - all);
    snprintf(want_list, sizeof want_list, "%.*s%s", (int)before, all, all + before + 14);
    assert_string_equal(names, want_list);
    assert_non_null(strstr(names, "amc/07_01_pca_r2.amc\n"));
    assert_non_null(strstr(names, "stills/"));
    const cJSON *e;
    int nfiles = 0;
    cJSON_ArrayForEach(e, cJSON_GetObjectItemCaseSensitive(m, "files")) {
        snprintf(p, sizeof p, "%s/%s", outd, entry_path(e));
        expect_hashed(e, p);
        nfiles++;
    }
    assert_true(nfiles >= 8); /* 2 AMC, errors.{csv,json,png}, the video, 2 stills */

    /* the config, then every input in the config's order, with their hashes */
    const char *want[][2] = {
        {"config", c},
        {"skeleton", "data/cmu/subjects/07/07.asf"},
        {"train", "data/cmu/subjects/07/07_02.amc"},
        {"test", "data/cmu/subjects/07/07_01.amc"},
    };
    const cJSON *config = cJSON_GetObjectItemCaseSensitive(m, "config");
    assert_string_equal(entry_path(config), c);
    char hex[65];
    sha256sum(c, hex);
    assert_string_equal(cJSON_GetObjectItemCaseSensitive(config, "sha256")->valuestring, hex);
    int i = 0;
    cJSON_ArrayForEach(e, cJSON_GetObjectItemCaseSensitive(m, "inputs")) {
        assert_true(i < 4);
        assert_string_equal(cJSON_GetObjectItemCaseSensitive(e, "role")->valuestring, want[i][0]);
        const char *path = entry_path(e);
        if (i == 0) {
            assert_string_equal(path, c);
        } else { /* resolved: absolute here, as the config gave them */
            snprintf(p, sizeof p, "%s/%s", root, want[i][1]);
            assert_string_equal(path, p);
        }
        expect_hashed(e, path);
        i++;
    }
    assert_int_equal(i, 4);

    /* the tool and every library with a version */
    assert_string_equal(cJSON_GetObjectItemCaseSensitive(m, "tool")->valuestring, "mocaprender");
    assert_true(cJSON_IsString(cJSON_GetObjectItemCaseSensitive(m, "version")));
    int nlibs = 0;
    cJSON_ArrayForEach(e, cJSON_GetObjectItemCaseSensitive(m, "libraries")) {
        const cJSON *v = cJSON_GetObjectItemCaseSensitive(e, "version");
        assert_true(cJSON_IsString(v) && strpbrk(v->valuestring, "0123456789"));
        nlibs++;
    }
    assert_true(nlibs >= 9);
    free(names);
    cJSON_Delete(m);
}

/* The study gets a manifest too (it commits through the same step). */
static void test_study(void **state)
{
    (void)state;
    char c[PATHCAP], log[PATHCAP], outd[PATHCAP], p[PATHCAP + 300], text[4096];
    snprintf(text, sizeof text,
             "[data]\nskeleton = %s/data/cmu/subjects/07/07.asf\n"
             "train = %s/data/cmu/subjects/07/07_01.amc %s/data/cmu/subjects/07/07_02.amc\n"
             "train = %s/data/cmu/subjects/07/07_03.amc\nfps = 30\nleave_one_out = true\n"
             "[study]\ninner_folds = 2\nthreads = 1\n[pca]\ndims = 2\n"
             "[output]\ndir = %s/study_out\namc = false\n[video]\nenabled = false\n",
             root, root, root, root, tmp);
    write_file(in_tmp(c, "study.ini"), text);
    assert_int_equal(run_cfg(c, in_tmp(log, "study.log")), 0);
    cJSON *m = read_manifest(in_tmp(outd, "study_out"));
    char *names = listed(m);
    assert_non_null(strstr(names, "study.csv\n"));
    const cJSON *e;
    cJSON_ArrayForEach(e, cJSON_GetObjectItemCaseSensitive(m, "files")) {
        snprintf(p, sizeof p, "%s/%s", outd, entry_path(e));
        expect_hashed(e, p);
    }
    int n = 0;
    cJSON_ArrayForEach(e, cJSON_GetObjectItemCaseSensitive(m, "inputs"))
        n++;
    assert_int_equal(n, 5); /* the config, the skeleton, three walks */
    free(names);
    cJSON_Delete(m);
}

/* ---- re-running into the folder -------------------------------------------- */

/* The tree under dir with sizes, inodes and mtimes (tree_of), into buf. */
static char *ids_of(const char *dir, char *buf, size_t cap)
{
    return tree_of(dir, 1, buf, cap);
}

/* The configs tmp/<name>1.ini (dims 2 5, a video with stills 2 and 3) and
 * <name>2.ini (dims 3 5, no video), both into tmp/<name>_out, and the first
 * one run: the paths in c1, c2, outd and log (PATHCAP bytes each). */
static void first_run(const char *name, char *c1, char *c2, char *outd, char *log)
{
    char n[4][200];
    const char *suffix[] = {"_out", "1.ini", "2.ini", ".log"};
    for (int i = 0; i < 4; i++)
        snprintf(n[i], sizeof n[i], "%s%s", name, suffix[i]);
    write_cfg(in_tmp(c1, n[1]), "2 5", "2 3", n[0]);
    write_cfg(in_tmp(c2, n[2]), "3 5", NULL, n[0]);
    in_tmp(outd, n[0]);
    assert_int_equal(run_cfg(c1, in_tmp(log, n[3])), 0);
}

/* outd/rel exists (want 1) or not (want 0). */
static void expect_there(const char *outd, const char *rel, int want)
{
    char p[PATHCAP + 300];
    snprintf(p, sizeof p, "%s/%s", outd, rel);
    if (file_exists(p) != want)
        fail_msg("%s: %s", p, want ? "missing" : "still there");
}

static void test_stale_replaced(void **state)
{
    (void)state;
    char c1[PATHCAP], c2[PATHCAP], outd[PATHCAP], log[PATHCAP];
    first_run("stale", c1, c2, outd, log);
    expect_there(outd, "amc/07_01_pca_r2.amc", 1);
    expect_there(outd, "stills", 1);
    expect_there(outd, "comparison.mp4", 1);

    assert_int_equal(run_cfg(c2, log), 0);
    expect_there(outd, "amc/07_01_pca_r2.amc", 0);
    expect_there(outd, "amc/07_01_pca_r3.amc", 1);
    expect_there(outd, "amc/07_01_pca_r5.amc", 1);
    expect_there(outd, "stills", 0); /* its files were the first run's: the folder went too */
    expect_there(outd, "comparison.mp4", 0);
    /* the folder holds exactly the second run's files and its manifest */
    char all[1 << 14], want[1 << 14];
    cJSON *m = read_manifest(outd);
    char *names = listed(m);
    files_of(outd, all, sizeof all);
    const char *after = strstr(names, "report.html\n"); /* sorts after manifest.json */
    int k = after ? (int)(after - names) : (int)strlen(names);
    snprintf(want, sizeof want, "%.*smanifest.json\n%s", k, names, names + k);
    assert_string_equal(all, want);
    assert_string_equal(names, "amc/07_01_pca_r3.amc\namc/07_01_pca_r5.amc\nerrors.csv\n"
                               "errors.json\nerrors.png\nerrors.svg\nerrors_angle.png\n"
                               "errors_angle.svg\nreport.html\nresults.xml\n");
    free(names);
    cJSON_Delete(m);
}

static void test_user_files_untouched(void **state)
{
    (void)state;
    char c1[PATHCAP], c2[PATHCAP], outd[PATHCAP], log[PATHCAP], p[PATHCAP + 300];
    const char *mine[] = {"notes.txt", "mine/deep.txt", "amc/mine.amc", "stills/mine.png", NULL};
    first_run("user", c1, c2, outd, log);
    for (int i = 0; mine[i]; i++) {
        snprintf(p, sizeof p, "%s/%s", outd, mine[i]);
        if (strchr(mine[i], '/')) {
            char d[PATHCAP + 300];
            snprintf(d, sizeof d, "%s", p);
            *strrchr(d, '/') = 0;
            assert_int_equal(make_dirs(d), 0);
        }
        write_file(p, mine[i]);
    }
    struct stat before[4], after;
    for (int i = 0; mine[i]; i++) {
        snprintf(p, sizeof p, "%s/%s", outd, mine[i]);
        assert_int_equal(stat(p, &before[i]), 0);
    }

    assert_int_equal(run_cfg(c2, log), 0);
    for (int i = 0; mine[i]; i++) {
        snprintf(p, sizeof p, "%s/%s", outd, mine[i]);
        assert_int_equal(stat(p, &after), 0);
        char *text = slurp(p, NULL);
        assert_string_equal(text, mine[i]);
        free(text);
        if (after.st_ino != before[i].st_ino || after.st_mtim.tv_sec != before[i].st_mtim.tv_sec ||
            after.st_mtim.tv_nsec != before[i].st_mtim.tv_nsec)
            fail_msg("%s: not the same file, or touched", p);
    }
    /* beside them the first run's files went: stills/ stays for the user's file */
    expect_there(outd, "amc/07_01_pca_r2.amc", 0);
    expect_there(outd, "stills/comparison_2.png", 0);
    expect_there(outd, "amc/07_01_pca_r3.amc", 1);
    /* and the manifest lists none of the user's files */
    cJSON *m = read_manifest(outd);
    char *names = listed(m);
    assert_null(strstr(names, "mine"));
    assert_null(strstr(names, "notes"));
    free(names);
    cJSON_Delete(m);
}

/* The config refused (exit 2) with want in its output, in a dry run and a
 * run, and the folder outd as before (every entry, inode and mtime). */
static void expect_refused(const char *cfgp, const char *outd, const char *log, const char *want)
{
    char before[1 << 14], now[1 << 14], args[PATHCAP + 16];
    ids_of(outd, before, sizeof before);
    for (int dry = 1; dry >= 0; dry--) {
        snprintf(args, sizeof args, "-q %s%s", dry ? "-n " : "", cfgp);
        int st = run(args, log);
        char *text = slurp(log, NULL);
        if (st != 2 || !strstr(text, want))
            fail_msg("%s: exit %d, expected 2 and '%s'; output:\n%s", dry ? "dry run" : "run",
                     st, want, text);
        free(text);
        assert_string_equal(ids_of(outd, now, sizeof now), before);
    }
    char *l = list_dir(tmp);
    assert_null(strstr(l, ".mocaprender.tmp-"));
    free(l);
}

static void test_refuses_overwrite(void **state)
{
    (void)state;
    char c1[PATHCAP], c2[PATHCAP], outd[PATHCAP], log[PATHCAP], p[PATHCAP + 300],
        want[2 * PATHCAP + 400], q0[PATHCAP + 100];
    first_run("over", c1, c2, outd, log);
    /* r3 is the second run's, but the first run's manifest does not list it */
    snprintf(p, sizeof p, "%s/amc/07_01_pca_r3.amc", outd);
    write_file(p, "my own r3\n");
    snprintf(want, sizeof want, "over2.ini:9: error: [output] dir: '%s' is in the way: the "
             "folder's manifest.json does not list it, so it is not an earlier run's output", p);
    expect_refused(c2, outd, log, want);
    char *text = slurp(log, NULL);
    assert_non_null(strstr(text, "move it away"));
    free(text);

    /* made during the run, after the check: the commit refuses it (exit 1),
     * nothing changes. The run (with a video, so it takes a while) is
     * stopped while it works in its staging folder, before its commit (it
     * writes the manifest there just before), and the file made then. */
    assert_int_equal(unlink(p), 0);
    char before[1 << 14], now[1 << 14], stg[PATHCAP + 64], args[PATHCAP + 8], c3[PATHCAP];
    write_cfg(in_tmp(c3, "over3.ini"), "3 5", "2", "over_out");
    snprintf(args, sizeof args, "-q %s", c3);
    pid_t pid = spawn(&(spawn_desc){ .prog = bin, .argline = args, .out = log, .err = log });
    snprintf(stg, sizeof stg, "%s/.over_out.mocaprender.tmp-%ld", tmp, (long)pid);
    assert_true(wait_for_path(stg, 60));
    kill(pid, SIGSTOP);
    snprintf(q0, sizeof q0, "%s/manifest.json", stg);
    int early = file_exists(stg) && !file_exists(q0);
    write_file(p, "my own r3\n");
    ids_of(outd, before, sizeof before);
    kill(pid, SIGCONT);
    assert_true(early);
    assert_int_equal(wait_exit(pid, 180), 1);
    text = slurp(log, NULL);
    snprintf(want, sizeof want, "cannot replace '%s': the folder's manifest.json does not list "
             "it, so it is not an earlier run's output", p);
    if (!strstr(text, want))
        fail_msg("expected '%s'; output:\n%s", want, text);
    free(text);
    assert_string_equal(ids_of(outd, now, sizeof now), before);

    /* a folder without a manifest (an older version's, or the user's): every
     * file in it is the user's */
    char d[PATHCAP], c[PATHCAP];
    in_tmp(d, "legacy_out");
    snprintf(p, sizeof p, "%s/errors.csv", d);
    assert_int_equal(make_dirs(d), 0);
    write_file(p, "an older version's table\n");
    write_cfg(in_tmp(c, "legacy.ini"), "2", NULL, "legacy_out");
    snprintf(want, sizeof want, "'%s' is in the way: the folder has no manifest.json", p);
    expect_refused(c, d, log, want);
    /* with the file moved away the run works, and keeps the user's others */
    char q[PATHCAP + 300];
    snprintf(q, sizeof q, "%s/kept.csv", d);
    assert_int_equal(rename(p, q), 0);
    assert_int_equal(run_cfg(c, log), 0);
    expect_there(d, "kept.csv", 1);
    expect_there(d, "errors.csv", 1);
}

static void test_corrupt_manifest(void **state)
{
    (void)state;
    char c1[PATHCAP], c2[PATHCAP], outd[PATHCAP], log[PATHCAP], p[PATHCAP + 300],
        want[2 * PATHCAP + 400];
    first_run("corrupt", c1, c2, outd, log);
    snprintf(p, sizeof p, "%s/manifest.json", outd);
    const char *bad[][2] = {
        {"{ \"format\": \"mocaprender-manifest-1\", \"files\": [", "it is not JSON"},
        {"{ \"files\": [] }", "its \"format\" is not \"mocaprender-manifest-1\""},
        {"{ \"format\": \"mocaprender-manifest-1\", \"files\": [{\"path\": \"../x\"}] }",
         "a \"files\" entry has no \"path\" inside the folder"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        write_file(p, bad[i][0]);
        snprintf(want, sizeof want, "%s: error: the output folder's manifest cannot be used (%s",
                 p, bad[i][1]);
        expect_refused(c2, outd, log, want);
    }
    /* a folder where the manifest goes */
    assert_int_equal(unlink(p), 0);
    assert_int_equal(mkdir(p, 0777), 0);
    snprintf(want, sizeof want, "%s: error: the output folder's manifest cannot be used (it is "
             "not a regular file", p);
    expect_refused(c2, outd, log, want);
}

/* ---- --version ------------------------------------------------------------ */

static void test_version(void **state)
{
    (void)state;
    char log[PATHCAP];
    assert_int_equal(run("--version", in_tmp(log, "version.log")), 0);
    char *text = slurp(log, NULL);
    assert_non_null(text);
    assert_int_equal(strncmp(text, "mocaprender ", 12), 0);
    const char *libs[] = {"OSMesa", "libavcodec", "libavformat", "libx264", "OpenBLAS",
                          "LAPACK", "cairo", "inih", "cJSON", NULL};
    for (int i = 0; libs[i]; i++) {
        char key[64];
        snprintf(key, sizeof key, "\n  %s ", libs[i]);
        const char *at = strstr(text, key);
        if (!at)
            fail_msg("--version does not name %s:\n%s", libs[i], text);
        /* a version: a digit on the line after the name */
        at += strlen(key);
        size_t eol = strcspn(at, "\n");
        size_t digit = strcspn(at, "0123456789");
        if (digit >= eol)
            fail_msg("--version gives %s no version:\n%s", libs[i], text);
    }
    free(text);
}

int main(void)
{
    if (!getcwd(root, sizeof root) ||
        !env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin) ||
        !scratch_dir("manifest", tmp, sizeof tmp))
        return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hashes),
        cmocka_unit_test(test_study),
        cmocka_unit_test(test_stale_replaced),
        cmocka_unit_test(test_user_files_untouched),
        cmocka_unit_test(test_refuses_overwrite),
        cmocka_unit_test(test_corrupt_manifest),
        cmocka_unit_test(test_version),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
