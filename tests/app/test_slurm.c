/* A real Slurm: tools/slurm/local_cluster.sh starts a one-node cluster on
 * 127.0.0.1 (munged, slurmctld, slurmd from Debian's packages) under the
 * scratch folder, and tools/slurm/submit.sh runs a small study (four
 * subject-07 walks, euler, PCA, kernel PCA with sigma = auto, Isomap with
 * neighbors = auto, [output] reproducible = true) on it as an array of four
 * shard tasks plus a merge job that waits for them (afterok):
 *
 *   - the merged folder holds the same files as a single run of the config
 *     on this machine, byte for byte (recursively);
 *   - with one task's part folder removed, `mocaprender merge` refuses with
 *     exit status 2 naming exactly that shard's units, and writes nothing;
 *   - that task alone resubmitted (sbatch --array=1 of the job script
 *     submit.sh wrote), then the merge after it (afterok), gives the single
 *     run's files again, and only task 1 ran the second time.
 *
 * Skipped (with a "skipped:" line) unless run as root with slurmctld,
 * slurmd, munged and sbatch installed (tools/deps.sh installs them). The
 * teardown stops the cluster whatever happened (local_cluster.sh stop: the
 * daemons by their recorded PIDs) and checks that none of them is left and
 * that its folder is gone.
 *
 * $MR_TEST_BIN: the binary; scratch files under $MR_TEST_TMP/slurm. Runs
 * from the repository root. */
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
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "tests/common/testutil.h"

static char root[512];
static char tmp[sizeof root + 200];
static char bin[sizeof root + 200];
static char cluster[sizeof tmp + 64];  /* the cluster's folder */
static char conf_env[sizeof cluster + 64]; /* SLURM_CONF=<cluster>/slurm.conf */
static int cluster_started;

#define PATHCAP (sizeof cluster + 300)
#define SHARDS 4
#define KILLED 1            /* the task whose work is removed and rerun */
#define QUEUE_WAIT 300.0    /* seconds the jobs get to drain */

static const char *const daemons[] = { "/usr/sbin/slurmctld", "/usr/sbin/slurmd",
                                       "/usr/sbin/munged", "/usr/bin/sbatch" };

static const char study_ini[] =
    "; a small study of the shape of configs/study.ini, for the Slurm test\n"
    "[data]\n"
    "skeleton = data/07.asf\n"
    "train = data/07_01.amc data/07_02.amc data/07_03.amc data/07_04.amc\n"
    "fps = 30\n"
    "leave_one_out = true\n"
    "[study]\n"
    "encodings = euler\n"
    "inner_folds = 3\n"
    "sigma_grid = 1 2\n"
    "neighbors_grid = 8 12\n"
    "[pca]\ndims = 2 5\n"
    "[kpca]\ndims = 2 5\nsigma = auto\n"
    "[isomap]\ndims = 2 5\nneighbors = auto\n"
    "[output]\ndir = single\namc = false\nreproducible = true\n"
    "[video]\nenabled = false\n";

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + t.tv_nsec / 1e9;
}

/* Runs prog with args in tmp, SLURM_CONF set to the cluster, stdout and
 * stderr into tmp/<log>.out / .err: its exit status. */
static int run_in_tmp(const char *prog, const char *const *args, const char *log,
                      double timeout_s)
{
    char out[PATHCAP], err[PATHCAP];
    snprintf(out, sizeof out, "%s/%s.out", tmp, log);
    snprintf(err, sizeof err, "%s/%s.err", tmp, log);
    const char *env[] = { conf_env, NULL };
    return spawn_wait(&(spawn_desc){ .prog = prog, .args = args, .env = env, .out = out,
                                     .err = err, .cwd = tmp }, timeout_s);
}

/* The text run_in_tmp kept of log's stream ("out" or "err"); caller frees.
 * Fails the test when it cannot be read. */
static char *log_text(const char *log, const char *stream)
{
    char p[PATHCAP];
    snprintf(p, sizeof p, "%s/%s.%s", tmp, log, stream);
    char *t = slurp(p, NULL);
    assert_non_null(t);
    return t;
}

