/* oscillatory — G′, G″, harmonics and Chebyshev coefficients per cycle.  See
 * oscillatory.h and docs/analysis.md. */
#include "oscillatory.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define HMAX 9
#define NQ (sizeof(tsim_osc_cycle) / sizeof(double))

void tsim_osc_opts_init(tsim_osc_opts *o)
{
    o->period = NAN;
    o->skip = 1;
    o->start = NAN;
    o->detrend = 0;
}

/* [a, b): indices of the samples of the window [ts, ts + T) (tolerance 1e-9 T) */
static void window(const double *t, size_t n, double ts, double T, size_t *a, size_t *b)
{
    double tol = 1e-9 * T;
    size_t i = 0;
    while (i < n && t[i] < ts - tol) i++;
    *a = i;
    while (i < n && t[i] < ts + T - tol) i++;
    *b = i;
}

static size_t count_cycles(const double *t, size_t n, double t0, double T, double skip)
{
    if (n < 1 || !(T > 0)) return 0;
    double tol = 1e-9 * T, last = t[n - 1];
    size_t k = 0;
    while (t0 + (skip + (double)k + 1) * T <= last + tol) k++;
    return k;
}

size_t tsim_oscillatory_count(const double *time, size_t n, const tsim_osc_opts *o)
{
    if (!time || !o || n < 1) return 0;
    double t0 = isnan(o->start) ? time[0] : o->start;
    return count_cycles(time, n, t0, o->period, o->skip);
}

/* least squares of y[a..b) on {1, sin jωτ, cos jωτ}: c[0] constant, c[2j−1] sin, c[2j] cos */
static int harmonic_fit(const double *t, const double *y, size_t a, size_t b, double ts, double w, int H,
                        gsl_matrix *X, gsl_vector *yv, gsl_vector *c, gsl_matrix *C,
                        gsl_multifit_linear_workspace *ws, double *out)
{
    int lin = X->size2 > (size_t)(2 * H + 1); /* detrend: a linear term (th/2π − 1/2) */
    for (size_t i = a; i < b; i++) {
        double th = w * (t[i] - ts);
        gsl_matrix_set(X, i - a, 0, 1.0);
        for (int j = 1; j <= H; j++) {
            gsl_matrix_set(X, i - a, (size_t)(2 * j - 1), sin(j * th));
            gsl_matrix_set(X, i - a, (size_t)(2 * j), cos(j * th));
        }
        if (lin) gsl_matrix_set(X, i - a, (size_t)(2 * H + 1), th / (2 * M_PI) - 0.5);
        gsl_vector_set(yv, i - a, y[i]);
    }
    double chisq;
    if (gsl_multifit_linear(X, yv, c, C, &chisq, ws) != GSL_SUCCESS) return -1;
    for (int k = 0; k <= 2 * H; k++) out[k] = gsl_vector_get(c, (size_t)k);
    return 0;
}

static int check_inputs(const char *fn, const double *time, const double *strain, const double *stress, size_t n,
                        const tsim_osc_opts *o, tsim_err *e)
{
    double T = o->period;
    if (!(T > 0) || !isfinite(T)) return tsim_err_set(e, TSIM_EINVAL, "%s: period must be a finite time > 0 (s), got %g", fn, T);
    if (!(o->skip >= 0) || !isfinite(o->skip))
        return tsim_err_set(e, TSIM_EINVAL, "%s: skip must be a finite number of cycles >= 0, got %g", fn, o->skip);
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(time[i])) return tsim_err_set(e, TSIM_EINVAL, "%s: time[%zu] must be finite, got %g", fn, i + 1, time[i]);
        if (!isfinite(strain[i])) return tsim_err_set(e, TSIM_EINVAL, "%s: strain[%zu] must be finite, got %g", fn, i + 1, strain[i]);
        if (!isfinite(stress[i])) return tsim_err_set(e, TSIM_EINVAL, "%s: stress[%zu] must be finite, got %g", fn, i + 1, stress[i]);
        if (i && !(time[i] > time[i - 1]))
            return tsim_err_set(e, TSIM_EINVAL, "%s: time must increase strictly, got time[%zu] = %g after %g", fn, i + 1,
                                time[i], time[i - 1]);
    }
    if (n < 3) return tsim_err_set(e, TSIM_EINVAL, "%s: need at least 3 samples, got %zu", fn, n);
    return TSIM_OK;
}

