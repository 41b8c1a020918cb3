/* creep — the creep compliance of a stress-controlled test (any series, no Lua):
 *     J(t_i) = (strain_i − strain_1) / σ0
 * with σ0 the applied stress (a number, or the mean of the stress series), and the
 * long-time rate over t in [from, to] (default the last half of the times) by batch means:
 * the samples of the window cut into B = min(10, samples/2) contiguous blocks, the
 * least-squares slope of each block, rate = their mean, rate_se = their sd/√B (B >= 3;
 * else rate = the window's least-squares slope and rate_se NaN).  A least-squares error
 * of the whole window would assume independent samples; a creep strain is the integral
 * of a fluctuating rate, its samples are strongly correlated, and that error is far too
 * small.  η = σ0 / rate. */
#ifndef TSIM_CREEP_H
#define TSIM_CREEP_H
#include "core/api.h"
#include <stddef.h>

#include "core/err.h"

typedef struct tsim_creep {
    double stress;      /* σ0 used */
    double rate, rate_se; /* 1/s; se NaN with two points */
    double viscosity;   /* σ0 / rate (stress unit × s); ±inf when rate = 0 */
    double from, to;    /* the time range of the fit */
    size_t nfit;
    size_t blocks;      /* B of the batch means (0: too few samples, rate_se NaN) */
} tsim_creep;
#define TSIM_CREEP_BLOCKS 10

/* stress: [n] or NULL with stress0 (≠ 0); J: [n] output; from/to NaN for the defaults */
TSIM_API int tsim_creep_analysis(const double *time, const double *strain, const double *stress, double stress0, size_t n,
                        double from, double to, double *J, tsim_creep *out, tsim_err *e);
#endif
