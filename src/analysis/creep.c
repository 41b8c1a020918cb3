/* creep — J(t) and the long-time rate.  See creep.h. */
#include "creep.h"

#include <math.h>
#include <string.h>

/* least-squares slope of y over t on [a, b) (b − a >= 2) */
static double ols_slope(const double *t, const double *y, size_t a, size_t b)
{
    double mx = 0, my = 0, sxx = 0, sxy = 0, m = (double)(b - a);
    for (size_t i = a; i < b; i++) { mx += t[i] / m; my += y[i] / m; }
    for (size_t i = a; i < b; i++) {
        sxx += (t[i] - mx) * (t[i] - mx);
        sxy += (t[i] - mx) * (y[i] - my);
    }
    return sxy / sxx;
}

int tsim_creep_analysis(const double *time, const double *strain, const double *stress, double stress0, size_t n,
                        double from, double to, double *J, tsim_creep *out, tsim_err *e)
{
    const char *fn = "tsim_creep_analysis";
    if (!time || !strain || !J || !out) return tsim_err_set(e, TSIM_EINVAL, "%s: time, strain, J and out must not be NULL", fn);
    memset(out, 0, sizeof *out);
    if (n < 2) return tsim_err_set(e, TSIM_EINVAL, "%s: need at least 2 samples, got %zu", fn, n);
    double s0 = 0;
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(time[i]) || !isfinite(strain[i]))
            return tsim_err_set(e, TSIM_EINVAL, "%s: time[%zu] and strain[%zu] must be finite", fn, i + 1, i + 1);
        if (i && !(time[i] > time[i - 1]))
            return tsim_err_set(e, TSIM_EINVAL, "%s: time must increase strictly, got time[%zu] = %g after %g", fn, i + 1,
                                time[i], time[i - 1]);
        if (stress) {
            if (!isfinite(stress[i])) return tsim_err_set(e, TSIM_EINVAL, "%s: stress[%zu] must be finite", fn, i + 1);
            s0 += stress[i] / (double)n;
        }
    }
    if (!stress) s0 = stress0;
    if (!isfinite(s0) || s0 == 0)
        return tsim_err_set(e, TSIM_EINVAL, "%s: the applied stress must be finite and != 0, got %g (a recovery at 0 has no compliance)",
                            fn, s0);
    for (size_t i = 0; i < n; i++) J[i] = (strain[i] - strain[0]) / s0;
    if (isnan(from)) from = time[0] + 0.5 * (time[n - 1] - time[0]);
    if (isnan(to)) to = time[n - 1];
    size_t a = 0, b;
    while (a < n && time[a] < from) a++;
    for (b = a; b < n && time[b] <= to; b++) {}
    if (b - a < 2) return tsim_err_set(e, TSIM_EINVAL, "%s: fewer than 2 samples with time in [from, to] = [%g, %g] s", fn, from, to);
    size_t m = b - a, nb = m / 2 < TSIM_CREEP_BLOCKS ? m / 2 : TSIM_CREEP_BLOCKS;
    double slope = ols_slope(time, strain, a, b);
    out->rate_se = NAN;
    out->blocks = 0;
    if (nb >= 3) { /* batch means of the block slopes */
        double sb[TSIM_CREEP_BLOCKS], mb = 0, v = 0;
        for (size_t k = 0; k < nb; k++) {
            sb[k] = ols_slope(time, strain, a + k * m / nb, a + (k + 1) * m / nb);
            mb += sb[k] / (double)nb;
        }
        for (size_t k = 0; k < nb; k++) v += (sb[k] - mb) * (sb[k] - mb);
        slope = mb;
        out->rate_se = sqrt(v / (double)(nb - 1) / (double)nb);
        out->blocks = nb;
    }
    out->stress = s0;
    out->rate = slope;
    out->viscosity = s0 / slope;
    out->from = from;
    out->to = to;
    out->nfit = (size_t)m;
    return TSIM_OK;
}
