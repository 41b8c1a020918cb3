/* relaxation — the relaxation modulus of a step-strain test (any series, no Lua):
 *     G(t_i) = stress_i / strain_i         (strain_i ≠ 0: the strain held, relative to the
 *                                           state before the step)
 * and the time tau_e at which G first falls to G(t_1)/e, interpolated linearly in ln G
 * between the bracketing samples (exact for a Maxwell G(t) = G0 exp(−t/τ)); NaN when G
 * never falls that far (TSIM_OK all the same; the caller says so).
 *
 * The stress before the step: a sheared or jammed state carries a residual stress σ_pre
 * that is no response to the step; tsim_relaxation subtracts stress_pre from every sample
 * (G = (σ − σ_pre)/γ).  tsim_relaxation_baseline measures it from a series sampled
 * before the step: mean, its standard error by batch means (B = min(10, n/2) blocks,
 * NaN below 3) and the sample standard deviation (NaN below 2 samples).  The error of one
 * sample of G, se(G(t)) = √(sd² + se²)/|γ|, takes the fluctuation after the step to be
 * that before it. */
#ifndef TSIM_RELAXATION_H
#define TSIM_RELAXATION_H
#include "core/api.h"
#include <stddef.h>

#include "core/err.h"

/* strain: [n], or NULL with strain0 the single step (≠ 0); G: [n] output */
TSIM_API int tsim_relaxation(const double *time, const double *stress, const double *strain, double strain0, size_t n,
                    double stress_pre, double *G, double *tau_e, tsim_err *e);
/* G_se[i] = √(sd² + se²)/|strain_i| (the error of one sample of G, see above) */
TSIM_API void tsim_relaxation_se(const double *strain, double strain0, size_t n, double sd, double se, double *G_se);
TSIM_API int tsim_relaxation_baseline(const double *pre, size_t n, double *mean, double *se, double *sd, tsim_err *e);
#endif
