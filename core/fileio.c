/* fileio: whole-file reads, atomic writes (temporary name, then rename),
 * mkdir -p. */
#include "core/fileio.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

/* What st is when it is not a regular file, for the message. */
static const char *kind_of(const struct stat *st)
{
    if (S_ISDIR(st->st_mode))
        return "a directory";
    if (S_ISCHR(st->st_mode))
        return "a character device";
    if (S_ISBLK(st->st_mode))
        return "a block device";
    if (S_ISFIFO(st->st_mode))
        return "a FIFO (named pipe)";
    if (S_ISSOCK(st->st_mode))
        return "a socket";
    return "a special file";
}

/* "1 GiB", "16 MiB" or "4096 bytes": a limit as the messages write it. */
static void size_text(size_t n, char *buf, size_t cap)
{
    if (n >= ((size_t)1 << 30) && n % ((size_t)1 << 30) == 0)
        snprintf(buf, cap, "%zu GiB", n >> 30);
    else if (n >= ((size_t)1 << 20) && n % ((size_t)1 << 20) == 0)
        snprintf(buf, cap, "%zu MiB", n >> 20);
    else
        snprintf(buf, cap, "%zu bytes", n);
}

/* The file is size bytes (or, size < 0, holds more than max bytes read). */
static int too_big(mr_err *err, const char *path, const char *what, double size, size_t max)
{
    char lim[32];
    const char *sp = what ? " " : "", *w = what ? what : "";
    size_text(max, lim, sizeof lim);
    if (size < 0)
        return mr_err_set(err, MR_ERANGE, path, 0,
                          "cannot read%s%s: it holds more than the %s limit", sp, w, lim);
    char mib[32] = "";
    if (size >= (1 << 20))
        snprintf(mib, sizeof mib, " (%.1f MiB)", size / (1 << 20));
    return mr_err_set(err, MR_ERANGE, path, 0,
                      "cannot read%s%s: it is %.0f bytes%s, over the %s limit", sp, w, size, mib,
                      lim);
}

/* Opens path for reading without blocking on a FIFO (O_NONBLOCK, cleared
 * again once fstat has said it is a regular file) and checks it is one of
 * at most max bytes (its size in *size). Returns the descriptor or a
 * negative code. */
static int open_regular(const char *path, const char *what, size_t max, size_t *size, mr_err *err)
{
    const char *sp = what ? " " : "", *w = what ? what : "";
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        return mr_err_set(err, MR_ENOENT, path, 0, "cannot open%s%s: %s", sp, w, strerror(errno));
    struct stat st;
    int ret = 0;
    if (fstat(fd, &st) != 0)
        ret = mr_err_set(err, MR_ENOENT, path, 0, "cannot read%s%s: %s", sp, w, strerror(errno));
    else if (!S_ISREG(st.st_mode))
        ret = mr_err_set(err, MR_ENOENT, path, 0, "cannot read%s%s: it is %s, not a file", sp, w,
                         kind_of(&st));
    else if ((uintmax_t)st.st_size > (uintmax_t)max)
        ret = too_big(err, path, what, (double)st.st_size, max);
    else if (fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) & ~O_NONBLOCK) != 0)
        ret = mr_err_set(err, MR_EIO, path, 0, "cannot read%s%s: %s", sp, w, strerror(errno));
    if (ret < 0) {
        close(fd);
        return ret;
    }
    *size = (size_t)st.st_size;
    return fd;
}

