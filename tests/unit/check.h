/* Minimal test harness for tsim's C tests.
 *
 * Each check prints one line, "ok - name" or "not ok - name: detail", and the test
 * program's exit code is the number of failures (capped at 100).  tests/run_all.sh
 * counts these lines across every test program and prints "N passed, N failed".
 */
#ifndef TSIM_CHECK_H
#define TSIM_CHECK_H
#include <math.h>
#include <stdarg.h>
#include <stdio.h>

static int check_failures_ = 0;
static int check_count_ = 0;

static void check_report_(int ok, const char *name, const char *fmt, ...)
{
    check_count_++;
    if (ok) {
        printf("ok - %s\n", name);
    } else {
        check_failures_++;
        printf("not ok - %s: ", name);
        va_list ap;
        va_start(ap, fmt);
        vprintf(fmt, ap);
        va_end(ap);
        printf("\n");
    }
    fflush(stdout);
}

/* A true condition. */
#define CHECK(cond, name) check_report_(!!(cond), (name), "%s", #cond)
/* |got - want| <= tol * max(|want|, floor); NaN fails. */
#define CHECK_REL(got, want, tol, name)                                              \
    do {                                                                             \
        double g_ = (got), w_ = (want), s_ = fabs(w_) > 1e-300 ? fabs(w_) : 1e-300;  \
        check_report_(fabs(g_ - w_) <= (tol) * s_, (name),                           \
                      "got %.17g want %.17g rel.err %.3g > %.3g", g_, w_,            \
                      fabs(g_ - w_) / s_, (double)(tol));                            \
    } while (0)
/* |got - want| <= tol; NaN fails. */
#define CHECK_ABS(got, want, tol, name)                                              \
    do {                                                                             \
        double g_ = (got), w_ = (want);                                              \
        check_report_(fabs(g_ - w_) <= (tol), (name),                                \
                      "got %.17g want %.17g abs.err %.3g > %.3g", g_, w_,            \
                      fabs(g_ - w_), (double)(tol));                                 \
    } while (0)
#define CHECK_DONE() return check_failures_ > 100 ? 100 : check_failures_
#endif
