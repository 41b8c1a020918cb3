/* histogram — linear or logarithmic bins, density in x-units.  See histogram.h. */
#include "histogram.h"

#include <math.h>
#include <string.h>

int tsim_histogram(const double *x, size_t n, const tsim_hist_opts *o, tsim_hist *h,
                   tsim_err *e)
{
    const char *fn = "tsim_histogram";
    if (!x || !o || !h || !h->edges || !h->centres || !h->counts || !h->density)
        return tsim_err_set(e, TSIM_EINVAL, "%s: data, options and all output arrays must not be NULL", fn);
    if (n < 1) return tsim_err_set(e, TSIM_EINVAL, "%s: data must not be empty", fn);
    size_t nb = o->nbins;
    if (nb < 1 || nb > 100000000)
        return tsim_err_set(e, TSIM_EINVAL, "%s: bins must be in [1, 1e8], got %zu", fn, nb);
    if (o->log != 0 && o->log != 1)
        return tsim_err_set(e, TSIM_EINVAL, "%s: log must be 0 or 1, got %d", fn, o->log);
    double mn = INFINITY, mx = -INFINITY;
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(x[i]))
            return tsim_err_set(e, TSIM_EINVAL, "%s: data[%zu] must be finite, got %g", fn, i + 1, x[i]);
        if (o->log && !(x[i] > 0))
            return tsim_err_set(e, TSIM_EINVAL, "%s: data[%zu] must be > 0 for log bins, got %g", fn, i + 1, x[i]);
        if (x[i] < mn) mn = x[i];
        if (x[i] > mx) mx = x[i];
    }
    double lo = isnan(o->lo) ? mn : o->lo, hi = isnan(o->hi) ? mx : o->hi;
    if (!isfinite(lo) || !isfinite(hi))
        return tsim_err_set(e, TSIM_EINVAL, "%s: min and max must be finite, got [%g, %g]", fn, lo, hi);
    if (o->log && !(lo > 0))
        return tsim_err_set(e, TSIM_EINVAL, "%s: min must be > 0 for log bins, got %g", fn, lo);
    if (hi < lo) return tsim_err_set(e, TSIM_EINVAL, "%s: max must be >= min, got [%g, %g]", fn, lo, hi);
    if (hi == lo) { /* all data equal: one unit-ish wide bin around it */
        double w = lo != 0 ? fabs(lo) * 1e-3 : 1e-3;
        if (o->log) { lo /= 1.001; hi *= 1.001; } else { lo -= w; hi += w; }
    }
    double a = o->log ? log(lo) : lo, b = o->log ? log(hi) : hi, w = (b - a) / (double)nb;
    for (size_t k = 0; k <= nb; k++) {
        double u = k == nb ? b : a + w * (double)k;
        h->edges[k] = o->log ? exp(u) : u;
    }
    h->edges[0] = lo;
    h->edges[nb] = hi;
    memset(h->counts, 0, nb * sizeof(double));
    h->outside = 0;
    for (size_t i = 0; i < n; i++) {
        if (x[i] < lo || x[i] > hi) { h->outside++; continue; }
        double u = o->log ? log(x[i]) : x[i];
        long k = (long)floor((u - a) / w);
        if (k < 0) k = 0;
        if (k >= (long)nb) k = (long)nb - 1;
        /* floating guard against the stored edges */
        while (k > 0 && x[i] < h->edges[k]) k--;
        while (k + 1 < (long)nb && x[i] >= h->edges[k + 1]) k++;
        h->counts[k] += 1;
    }
    h->peak = -1;
    h->peak_at = NAN;
    for (size_t k = 0; k < nb; k++) {
        double l = h->edges[k], r = h->edges[k + 1];
        h->centres[k] = o->log ? sqrt(l * r) : 0.5 * (l + r);
        h->density[k] = h->counts[k] / ((double)n * (r - l));
        if (h->density[k] > h->peak) { h->peak = h->density[k]; h->peak_at = h->centres[k]; }
    }
    return TSIM_OK;
}
