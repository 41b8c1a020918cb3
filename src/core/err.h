/* err — the core's error reporting.
 *
 * Core functions never print, abort or exit.  A function that can fail returns an
 * int status (TSIM_OK = 0, or one of the codes below) and, when given a non-NULL
 * tsim_err*, fills it with a message that names the function, the field and the
 * allowed range, e.g. "tsim_tissue_new: phi must be in (0, 1), got 1.3".
 *
 * The rule is errno's.  A tsim_err is filled when a call fails; a call that succeeds
 * need not touch it (most leave it as it was, so it may still hold the message of an
 * earlier failure; a few clear it on entry).
 * So test the return value (status != TSIM_OK, NULL, or a negative count) and read
 * e->code and e->msg only then; to reuse one tsim_err across calls and test it
 * instead, clear it first (tsim_err_clear).  A message always names the function
 * that failed, and for files the path and the operating system's reason.
 */
#ifndef TSIM_ERR_H
#define TSIM_ERR_H
#include "api.h"

enum {
    TSIM_OK = 0,
    TSIM_EINVAL = 1,    /* bad argument: out of range, NaN, wrong shape          */
    TSIM_ENOMEM = 2,    /* allocation failed                                      */
    TSIM_EIO = 3,       /* file could not be opened, written or read              */
    TSIM_EEXIST = 4,    /* output exists and overwrite was not asked for          */
    TSIM_EINTR = 5,     /* interrupted by tsim_interrupt()                         */
    TSIM_EUNSTABLE = 6, /* explicit step unstable / NaN detected                  */
    TSIM_ENOCONV = 7,   /* solver or fit did not converge                         */
    TSIM_ESINGULAR = 8  /* singular matrix / degenerate data                      */
};

typedef struct tsim_err {
    int code;
    char msg[512];
} tsim_err;

/* Set e (if non-NULL) and return code. printf-style. */
TSIM_API int tsim_err_set(tsim_err *e, int code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
/* Clear e (if non-NULL). */
TSIM_API void tsim_err_clear(tsim_err *e);
/* A short name for a code ("invalid argument", ...). */
TSIM_API const char *tsim_strerror(int code);
#endif
