/* stage_keep: see stage_keep.h. */
#define _GNU_SOURCE /* utimensat */
#include "app/stage_keep.h"

#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "app/manifest.h"

int stage_join(char *buf, const char *a, const char *b)
{
    int n = snprintf(buf, PATH_MAX, "%s/%s", a, b);
    return n < 0 || n >= PATH_MAX ? -1 : 0;
}

/* 1 when the old folder's entry old (lstat: os) is a file the earlier
 * run's manifest lists and not an input of this run: it goes with the old
 * set. */
static int owned_by_predecessor(const stage_keep *k, const char *old, const struct stat *os)
{
    const char *rel = old + k->tlen + 1;
    if (!S_ISREG(os->st_mode) || strmap_get(k->owned, rel, strlen(rel)) < 0)
        return 0;
    for (int i = 0; i < k->st->ninputs; i++)
        if (k->st->inputs[i].dev == os->st_dev && k->st->inputs[i].ino == os->st_ino)
            return 0;
    return 1;
}

/* The old folder's path old as the user names it (final_dir/...), in buf. */
static const char *shown(const stage_keep *k, const char *old, char *buf)
{
    snprintf(buf, PATH_MAX, "%s%s", k->st->final_dir, old + k->tlen);
    return buf;
}

/* A staging folder's name, ".<name>.mocaprender.tmp-<pid>" (or that of
 * older versions, ".mocaprender.tmp-<pid>"): never carried over. */
static int is_staging_name(const char *name)
{
    const char *t = name[0] == '.' ? strstr(name, STAGE_TAG) : NULL;
    if (!t)
        return 0;
    t += sizeof STAGE_TAG - 1;
    if (!*t)
        return 0;
    while (isdigit((unsigned char)*t))
        t++;
    return !*t;
}

/* Copies the file or symbolic link old to neu, keeping mode and times:
 * where the file system refuses a hard link. 0, or -1 with errno set. */
static int copy_entry(const char *old, const struct stat *os, const char *neu)
{
    if (S_ISLNK(os->st_mode)) {
        char l[PATH_MAX];
        ssize_t n = readlink(old, l, sizeof l - 1);
        if (n < 0)
            return -1;
        l[n] = 0;
        return symlink(l, neu);
    }
    if (!S_ISREG(os->st_mode))
        return errno = EPERM, -1;
    int in = open(old, O_RDONLY | O_NOFOLLOW | O_CLOEXEC), out = -1, ret = -1;
    if (in < 0 || (out = open(neu, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600)) < 0)
        goto done;
    char buf[16384];
    for (;;) {
        ssize_t n = read(in, buf, sizeof buf);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0) {
            ret = (int)n;
            break;
        }
        for (ssize_t w, off = 0; off < n; off += w)
            if ((w = write(out, buf + off, (size_t)(n - off))) < 0) {
                if (errno != EINTR)
                    goto done;
                w = 0;
            }
    }
    struct timespec ts[2] = {os->st_atim, os->st_mtim};
    if (ret == 0 && (fchmod(out, os->st_mode & 07777) != 0 || futimens(out, ts) != 0))
        ret = -1;
done:;
    int e = errno;
    if (out >= 0 && close(out) != 0 && ret == 0)
        e = errno, ret = -1;
    if (in >= 0)
        close(in);
    errno = e;
    return ret;
}


/* Whether the old folder old has anything to keep: it is empty (a folder
 * of the user's), or holds something the earlier run's manifest does not
 * list. A folder that held only the earlier run's files (stills/, amc/)
 * goes with them. */
static int keepable(const stage_keep *k, const char *old)
{
    DIR *d = opendir(old);
    if (!d)
        return 1; /* keep_tree reports it */
    int any = 0, keep_it = 0;
    char o[PATH_MAX];
    for (struct dirent *e; !keep_it && (e = readdir(d));) {
        struct stat os;
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..") || is_staging_name(e->d_name))
            continue;
        any = 1;
        if (stage_join(o, old, e->d_name) < 0 || lstat(o, &os) != 0)
            keep_it = 1; /* keep_tree reports it */
        else if (S_ISDIR(os.st_mode))
            keep_it = keepable(k, o);
        else
            keep_it = !owned_by_predecessor(k, o, &os);
    }
    closedir(d);
    return !any || keep_it;
}

