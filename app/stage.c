/* stage: see stage.h. */
#define _GNU_SOURCE /* renameat2 and RENAME_EXCHANGE (glibc 2.28+), utimensat */
#include "app/stage.h"
#include "app/manifest.h"
#include "app/stage_keep.h"

#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

/* rm -r without following symbolic links; errors are ignored (it cleans up
 * after a failure, and a folder that is already gone is fine). */
static void remove_tree(const char *path)
{
    struct stat sb;
    if (lstat(path, &sb) != 0)
        return;
    if (S_ISDIR(sb.st_mode)) {
        DIR *d = opendir(path);
        if (d) {
            char p[PATH_MAX];
            for (struct dirent *e; (e = readdir(d));) {
                if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
                    continue;
                if (stage_join(p, path, e->d_name) == 0)
                    remove_tree(p);
            }
            closedir(d);
        }
        rmdir(path);
    } else {
        unlink(path);
    }
}

/* ---- stale staging folders ---------------------------------------------- */

/* When name is prefix<pid> of a process that no longer exists, and nobody
 * holds the lock of the folder dir/name: a descriptor of that folder
 * holding its lock (the caller removes the folder, then closes it). Else
 * -1. The pid test covers the moment between a live run's mkdir and its
 * flock; the lock covers runs whose pids this process cannot see. */
