/* rheology — yield (overshoot) point, steady-state stress, viscosity.
 * Conventions of every analysis (units, array layout, errors): analysis.h; the
 * reference is docs/analysis.md. */
#ifndef TSIM_ANALYSIS_RHEOLOGY_H
#define TSIM_ANALYSIS_RHEOLOGY_H
#include "core/api.h"
#include <stddef.h>

#include "core/err.h"

/* ------------------------------------------------------------------------------------
 * Rheology.
 * ---------------------------------------------------------------------------------- */
/* Yield (overshoot) point: the maximum of the stress after a centred moving average of
 * `window` samples (odd, >= 1; 1 = no smoothing; truncated at the ends).  Outputs the
 * smoothed peak value, the strain at that sample and its index; smoothed: [n] or NULL. */
TSIM_API int tsim_yield(const double *strain, const double *stress, size_t n, size_t window,
               double *sigma_p, double *strain_p, size_t *index, double *smoothed,
               tsim_err *e);
/* Steady state: mean, sd and standard error of the stress over samples with x in
 * [x_lo, x_hi] (NaN: x_lo = midpoint of the x range, x_hi = last x).  sem_block uses
 * `nblocks` contiguous blocks (0 -> 5; NaN if fewer than 2 samples per block). */
typedef struct tsim_steady {
    double mean, sd, sem, sem_block;
    size_t n;
    double x_lo, x_hi;
} tsim_steady;
TSIM_API int tsim_steady_state(const double *x, const double *stress, size_t n, double x_lo,
                      double x_hi, size_t nblocks, tsim_steady *out, tsim_err *e);
/* η = σ / γ̇ elementwise (γ̇ > 0); eta: [n]. Pa and 1/s give Pa·s. */
TSIM_API int tsim_viscosity(const double *stress, size_t n, double rate, double *eta, tsim_err *e);

#endif
