/* overlap — the overlap Q and the four-point susceptibility χ4 (paper: Q(γ), χ4(γ)).
 * Conventions of every analysis (units, array layout, errors): analysis.h; the
 * reference is docs/analysis.md. */
#ifndef TSIM_ANALYSIS_OVERLAP_H
#define TSIM_ANALYSIS_OVERLAP_H
#include "core/api.h"
#include <stddef.h>

#include "core/err.h"

/* ------------------------------------------------------------------------------------
 * Overlap Q and four-point susceptibility χ4 (paper Eqs. for Q(γ), χ4(γ)).
 * Q = (1/N) Σ W(D²min ≤ Dc²) over the finite entries (NaN = invalid cell, skipped).
 * For an ensemble of M fields: <Q> = mean of the M values, χ4 = N̄ (<Q²> − <Q>²) with the
 * population variance (1/M) and N̄ the mean number of finite entries per field.
 * ---------------------------------------------------------------------------------- */
TSIM_API int tsim_overlap(const double *d2min, size_t n, double dc2, double *q, size_t *n_used,
                 tsim_err *e);
/* fields: m fields, field f has len[f] entries starting at data + off[f].
 * q_each: [m] or NULL. */
TSIM_API int tsim_chi4(const double *data, const size_t *off, const size_t *len, size_t m,
              double dc2, double *q_mean, double *chi4, double *q_each, tsim_err *e);

#endif
