/* lex: the text scanning every input parser shares: lines of any ending,
 * numbers, the is-this-text check, and number formatting for the writers.
 *
 *     const char *p = buf, *end = buf + len, *ls, *le;
 *     while (lex_next_line(&p, end, &ls, &le)) { ... lex_scan_double(ls, le, &v) ... }
 *
 * Works on [p, end) ranges; buffers need not be NUL-terminated. Nothing here
 * allocates (except the rare strtod fallback), prints or exits.
 */
#ifndef MR_LEX_H
#define MR_LEX_H

#include <stddef.h>

#include "core/err.h"

/* Scans one decimal number at p (p < end; the buffer need not be
 * NUL-terminated): optional sign, digits, optional '.', digits, optional
 * exponent e/E[sign]digits. Also accepts "inf", "infinity", "nan" (any case)
 * so that callers can report MR_ENONFINITE rather than MR_ENUMBER. Leading
 * whitespace is NOT skipped. Returns the pointer just past the number, or
 * NULL when no number starts at p. The result is correctly rounded for up to
 * 19 significant digits with exponents in the double range fast path, and
 * falls back to strtod (on a bounded copy) otherwise, so it always equals
 * strtod's result. */
const char *lex_scan_double(const char *p, const char *end, double *out);

/* The largest magnitude a number in an ASF, AMC or BVH file may have: a
 * million degrees, or a million length units (22 km in CMU's units), is no
 * capture. The parsers reject larger values (MR_ERANGE, "absurd magnitude")
 * before they can overflow forward kinematics or the analysis. */
#define LEX_MAX_ABS 1e6

/* Appends value formatted as "%.*g" with `digits` significant digits (1..17)
 * into dst (size cap, NUL-terminated); returns the length written, like
 * snprintf. Negative zero is written as "0". */
int lex_format_double(char *dst, size_t cap, double value, int digits);

/* Line iterator for LF, CRLF, CR and mixed endings over [*p, end): sets
 * [*ls, *le) to the next line without its terminator, advances *p past the
 * terminator and returns 1; returns 0 when *p == end. */
int lex_next_line(const char **p, const char *end, const char **ls, const char **le);

/* 1 if the bytes look like text: no NUL and no control characters other
 * than tab, LF, VT, FF, CR (bytes >= 0x80 are allowed). On 0, *bad_off (if
 * non-NULL) gets the offset of the first offending byte. */
int lex_is_text(const char *buf, size_t len, size_t *bad_off);

/* The check every text parser starts with: MR_EEMPTY for len == 0, MR_EBINARY
 * (naming `name`, the line and offset of the first offending byte and
 * `what`, e.g. "an AMC") when lex_is_text fails, else 0. */
int lex_check_text(const char *buf, size_t len, const char *name, const char *what,
                   mr_err *err);

#endif