int fio_read_input(const char *path, const char *what, size_t max, char **buf, size_t *len,
                   mr_err *err)
{
    int ret = 0, fd = -1;
    char *b = NULL;
    size_t cap = 4096, n = 0, size = 0;

    *buf = NULL;
    *len = 0;
    if (!path)
        return mr_err_set(err, MR_EARG, NULL, 0, "fio_read_file: NULL path");
    if ((fd = open_regular(path, what, max, &size, err)) < 0)
        return fd;
    /* The size is a hint only: the file may grow, or say 0 like a /proc
     * file. The buffer never needs more than max + 2 bytes: max + 1 read
     * is one too many. */
    if (size > 0)
        cap = size + 2;
    if (cap > max + 2)
        cap = max + 2;
    if (!(b = malloc(cap)))
        goto nomem;
    for (;;) {
        if (n + 1 >= cap) {
            if (cap >= max + 2) {
                ret = too_big(err, path, what, -1, max);
                goto fail;
            }
            size_t ncap = cap > max / 2 ? max + 2 : cap * 2;
            char *nb = realloc(b, ncap);
            if (!nb)
                goto nomem;
            b = nb;
            cap = ncap;
        }
        ssize_t got = read(fd, b + n, cap - 1 - n);
        if (got < 0 && errno == EINTR)
            continue;
        if (got < 0) {
            ret = mr_err_set(err, MR_EIO, path, 0, "cannot read%s%s: %s", what ? " " : "",
                             what ? what : "", strerror(errno));
            goto fail;
        }
        if (got == 0)
            break;
        n += (size_t)got;
    }
    b[n] = 0;
    close(fd);
    *buf = b;
    *len = n;
    return 0;
nomem:
    ret = mr_err_set(err, MR_ENOMEM, path, 0, "out of memory reading the file");
fail:
    close(fd);
    free(b);
    return ret;
}

int fio_read_file(const char *path, char **buf, size_t *len, mr_err *err)
{
    return fio_read_input(path, NULL, FIO_MAX_INPUT, buf, len, err);
}

int fio_temp_name(const char *path, char *buf, size_t n)
{
    const char *slash = strrchr(path, '/');
    int dirlen = slash ? (int)(slash - path + 1) : 0;
    const char *base = slash ? slash + 1 : path;
    int w = snprintf(buf, n, "%.*s.%s.tmp-%ld", dirlen, path, base, (long)getpid());
    return (w < 0 || (size_t)w >= n) ? -1 : 0;
}

int fio_write_atomic(const char *path, const void *buf, size_t len, mr_err *err)
{
    int ret = 0;
    char *tmp = NULL;
    FILE *f = NULL;
    size_t n;

    if (!path || (!buf && len))
        return mr_err_set(err, MR_EARG, NULL, 0, "fio_write_atomic: NULL argument");
    n = strlen(path) + 32;
    tmp = malloc(n);
    if (!tmp)
        return mr_err_set(err, MR_ENOMEM, path, 0, "out of memory");
    fio_temp_name(path, tmp, n);
    f = fopen(tmp, "wb");
    if (!f) {
        ret = mr_err_set(err, MR_EIO, path, 0, "cannot create '%s': %s", tmp, strerror(errno));
        goto fail;
    }
    if (len && fwrite(buf, 1, len, f) != len) {
        ret = mr_err_set(err, MR_EIO, path, 0, "write error: %s", strerror(errno));
        goto fail;
    }
    if (fclose(f) != 0) {
        f = NULL;
        ret = mr_err_set(err, MR_EIO, path, 0, "write error on close: %s", strerror(errno));
        goto fail;
    }
    f = NULL;
    if (rename(tmp, path) != 0) {
        ret = mr_err_set(err, MR_EIO, path, 0, "cannot rename '%s' into place: %s", tmp,
                         strerror(errno));
        goto fail;
    }
    free(tmp);
    return 0;
fail:
    if (f)
        fclose(f);
    if (tmp) {
        remove(tmp);
        free(tmp);
    }
    return ret;
}

int fio_mkdirs(const char *dir, mr_err *err)
{
    int ret = 0;
    char *p, *s;
    struct stat st;

    if (!dir || !*dir)
        return mr_err_set(err, MR_EARG, NULL, 0, "fio_mkdirs: empty path");
    s = strdup(dir);
    if (!s)
        return mr_err_set(err, MR_ENOMEM, dir, 0, "out of memory");
    for (p = s + 1;; p++) {
        char c = *p;
        if (c == '/' || c == 0) {
            *p = 0;
            if (mkdir(s, 0777) != 0 && errno != EEXIST) {
                ret = mr_err_set(err, MR_EIO, dir, 0, "cannot create directory '%s': %s", s,
                                 strerror(errno));
                goto fail;
            }
            *p = c;
            if (c == 0)
                break;
        }
    }
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
        ret = mr_err_set(err, MR_EIO, dir, 0, "not a directory");
        goto fail;
    }
fail:
    free(s);
    return ret;
}

