/* lex: the text scanning the ASF, AMC and BVH parsers share (see lex.h). */
#include "core/lex.h"

#include <math.h>
#include <stdarg.h>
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

/* 1 if [p, end) starts with the lower-case word w, ignoring case. */
static int starts_with_word(const char *p, const char *end, const char *w)
{
    size_t n = strlen(w);
    if ((size_t)(end - p) < n)
        return 0;
    for (size_t i = 0; i < n; i++)
        if (lower((unsigned char)p[i]) != w[i])
            return 0;
    return 1;
}

/* "inf", "infinity" or "nan" at p (after the sign): the end, or NULL. */
static const char *scan_special(const char *p, const char *end, int neg, double *out)
{
    if (starts_with_word(p, end, "infinity")) {
        *out = neg ? -HUGE_VAL : HUGE_VAL;
        return p + 8;
    }
    if (starts_with_word(p, end, "inf")) {
        *out = neg ? -HUGE_VAL : HUGE_VAL;
        return p + 3;
    }
    if (starts_with_word(p, end, "nan")) {
        *out = NAN;
        return p + 3;
    }
    return NULL;
}

/* The exponent at p (*p is 'e' or 'E'): adds it to *exp10 and returns its
 * end; returns p itself when no digits follow (the 'e' is not taken). */
static const char *scan_exponent(const char *p, const char *end, int *exp10)
{
    const char *q = p + 1;
    int eneg = 0;
    long ev = 0;
    if (q < end && (*q == '+' || *q == '-')) {
        eneg = *q == '-';
        q++;
    }
    if (q >= end || (unsigned)(*q - '0') >= 10)
        return p;
    while (q < end && (unsigned)(*q - '0') < 10) {
        if (ev < 100000)
            ev = ev * 10 + (*q - '0');
        q++;
    }
    *exp10 += (int)(eneg ? -ev : ev);
    return q;
}

/* The slow path: strtod on a NUL-terminated copy of exactly [s, e). */
static void scan_strtod(const char *s, const char *e, double *out)
{
    size_t n = (size_t)(e - s);
    char small[64];
    char *copy = n < sizeof small ? small : malloc(n + 1);
    if (!copy) {
        *out = NAN; /* cannot happen in practice; keep the token consumed */
        return;
    }
    memcpy(copy, s, n);
    copy[n] = 0;
    *out = strtod(copy, NULL);
    if (copy != small)
        free(copy);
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
    if (p < end && (*p == 'i' || *p == 'I' || *p == 'n' || *p == 'N'))
        return scan_special(p, end, neg, out);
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
    if (p < end && (*p == 'e' || *p == 'E'))
        p = scan_exponent(p, end, &exp10);
    if (!dropped && mant < (UINT64_C(1) << 53) && exp10 >= -22 && exp10 <= 22) {
        double v = (double)mant;
        if (exp10 < 0)
            v /= pow10_tab[-exp10];
        else
            v *= pow10_tab[exp10];
        *out = neg ? -v : v;
    } else if (mant == 0 && !dropped) {
        *out = neg ? -0.0 : 0.0;
    } else {
        scan_strtod(s, p, out);
    }
    return p;
}

int lex_word_double(const char *ws, const char *we, double *v)
{
    const char *e = lex_scan_double(ws, we, v);
    return e && e == we ? 0 : -1;
}

int lex_err_number(mr_err *err, const char *name, int line, const char *ws, const char *we,
                   const char *fmt, ...)
{
    char what[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    return mr_err_set(err, MR_ENUMBER, name, line, "%s: '%.*s' is not a number", what,
                      LEX_TOKF(ws, we));
}

int lex_word(const char **p, const char *end, const char **ws, const char **we)
{
    const char *s = lex_skip_blanks(*p, end);
    if (s >= end || lex_is_eol(*s)) {
        *p = s;
        return 0;
    }
    *ws = s;
    *we = *p = lex_word_end(s, end);
    return 1;
}

int lex_eq(const char *ws, const char *we, const char *w)
{
    size_t n = strlen(w);
    return (size_t)(we - ws) == n && memcmp(ws, w, n) == 0;
}

int lex_ieq(const char *ws, const char *we, const char *w)
{
    size_t n = strlen(w);
    if ((size_t)(we - ws) != n)
        return 0;
    for (size_t i = 0; i < n; i++)
        if (lower((unsigned char)ws[i]) != lower((unsigned char)w[i]))
            return 0;
    return 1;
}

int lex_find(const char *ws, const char *we, const char *const *words, int n)
{
    for (int i = 0; i < n; i++)
        if (lex_ieq(ws, we, words[i]))
            return i;
    return -1;
}

char *lex_dup(const char *ws, const char *we)
{
    size_t n = (size_t)(we - ws);
    char *s = malloc(n + 1);
    if (s) {
        memcpy(s, ws, n);
        s[n] = 0;
    }
    return s;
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

int lex_cursor_line(lex_cursor *c, const char **ls, const char **le)
{
    int line = c->line;
    if (!lex_next_line(&c->p, c->end, ls, le))
        return 0;
    if (*le < c->end)
        c->line++; /* the line had a terminator */
    return line;
}

/* Moves past the line end at p (LF, CRLF or CR). */
static const char *skip_eol(const char *p, const char *end)
{
    if (*p == '\r' && p + 1 < end && p[1] == '\n')
        return p + 2;
    return p + 1;
}

static int is_punct(const char *punct, char c)
{
    return punct && c && strchr(punct, c);
}

void lex_cursor_end_line(lex_cursor *c)
{
    const char *p = c->p;
    while (p < c->end && !lex_is_eol(*p))
        p++;
    if (p < c->end) {
        p = skip_eol(p, c->end);
        c->line++;
    }
    c->p = p;
}

int lex_cursor_token(lex_cursor *c, const char *punct, const char **ts, const char **te)
{
    const char *p = c->p, *end = c->end;
    for (;;) {
        p = lex_skip_blanks(p, end);
        if (p >= end) {
            c->p = p;
            return 0;
        }
        if (!lex_is_eol(*p))
            break;
        p = skip_eol(p, end);
        c->line++;
    }
    *ts = p;
    if (is_punct(punct, *p)) {
        p++;
    } else {
        while (p < end && !lex_is_blank(*p) && !lex_is_eol(*p) && !is_punct(punct, *p))
            p++;
    }
    *te = c->p = p;
    return c->line;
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

void lex_skip_bom(const char **buf, size_t *len)
{
    if (*len >= 3 && memcmp(*buf, "\xEF\xBB\xBF", 3) == 0) {
        *buf += 3;
        *len -= 3;
    }
}
