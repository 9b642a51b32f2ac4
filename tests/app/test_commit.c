/* The commit through the real binary: a run's outputs replace the output
 * folder's set of files as a unit (app/stage.c), and staging folders left
 * by killed runs are removed by the next run into the same folder.
 *
 *   - a folder where the run puts a file: exit 1 with the message, and the
 *     output folder is byte for byte what it was (no new AMC, no new table);
 *   - a user's own file and subfolder in the output folder survive a run as
 *     they were (same content, same inode, modes and times of folders);
 *   - SIGKILL in the middle of a commit (slowed down by the test-only
 *     MR_TEST_COMMIT_DELAY, see app/stage.h) leaves the complete old set or
 *     the complete new set, never a mix, and the next run removes the stale
 *     staging folder;
 *   - a stale staging folder made by hand with a dead pid's name is removed
 *     by the next run; one of another output folder is not;
 *   - a live run's staging folder is not removed by a second run into the
 *     same folder, and the two commits happen one after the other.
 *
 * $MR_TEST_BIN: the binary; scratch files under $MR_TEST_TMP/commit. Runs
 * from the repository root. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tests/common/testutil.h"

static char root[512];
static char tmp[sizeof root + 200];
static char bin[sizeof root + 200];

#define PATHCAP (sizeof tmp + 300)

/* A PCA-only config of the 07 walks (train 07_02, test 07_01) with the
 * given dims, writing into tmp/out (AMC files, table, plot; no video). */
static void write_cfg(const char *path, const char *dims, const char *out)
{
    char text[4096];
    snprintf(text, sizeof text,
             "[data]\nskeleton = %s/data/cmu/subjects/07/07.asf\n"
             "train = %s/data/cmu/subjects/07/07_02.amc\n"
             "test = %s/data/cmu/subjects/07/07_01.amc\nfps = 30\n"
             "[pca]\ndims = %s\n[output]\ndir = %s/%s\n[video]\nenabled = false\n",
             root, root, root, dims, tmp, out);
    write_file(path, text);
}

/* tmp/name into buf (PATHCAP). */
static char *in_tmp(char *buf, const char *name)
{
    snprintf(buf, PATHCAP, "%s/%s", tmp, name);
    return buf;
}

/* The staging folder of a run with pid into tmp/out: tmp/.out.mocaprender.tmp-pid. */
static char *staging_of(char *buf, const char *out, long pid)
{
    snprintf(buf, PATHCAP, "%s/.%s.mocaprender.tmp-%ld", tmp, out, pid);
    return buf;
}

/* Starts a run of the config (stdout and stderr into log), env one
 * "NAME=value" or NULL. */
static pid_t start(const char *cfgp, const char *env, const char *log)
{
    const char *args[] = {"-q", cfgp, NULL};
    const char *envv[] = {env, NULL};
    return spawn(&(spawn_desc){ .prog = bin, .args = args, .env = env ? envv : NULL,
                                .out = log, .err = log });
}

/* Runs the config to the end: its exit status. */
static int run_cfg(const char *cfgp, const char *log)
{
    return wait_exit(start(cfgp, NULL, log), 120);
}

/* FNV-1a of a file's bytes, or 0 when it cannot be read. */
static unsigned long long file_hash(const char *path)
{
    size_t len;
    unsigned char *b = slurp(path, &len);
    if (!b)
        return 0;
    unsigned long long h = 14695981039346656037ull;
    for (size_t i = 0; i < len; i++)
        h = (h ^ b[i]) * 1099511628211ull;
    free(b);
    return h;
}

/* Appends to f every entry under dir (rel: its name so far), sorted: one
 * line each, "rel d|l|f size hash" (contents only with content = 1). */
static void walk(FILE *f, const char *dir, const char *rel, int content)
{
    struct dirent **names;
    int n = scandir(dir, &names, NULL, alphasort);
    for (int i = 0; i < n; i++) {
        const char *nm = names[i]->d_name;
        char p[PATHCAP + 300], r[PATHCAP + 300];
        struct stat sb;
        snprintf(p, sizeof p, "%s/%s", dir, nm);
        snprintf(r, sizeof r, "%s%s%s", rel, *rel ? "/" : "", nm);
        if (strcmp(nm, ".") && strcmp(nm, "..") && lstat(p, &sb) == 0) {
            char kind = S_ISDIR(sb.st_mode) ? 'd' : S_ISLNK(sb.st_mode) ? 'l' : 'f';
            if (content && kind == 'f')
                fprintf(f, "%s f %lld %llx\n", r, (long long)sb.st_size, file_hash(p));
            else
                fprintf(f, "%s %c\n", r, kind);
            if (kind == 'd')
                walk(f, p, r, content);
        }
        free(names[i]);
    }
    if (n >= 0)
        free(names);
}