/* the fit of cycle k: strain harmonics cg[], stress harmonics cs[] (2H + 1 each) */
static int fit_cycle(const char *fn, const double *time, const double *strain, const double *stress, size_t n,
                     double ts, double T, int H, int detrend, double *cg, double *cs, size_t *m_out, tsim_err *e)
{
    size_t a, b, np = (size_t)(2 * H + 1 + (detrend != 0));
    window(time, n, ts, T, &a, &b);
    size_t m = b - a;
    *m_out = m;
    gsl_matrix *X = gsl_matrix_alloc(m, np), *C = gsl_matrix_alloc(np, np);
    gsl_vector *yv = gsl_vector_alloc(m), *cv = gsl_vector_alloc(np);
    gsl_multifit_linear_workspace *ws = gsl_multifit_linear_alloc(m, np);
    int s = TSIM_OK;
    double w = 2 * M_PI / T;
    if (!X || !C || !yv || !cv || !ws) s = tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory", fn);
    else if (harmonic_fit(time, strain, a, b, ts, w, H, X, yv, cv, C, ws, cg) ||
             harmonic_fit(time, stress, a, b, ts, w, H, X, yv, cv, C, ws, cs))
        s = tsim_err_set(e, TSIM_ESINGULAR, "%s: the least-squares fit of the cycle at t = %g failed", fn, ts);
    if (X) gsl_matrix_free(X);
    if (C) gsl_matrix_free(C);
    if (yv) gsl_vector_free(yv);
    if (cv) gsl_vector_free(cv);
    if (ws) gsl_multifit_linear_free(ws);
    return s;
}

/* G′_n, G″_n of the stress harmonic n in the strain's phase φ */
static void moduli_n(const double *cs, int nn, double phi, double g0, double *Gp, double *Gpp)
{
    double an = cs[2 * nn - 1], bn = cs[2 * nn], cp = cos(nn * phi), sp = sin(nn * phi);
    *Gp = (an * cp + bn * sp) / g0;
    *Gpp = (-an * sp + bn * cp) / g0;
}

/* every per-cycle quantity from the fitted harmonics */
static void cycle_quantities(tsim_osc_cycle *c, const double *cg, const double *cs, int H, double w)
{
    double g0 = hypot(cg[1], cg[2]), phi = atan2(cg[2], cg[1]);
    c->amplitude = g0;
    c->phase = phi;
    for (int q = 0; q < TSIM_OSC_NODD && 2 * q + 1 <= H; q++) {
        double Gp, Gpp, sgn = (q % 2) ? -1.0 : 1.0;
        moduli_n(cs, 2 * q + 1, phi, g0, &Gp, &Gpp);
        c->Gp[q] = Gp;
        c->Gpp[q] = Gpp;
        c->harmonics[q] = hypot(Gp, Gpp) / hypot(c->Gp[0], c->Gpp[0]);
        c->e[q] = Gp * sgn;
        c->v[q] = Gpp / w;
    }
    for (int q = 0; q < 2 && 2 * q + 2 <= H; q++) moduli_n(cs, 2 * q + 2, phi, g0, &c->Gp_even[q], &c->Gpp_even[q]);
    double GM = 0, GL = 0, eM = 0, eL = 0;
    for (int nn = 1; nn <= H; nn += 2) { /* GM, GL, ηM, ηL over every odd harmonic fitted */
        double Gp, Gpp, sgn = ((nn - 1) / 2 % 2) ? -1.0 : 1.0;
        moduli_n(cs, nn, phi, g0, &Gp, &Gpp);
        GM += nn * Gp;
        GL += sgn * Gp;
        eM += nn * sgn * Gpp;
        eL += Gpp;
    }
    c->GM = GM;
    c->GL = GL;
    c->etaM = eM / w;
    c->etaL = eL / w;
    c->storage = c->Gp[0];
    c->loss = c->Gpp[0];
    c->modulus = hypot(c->Gp[0], c->Gpp[0]);
    c->tan_delta = c->Gpp[0] / c->Gp[0];
}

#define Q(c, q) (((const double *)(c))[q])
#define OFF(member) (offsetof(tsim_osc_cycle, member) / sizeof(double))

/* delta-method se of f(x̄): grad[j] at the member offsets idx[j] (nv of them) */
static double delta_se(const tsim_osc_cycle *cyc, size_t K, const tsim_osc_cycle *mean, const size_t *idx,
                       const double *grad, int nv)
{
    if (K < 2) return NAN;
    double v = 0;
    for (size_t k = 0; k < K; k++) {
        double d = 0;
        for (int j = 0; j < nv; j++) d += grad[j] * (Q(&cyc[k], idx[j]) - Q(mean, idx[j]));
        v += d * d;
    }
    return sqrt(v / (double)(K - 1) / (double)K);
}

