/* avalanches — stress drops against the loading direction.  See avalanches.h. */
#include "avalanches.h"

#include <math.h>

int tsim_avalanches(const double *strain, const double *stress, const double *energy, size_t n, double min_size,
                    tsim_drop *drops, size_t *ndrops, tsim_err *e)
{
    const char *fn = "tsim_avalanches";
    if (!strain || !stress || !drops || !ndrops)
        return tsim_err_set(e, TSIM_EINVAL, "%s: strain, stress, drops and ndrops must not be NULL", fn);
    *ndrops = 0;
    if (n < 2) return tsim_err_set(e, TSIM_EINVAL, "%s: need at least 2 samples, got %zu", fn, n);
    if (!(min_size >= 0) || !isfinite(min_size))
        return tsim_err_set(e, TSIM_EINVAL, "%s: min_size must be a finite stress >= 0, got %g", fn, min_size);
    for (size_t i = 0; i < n; i++)
        if (!isfinite(strain[i]) || !isfinite(stress[i]) || (energy && !isfinite(energy[i])))
            return tsim_err_set(e, TSIM_EINVAL, "%s: strain[%zu], stress[%zu]%s must be finite", fn, i + 1, i + 1,
                                energy ? " and energy" : "");
    size_t nd = 0, i = 0;
    while (i + 1 < n) {
        double dg = strain[i + 1] - strain[i];
        int sg = dg > 0 ? 1 : dg < 0 ? -1 : 0;
        if (sg == 0 || sg * (stress[i + 1] - stress[i]) >= 0) { i++; continue; }
        size_t a = i, b = i + 1; /* extend while the next step drops in the same direction */
        while (b + 1 < n) {
            double d2 = strain[b + 1] - strain[b];
            int s2 = d2 > 0 ? 1 : d2 < 0 ? -1 : 0;
            if (s2 != sg || s2 * (stress[b + 1] - stress[b]) >= 0) break;
            b++;
        }
        double size = -sg * (stress[b] - stress[a]);
        if (size >= min_size && size > 0) {
            tsim_drop *d = &drops[nd++];
            d->strain = strain[a];
            d->strain_end = strain[b];
            d->size = size;
            d->energy = energy ? energy[a] - energy[b] : NAN;
            d->index = a;
            d->end = b;
            d->direction = sg;
        }
        i = b;
    }
    *ndrops = nd;
    return TSIM_OK;
}