/* The whole tree under dir as text (see walk); caller frees. */
static char *snapshot(const char *dir, int content)
{
    char *s = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&s, &len);
    assert_non_null(f);
    walk(f, dir, "", content);
    fclose(f);
    return s;
}

/* The names in tmp that are staging folders of runs into tmp/out. */
static int count_staging(const char *out)
{
    char pre[300];
    snprintf(pre, sizeof pre, ".%s.mocaprender.tmp-", out);
    DIR *d = opendir(tmp);
    int n = 0;
    for (struct dirent *e; d && (e = readdir(d));)
        n += !strncmp(e->d_name, pre, strlen(pre));
    if (d)
        closedir(d);
    return n;
}

/* Puts count files u000, u001, ... ("user file N\n") into dir. */
static void user_files(const char *dir, int count)
{
    for (int i = 0; i < count; i++) {
        char p[PATHCAP + 16], text[32];
        snprintf(p, sizeof p, "%s/u%03d", dir, i);
        snprintf(text, sizeof text, "user file %d\n", i);
        write_file(p, text);
    }
}

/* Whether the folder (a staging folder) holds one of user_files' files yet:
 * the commit is then keeping the old folder's entries. */
static int holds_user_file(void *dir)
{
    char *l = list_dir(dir);
    int found = strstr(l, "/u0") != NULL;
    free(l);
    return found;
}

/* A pid that no process has (a child that has exited and been reaped). */
static long dead_pid(void)
{
    pid_t p = fork();
    assert_true(p >= 0);
    if (p == 0)
        _exit(0);
    assert_int_equal(wait_exit(p, 60), 0);
    return (long)p;
}

/* A test's two configs, tmp/<name>1.ini (dims 2 5) and <name>2.ini (dims
 * 3 5), both into tmp/<name>_out, and the first one run: the paths in c1,
 * c2, outd and log (tmp/<name>.log), PATHCAP bytes each. */
static void first_run(const char *name, char *c1, char *c2, char *outd, char *log)
{
    char n[200];
    snprintf(n, sizeof n, "%s_out", name);
    snprintf(c1, PATHCAP, "%s/%s1.ini", tmp, name);
    snprintf(c2, PATHCAP, "%s/%s2.ini", tmp, name);
    snprintf(log, PATHCAP, "%s/%s.log", tmp, name);
    write_cfg(c1, "2 5", n);
    write_cfg(c2, "3 5", n);
    in_tmp(outd, n);
    assert_int_equal(run_cfg(c1, log), 0);
}

/* ---- a folder where the run puts a file ---------------------------------- */

/* A run refused with want in its log (a folder at errors.png): the output
 * folder exactly as before, no new AMC file, no staging folder left. */
static void expect_refused(const char *outd, const char *before, const char *log,
                           const char *want)
{
    char amc[PATHCAP + 32];
    char *msg = slurp(log, NULL);
    if (!strstr(msg, want))
        fprintf(stderr, "output:\n%s\n", msg);
    assert_non_null(strstr(msg, want));
    char *after = snapshot(outd, 1);
    assert_string_equal(before, after); /* every file as it was */
    snprintf(amc, sizeof amc, "%s/amc/07_01_pca_r3.amc", outd);
    assert_false(file_exists(amc));
    assert_int_equal(count_staging("way_out"), 0);
    free(msg);
    free(after);
}

static void test_folder_in_the_way(void **state)
{
    (void)state;
    char c1[PATHCAP], c2[PATHCAP], outd[PATHCAP], log[PATHCAP], png[PATHCAP + 32],
        stg[PATHCAP], want[PATHCAP + 100];
    first_run("way", c1, c2, outd, log);
    snprintf(png, sizeof png, "%s/errors.png", outd);

    /* there before the run: refused by the output check, before anything runs */
    assert_int_equal(unlink(png), 0);
    assert_int_equal(mkdir(png, 0777), 0);
    char *before = snapshot(outd, 1);
    assert_int_equal(run_cfg(c2, log), 2);
    snprintf(want, sizeof want, "'%s' is a folder, where the run writes a file", png);
    expect_refused(outd, before, log, want);
    free(before);

    /* made while the run works (after the check, before the commit): the
     * commit finds it before anything visible changes */
    assert_int_equal(rmdir(png), 0);
    assert_int_equal(run_cfg(c1, log), 0);
    pid_t pid = start(c2, "MR_TEST_COMMIT_DELAY=200", log);
    staging_of(stg, "way_out", (long)pid);
    assert_true(wait_for_path(stg, 60));
    assert_int_equal(unlink(png), 0);
    assert_int_equal(mkdir(png, 0777), 0);
    before = snapshot(outd, 1);
    assert_int_equal(wait_exit(pid, 120), 1);
    snprintf(want, sizeof want, "cannot move '%s' into place: Is a directory", png);
    expect_refused(outd, before, log, want);
    free(before);
}