static int lock_if_stale(const char *dir, const char *name, const char *prefix)
{
    size_t n = strlen(prefix);
    if (strncmp(name, prefix, n) != 0 || !isdigit((unsigned char)name[n]))
        return -1;
    char *end;
    errno = 0;
    long pid = strtol(name + n, &end, 10);
    if (*end || errno || pid <= 0 || pid > INT_MAX || pid == (long)getpid())
        return -1;
    if (kill((pid_t)pid, 0) == 0 || errno != ESRCH)
        return -1; /* alive (EPERM: someone else's live process) */
    char p[PATH_MAX];
    if (stage_join(p, dir, name) < 0)
        return -1;
    int fd = open(p, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    if (fd >= 0 && flock(fd, LOCK_EX | LOCK_NB) != 0) {
        close(fd);
        fd = -1;
    }
    return fd;
}

/* Removes the stale folders dir/prefix<pid> (see lock_if_stale). */
static void remove_stale(const char *dir, const char *prefix)
{
    DIR *d = opendir(dir);
    if (!d)
        return;
    char p[PATH_MAX];
    for (struct dirent *e; (e = readdir(d));) {
        int fd = lock_if_stale(dir, e->d_name, prefix);
        if (fd < 0)
            continue;
        if (stage_join(p, dir, e->d_name) == 0)
            remove_tree(p);
        close(fd);
    }
    closedir(d);
}

/* ---- opening ------------------------------------------------------------ */

/* mkdir -p of every component of path but the last, remembering in st->made
 * the folders it made. 0 or MR_ENOMEM; a folder that cannot be made is left
 * to the checks that follow (they name the output folder). */
static int make_parents(stage *st, char *path)
{
    for (char *p = path + 1; *p; p++) {
        if (*p != '/')
            continue;
        *p = 0;
        /* room for the name first: a folder made must be on the list */
        char **m = realloc(st->made, sizeof *m * (size_t)(st->nmade + 1));
        if (!m) {
            *p = '/';
            return MR_ENOMEM;
        }
        st->made = m;
        if (!(st->made[st->nmade] = strdup(path))) {
            *p = '/';
            return MR_ENOMEM;
        }
        if (mkdir(path, 0777) == 0)
            st->nmade++;
        else
            free(st->made[st->nmade]);
        *p = '/';
    }
    return 0;
}

/* The folder the swap replaces (see stage.h's target), new; NULL with
 * errno set when it cannot be resolved or memory ran out. */
static char *target_of(const char *dir)
{
    const char *slash = strrchr(dir, '/');
    const char *base = slash ? slash + 1 : dir;
    struct stat sb;
    int resolve = !*base || !strcmp(base, ".") || !strcmp(base, "..") ||
                  (lstat(dir, &sb) == 0 && S_ISLNK(sb.st_mode));
    if (resolve)
        return realpath(dir, NULL);
    char *t = strdup(dir);
    if (!t)
        errno = ENOMEM;
    return t;
}

/* The staging folder's name for st->target, into st->dir, and the parent
 * folder it goes into (new, into *parent). 0, MR_ENOMEM or MR_EIO. */
static int name_staging(stage *st, char **parent, mr_err *err)
{
    const char *t = st->target;
    const char *slash = strrchr(t, '/');
    const char *base = slash ? slash + 1 : t;
    if (!*base) /* "/" */
        return mr_err_set(err, MR_EIO, NULL, 0, "the output folder '%s' cannot be replaced "
                          "as a whole; use a folder inside it", st->final_dir);
    size_t plen = slash ? (slash == t ? 1 : (size_t)(slash - t)) : 1;
    size_t cap = plen + strlen(base) + sizeof STAGE_TAG + 32;
    *parent = malloc(plen + 1);
    st->dir = malloc(cap);
    if (!*parent || !st->dir) {
        free(st->dir);
        st->dir = NULL;
        return MR_ENOMEM;
    }
    memcpy(*parent, slash ? t : ".", plen);
    (*parent)[plen] = 0;
    snprintf(st->dir, cap, "%s/.%s" STAGE_TAG "%ld", *parent, base, (long)getpid());
    return 0;
}

/* What the output folder is: st->existed set, or MR_EIO when it is
 * something else than a folder of the parent's file system. */
static int check_target(stage *st, const char *parent, mr_err *err)
{
    struct stat sb, pb;
    if (stat(parent, &pb) != 0 || !S_ISDIR(pb.st_mode))
        return mr_err_set(err, MR_EIO, NULL, 0, "cannot create the output folder '%s': %s",
                          st->final_dir, strerror(errno ? errno : ENOTDIR));
    if (lstat(st->target, &sb) != 0) {
        if (errno == ENOENT)
            return 0;
        return mr_err_set(err, MR_EIO, NULL, 0, "cannot create the output folder '%s': %s",
                          st->final_dir, strerror(errno));
    }
    if (!S_ISDIR(sb.st_mode))
        return mr_err_set(err, MR_EIO, NULL, 0, "the output folder '%s' is not a folder",
                          st->final_dir);
    if (sb.st_dev != pb.st_dev)
        return mr_err_set(err, MR_EIO, NULL, 0, "the output folder '%s' is a mount point, which "
                          "cannot be replaced as a whole; use a folder inside it", st->final_dir);
    st->existed = 1;
    return 0;
}

/* Whether folders under dir can be swapped in one step: 0 or an errno. */
static int probe_exchange(const char *dir)
{
    char a[PATH_MAX], b[PATH_MAX];
    if (stage_join(a, dir, "probe-a") < 0 || stage_join(b, dir, "probe-b") < 0)
        return ENAMETOOLONG;
    int e = 0;
    if (mkdir(a, 0700) != 0 || mkdir(b, 0700) != 0 ||
        renameat2(AT_FDCWD, a, AT_FDCWD, b, RENAME_EXCHANGE) != 0)
        e = errno;
    rmdir(a);
    rmdir(b);
    return e;
}

/* Makes st->dir beside the output folder and takes its lock. */
static int make_staging(stage *st, const char *parent, mr_err *err)
{
    /* one left by an earlier process with this pid, killed hard, unless
     * a process of another pid namespace holds it */
    int ret, fd = open(st->dir, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    if (fd >= 0) {
        if (flock(fd, LOCK_EX | LOCK_NB) == 0)
            remove_tree(st->dir);
        close(fd);
    }
    if (mkdir(st->dir, 0777) != 0) {
        ret = mr_err_set(err, MR_EIO, NULL, 0, "cannot write into '%s', where the new output "
                         "folder '%s' is made before it replaces the old one: %s", parent,
                         st->final_dir, strerror(errno));
        free(st->dir); /* not made: not ours to remove */
        st->dir = NULL;
        return ret;
    }
    st->lock_fd = open(st->dir, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    if (st->lock_fd < 0 || flock(st->lock_fd, LOCK_EX | LOCK_NB) != 0)
        return mr_err_set(err, MR_EIO, NULL, 0, "cannot lock the staging folder '%s': %s",
                          st->dir, strerror(errno));
    int e = probe_exchange(st->dir);
    if (e == EINVAL || e == ENOSYS || e == EOPNOTSUPP)
        return mr_err_set(err, MR_EIO, NULL, 0, "the file system of '%s' cannot swap two folders "
                          "in one step (renameat2 RENAME_EXCHANGE: %s), which replacing the "
                          "output folder '%s' as a whole needs; write to a local file system",
                          parent, strerror(e), st->final_dir);
    if (e)
        return mr_err_set(err, MR_EIO, NULL, 0, "cannot write into '%s': %s", st->dir,
                          strerror(e));
    return 0;
}

/* Copies path to publish for a signal handler: the rest first, the first
 * byte last, so the handler never reads a half-copied path. */
static void publish_path(char *publish, size_t cap, const char *path)
{
    size_t n = strlen(path);
    if (!publish || n == 0 || n >= cap)
        return;
    memcpy(publish + 1, path + 1, n);
    __atomic_store_n(&publish[0], path[0], __ATOMIC_RELEASE);
}

int stage_open(const char *dir, stage *st, char *publish, size_t cap, mr_err *err)
{
    int ret = 0;
    char *parent = NULL;
    memset(st, 0, sizeof *st);
    st->lock_fd = -1;
    if (!dir || !*dir)
        return mr_err_set(err, MR_EARG, NULL, 0, "stage_open: empty path");
    if (!(st->final_dir = strdup(dir)))
        goto nomem;
    for (size_t n = strlen(st->final_dir); n > 1 && st->final_dir[n - 1] == '/';)
        st->final_dir[--n] = 0;
    if ((ret = make_parents(st, st->final_dir)) < 0)
        goto nomem;
    if (!(st->target = target_of(st->final_dir))) {
        if (errno == ENOMEM)
            goto nomem;
        ret = mr_err_set(err, MR_EIO, NULL, 0, "the output folder '%s' is not a folder: %s",
                         dir, strerror(errno));
        goto fail;
    }
    if ((ret = name_staging(st, &parent, err)) == MR_ENOMEM)
        goto nomem;
    if (ret < 0 || (ret = check_target(st, parent, err)) < 0) {
        free(st->dir); /* not made yet: not ours to remove */
        st->dir = NULL;
        goto fail;
    }
    /* the others of this output folder: the name without the pid */
    char prefix[PATH_MAX];
    const char *name = strrchr(st->dir, '/') + 1;
    size_t k = strlen(name);
    while (k && isdigit((unsigned char)name[k - 1]))
        k--;
    snprintf(prefix, sizeof prefix, "%.*s", (int)k, name);
    remove_stale(parent, prefix);
    publish_path(publish, cap, st->dir);
    if ((ret = make_staging(st, parent, err)) < 0)
        goto fail;
    free(parent);
    return 0;
nomem:
    ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
fail:
    free(parent);
    stage_close(st);
    return ret;
}

/* ---- committing --------------------------------------------------------- */

/* Takes the flock on the output folder that orders the commits of two runs
 * into it: a descriptor holding it, or a negative code. Waits while another
 * run commits, then locks the folder that run swapped in. */
static int lock_output(const stage *st, mr_err *err)
{
    for (;;) {
        struct stat a, b;
        int fd = open(st->target, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
        if (fd < 0)
            return mr_err_set(err, MR_EIO, NULL, 0, "cannot replace the output folder '%s': %s",
                              st->final_dir, strerror(errno));
        if (flock(fd, LOCK_EX) != 0) {
            int e = errno;
            close(fd);
            return e == EINTR ? mr_err_set(err, MR_EINTR, NULL, 0, "interrupted")
                              : mr_err_set(err, MR_EIO, NULL, 0, "cannot lock the output folder "
                                           "'%s': %s", st->final_dir, strerror(e));
        }
        if (fstat(fd, &a) == 0 && stat(st->target, &b) == 0 && a.st_dev == b.st_dev &&
            a.st_ino == b.st_ino)
            return fd;
        close(fd);
    }
}

/* MR_TEST_COMMIT_DELAY in ms (see stage.h), 0 when unset or out of range. */
static long commit_delay(void)
{
    const char *s = getenv("MR_TEST_COMMIT_DELAY");
    long ms = s ? strtol(s, NULL, 10) : 0;
    return ms >= 1 && ms <= 1000 ? ms : 0;
}

/* The output folder exists: keep what the run did not write, then swap. */
static int swap_in(stage *st, mr_err *err)
{
    struct stat sb;
    strmap owned = {0};
    int found = 0, fd = lock_output(st, err);
    if (fd < 0)
        return fd;
    /* read under the lock: the manifest of the set this commit replaces */
    int ret = manifest_owned(st->target, st->final_dir, &owned, &found, err);
    stage_keep k = {.st = st, .tlen = strlen(st->target), .delay_ms = commit_delay(),
              .owned = &owned, .found = found};
    if (ret == 0)
        ret = stage_keep_tree(&k, st->target, st->dir, err);
    if (ret == 0 && (lstat(st->target, &sb) != 0 || chmod(st->dir, sb.st_mode & 07777) != 0))
        ret = mr_err_set(err, MR_EIO, NULL, 0, "cannot replace the output folder '%s': %s",
                         st->final_dir, strerror(errno));
    if (ret == 0 && renameat2(AT_FDCWD, st->dir, AT_FDCWD, st->target, RENAME_EXCHANGE) != 0)
        ret = mr_err_set(err, MR_EIO, NULL, 0, "cannot swap the new output folder in for '%s': "
                         "%s", st->final_dir, strerror(errno));
    if (ret == 0) {
        /* the old tree is now under the staging name: carry over what
         * appeared in it since keep_tree read it (a user's file written
         * meanwhile), then remove it; when that fails it stays, stale */
        mr_err scratch = {0};
        stage_keep late = {.st = st, .tlen = strlen(st->dir), .owned = &owned, .found = found,
                     .late = 1};
        st->committed = 1;
        if (stage_keep_tree(&late, st->dir, st->target, &scratch) == 0)
            remove_tree(st->dir);
    }
    strmap_free(&owned);
    close(fd);
    return ret;
}

int stage_keep_inputs(stage *st, const char *const *paths, int n, mr_err *err)
{
    struct stage_id *v = realloc(st->inputs, sizeof *v * (size_t)(n > 0 ? n : 1));
    if (!v)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    st->inputs = v;
    st->ninputs = 0;
    for (int i = 0; i < n; i++) {
        struct stat sb;
        if (paths[i] && stat(paths[i], &sb) == 0)
            v[st->ninputs++] = (struct stage_id){sb.st_dev, sb.st_ino};
    }
    return 0;
}

int stage_commit(stage *st, mr_err *err)
{
    if (!st || !st->dir)
        return mr_err_set(err, MR_EARG, NULL, 0, "stage_commit: no stage");
    struct stat sb;
    if (lstat(st->target, &sb) == 0)
        return S_ISDIR(sb.st_mode) ? swap_in(st, err)
                                   : mr_err_set(err, MR_EIO, NULL, 0, "the output folder '%s' is "
                                                "no longer a folder", st->final_dir);
    if (errno != ENOENT || st->existed)
        return mr_err_set(err, MR_EIO, NULL, 0, "cannot replace the output folder '%s' (did it "
                          "disappear during the run?): %s", st->final_dir, strerror(errno));
    if (rename(st->dir, st->target) != 0)
        return mr_err_set(err, MR_EIO, NULL, 0, "cannot move the new output folder into place "
                          "as '%s': %s", st->final_dir, strerror(errno));
    st->committed = 1;
    return 0;
}

void stage_close(stage *st)
{
    if (!st)
        return;
    if (st->dir) {
        if (!st->committed) /* after a commit swap_in has dealt with it */
            remove_tree(st->dir);
        if (st->lock_fd >= 0)
            close(st->lock_fd);
    }
    for (int i = st->nmade - 1; i >= 0; i--) {
        if (!st->committed)
            rmdir(st->made[i]); /* only when empty */
        free(st->made[i]);
    }
    free(st->made);
    free(st->inputs);
    free(st->dir);
    free(st->target);
    free(st->final_dir);
    memset(st, 0, sizeof *st);
}

/* s (a buffer of cap bytes) with every occurrence of from replaced by to,
 * truncated to fit. */
static void replace_all(char *s, size_t cap, const char *from, const char *to)
{
    size_t nf = strlen(from);
    if (nf == 0)
        return;
    char out[1024];
    size_t o = 0;
    for (const char *p = s; *p && o + 1 < sizeof out;) {
        if (!strncmp(p, from, nf)) {
            o += (size_t)snprintf(out + o, sizeof out - o, "%s", to);
            p += nf;
        } else {
            out[o++] = *p++;
        }
    }
    out[o < sizeof out ? o : sizeof out - 1] = 0;
    snprintf(s, cap, "%s", out);
}

void stage_err_final(const stage *st, mr_err *err)
{
    if (!st || !st->dir || !st->final_dir || !err)
        return;
    replace_all(err->file, sizeof err->file, st->dir, st->final_dir);
    replace_all(err->msg, sizeof err->msg, st->dir, st->final_dir);
}
