/* creep — J(t) and the long-time rate.  See creep.h. */
#include "creep.h"

#include <math.h>
#include <string.h>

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
    double sx = 0, sy = 0, m = 0;
    for (size_t i = 0; i < n; i++)
        if (time[i] >= from && time[i] <= to) { sx += time[i]; sy += strain[i]; m += 1; }
    if (m < 2) return tsim_err_set(e, TSIM_EINVAL, "%s: fewer than 2 samples with time in [from, to] = [%g, %g] s", fn, from, to);
    double mx = sx / m, my = sy / m, sxx = 0, sxy = 0;
    for (size_t i = 0; i < n; i++)
        if (time[i] >= from && time[i] <= to) {
            sxx += (time[i] - mx) * (time[i] - mx);
            sxy += (time[i] - mx) * (strain[i] - my);
        }
    double slope = sxy / sxx, a = my - slope * mx, ssr = 0;
    for (size_t i = 0; i < n; i++)
        if (time[i] >= from && time[i] <= to) {
            double r = strain[i] - a - slope * time[i];
            ssr += r * r;
        }
    out->stress = s0;
    out->rate = slope;
    out->rate_se = m > 2 ? sqrt(ssr / (m - 2) / sxx) : NAN;
    out->viscosity = s0 / slope;
    out->from = from;
    out->to = to;
    out->nfit = (size_t)m;
    return TSIM_OK;
}