/* ---- a user's own files ------------------------------------------------- */

static void test_user_files_kept(void **state)
{
    (void)state;
    char c1[PATHCAP], c2[PATHCAP], outd[PATHCAP], log[PATHCAP], notes[PATHCAP + 32],
        mine[PATHCAP + 32], deep[PATHCAP + 32], amc[PATHCAP + 32];
    first_run("user", c1, c2, outd, log);
    snprintf(notes, sizeof notes, "%s/notes.txt", outd);
    snprintf(mine, sizeof mine, "%s/mine", outd);
    snprintf(deep, sizeof deep, "%s/mine/deep.txt", outd);
    write_file(notes, "my notes\n");
    assert_int_equal(mkdir(mine, 0750), 0);
    write_file(deep, "deeper\n");
    assert_int_equal(chmod(mine, 0750), 0);
    struct stat n0, d0, m0, n1, d1, m1;
    assert_int_equal(stat(notes, &n0), 0);
    assert_int_equal(stat(deep, &d0), 0);
    assert_int_equal(stat(mine, &m0), 0);

    assert_int_equal(run_cfg(c2, log), 0);
    char *t = slurp(notes, NULL), *u = slurp(deep, NULL);
    assert_string_equal(t, "my notes\n");
    assert_string_equal(u, "deeper\n");
    assert_int_equal(stat(notes, &n1), 0);
    assert_int_equal(stat(deep, &d1), 0);
    assert_int_equal(stat(mine, &m1), 0);
    assert_true(n1.st_ino == n0.st_ino && n1.st_nlink == 1); /* the same file, not a copy */
    assert_true(d1.st_ino == d0.st_ino && d1.st_nlink == 1);
    assert_int_equal(m1.st_mode & 07777, 0750);
    assert_true(m1.st_mtim.tv_sec == m0.st_mtim.tv_sec && m1.st_mtim.tv_nsec == m0.st_mtim.tv_nsec);
    /* the second run's outputs are there; the first run's it did not redo
     * went with the first run's set (its manifest.json listed them) */
    snprintf(amc, sizeof amc, "%s/amc/07_01_pca_r3.amc", outd);
    assert_true(file_exists(amc));
    snprintf(amc, sizeof amc, "%s/amc/07_01_pca_r2.amc", outd);
    assert_false(file_exists(amc));
    assert_int_equal(count_staging("user_out"), 0);
    free(t);
    free(u);
}

/* ---- SIGKILL during the commit ------------------------------------------ */

/* Whether the tree listing names (snapshot(dir, 0)) is old's with the
 * second run's new AMC file in place of the first run's r2 (which the
 * first run's manifest.json listed), and its table is the second run's. */
static int is_new_set(const char *outd, const char *old_names)
{
    char *names = snapshot(outd, 0), want[1 << 14], json[PATHCAP + 32];
    const char *at = strstr(old_names, "amc/07_01_pca_r2.amc f\n");
    snprintf(want, sizeof want, "%.*samc/07_01_pca_r3.amc f\n%s", at ? (int)(at - old_names) : 0,
             old_names, at ? at + 23 : "");
    snprintf(json, sizeof json, "%s/errors.json", outd);
    char *j = slurp(json, NULL);
    int ok = !strcmp(names, want) && j && strstr(j, "\"dim\":\t3");
    free(names);
    free(j);
    return ok;
}

