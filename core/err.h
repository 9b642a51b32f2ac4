/* err: error codes, messages and input locations, shared by every wing.
 *
 * Every wing (model/, analysis/, render/, app/) includes it; it depends on
 * libc only. Library functions return 0 on success or a negative MR_E* code,
 * and, when handed a non-NULL mr_err, fill it with the code, the input
 * location (file name and 1-based line, 0 when there is none) and a message
 * formatted like GCC's:   07_03.amc:1187: error: bone 'lfemur' has 2 values,
 * its dof line declares 3
 *
 *     mr_err err = {0};
 *     if (amc_load(path, skel, &m, &err) < 0) {
 *         fprintf(stderr, "%s\n", err.msg);
 *         return mr_err_exit_status(err.code);
 *     }
 *
 * Library code never prints and never exits; main decides the exit status.
 * The codes and their short descriptions are defined once, in MR_ERRORS.
 */
#ifndef MR_ERR_H
#define MR_ERR_H

#include <stdarg.h>

/* X(name, value, exit status, description). Exit status 2 marks bad usage,
 * config or input; 1 marks a runtime failure; 3 a run that succeeded but
 * whose results are worse than its --baseline's (app/regress.h). */
#define MR_ERRORS(X)                                                          \
    X(MR_OK,          0,  0, "success")                                       \
    X(MR_ENOMEM,     -1,  1, "out of memory")                                 \
    X(MR_EIO,        -2,  1, "input/output error")                            \
    X(MR_ENOENT,     -3,  2, "file not found or unreadable")                  \
    X(MR_EEMPTY,     -4,  2, "empty input")                                   \
    X(MR_EBINARY,    -5,  2, "binary data where text was expected")           \
    X(MR_ESYNTAX,    -6,  2, "syntax error")                                  \
    X(MR_ETRUNC,     -7,  2, "unexpected end of input")                       \
    X(MR_ENUMBER,    -8,  2, "not a number")                                  \
    X(MR_ENONFINITE, -9,  2, "value is not finite")                           \
    X(MR_ECOUNT,    -10,  2, "wrong number of values")                        \
    X(MR_EUNKBONE,  -11,  2, "unknown bone")                                  \
    X(MR_EMISSBONE, -12,  2, "missing bone")                                  \
    X(MR_EDUPBONE,  -13,  2, "bone given twice")                              \
    X(MR_EFRAME,    -14,  2, "frame numbers do not run without gaps")         \
    X(MR_ESKEL,     -15,  2, "motion does not fit the skeleton")              \
    X(MR_ECONFIG,   -16,  2, "configuration error")                           \
    X(MR_ERANGE,    -17,  2, "value out of range")                            \
    X(MR_EUSAGE,    -18,  2, "bad usage")                                     \
    X(MR_EARG,      -19,  1, "invalid argument")                              \
    X(MR_ENUMERIC,  -20,  1, "numerical failure")                             \
    X(MR_EGRAPH,    -21,  2, "neighbourhood graph is disconnected")           \
    X(MR_EGL,       -22,  1, "OpenGL/OSMesa failure")                         \
    X(MR_EAV,       -23,  1, "FFmpeg encoder/decoder failure")                \
    X(MR_EFONT,     -24,  1, "font or text rendering failure")                \
    X(MR_EINTR,     -25,  1, "interrupted")                                   \
    X(MR_EREGRESS,  -26,  3, "results worse than the baseline")

enum mr_code {
#define MR_ERR_ENUM_(name, value, status, desc) name = value,
    MR_ERRORS(MR_ERR_ENUM_)
#undef MR_ERR_ENUM_
};

/* An error report. `msg` holds the whole formatted line (truncated, never
 * overflowed, if very long); `file` the input name it refers to (may be
 * truncated; empty when none); `line` the 1-based input line, 0 when none. */
typedef struct mr_err {
    int code;
    int line;
    char file[256];
    char msg[1024];
} mr_err;

/* Fills *err (if err is non-NULL) and returns code, so callers can write
 * `return mr_err_set(err, MR_ECOUNT, name, line, "bone '%s' ...", ...)`.
 * file may be NULL and line 0 when there is no input location; the message
 * then reads "error: ..." without a location prefix. */
int mr_err_set(mr_err *err, int code, const char *file, int line,
               const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 5, 6)))
#endif
    ;
int mr_err_setv(mr_err *err, int code, const char *file, int line,
                const char *fmt, va_list ap);

/* The short description of a code ("unknown error" for a code not in the
 * table); never NULL. */
const char *mr_strerror(int code);

/* The process exit status for a code: 0, 1 (runtime), 2 (usage/config/input)
 * or 3 (a regression). */
int mr_err_exit_status(int code);

/* Name of the code as a string ("MR_ECOUNT"), for tests and logs. */
const char *mr_err_name(int code);

#endif
