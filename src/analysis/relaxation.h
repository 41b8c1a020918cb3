/* relaxation — the relaxation modulus of a step-strain test (any series, no Lua):
 *     G(t_i) = stress_i / strain_i         (strain_i ≠ 0: the strain held, relative to the
 *                                           state before the step)
 * and the time tau_e at which G first falls to G(t_1)/e, interpolated linearly in ln G
 * between the bracketing samples (exact for a Maxwell G(t) = G0 exp(−t/τ)); NaN when G
 * never falls that far (TSIM_OK all the same; the caller says so). */
#ifndef TSIM_RELAXATION_H
#define TSIM_RELAXATION_H
#include <stddef.h>

#include "core/err.h"

/* strain: [n], or NULL with strain0 the single step (≠ 0); G: [n] output */
int tsim_relaxation(const double *time, const double *stress, const double *strain, double strain0, size_t n,
                    double *G, double *tau_e, tsim_err *e);
#endif