static void test_kill_during_commit(void **state)
{
    (void)state;
    char c1[PATHCAP], c2[PATHCAP], outd[PATHCAP], log[PATHCAP], stg[PATHCAP];
    first_run("kill", c1, c2, outd, log);
    user_files(outd, 100);
    char *old = snapshot(outd, 1), *old_names = snapshot(outd, 0);

    /* 200 ms before each of the ~105 entries kept: about 20 s of commit */
    pid_t pid = start(c2, "MR_TEST_COMMIT_DELAY=200", log);
    staging_of(stg, "kill_out", (long)pid);
    int mid = wait_until(holds_user_file, stg, 60);
    kill(pid, SIGKILL);
    assert_true(mid);
    assert_int_equal(wait_exit(pid, 60), WAIT_SIGNALED + SIGKILL);
    char *now = snapshot(outd, 1);
    int was_old = !strcmp(now, old);
    if (!was_old && !is_new_set(outd, old_names))
        fprintf(stderr, "a mix after SIGKILL:\n--- before\n%s--- after\n%s", old, now);
    assert_true(was_old || is_new_set(outd, old_names));
    if (was_old) /* killed before the swap: its staging folder stays, stale */
        assert_true(file_exists(stg));

    /* the next run removes the stale folder and commits the new set */
    assert_int_equal(run_cfg(c2, log), 0);
    assert_false(file_exists(stg));
    assert_int_equal(count_staging("kill_out"), 0);
    assert_true(is_new_set(outd, old_names));
    free(old);
    free(old_names);
    free(now);
}

/* ---- stale and live staging folders ------------------------------------- */

static void test_stale_by_hand(void **state)
{
    (void)state;
    char c[PATHCAP], log[PATHCAP], stale[PATHCAP], other[PATHCAP], junk[PATHCAP + 16],
        legacy[PATHCAP + 64];
    write_cfg(in_tmp(c, "stale.ini"), "2", "stale_out");
    in_tmp(log, "stale.log");
    long dead = dead_pid();
    staging_of(stale, "stale_out", dead);
    staging_of(other, "stale_other", dead);
    assert_int_equal(make_dirs(stale), 0);
    assert_int_equal(make_dirs(other), 0);
    snprintf(junk, sizeof junk, "%s/junk.amc", stale);
    write_file(junk, "half a file");
    /* older versions staged inside the output folder */
    snprintf(legacy, sizeof legacy, "%s/stale_out/.mocaprender.tmp-%ld", tmp, dead);
    assert_int_equal(make_dirs(legacy), 0);

    assert_int_equal(run_cfg(c, log), 0);
    assert_false(file_exists(stale));
    assert_false(file_exists(legacy));
    assert_true(file_exists(other)); /* another output folder's: not this run's business */
    assert_int_equal(count_staging("stale_out"), 0);
}

/* Whether a child is still running (not reaped). */
static int running(pid_t pid)
{
    int st;
    return waitpid(pid, &st, WNOHANG) == 0;
}

static void test_live_staging_kept(void **state)
{
    (void)state;
    char c1[PATHCAP], c2[PATHCAP], outd[PATHCAP], loga[PATHCAP], logb[PATHCAP], sa[PATHCAP],
        sb[PATHCAP];
    first_run("live", c1, c2, outd, loga);
    in_tmp(logb, "liveb.log");
    user_files(outd, 100);

    /* run A in the middle of a slow commit (about 20 s to go) */
    pid_t a = start(c1, "MR_TEST_COMMIT_DELAY=200", loga);
    staging_of(sa, "live_out", (long)a);
    int mid = wait_until(holds_user_file, sa, 60);
    /* run B starts: its staging folder appears after it has removed the
     * stale ones, and stays while it waits for A's commit */
    pid_t b = start(c2, NULL, logb);
    staging_of(sb, "live_out", (long)b);
    int b_open = wait_for_path(sb, 60);
    int a_alive = running(a), a_kept = file_exists(sa);
    kill(a, SIGKILL);
    assert_true(mid);
    assert_true(b_open);
    assert_true(a_alive);
    assert_true(a_kept);
    assert_int_equal(wait_exit(a, 60), WAIT_SIGNALED + SIGKILL);
    /* B commits once A's lock is gone: its complete set */
    assert_int_equal(wait_exit(b, 120), 0);
    char amc[PATHCAP + 32];
    snprintf(amc, sizeof amc, "%s/amc/07_01_pca_r3.amc", outd);
    assert_true(file_exists(amc));
    /* A's folder is stale now: the next run removes it */
    assert_int_equal(run_cfg(c2, logb), 0);
    assert_int_equal(count_staging("live_out"), 0);
}

int main(void)
{
    if (!getcwd(root, sizeof root) || !scratch_dir("commit", tmp, sizeof tmp) ||
        !env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin))
        return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_folder_in_the_way),
        cmocka_unit_test(test_user_files_kept),
        cmocka_unit_test(test_kill_during_commit),
        cmocka_unit_test(test_stale_by_hand),
        cmocka_unit_test(test_live_staging_kept),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
