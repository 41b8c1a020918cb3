/* oscillatory — G′, G″, harmonics and Chebyshev coefficients per cycle.  See
 * oscillatory.h and docs/analysis.md. */
#include "oscillatory.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit.h>
#include <math.h>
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
    for (size_t i = a; i < b; i++) {
        double th = w * (t[i] - ts);
        gsl_matrix_set(X, i - a, 0, 1.0);
        for (int j = 1; j <= H; j++) {
            gsl_matrix_set(X, i - a, (size_t)(2 * j - 1), sin(j * th));
            gsl_matrix_set(X, i - a, (size_t)(2 * j), cos(j * th));
        }
        gsl_vector_set(yv, i - a, y[i]);
    }
    double chisq;
    if (gsl_multifit_linear(X, yv, c, C, &chisq, ws) != GSL_SUCCESS) return -1;
    for (int k = 0; k <= 2 * H; k++) out[k] = gsl_vector_get(c, (size_t)k);
    return 0;
}

int tsim_oscillatory(const double *time, const double *strain, const double *stress, size_t n,
                     const tsim_osc_opts *o, tsim_osc *out, tsim_osc_cycle *cycles, tsim_err *e)
{
    const char *fn = "tsim_oscillatory";
    gsl_set_error_handler_off();
    if (!time || !strain || !stress || !o || !out)
        return tsim_err_set(e, TSIM_EINVAL, "%s: time, strain, stress, opts and out must not be NULL", fn);
    memset(out, 0, sizeof *out);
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
    double t0 = isnan(o->start) ? time[0] : o->start;
    if (!isfinite(t0)) return tsim_err_set(e, TSIM_EINVAL, "%s: start must be finite, got %g", fn, t0);
    size_t K = count_cycles(time, n, t0, T, o->skip);
    if (K < 1)
        return tsim_err_set(e, TSIM_EINVAL,
                            "%s: the series (%g s from start to its end) holds no whole cycle of period %g s after skip = %g cycles",
                            fn, time[n - 1] - t0, T, o->skip);
    size_t mmin = (size_t)-1;
    for (size_t k = 0; k < K; k++) {
        size_t a, b;
        window(time, n, t0 + (o->skip + (double)k) * T, T, &a, &b);
        if (b - a < mmin) mmin = b - a;
    }
    if (mmin < 3)
        return tsim_err_set(e, TSIM_EINVAL, "%s: a cycle holds %zu samples; at least 3 per cycle are needed (64 are usual)", fn,
                            mmin);
    int H = (int)((mmin - 1) / 2);
    if (H > HMAX) H = HMAX;
    double w = 2 * M_PI / T;
    size_t np = (size_t)(2 * H + 1);
    tsim_osc_cycle *cyc = malloc(K * sizeof *cyc);
    if (!cyc) return tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory", fn);
    int s = TSIM_OK;
    for (size_t k = 0; k < K && !s; k++) {
        double ts = t0 + (o->skip + (double)k) * T;
        size_t a, b;
        window(time, n, ts, T, &a, &b);
        size_t m = b - a;
        gsl_matrix *X = gsl_matrix_alloc(m, np), *C = gsl_matrix_alloc(np, np);
        gsl_vector *yv = gsl_vector_alloc(m), *cv = gsl_vector_alloc(np);
        gsl_multifit_linear_workspace *ws = gsl_multifit_linear_alloc(m, np);
        double cg[2 * HMAX + 1], cs[2 * HMAX + 1];
        if (!X || !C || !yv || !cv || !ws) s = tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory", fn);
        else if (harmonic_fit(time, strain, a, b, ts, w, H, X, yv, cv, C, ws, cg) ||
                 harmonic_fit(time, stress, a, b, ts, w, H, X, yv, cv, C, ws, cs))
            s = tsim_err_set(e, TSIM_ESINGULAR, "%s: the least-squares fit of cycle %zu failed", fn, k + 1);
        if (X) gsl_matrix_free(X);
        if (C) gsl_matrix_free(C);
        if (yv) gsl_vector_free(yv);
        if (cv) gsl_vector_free(cv);
        if (ws) gsl_multifit_linear_free(ws);
        if (s) break;
        tsim_osc_cycle *c = &cyc[k];
        for (size_t q = 0; q < NQ; q++) ((double *)c)[q] = NAN;
        c->start = ts;
        c->samples = (double)m;
        double g0 = hypot(cg[1], cg[2]), phi = atan2(cg[2], cg[1]);
        if (!(g0 > 0)) {
            s = tsim_err_set(e, TSIM_EINVAL, "%s: the strain does not oscillate at the period %g s in cycle %zu (amplitude 0)", fn,
                             T, k + 1);
            break;
        }
        c->amplitude = g0;
        c->phase = phi;
        double I1 = NAN, GM = 0, GL = 0, eM = 0, eL = 0;
        for (int q = 0; q < TSIM_OSC_NODD; q++) {
            int nn = 2 * q + 1;
            if (nn > H) break;
            double an = cs[2 * nn - 1], bn = cs[2 * nn], cp = cos(nn * phi), sp = sin(nn * phi);
            double Gp = (an * cp + bn * sp) / g0, Gpp = (-an * sp + bn * cp) / g0, sgn = (q % 2) ? -1.0 : 1.0;
            c->Gp[q] = Gp;
            c->Gpp[q] = Gpp;
            double I = hypot(Gp, Gpp);
            if (q == 0) I1 = I;
            c->harmonics[q] = I / I1;
            c->e[q] = Gp * sgn;
            c->v[q] = Gpp / w;
        }
        for (int nn = 1; nn <= H; nn += 2) { /* GM, GL, ηM, ηL over every odd harmonic fitted */
            double an = cs[2 * nn - 1], bn = cs[2 * nn], cp = cos(nn * phi), sp = sin(nn * phi);
            double Gp = (an * cp + bn * sp) / g0, Gpp = (-an * sp + bn * cp) / g0, sgn = ((nn - 1) / 2 % 2) ? -1.0 : 1.0;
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
        c->modulus = I1;
        c->tan_delta = c->Gpp[0] / c->Gp[0];
    }
    if (!s) {
        for (size_t q = 0; q < NQ; q++) {
            double m = 0, v = 0;
            for (size_t k = 0; k < K; k++) m += ((double *)&cyc[k])[q];
            m /= (double)K;
            for (size_t k = 0; k < K; k++) {
                double d = ((double *)&cyc[k])[q] - m;
                v += d * d;
            }
            ((double *)&out->mean)[q] = m;
            ((double *)&out->se)[q] = K > 1 ? sqrt(v / (double)(K - 1) / (double)K) : NAN;
        }
        out->ncycles = K;
        out->nharm = H;
        out->omega = w;
        if (cycles) memcpy(cycles, cyc, K * sizeof *cyc);
    }
    free(cyc);
    return s;
}
