/* output: whole-file reads, atomic writes, mkdir -p, and the fast decimal
 * number scanner and formatter the text parsers and writers share.
 *
 *     char *buf; size_t len;
 *     if (out_read_file(path, &buf, &len, &err) < 0) ...   // caller frees buf
 *     out_write_atomic("out/a.amc", text, n, &err);         // temp + rename
 *
 * Atomic writes go to "<path>.tmp-<pid>" and are renamed over path when
 * complete, so a failed run never leaves a half-written file under its final
 * name. Nothing here prints or exits.
 */
#ifndef MR_OUTPUT_H
#define MR_OUTPUT_H

#include <stddef.h>

#include "src/err.h"

/* Reads the whole file into a new buffer (*buf, *len bytes; one extra NUL is
 * appended but not counted). Caller frees *buf. Returns 0, MR_ENOENT if the
 * file is missing or unreadable, MR_EIO on a read error, MR_ENOMEM. On
 * failure *buf is NULL and *len 0. */
int out_read_file(const char *path, char **buf, size_t *len, mr_err *err);

/* Writes buf to path.tmp-<pid> (no fsync) and renames it over path. On
 * failure the temporary file is removed and path is left untouched.
 * Returns 0 or MR_EIO (message names the path and strerror). */
int out_write_atomic(const char *path, const void *buf, size_t len, mr_err *err);

/* mkdir -p: creates dir and its missing parents (mode 0777 & ~umask). An
 * existing directory is fine. Returns 0 or MR_EIO. */
int out_mkdirs(const char *dir, mr_err *err);

/* Scans one decimal number at p (p < end; the buffer need not be
 * NUL-terminated): optional sign, digits, optional '.', digits, optional
 * exponent e/E[sign]digits. Also accepts "inf", "infinity", "nan" (any case)
 * so that callers can report MR_ENONFINITE rather than MR_ENUMBER. Leading
 * whitespace is NOT skipped. Returns the pointer just past the number, or
 * NULL when no number starts at p. The result is correctly rounded for up to
 * 19 significant digits with exponents in the double range fast path, and
 * falls back to strtod (on a bounded copy) otherwise, so it always equals
 * strtod's result. */
const char *out_scan_double(const char *p, const char *end, double *out);

/* The largest magnitude a number in an ASF, AMC or BVH file may have: a
 * million degrees, or a million length units (22 km in CMU's units), is no
 * capture. The parsers reject larger values (MR_ERANGE, "absurd magnitude")
 * before they can overflow forward kinematics or the analysis. */
#define OUT_MAX_ABS 1e6

/* Appends value formatted as "%.*g" with `digits` significant digits (1..17)
 * into dst (size cap, NUL-terminated); returns the length written, like
 * snprintf. Negative zero is written as "0". */
int out_format_double(char *dst, size_t cap, double value, int digits);

/* Line iterator for LF, CRLF, CR and mixed endings over [*p, end): sets
 * [*ls, *le) to the next line without its terminator, advances *p past the
 * terminator and returns 1; returns 0 when *p == end. */
int out_next_line(const char **p, const char *end, const char **ls, const char **le);

/* 1 if the bytes look like text: no NUL and no control characters other
 * than tab, LF, VT, FF, CR (bytes >= 0x80 are allowed). On 0, *bad_off (if
 * non-NULL) gets the offset of the first offending byte. */
int out_is_text(const char *buf, size_t len, size_t *bad_off);

/* The check every text parser starts with: MR_EEMPTY for len == 0, MR_EBINARY
 * (naming `name`, the line and offset of the first offending byte and
 * `what`, e.g. "an AMC") when out_is_text fails, else 0. */
int out_check_text(const char *buf, size_t len, const char *name, const char *what,
                   mr_err *err);

/* The file stem of a path: "data/x/07_01.amc" -> "07_01", as a new string
 * (caller frees; NULL on allocation failure; NULL path -> ""). */
char *out_stem(const char *path);

#endif
