/* creep — the creep compliance of a stress-controlled test (any series, no Lua):
 *     J(t_i) = (strain_i − strain_1) / σ0
 * with σ0 the applied stress (a number, or the mean of the stress series), and the
 * long-time rate: the least-squares slope of the strain over t in [from, to] (default the
 * last half of the times), with its standard error, and η = σ0 / rate. */
#ifndef TSIM_CREEP_H
#define TSIM_CREEP_H
#include <stddef.h>

#include "core/err.h"

typedef struct tsim_creep {
    double stress;      /* σ0 used */
    double rate, rate_se; /* 1/s; se NaN with two points */
    double viscosity;   /* σ0 / rate (stress unit × s); ±inf when rate = 0 */
    double from, to;    /* the time range of the fit */
    size_t nfit;
} tsim_creep;

/* stress: [n] or NULL with stress0 (≠ 0); J: [n] output; from/to NaN for the defaults */
int tsim_creep_analysis(const double *time, const double *strain, const double *stress, double stress0, size_t n,
                        double from, double to, double *J, tsim_creep *out, tsim_err *e);
#endif
