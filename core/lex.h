/* lex: the text scanning every input parser shares: characters, words and
 * keywords on a line, numbers with their "not a number" message, a cursor
 * over lines or tokens with line numbers, the is-this-text check, and number
 * formatting for the writers.
 *
 *     lex_cursor c = { buf, buf + len, 1 };
 *     const char *ls, *le, *ws, *we;
 *     int line;
 *     while ((line = lex_cursor_line(&c, &ls, &le)) > 0)
 *         while (lex_word(&ls, le, &ws, &we)) { ... lex_ieq(ws, we, "begin") ... }
 *
 * Works on [p, end) ranges; buffers need not be NUL-terminated. A "blank" is
 * a space, tab, VT or FF; a line ends at LF, CRLF or CR. Words are runs of
 * non-blank characters and never cross a line end. Nothing here allocates
 * (except lex_dup and the rare strtod fallback), prints or exits; errors are
 * reported through mr_err with the caller's file name and line.
 */
#ifndef MR_LEX_H
#define MR_LEX_H

#include <stddef.h>

#include "core/err.h"

/* ---- characters ---------------------------------------------------------- */

/* 1 for a blank (space, tab, VT, FF): what separates words on a line. */
static inline int lex_is_blank(char c)
{
    return c == ' ' || c == '\t' || c == '\v' || c == '\f';
}

/* 1 for a line-end character (LF or CR). */
static inline int lex_is_eol(char c)
{
    return c == '\n' || c == '\r';
}

/* The first non-blank at or after p (end when there is none). */
static inline const char *lex_skip_blanks(const char *p, const char *end)
{
    while (p < end && lex_is_blank(*p))
        p++;
    return p;
}

/* The end of the word at p: the first blank or line end at or after p
 * (end when there is none). */
static inline const char *lex_word_end(const char *p, const char *end)
{
    while (p < end && !lex_is_blank(*p) && !lex_is_eol(*p))
        p++;
    return p;
}

/* ---- words on one line --------------------------------------------------- */

/* Next word in [*p, end): skips blanks, sets [*ws, *we) to the word, moves
 * *p past it and returns 1; returns 0 (with *p at the line end or end) when
 * the line has no more words. */
int lex_word(const char **p, const char *end, const char **ws, const char **we);

/* 1 if [ws, we) is exactly w. */
int lex_eq(const char *ws, const char *we, const char *w);

/* 1 if [ws, we) equals w ignoring ASCII case. */
int lex_ieq(const char *ws, const char *we, const char *w);

/* The index in words[0..n) of the first entry [ws, we) equals ignoring ASCII
 * case, or -1 when none does. */
int lex_find(const char *ws, const char *we, const char *const *words, int n);

/* A NUL-terminated copy of [ws, we) (free it), or NULL when out of memory. */
char *lex_dup(const char *ws, const char *we);

/* printf arguments for "%.*s" showing at most n characters of [ws, we), so a
 * message quotes a runaway token without flooding: LEX_TOKF shows 40. */
#define LEX_TOKF_N(ws, we, n) (int)((we) - (ws) > (n) ? (n) : (we) - (ws)), (ws)
#define LEX_TOKF(ws, we) LEX_TOKF_N(ws, we, 40)

/* ---- numbers ------------------------------------------------------------- */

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

/* Next number on the line [*p, end): skips blanks; returns 1 with the value
 * in *v (possibly inf or nan), *ns at the number and *p just past it; 0 at
 * the line end (*p then at the LF/CR or at end); -1 when the word at *ns is
 * not a number (*p unchanged). A number must end its word. Inline: it is
 * the loop of the AMC and BVH frame readers. */
static inline int lex_number(const char **p, const char *end, double *v, const char **ns)
{
    const char *s = lex_skip_blanks(*p, end);
    if (s == end || lex_is_eol(*s)) {
        *p = s;
        return 0;
    }
    *ns = s;
    const char *e = lex_scan_double(s, end, v);
    if (!e || (e < end && !lex_is_blank(*e) && !lex_is_eol(*e)))
        return -1;
    *p = e;
    return 1;
}

/* 0 when the whole word [ws, we) is one number (which may be inf or nan; the
 * caller checks), with the value in *v; -1 otherwise. */
int lex_word_double(const char *ws, const char *we, double *v);


/* Reports MR_ENUMBER "<what>: '<word>' is not a number" at name:line, where
 * <what> is formatted from fmt and <word> is [ws, we) (shown up to 40
 * characters). Returns MR_ENUMBER. */
int lex_err_number(mr_err *err, const char *name, int line, const char *ws, const char *we,
                   const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 6, 7)))
#endif
    ;

/* The largest magnitude a number in an ASF, AMC or BVH file may have: a
 * million degrees, or a million length units (22 km in CMU's units), is no
 * capture. The parsers reject larger values (MR_ERANGE, "absurd magnitude")
 * before they can overflow forward kinematics or the analysis. */
#define LEX_MAX_ABS 1e6

/* Appends value formatted as "%.*g" with `digits` significant digits (1..17)
 * into dst (size cap, NUL-terminated); returns the length written, like
 * snprintf. Negative zero is written as "0". */
int lex_format_double(char *dst, size_t cap, double value, int digits);

/* ---- lines and tokens ---------------------------------------------------- */

/* Line iterator for LF, CRLF, CR and mixed endings over [*p, end): sets
 * [*ls, *le) to the next line without its terminator, advances *p past the
 * terminator and returns 1; returns 0 when *p == end. */
int lex_next_line(const char **p, const char *end, const char **ls, const char **le);

/* A read position with its line number: { buf, buf + len, 1 } starts at the
 * first line. line is the 1-based number of the line p is on, so it counts
 * every line end consumed (after a final line end it is one past the last
 * line). */
typedef struct lex_cursor {
    const char *p, *end;
    int line;
} lex_cursor;

/* The rest of the current line as [*ls, *le) (without its terminator);
 * moves past the terminator. Returns the line's number, or 0 at the end of
 * input. */
int lex_cursor_line(lex_cursor *c, const char **ls, const char **le);

/* Ends the current line, whose text has been read up to c->p: moves past
 * the rest of the line and its terminator (counting the line). For parsers
 * that read a line word by word without finding its end first. */
void lex_cursor_end_line(lex_cursor *c);

/* The next token across lines: skips blanks and line ends; a token is one
 * character of punct (e.g. "{}"; NULL for none) or a run of characters that
 * are neither blanks, line ends nor punct. Sets [*ts, *te) and returns the
 * token's line number; returns 0 at the end of input (c->line is then the
 * line the input ends on). */
int lex_cursor_token(lex_cursor *c, const char *punct, const char **ts, const char **te);

/* ---- text check ---------------------------------------------------------- */

/* 1 if the bytes look like text: no NUL and no control characters other
 * than tab, LF, VT, FF, CR (bytes >= 0x80 are allowed). On 0, *bad_off (if
 * non-NULL) gets the offset of the first offending byte. */
int lex_is_text(const char *buf, size_t len, size_t *bad_off);

/* The check every text parser starts with: MR_EEMPTY for len == 0, MR_EBINARY
 * (naming `name`, the line and offset of the first offending byte and
 * `what`, e.g. "an AMC") when lex_is_text fails, else 0. */
int lex_check_text(const char *buf, size_t len, const char *name, const char *what,
                   mr_err *err);

/* Steps *buf and *len past a UTF-8 byte-order mark at the start, if there
 * is one (it is not text to parse, and line 1 stays line 1). */
void lex_skip_bom(const char **buf, size_t *len);

#endif
