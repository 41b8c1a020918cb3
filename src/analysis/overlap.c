/* overlap — the overlap Q of a D²min field and the four-point susceptibility χ4
 * over an ensemble of fields (paper Eqs. for Q(γ) and χ4(γ)).  See overlap.h. */
#include "overlap.h"

#include <math.h>

int tsim_overlap(const double *d2min, size_t n, double dc2, double *q, size_t *n_used,
                 tsim_err *e)
{
    const char *fn = "tsim_overlap";
    if (!d2min || !q) return tsim_err_set(e, TSIM_EINVAL, "%s: d2min and q must not be NULL", fn);
    if (!(dc2 >= 0) || !isfinite(dc2))
        return tsim_err_set(e, TSIM_EINVAL, "%s: cutoff (Dc², µm²) must be a finite number >= 0, got %g", fn, dc2);
    size_t m = 0, in = 0;
    for (size_t i = 0; i < n; i++) {
        if (isnan(d2min[i])) continue; /* invalid cell */
        if (d2min[i] < 0)
            return tsim_err_set(e, TSIM_EINVAL, "%s: d2min[%zu] must be >= 0 (or NaN for an invalid cell), got %g",
                                fn, i + 1, d2min[i]);
        m++;
        if (d2min[i] <= dc2) in++;
    }
    if (n_used) *n_used = m;
    if (m == 0) {
        *q = NAN;
        return tsim_err_set(e, TSIM_EINVAL, "%s: d2min has no valid (non-NaN) entry among %zu", fn, n);
    }
    *q = (double)in / (double)m;
    return TSIM_OK;
}

int tsim_chi4(const double *data, const size_t *off, const size_t *len, size_t m, double dc2,
              double *q_mean, double *chi4, double *q_each, tsim_err *e)
{
    const char *fn = "tsim_chi4";
    if (!data || !off || !len || !q_mean || !chi4)
        return tsim_err_set(e, TSIM_EINVAL, "%s: data, offsets, lengths and outputs must not be NULL", fn);
    if (m < 1) return tsim_err_set(e, TSIM_EINVAL, "%s: fields must hold at least 1 field, got 0", fn);
    double s = 0, s2 = 0, nsum = 0;
    for (size_t f = 0; f < m; f++) {
        double q;
        size_t used;
        tsim_err e2;
        int st = tsim_overlap(data + off[f], len[f], dc2, &q, &used, &e2);
        if (st) return tsim_err_set(e, st, "%s: fields[%zu]: %s", fn, f + 1, e2.msg);
        if (q_each) q_each[f] = q;
        s += q;
        s2 += q * q;
        nsum += (double)used;
    }
    double mean = s / (double)m, var = s2 / (double)m - mean * mean;
    if (var < 0) var = 0;
    *q_mean = mean;
    *chi4 = nsum / (double)m * var;
    return TSIM_OK;
}