/* Prints the Slurm job logs submit.sh's scripts wrote (for a failure). */
static void print_job_logs(void)
{
    char dir[PATHCAP];
    snprintf(dir, sizeof dir, "%s/merged.shards/slurm", tmp);
    char *names = list_dir(dir);
    for (char *n = names, *e; n && (e = strchr(n, '/')); n = e + 1) {
        *e = '\0';
        if (strstr(n, ".out")) {
            char p[PATHCAP + 64];
            snprintf(p, sizeof p, "%s/%s", dir, n);
            char *t = slurp(p, NULL);
            print_message("--- %s\n%s", p, t ? t : "(unreadable)\n");
            free(t);
        }
    }
    free(names);
}

/* Polls squeue (once a second) until the cluster has no job left: 1, or 0
 * after QUEUE_WAIT seconds. */
static int queue_drained(void)
{
    const char *args[] = { "-h", "-o", "%i %T %r", NULL };
    double t0 = now();
    for (;;) {
        if (run_in_tmp("/usr/bin/squeue", args, "squeue", 30) == 0) {
            char *q = log_text("squeue", "out");
            int empty = q[0] == '\0';
            free(q);
            if (empty)
                return 1;
        }
        if (now() - t0 > QUEUE_WAIT)
            return 0;
        nanosleep(&(struct timespec){ .tv_sec = 1 }, NULL);
    }
}

static void wait_jobs(const char *what)
{
    if (!queue_drained()) {
        char *q = log_text("squeue", "out");
        print_job_logs();
        fail_msg("%s: jobs still queued after %.0f s:\n%s", what, QUEUE_WAIT, q);
    }
}

/* Fails the test unless folders a and b hold the same names, and their
 * files the same bytes, all the way down. */
static void same_tree(const char *a, const char *b)
{
    char *la = list_dir(a), *lb = list_dir(b);
    if (!la[0] || strcmp(la, lb))
        fail_msg("%s holds [%s], %s holds [%s]", a, la, b, lb);
    for (char *n = la, *e; (e = strchr(n, '/')); n = e + 1) {
        *e = '\0';
        if (!strcmp(n, ".") || !strcmp(n, ".."))
            continue;
        char pa[PATHCAP + 200], pb[PATHCAP + 200];
        snprintf(pa, sizeof pa, "%s/%s", a, n);
        snprintf(pb, sizeof pb, "%s/%s", b, n);
        struct stat st;
        assert_int_equal(lstat(pa, &st), 0);
        if (S_ISDIR(st.st_mode)) {
            same_tree(pa, pb);
            continue;
        }
        size_t na, nb;
        char *ta = slurp(pa, &na), *tb = slurp(pb, &nb);
        if (!ta || !tb || na != nb || memcmp(ta, tb, na))
            fail_msg("%s and %s differ (%zu and %zu bytes)", pa, pb, na, nb);
        free(ta);
        free(tb);
    }
    free(la);
    free(lb);
}

/* The first line of tmp/<log>.out without its end and a ";cluster" suffix
 * (sbatch --parsable's job id), in id. */
static void job_id(const char *log, char *id, size_t cap)
{
    char *t = log_text(log, "out");
    t[strcspn(t, ";\n")] = '\0';
    if (!t[0] || strspn(t, "0123456789") != strlen(t))
        fail_msg("sbatch printed '%s', not a job id", t);
    snprintf(id, cap, "%s", t);
    free(t);
}

/* `merge` with shard KILLED's part gone: exit 2, every unit of that shard
 * named with its description (from --list-units), no other, nothing written. */
static void check_refusal(void)
{
    char parts[SHARDS][64];
    const char *args[SHARDS + 6] = { "merge", "-q", "-o", "refused", "study.ini" };
    int n = 5;
    for (int k = 0; k < SHARDS; k++)
        if (k != KILLED) {
            snprintf(parts[k], sizeof parts[k], "merged.shards/%d-of-%d", k, SHARDS);
            args[n++] = parts[k];
        }
    args[n] = NULL;
    assert_int_equal(run_in_tmp(bin, args, "refused", 120), 2);
    const char *largs[] = { "--list-units", "study.ini", NULL };
    assert_int_equal(run_in_tmp(bin, largs, "units", 60), 0);
    char *err = log_text("refused", "err"), *units = log_text("units", "out");
    int named = 0;
    for (char *line = units, *e; (e = strchr(line, '\n')); line = e + 1) {
        *e = '\0';
        int i = atoi(line);
        char want[512];
        snprintf(want, sizeof want, "%d (%s)", i, strchr(line, '\t') + 1);
        if ((i % SHARDS == KILLED) != (strstr(err, want) != NULL))
            fail_msg("unit '%s' %s in the refusal:\n%s", want,
                     i % SHARDS == KILLED ? "not named" : "named", err);
        named += i % SHARDS == KILLED;
    }
    assert_true(named >= 1);
    char p[PATHCAP];
    snprintf(p, sizeof p, "%s/refused", tmp);
    assert_false(file_exists(p));
    free(err);
    free(units);
}

