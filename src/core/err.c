#include "err.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

/* printf writes a NaN with its sign bit set as "-nan"; a NaN has no sign: "nan". */
static void unsign_nan(char *s)
{
    for (char *p = s; (p = strstr(p, "-nan")) != NULL;) memmove(p, p + 1, strlen(p + 1) + 1);
}

int tsim_err_set(tsim_err *e, int code, const char *fmt, ...)
{
    if (e) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(e->msg, sizeof e->msg, fmt, ap);
        va_end(ap);
        unsign_nan(e->msg);
        e->code = code;
    }
    return code;
}

void tsim_err_clear(tsim_err *e)
{
    if (e) {
        e->code = TSIM_OK;
        e->msg[0] = '\0';
    }
}

const char *tsim_strerror(int code)
{
    switch (code) {
    case TSIM_OK: return "ok";
    case TSIM_EINVAL: return "invalid argument";
    case TSIM_ENOMEM: return "out of memory";
    case TSIM_EIO: return "input/output error";
    case TSIM_EEXIST: return "file exists";
    case TSIM_EINTR: return "interrupted";
    case TSIM_EUNSTABLE: return "numerically unstable";
    case TSIM_ENOCONV: return "did not converge";
    case TSIM_ESINGULAR: return "singular";
    default: return "unknown error";
    }
}