/* |G*|, tan δ and I_n/I_1 of the mean harmonics, with delta-method errors */
static void ratios_of_means(const tsim_osc_cycle *cyc, size_t K, tsim_osc *out)
{
    tsim_osc_cycle *m = &out->mean, *se = &out->se;
    double a = m->Gp[0], b = m->Gpp[0], r1 = hypot(a, b);
    size_t i1[2] = {OFF(Gp[0]), OFF(Gpp[0])};
    m->modulus = r1;
    se->modulus = delta_se(cyc, K, m, i1, (double[]){a / r1, b / r1}, 2);
    m->tan_delta = b / a;
    se->tan_delta = delta_se(cyc, K, m, i1, (double[]){-b / (a * a), 1 / a}, 2);
    for (int q = 0; q < TSIM_OSC_NODD; q++) {
        if (isnan(m->Gp[q])) continue;
        double c = m->Gp[q], d = m->Gpp[q], rn = hypot(c, d);
        size_t ix[4] = {OFF(Gp[0]), OFF(Gpp[0]), OFF(Gp[0]) + (size_t)q, OFF(Gpp[0]) + (size_t)q};
        double g[4] = {-rn * a / (r1 * r1 * r1), -rn * b / (r1 * r1 * r1), c / (rn * r1), d / (rn * r1)};
        m->harmonics[q] = rn / r1;
        se->harmonics[q] = q == 0 ? 0 : (rn > 0 ? delta_se(cyc, K, m, ix, g, 4) : NAN);
    }
}

/* the noise floor from the mean even harmonics; resolved[] against twice it */
static void noise_floor(tsim_osc *out)
{
    const tsim_osc_cycle *m = &out->mean;
    double r1 = hypot(m->Gp[0], m->Gpp[0]), s2 = 0;
    int ne = 0;
    for (int q = 0; q < 2; q++) {
        out->even[q] = hypot(m->Gp_even[q], m->Gpp_even[q]) / r1;
        if (!isnan(out->even[q])) { s2 += out->even[q] * out->even[q]; ne++; }
    }
    out->floor = ne ? sqrt(s2 / ne) : NAN;
    for (int q = 0; q < TSIM_OSC_NODD; q++)
        out->resolved[q] = q == 0 ? 1 : (!isnan(m->harmonics[q]) && !isnan(out->floor) && m->harmonics[q] >= 2 * out->floor);
}

/* slope of a member over the cycle index, se from the residuals (K >= 3) */
static void cycle_trend(const tsim_osc_cycle *cyc, size_t K, size_t q, double *slope, double *se)
{
    *slope = *se = NAN;
    if (K < 3) return;
    double mx = 0.5 * (double)(K - 1), my = 0, sxx = 0, sxy = 0, ssr = 0;
    for (size_t k = 0; k < K; k++) my += Q(&cyc[k], q) / (double)K;
    for (size_t k = 0; k < K; k++) {
        sxx += ((double)k - mx) * ((double)k - mx);
        sxy += ((double)k - mx) * (Q(&cyc[k], q) - my);
    }
    *slope = sxy / sxx;
    for (size_t k = 0; k < K; k++) {
        double r = Q(&cyc[k], q) - my - *slope * ((double)k - mx);
        ssr += r * r;
    }
    *se = sqrt(ssr / (double)(K - 2) / sxx);
}

/* two-sided 5 % quantile of Student's t with dof degrees of freedom (table to 10, then
 * 1.96 + 2.5/dof, within 0.3 % of the exact value) */
static double t95(size_t dof)
{
    static const double t[11] = {NAN, 12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228};
    return dof <= 10 ? t[dof] : 1.96 + 2.5 / (double)dof;
}