/* Puts the old folder's entry old, which the run did not write, at neu in
 * the staging folder: a hard link (or a copy), or for a folder a new one
 * with the same mode and times holding the same. */
static int keep_entry(const stage_keep *k, const char *old, const struct stat *os, const char *neu,
                      mr_err *err)
{
    char b[PATH_MAX];
    if (k->delay_ms > 0) {
        struct timespec ts = {k->delay_ms / 1000, (k->delay_ms % 1000) * 1000000L};
        nanosleep(&ts, NULL);
    }
    int ret = 0;
    if (S_ISDIR(os->st_mode)) {
        struct timespec ts[2] = {os->st_atim, os->st_mtim};
        if (!keepable(k, old))
            return 0;
        if (mkdir(neu, 0700) != 0)
            goto fail;
        if ((ret = stage_keep_tree(k, old, neu, err)) < 0)
            return ret;
        if (chmod(neu, os->st_mode & 07777) != 0 || utimensat(AT_FDCWD, neu, ts, 0) != 0)
            goto fail;
        return 0;
    }
    if (linkat(AT_FDCWD, old, AT_FDCWD, neu, 0) == 0)
        return 0;
    if ((errno == EPERM || errno == EMLINK || errno == EXDEV) && copy_entry(old, os, neu) == 0)
        return 0;
fail:
    return mr_err_set(err, MR_EIO, NULL, 0, "cannot keep '%s' in the new output folder: %s",
                      shown(k, old, b), strerror(errno));
}

int stage_keep_tree(const stage_keep *k, const char *old, const char *neu, mr_err *err)
{
    char o[PATH_MAX], n[PATH_MAX], b[PATH_MAX];
    DIR *d = opendir(old);
    if (!d)
        return mr_err_set(err, MR_EIO, NULL, 0, "cannot read '%s': %s", shown(k, old, b),
                          strerror(errno));
    int ret = 0;
    for (struct dirent *e; ret == 0 && (e = readdir(d));) {
        const char *name = e->d_name;
        if (!strcmp(name, ".") || !strcmp(name, "..") || is_staging_name(name))
            continue;
        struct stat os, ns;
        if (stage_join(o, old, name) < 0 || stage_join(n, neu, name) < 0)
            ret = mr_err_set(err, MR_EIO, NULL, 0, "path too long in '%s'", shown(k, old, b));
        else if (lstat(o, &os) != 0)
            ret = errno == ENOENT ? 0 /* removed meanwhile */
                                  : mr_err_set(err, MR_EIO, NULL, 0, "cannot stat '%s': %s",
                                               shown(k, o, b), strerror(errno));
        else if (owned_by_predecessor(k, o, &os))
            continue; /* the earlier run's: replaced by this run's set */
        else if (lstat(n, &ns) != 0)
            ret = errno == ENOENT ? keep_entry(k, o, &os, n, err)
                                  : mr_err_set(err, MR_EIO, NULL, 0, "cannot stat '%s': %s", n,
                                               strerror(errno));
        else if (S_ISDIR(os.st_mode) && S_ISDIR(ns.st_mode))
            ret = stage_keep_tree(k, o, n, err);
        else if (S_ISDIR(os.st_mode) != S_ISDIR(ns.st_mode))
            ret = mr_err_set(err, MR_EIO, NULL, 0, "cannot move '%s' into place: %s",
                             shown(k, o, b), strerror(S_ISDIR(os.st_mode) ? EISDIR : ENOTDIR));
        else if (!k->late) /* a file of the user's, made during the run */
            ret = mr_err_set(err, MR_EIO, NULL, 0, "cannot replace '%s': %s, so it is not an "
                             "earlier run's output and is not overwritten; move it away, or "
                             "write into another folder", shown(k, o, b),
                             k->found ? "the folder's " MANIFEST_NAME " does not list it"
                                      : "the folder has no " MANIFEST_NAME);
        /* else (after the swap) the run's new file stays */
    }
    closedir(d);
    return ret;
}

