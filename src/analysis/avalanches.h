/* avalanches — stress drops of an athermal quasistatic (AQS) or any strain-driven series
 * (no Lua).  The loading direction of step i → i+1 is s = sign(strain_{i+1} − strain_i)
 * (steps with no strain change are skipped); the step is a drop when the stress moves
 * against it, s·(stress_{i+1} − stress_i) < 0.  Consecutive drop steps in the same
 * direction form one avalanche:
 *     strain = strain at its first sample, size = −s·Σ Δstress (> 0),
 *     energy = energy at its first sample − energy at its last (the energy released),
 *     index = its first sample (0-based).
 * Drops smaller than min_size are not reported (not merged either). Works for cyclic
 * AQS: on the reverse branch the stress falls elastically and only rises in a drop. */
#ifndef TSIM_AVALANCHES_H
#define TSIM_AVALANCHES_H
#include "core/api.h"
#include <stddef.h>

#include "core/err.h"

typedef struct tsim_drop {
    double strain, size, energy, strain_end;
    size_t index, end;  /* first and last sample (0-based) */
    int direction;      /* +1 forward, −1 backward */
} tsim_drop;

/* energy: [n] or NULL (then drop energies are NaN); drops: capacity n − 1 (at most
 * that many); *ndrops set. */
TSIM_API int tsim_avalanches(const double *strain, const double *stress, const double *energy, size_t n, double min_size,
                    tsim_drop *drops, size_t *ndrops, tsim_err *e);
#endif