/* member-wise means and se over the cycles, then ratios, floor and trend */
static void reduce(const tsim_osc_cycle *cyc, size_t K, tsim_osc *out)
{
    for (size_t q = 0; q < NQ; q++) {
        double m = 0, v = 0;
        for (size_t k = 0; k < K; k++) m += Q(&cyc[k], q);
        m /= (double)K;
        for (size_t k = 0; k < K; k++) v += (Q(&cyc[k], q) - m) * (Q(&cyc[k], q) - m);
        ((double *)&out->mean)[q] = m;
        ((double *)&out->se)[q] = K > 1 ? sqrt(v / (double)(K - 1) / (double)K) : NAN;
    }
    ratios_of_means(cyc, K, out);
    noise_floor(out);
    out->drifting = 0;
    for (int j = 0; j < 2; j++) {
        cycle_trend(cyc, K, j ? OFF(loss) : OFF(storage), &out->trend[j], &out->trend_se[j]);
        if (K >= 3 && fabs(out->trend[j]) > t95(K - 2) * out->trend_se[j]) out->drifting = 1;
    }
}

/* the smallest sample count of the K cycles */
static size_t min_samples(const double *time, size_t n, double t0, const tsim_osc_opts *o, size_t K)
{
    size_t mmin = (size_t)-1;
    for (size_t k = 0; k < K; k++) {
        size_t a, b;
        window(time, n, t0 + (o->skip + (double)k) * o->period, o->period, &a, &b);
        if (b - a < mmin) mmin = b - a;
    }
    return mmin;
}

static int analyse_cycles(const char *fn, const double *time, const double *strain, const double *stress, size_t n,
                          const tsim_osc_opts *o, double t0, int H, size_t K, tsim_osc_cycle *cyc, tsim_err *e)
{
    double T = o->period, w = 2 * M_PI / T;
    for (size_t k = 0; k < K; k++) {
        double ts = t0 + (o->skip + (double)k) * T, cg[2 * HMAX + 1], cs[2 * HMAX + 1];
        size_t m;
        int s = fit_cycle(fn, time, strain, stress, n, ts, T, H, o->detrend, cg, cs, &m, e);
        if (s) return s;
        tsim_osc_cycle *c = &cyc[k];
        for (size_t q = 0; q < NQ; q++) ((double *)c)[q] = NAN;
        c->start = ts;
        c->samples = (double)m;
        if (!(hypot(cg[1], cg[2]) > 0))
            return tsim_err_set(e, TSIM_EINVAL, "%s: the strain does not oscillate at the period %g s in cycle %zu (amplitude 0)",
                                fn, T, k + 1);
        cycle_quantities(c, cg, cs, H, w);
    }
    return TSIM_OK;
}

int tsim_oscillatory(const double *time, const double *strain, const double *stress, size_t n,
                     const tsim_osc_opts *o, tsim_osc *out, tsim_osc_cycle *cycles, tsim_err *e)
{
    const char *fn = "tsim_oscillatory";
    gsl_set_error_handler_off();
    if (!time || !strain || !stress || !o || !out)
        return tsim_err_set(e, TSIM_EINVAL, "%s: time, strain, stress, opts and out must not be NULL", fn);
    memset(out, 0, sizeof *out);
    int s = check_inputs(fn, time, strain, stress, n, o, e);
    if (s) return s;
    double T = o->period, t0 = isnan(o->start) ? time[0] : o->start;
    if (!isfinite(t0)) return tsim_err_set(e, TSIM_EINVAL, "%s: start must be finite, got %g", fn, t0);
    size_t K = count_cycles(time, n, t0, T, o->skip);
    if (K < 1)
        return tsim_err_set(e, TSIM_EINVAL,
                            "%s: the series (%g s from start to its end) holds no whole cycle of period %g s after skip = %g cycles",
                            fn, time[n - 1] - t0, T, o->skip);
    size_t mmin = min_samples(time, n, t0, o, K);
    if (mmin < 3)
        return tsim_err_set(e, TSIM_EINVAL, "%s: a cycle holds %zu samples; at least 3 per cycle are needed (64 are usual)", fn,
                            mmin);
    int H = (int)((mmin - 1 - (o->detrend != 0)) / 2);
    if (H > HMAX) H = HMAX;
    if (H < 1) return tsim_err_set(e, TSIM_EINVAL, "%s: a cycle holds %zu samples; detrend needs at least 4", fn, mmin);
    tsim_osc_cycle *cyc = malloc(K * sizeof *cyc);
    if (!cyc) return tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory", fn);
    s = analyse_cycles(fn, time, strain, stress, n, o, t0, H, K, cyc, e);
    if (!s) {
        reduce(cyc, K, out);
        out->ncycles = K;
        out->nharm = H;
        out->omega = 2 * M_PI / T;
        if (cycles) memcpy(cycles, cyc, K * sizeof *cyc);
    }
    free(cyc);
    return s;
}
