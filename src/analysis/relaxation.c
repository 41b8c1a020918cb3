/* relaxation — G(t) = σ(t)/γ0 and its 1/e time.  See relaxation.h. */
#include "relaxation.h"

#include <math.h>

int tsim_relaxation(const double *time, const double *stress, const double *strain, double strain0, size_t n,
                    double stress_pre, double *G, double *tau_e, tsim_err *e)
{
    const char *fn = "tsim_relaxation";
    if (!time || !stress || !G) return tsim_err_set(e, TSIM_EINVAL, "%s: time, stress and G must not be NULL", fn);
    if (n < 1) return tsim_err_set(e, TSIM_EINVAL, "%s: the series must not be empty", fn);
    if (!isfinite(stress_pre)) return tsim_err_set(e, TSIM_EINVAL, "%s: the pre-step stress must be finite, got %g", fn, stress_pre);
    if (!strain && (!isfinite(strain0) || strain0 == 0))
        return tsim_err_set(e, TSIM_EINVAL, "%s: strain must be a finite step != 0, got %g", fn, strain0);
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(time[i]) || !isfinite(stress[i]))
            return tsim_err_set(e, TSIM_EINVAL, "%s: time[%zu] and stress[%zu] must be finite", fn, i + 1, i + 1);
        if (i && !(time[i] > time[i - 1]))
            return tsim_err_set(e, TSIM_EINVAL, "%s: time must increase strictly, got time[%zu] = %g after %g", fn, i + 1,
                                time[i], time[i - 1]);
        double g = strain ? strain[i] : strain0;
        if (!isfinite(g) || g == 0)
            return tsim_err_set(e, TSIM_EINVAL, "%s: strain[%zu] must be finite and != 0 (the step held), got %g", fn, i + 1, g);
        G[i] = (stress[i] - stress_pre) / g;
    }
    if (tau_e) {
        *tau_e = NAN;
        double lv = G[0] / exp(1.0);
        if (G[0] > 0)
            for (size_t i = 1; i < n; i++)
                if (G[i] <= lv) {
                    if (G[i] > 0)
                        *tau_e = time[i - 1] + (time[i] - time[i - 1]) * (log(G[i - 1]) - log(lv)) / (log(G[i - 1]) - log(G[i]));
                    else
                        *tau_e = time[i - 1] + (time[i] - time[i - 1]) * (G[i - 1] - lv) / (G[i - 1] - G[i]);
                    break;
                }
    }
    return TSIM_OK;
}

int tsim_relaxation_baseline(const double *pre, size_t n, double *mean, double *se, double *sd, tsim_err *e)
{
    const char *fn = "tsim_relaxation_baseline";
    if (!pre || n < 1) return tsim_err_set(e, TSIM_EINVAL, "%s: the pre-step series must hold at least 1 sample", fn);
    double m = 0, v = 0;
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(pre[i])) return tsim_err_set(e, TSIM_EINVAL, "%s: pre[%zu] must be finite, got %g", fn, i + 1, pre[i]);
        m += pre[i] / (double)n;
    }
    for (size_t i = 0; i < n; i++) v += (pre[i] - m) * (pre[i] - m);
    *mean = m;
    *sd = n > 1 ? sqrt(v / (double)(n - 1)) : NAN;
    size_t nb = n / 2 < 10 ? n / 2 : 10;
    *se = NAN;
    if (nb >= 3) {
        double bm[10], mb = 0, vb = 0;
        for (size_t k = 0; k < nb; k++) {
            size_t a = k * n / nb, b = (k + 1) * n / nb;
            bm[k] = 0;
            for (size_t i = a; i < b; i++) bm[k] += pre[i] / (double)(b - a);
            mb += bm[k] / (double)nb;
        }
        for (size_t k = 0; k < nb; k++) vb += (bm[k] - mb) * (bm[k] - mb);
        *se = sqrt(vb / (double)(nb - 1) / (double)nb);
    }
    return TSIM_OK;
}

void tsim_relaxation_se(const double *strain, double strain0, size_t n, double sd, double se, double *G_se)
{
    double q = sqrt(sd * sd + se * se);
    for (size_t i = 0; i < n; i++) G_se[i] = q / fabs(strain ? strain[i] : strain0);
}
