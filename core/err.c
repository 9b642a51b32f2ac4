#include "core/err.h"

#include <stdio.h>
#include <string.h>

int mr_err_setv(mr_err *err, int code, const char *file, int line,
                const char *fmt, va_list ap)
{
    if (!err)
        return code;
    err->code = code;
    err->line = line;
    snprintf(err->file, sizeof err->file, "%s", file ? file : "");
    /* Prefix first, then the text after it: a long message is truncated,
     * never overflowed. */
    int n;
    if (file && *file && line > 0)
        n = snprintf(err->msg, sizeof err->msg, "%s:%d: error: ", file, line);
    else if (file && *file)
        n = snprintf(err->msg, sizeof err->msg, "%s: error: ", file);
    else
        n = snprintf(err->msg, sizeof err->msg, "error: ");
    if (n < 0)
        n = 0;
    if ((size_t)n < sizeof err->msg)
        vsnprintf(err->msg + n, sizeof err->msg - (size_t)n, fmt, ap);
    return code;
}

int mr_err_set(mr_err *err, int code, const char *file, int line,
               const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    mr_err_setv(err, code, file, line, fmt, ap);
    va_end(ap);
    return code;
}

const char *mr_strerror(int code)
{
    switch (code) {
#define MR_ERR_DESC_(name, value, status, desc) case value: return desc;
        MR_ERRORS(MR_ERR_DESC_)
#undef MR_ERR_DESC_
    }
    return "unknown error";
}

int mr_err_exit_status(int code)
{
    switch (code) {
#define MR_ERR_STATUS_(name, value, status, desc) case value: return status;
        MR_ERRORS(MR_ERR_STATUS_)
#undef MR_ERR_STATUS_
    }
    return 1;
}

const char *mr_err_name(int code)
{
    switch (code) {
#define MR_ERR_NAME_(name, value, status, desc) case value: return #name;
        MR_ERRORS(MR_ERR_NAME_)
#undef MR_ERR_NAME_
    }
    return "MR_E?";
}
