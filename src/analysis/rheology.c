/* rheology — yield point (σ_P, strain at the peak), steady-state stress, viscosity.
 * See rheology.h. */
#include "rheology.h"

#include <math.h>
#include <stdlib.h>

int tsim_yield(const double *strain, const double *stress, size_t n, size_t window,
               double *sigma_p, double *strain_p, size_t *index, double *smoothed,
               tsim_err *e)
{
    const char *fn = "tsim_yield";
    if (!strain || !stress || !sigma_p || !strain_p)
        return tsim_err_set(e, TSIM_EINVAL, "%s: strain, stress and outputs must not be NULL", fn);
    if (n < 1) return tsim_err_set(e, TSIM_EINVAL, "%s: stress must not be empty", fn);
    if (window < 1 || window % 2 == 0)
        return tsim_err_set(e, TSIM_EINVAL, "%s: smooth (window) must be an odd number of samples >= 1, got %zu",
                            fn, window);
    for (size_t i = 0; i < n; i++)
        if (!isfinite(strain[i]) || !isfinite(stress[i]))
            return tsim_err_set(e, TSIM_EINVAL, "%s: strain[%zu] and stress[%zu] must be finite, got %g, %g", fn,
                                i + 1, i + 1, strain[i], stress[i]);
    size_t h = window / 2, best = 0;
    double bv = -INFINITY;
    for (size_t i = 0; i < n; i++) {
        size_t a = i >= h ? i - h : 0, b = i + h < n ? i + h : n - 1;
        double s = 0;
        for (size_t k = a; k <= b; k++) s += stress[k];
        s /= (double)(b - a + 1);
        if (smoothed) smoothed[i] = s;
        if (s > bv) { bv = s; best = i; }
    }
    *sigma_p = bv;
    *strain_p = strain[best];
    if (index) *index = best;
    return TSIM_OK;
}

int tsim_steady_state(const double *x, const double *stress, size_t n, double x_lo,
                      double x_hi, size_t nblocks, tsim_steady *out, tsim_err *e)
{
    const char *fn = "tsim_steady_state";
    if (!x || !stress || !out) return tsim_err_set(e, TSIM_EINVAL, "%s: x, stress and out must not be NULL", fn);
    if (n < 1) return tsim_err_set(e, TSIM_EINVAL, "%s: stress must not be empty", fn);
    double mn = INFINITY, mx = -INFINITY;
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(x[i]) || !isfinite(stress[i]))
            return tsim_err_set(e, TSIM_EINVAL, "%s: strain[%zu] and stress[%zu] must be finite, got %g, %g", fn,
                                i + 1, i + 1, x[i], stress[i]);
        if (x[i] < mn) mn = x[i];
        if (x[i] > mx) mx = x[i];
    }
    if (isnan(x_lo)) x_lo = 0.5 * (mn + mx);
    if (isnan(x_hi)) x_hi = mx;
    if (!(x_hi >= x_lo))
        return tsim_err_set(e, TSIM_EINVAL, "%s: window must have from <= to, got [%g, %g]", fn, x_lo, x_hi);
    if (nblocks == 0) nblocks = 5;
    double s = 0, s2 = 0;
    size_t m = 0;
    for (size_t i = 0; i < n; i++)
        if (x[i] >= x_lo && x[i] <= x_hi) { s += stress[i]; m++; }
    if (m == 0)
        return tsim_err_set(e, TSIM_EINVAL, "%s: no sample with strain in the window [%g, %g]", fn, x_lo, x_hi);
    double mean = s / (double)m;
    for (size_t i = 0; i < n; i++)
        if (x[i] >= x_lo && x[i] <= x_hi) s2 += (stress[i] - mean) * (stress[i] - mean);
    out->mean = mean;
    out->n = m;
    out->sd = m > 1 ? sqrt(s2 / (double)(m - 1)) : NAN;
    out->sem = m > 1 ? out->sd / sqrt((double)m) : NAN;
    out->x_lo = x_lo;
    out->x_hi = x_hi;
    out->sem_block = NAN;
    if (nblocks >= 2 && m >= 2 * nblocks) {
        /* contiguous blocks of the selected samples, in input order */
        size_t per = m / nblocks, k = 0, blk = 0;
        double bs = 0, bsum = 0, bsum2 = 0;
        for (size_t i = 0; i < n && blk < nblocks; i++) {
            if (!(x[i] >= x_lo && x[i] <= x_hi)) continue;
            bs += stress[i];
            if (++k == per) {
                double bm = bs / (double)per;
                bsum += bm;
                bsum2 += bm * bm;
                blk++;
                k = 0;
                bs = 0;
            }
        }
        double bmean = bsum / (double)nblocks;
        double bvar = (bsum2 - (double)nblocks * bmean * bmean) / (double)(nblocks - 1);
        out->sem_block = sqrt(bvar > 0 ? bvar : 0) / sqrt((double)nblocks);
    }
    return TSIM_OK;
}

int tsim_viscosity(const double *stress, size_t n, double rate, double *eta, tsim_err *e)
{
    const char *fn = "tsim_viscosity";
    if (!stress || !eta) return tsim_err_set(e, TSIM_EINVAL, "%s: stress and eta must not be NULL", fn);
    if (!(rate > 0) || !isfinite(rate))
        return tsim_err_set(e, TSIM_EINVAL, "%s: rate must be a finite shear rate > 0 (1/s), got %g", fn, rate);
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(stress[i]))
            return tsim_err_set(e, TSIM_EINVAL, "%s: stress[%zu] must be finite, got %g", fn, i + 1, stress[i]);
        eta[i] = stress[i] / rate;
    }
    return TSIM_OK;
}
