/* output: file reading, atomic writing, mkdir -p, number scanning. */
#include "src/output.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

int out_read_file(const char *path, char **buf, size_t *len, mr_err *err)
{
    int ret = 0;
    FILE *f = NULL;
    char *b = NULL;
    size_t cap = 0, n = 0;

    *buf = NULL;
    *len = 0;
    if (!path)
        return mr_err_set(err, MR_EARG, NULL, 0, "out_read_file: NULL path");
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

int out_write_atomic(const char *path, const void *buf, size_t len, mr_err *err)
{
    int ret = 0;
    char *tmp = NULL;
    FILE *f = NULL;
    size_t n;

    if (!path || (!buf && len))
        return mr_err_set(err, MR_EARG, NULL, 0, "out_write_atomic: NULL argument");
    n = strlen(path) + 32;
    tmp = malloc(n);
    if (!tmp)
        return mr_err_set(err, MR_ENOMEM, path, 0, "out of memory");
    snprintf(tmp, n, "%s.tmp-%ld", path, (long)getpid());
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

int out_mkdirs(const char *dir, mr_err *err)
{
    int ret = 0;
    char *p, *s;
    struct stat st;

    if (!dir || !*dir)
        return mr_err_set(err, MR_EARG, NULL, 0, "out_mkdirs: empty path");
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

/* Exact powers of ten representable in a double. */
static const double pow10_tab[23] = {
    1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
    1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
};

static int lower(int c)
{
    return (c >= 'A' && c <= 'Z') ? c + 32 : c;
}

static int match_word(const char *p, const char *end, const char *w)
{
    size_t n = strlen(w);
    if ((size_t)(end - p) < n)
        return 0;
    for (size_t i = 0; i < n; i++)
        if (lower((unsigned char)p[i]) != w[i])
            return 0;
    return 1;
}

const char *out_scan_double(const char *p, const char *end, double *out)
{
    const char *s = p;
    int neg = 0;
    uint64_t mant = 0;
    int nsig = 0;      /* significant digits accumulated into mant */
    int dropped = 0;   /* nonzero digits beyond what mant holds */
    int exp10 = 0;
    int ndig = 0;

    if (p >= end)
        return NULL;
    if (*p == '+' || *p == '-') {
        neg = *p == '-';
        p++;
    }
    if (p < end && (*p == 'i' || *p == 'I' || *p == 'n' || *p == 'N')) {
        if (match_word(p, end, "infinity")) {
            *out = neg ? -HUGE_VAL : HUGE_VAL;
            return p + 8;
        }
        if (match_word(p, end, "inf")) {
            *out = neg ? -HUGE_VAL : HUGE_VAL;
            return p + 3;
        }
        if (match_word(p, end, "nan")) {
            *out = NAN;
            return p + 3;
        }
        return NULL;
    }
    while (p < end && (unsigned)(*p - '0') < 10) {
        unsigned d = (unsigned)(*p - '0');
        if (nsig < 19) {
            if (mant || d) {
                mant = mant * 10 + d;
                if (mant)
                    nsig++;
            }
        } else {
            exp10++;
            if (d)
                dropped = 1;
        }
        ndig++;
        p++;
    }
    if (p < end && *p == '.') {
        p++;
        while (p < end && (unsigned)(*p - '0') < 10) {
            unsigned d = (unsigned)(*p - '0');
            if (nsig < 19) {
                if (mant || d) {
                    mant = mant * 10 + d;
                    nsig++;
                }
                exp10--;
            } else if (d) {
                dropped = 1;
            }
            ndig++;
            p++;
        }
    }
    if (ndig == 0)
        return NULL;
    if (p < end && (*p == 'e' || *p == 'E')) {
        const char *q = p + 1;
        int eneg = 0;
        long ev = 0;
        if (q < end && (*q == '+' || *q == '-')) {
            eneg = *q == '-';
            q++;
        }
        if (q < end && (unsigned)(*q - '0') < 10) {
            while (q < end && (unsigned)(*q - '0') < 10) {
                if (ev < 100000)
                    ev = ev * 10 + (*q - '0');
                q++;
            }
            exp10 += (int)(eneg ? -ev : ev);
            p = q;
        }
    }
    if (!dropped && mant < (UINT64_C(1) << 53) && exp10 >= -22 && exp10 <= 22) {
        double v = (double)mant;
        if (exp10 < 0)
            v /= pow10_tab[-exp10];
        else
            v *= pow10_tab[exp10];
        *out = neg ? -v : v;
        return p;
    }
    if (mant == 0 && !dropped) {
        *out = neg ? -0.0 : 0.0;
        return p;
    }
    {
        /* Slow path: strtod on a NUL-terminated copy of exactly this token. */
        size_t n = (size_t)(p - s);
        char small[64];
        char *copy = n < sizeof small ? small : malloc(n + 1);
        if (!copy) {
            *out = NAN; /* cannot happen in practice; keep the token consumed */
            return p;
        }
        memcpy(copy, s, n);
        copy[n] = 0;
        *out = strtod(copy, NULL);
        if (copy != small)
            free(copy);
    }
    return p;
}

int out_format_double(char *dst, size_t cap, double value, int digits)
{
    if (digits < 1)
        digits = 1;
    if (digits > 17)
        digits = 17;
    if (value == 0)
        value = 0; /* turns -0 into +0 */
    int n = snprintf(dst, cap, "%.*g", digits, value);
    if (n > 0 && (size_t)n < cap && dst[0] == '-' && strspn(dst + 1, "0.") == (size_t)(n - 1)) {
        /* "-0" after rounding a tiny negative: write "0" */
        memmove(dst, dst + 1, (size_t)n);
        n--;
    }
    return n;
}

int out_next_line(const char **p, const char *end, const char **ls, const char **le)
{
    const char *s = *p;
    if (s >= end)
        return 0;
    const char *q = s;
    while (q < end && *q != '\n' && *q != '\r')
        q++;
    *ls = s;
    *le = q;
    if (q < end) {
        if (*q == '\r' && q + 1 < end && q[1] == '\n')
            q += 2;
        else
            q++;
    }
    *p = q;
    return 1;
}

int out_is_text(const char *buf, size_t len, size_t *bad_off)
{
    const unsigned char *b = (const unsigned char *)buf;
    for (size_t i = 0; i < len; i++) {
        unsigned c = b[i];
        if (c < 0x20 && !(c >= 9 && c <= 13)) {
            if (bad_off)
                *bad_off = i;
            return 0;
        }
        if (c == 0x7f) {
            if (bad_off)
                *bad_off = i;
            return 0;
        }
    }
    return 1;
}

char *out_stem(const char *path)
{
    if (!path)
        return strdup("");
    const char *b = strrchr(path, '/');
    b = b ? b + 1 : path;
    const char *dot = strrchr(b, '.');
    size_t n = dot && dot != b ? (size_t)(dot - b) : strlen(b);
    char *s = malloc(n + 1);
    if (!s)
        return NULL;
    memcpy(s, b, n);
    s[n] = 0;
    return s;
}

int out_check_text(const char *buf, size_t len, const char *name, const char *what,
                   mr_err *err)
{
    size_t bad = 0;
    if (len == 0)
        return mr_err_set(err, MR_EEMPTY, name, 0, "empty file");
    if (out_is_text(buf, len, &bad))
        return 0;
    int line = 1;
    for (size_t i = 0; i < bad; i++)
        line += buf[i] == '\n';
    return mr_err_set(err, MR_EBINARY, name, line,
                      "binary data (byte 0x%02x at offset %zu): not %s text file",
                      (unsigned char)buf[bad], bad, what);
}