/* 1 when user can search the scratch folder (setpriv runs test -x as it). */
static int reachable(const char *user)
{
    char id[64], gid[64];
    snprintf(id, sizeof id, "--reuid=%s", user);
    snprintf(gid, sizeof gid, "--regid=%s", user);
    const char *args[] = { id, gid, "--clear-groups", "test", "-x", tmp, NULL };
    return access("/usr/bin/setpriv", X_OK) == 0 &&
           spawn_wait(&(spawn_desc){ .prog = "/usr/bin/setpriv", .args = args }, 30) == 0;
}

/* The cluster's folder, in cluster and SLURM_CONF in conf_env: tmp/cluster.
 * munged's socket path must fit a sockaddr_un (108 bytes), and the munge
 * and slurm users must reach the folder: a scratch folder too deep or below
 * one they cannot search (a clone under /root) puts it under /tmp instead. */
static void cluster_dir(void)
{
    snprintf(cluster, sizeof cluster, "%s/cluster", tmp);
    if (strlen(cluster) + sizeof "/munge/munge.socket.2" > 100 || !reachable("munge") ||
        !reachable("slurm")) {
        snprintf(cluster, sizeof cluster, "/tmp/mr-slurm-XXXXXX");
        assert_non_null(mkdtemp(cluster));
        print_message("the cluster runs in %s (the scratch folder is too deep, or not "
                      "reachable by the munge and slurm users)\n", cluster);
    }
    snprintf(conf_env, sizeof conf_env, "SLURM_CONF=%s/slurm.conf", cluster);
}

static void test_slurm_round(void **state)
{
    (void)state;
    if (geteuid() != 0) {
        print_message("skipped: not root (slurmd runs the jobs as their users)\n");
        skip();
    }
    for (size_t i = 0; i < sizeof daemons / sizeof *daemons; i++)
        if (access(daemons[i], X_OK) != 0) {
            print_message("skipped: no %s (tools/deps.sh installs it)\n", daemons[i]);
            skip();
        }
    char p[PATHCAP], data[PATHCAP], sh_start[PATHCAP], sh_submit[PATHCAP];
    snprintf(data, sizeof data, "%s/data/cmu/subjects/07", root);
    snprintf(p, sizeof p, "%s/data", tmp);
    assert_int_equal(symlink(data, p), 0); /* the config's paths are relative */
    snprintf(p, sizeof p, "%s/study.ini", tmp);
    write_file(p, study_ini);

    /* the single run on this machine */
    const char *single[] = { "-q", "study.ini", NULL };
    assert_int_equal(run_in_tmp(bin, single, "single", 300), 0);

    cluster_dir();
    cluster_started = 1; /* from here on the teardown stops it (and removes its folder) */
    snprintf(sh_start, sizeof sh_start, "%s/tools/slurm/local_cluster.sh", root);
    const char *start[] = { sh_start, "start", cluster, NULL };
    if (run_in_tmp("/bin/sh", start, "cluster", 240) != 0) {
        char *e = log_text("cluster", "err");
        fail_msg("local_cluster.sh start failed:\n%s", e);
    }

    snprintf(sh_submit, sizeof sh_submit, "%s/tools/slurm/submit.sh", root);
    const char *submit[] = { sh_submit, "-n", "4", "--bin", bin, "study.ini", "merged", NULL };
    assert_int_equal(run_in_tmp("/bin/sh", submit, "submit", 120), 0);
    char *said = log_text("submit", "out");
    assert_non_null(strstr(said, "shards: job "));
    assert_non_null(strstr(said, "(array 0-3, 4 tasks)"));
    assert_non_null(strstr(said, "merge: job "));
    assert_non_null(strstr(said, "sbatch --parsable --array=K "));
    free(said);
    wait_jobs("the first round");
    snprintf(p, sizeof p, "%s/merged/manifest.json", tmp);
    if (!file_exists(p)) {
        print_job_logs();
        fail_msg("the merge job wrote no %s", p);
    }
    char a[PATHCAP], b[PATHCAP];
    snprintf(a, sizeof a, "%s/single", tmp);
    snprintf(b, sizeof b, "%s/merged", tmp);
    same_tree(a, b);

    /* kill one task's work: its part is gone, the merge refuses */
    snprintf(p, sizeof p, "%s/merged.shards/%d-of-%d", tmp, KILLED, SHARDS);
    assert_int_equal(remove_tree(p), 0);
    assert_int_equal(remove_tree(b), 0);
    check_refusal();

    /* that task alone again, then the merge after it */
    char id[64], dep[128], arr[32];
    snprintf(arr, sizeof arr, "--array=%d", KILLED);
    const char *again[] = { "--parsable", arr, "merged.shards/slurm/shard.sh", NULL };
    assert_int_equal(run_in_tmp("/usr/bin/sbatch", again, "again", 60), 0);
    job_id("again", id, sizeof id);
    snprintf(dep, sizeof dep, "--dependency=afterok:%s", id);
    const char *merge[] = { "--parsable", dep, "merged.shards/slurm/merge.sh", NULL };
    assert_int_equal(run_in_tmp("/usr/bin/sbatch", merge, "merge", 60), 0);
    wait_jobs("the rerun");
    snprintf(p, sizeof p, "%s/merged.shards/slurm/shard-%s_%d.out", tmp, id, KILLED);
    assert_true(file_exists(p));
    snprintf(p, sizeof p, "%s/merged.shards/slurm/shard-%s_%d.out", tmp, id, (KILLED + 1) % SHARDS);
    assert_false(file_exists(p)); /* only that task ran */
    snprintf(p, sizeof p, "%s/merged/manifest.json", tmp);
    if (!file_exists(p)) {
        print_job_logs();
        fail_msg("the second merge wrote no %s", p);
    }
    same_tree(a, b);
}

