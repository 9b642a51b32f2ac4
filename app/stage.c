/* stage: see stage.h. */
#include "app/stage.h"
#include "core/path.h"

#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* a/b into buf (PATH_MAX): committing and cleaning up allocate nothing, so
 * they work when memory has run out. 0, or -1 when too long. */
static int join_buf(char *buf, const char *a, const char *b)
{
    int n = snprintf(buf, PATH_MAX, "%s/%s", a, b);
    return n < 0 || n >= PATH_MAX ? -1 : 0;
}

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
                if (join_buf(p, path, e->d_name) == 0)
                    remove_tree(p);
            }
            closedir(d);
        }
        rmdir(path);
    } else {
        unlink(path);
    }
}

int stage_open(const char *dir, stage *st, mr_err *err)
{
    int ret = 0;
    memset(st, 0, sizeof *st);
    if (!dir || !*dir)
        return mr_err_set(err, MR_EARG, NULL, 0, "stage_open: empty path");
    char *s = strdup(dir);
    st->final_dir = strdup(dir);
    if (!s || !st->final_dir)
        goto nomem;
    /* mkdir -p, one component at a time, remembering what it made */
    for (char *p = s + 1;; p++) {
        char c = *p;
        if (c != '/' && c != 0)
            continue;
        *p = 0;
        /* room for the name first: a folder made must be on the list */
        char **m = realloc(st->made, sizeof *m * (size_t)(st->nmade + 1));
        if (!m)
            goto nomem;
        st->made = m;
        if (!(st->made[st->nmade] = strdup(s)))
            goto nomem;
        if (mkdir(s, 0777) == 0) {
            st->nmade++;
        } else if (errno != EEXIST) {
            int e = errno;
            free(st->made[st->nmade]);
            ret = mr_err_set(err, MR_EIO, NULL, 0, "cannot create the output folder '%s': %s", s,
                             strerror(e));
            goto fail;
        } else {
            free(st->made[st->nmade]);
        }
        *p = c;
        if (c == 0)
            break;
    }
    struct stat sb;
    if (stat(dir, &sb) != 0 || !S_ISDIR(sb.st_mode)) {
        ret = mr_err_set(err, MR_EIO, NULL, 0, "the output folder '%s' is not a folder", dir);
        goto fail;
    }
    char name[64];
    snprintf(name, sizeof name, ".mocaprender.tmp-%ld", (long)getpid());
    if (!(st->dir = path_join(dir, name)))
        goto nomem;
    remove_tree(st->dir); /* left by an earlier process with this pid, killed hard */
    if (mkdir(st->dir, 0777) != 0) {
        ret = mr_err_set(err, MR_EIO, NULL, 0, "cannot write into the output folder '%s': %s", dir,
                         strerror(errno));
        free(st->dir);
        st->dir = NULL;
        goto fail;
    }
    free(s);
    return 0;
nomem:
    ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
fail:
    free(s);
    stage_close(st);
    return ret;
}

/* Moves the tree under src to dst (a folder that exists). */
static int move_tree(const char *src, const char *dst, mr_err *err)
{
    int ret = 0;
    DIR *d = opendir(src);
    if (!d)
        return mr_err_set(err, MR_EIO, NULL, 0, "cannot read '%s' (did the output folder "
                          "disappear during the run?): %s", src, strerror(errno));
    char s[PATH_MAX], t[PATH_MAX];
    for (struct dirent *e; ret == 0 && (e = readdir(d));) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
            continue;
        struct stat sb;
        if (join_buf(s, src, e->d_name) < 0 || join_buf(t, dst, e->d_name) < 0) {
            ret = mr_err_set(err, MR_EIO, NULL, 0, "path too long in '%s'", dst);
        } else if (lstat(s, &sb) != 0) {
            ret = mr_err_set(err, MR_EIO, NULL, 0, "cannot stat '%s': %s", s, strerror(errno));
        } else if (S_ISDIR(sb.st_mode)) {
            if (mkdir(t, 0777) != 0 && errno != EEXIST)
                ret = mr_err_set(err, MR_EIO, NULL, 0, "cannot create directory '%s': %s", t,
                                 strerror(errno));
            else
                ret = move_tree(s, t, err);
        } else if (rename(s, t) != 0) {
            ret = mr_err_set(err, MR_EIO, NULL, 0, "cannot move '%s' into place: %s", t,
                             strerror(errno));
        }
    }
    closedir(d);
    return ret;
}

int stage_commit(stage *st, mr_err *err)
{
    if (!st || !st->dir)
        return mr_err_set(err, MR_EARG, NULL, 0, "stage_commit: no stage");
    int ret = move_tree(st->dir, st->final_dir, err);
    if (ret == 0)
        st->committed = 1;
    return ret;
}

void stage_close(stage *st)
{
    if (!st)
        return;
    if (st->dir)
        remove_tree(st->dir);
    for (int i = st->nmade - 1; i >= 0; i--) {
        if (!st->committed)
            rmdir(st->made[i]); /* only when empty */
        free(st->made[i]);
    }
    free(st->made);
    free(st->dir);
    free(st->final_dir);
    memset(st, 0, sizeof *st);
}
