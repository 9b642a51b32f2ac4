/* lex: the text scanning the ASF, AMC and BVH parsers share. */
#include "core/lex.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

const char *lex_scan_double(const char *p, const char *end, double *out)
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

int lex_format_double(char *dst, size_t cap, double value, int digits)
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

int lex_next_line(const char **p, const char *end, const char **ls, const char **le)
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

int lex_is_text(const char *buf, size_t len, size_t *bad_off)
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

int lex_check_text(const char *buf, size_t len, const char *name, const char *what,
                   mr_err *err)
{
    size_t bad = 0;
    if (len == 0)
        return mr_err_set(err, MR_EEMPTY, name, 0, "empty file");
    if (lex_is_text(buf, len, &bad))
        return 0;
    int line = 1;
    for (size_t i = 0; i < bad; i++)
        line += buf[i] == '\n';
    return mr_err_set(err, MR_EBINARY, name, line,
                      "binary data (byte 0x%02x at offset %zu): not %s text file",
                      (unsigned char)buf[bad], bad, what);
}