/* The PID local_cluster.sh recorded for daemon name, or 0. */
static pid_t recorded_pid(const char *name)
{
    char p[PATHCAP];
    snprintf(p, sizeof p, "%s/run/%s.pid", cluster, name);
    char *t = slurp(p, NULL);
    pid_t pid = t ? (pid_t)atol(t) : 0;
    free(t);
    return pid;
}

/* 1 when pid runs (a zombie, waiting for its reaper, does not). */
static int running(pid_t pid)
{
    char p[64], state = 'Z';
    snprintf(p, sizeof p, "/proc/%ld/stat", (long)pid);
    FILE *f = fopen(p, "r");
    if (f && fscanf(f, "%*d (%*[^)]) %c", &state) != 1)
        state = '?'; /* there, but unreadable: count it as running */
    if (f)
        fclose(f);
    return state != 'Z';
}

static int teardown(void **state)
{
    (void)state;
    if (!cluster_started)
        return 0;
    cluster_started = 0;
    static const char *const names[] = { "munged", "slurmctld", "slurmd" };
    pid_t pids[3];
    for (int i = 0; i < 3; i++)
        pids[i] = recorded_pid(names[i]);
    char sh[PATHCAP];
    snprintf(sh, sizeof sh, "%s/tools/slurm/local_cluster.sh", root);
    const char *stop[] = { sh, "stop", cluster, NULL };
    int rc = run_in_tmp("/bin/sh", stop, "stop", 180);
    int bad = rc != 0;
    for (int i = 0; i < 3; i++)
        if (pids[i] > 0 && running(pids[i])) {
            fprintf(stderr, "test_slurm: %s (PID %ld) still runs; killing it\n", names[i],
                    (long)pids[i]);
            kill(pids[i], SIGKILL);
            bad = 1;
        }
    if (file_exists(cluster)) {
        fprintf(stderr, "test_slurm: %s is left behind\n", cluster);
        remove_tree(cluster);
        bad = 1;
    }
    if (bad)
        fprintf(stderr, "test_slurm: local_cluster.sh stop: exit %d\n", rc);
    return bad ? -1 : 0;
}

int main(void)
{
    if (!getcwd(root, sizeof root) || !env_path("MR_TEST_BIN", "out/bin/mocaprender", bin,
                                                sizeof bin) ||
        !scratch_dir("slurm", tmp, sizeof tmp)) {
        fprintf(stderr, "test_slurm: paths too long\n");
        return 1;
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_teardown(test_slurm_round, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
