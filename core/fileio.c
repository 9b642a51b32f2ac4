/* fileio: whole-file reads, atomic writes (temporary name, then rename),
 * mkdir -p. */
#include "core/fileio.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

int fio_read_file(const char *path, char **buf, size_t *len, mr_err *err)
{
    int ret = 0;
    FILE *f = NULL;
    char *b = NULL;
    size_t cap = 0, n = 0;

    *buf = NULL;
    *len = 0;
    if (!path)
        return mr_err_set(err, MR_EARG, NULL, 0, "fio_read_file: NULL path");
    f = fopen(path, "rb");
    if (!f) {
        ret = mr_err_set(err, MR_ENOENT, path, 0, "cannot open: %s", strerror(errno));
        goto fail;
    }
    struct stat sb;
    if (fstat(fileno(f), &sb) == 0 && S_ISDIR(sb.st_mode)) {
        ret = mr_err_set(err, MR_ENOENT, path, 0, "cannot read: it is a folder, not a file");
        goto fail;
    }
    if (fseek(f, 0, SEEK_END) == 0) {
        long sz = ftell(f);
        if (sz > 0)
            cap = (size_t)sz + 1;
        rewind(f);
    }
    if (cap < 4096)
        cap = 4096;
    b = malloc(cap);
    if (!b) {
        ret = mr_err_set(err, MR_ENOMEM, path, 0, "out of memory reading the file");
        goto fail;
    }
    for (;;) {
        if (n + 1 >= cap) {
            size_t ncap = cap * 2;
            char *nb = realloc(b, ncap);
            if (!nb) {
                ret = mr_err_set(err, MR_ENOMEM, path, 0, "out of memory reading the file");
                goto fail;
            }
            b = nb;
            cap = ncap;
        }
        size_t got = fread(b + n, 1, cap - 1 - n, f);
        n += got;
        if (got == 0) {
            if (ferror(f)) {
                ret = mr_err_set(err, MR_EIO, path, 0, "read error: %s", strerror(errno));
                goto fail;
            }
            break;
        }
    }
    b[n] = 0;
    fclose(f);
    *buf = b;
    *len = n;
    return 0;
fail:
    if (f)
        fclose(f);
    free(b);
    return ret;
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

