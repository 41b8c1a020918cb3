/* dynamics — MSD with the affine part removed, F_s(k,t), diffusion constant, τ_α
 * (paper Appendix E).  See dynamics.h and docs/analysis.md. */
#include "dynamics.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_sf_bessel.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ------------------------------------------------------- trajectories ---- */

enum { ACC_MSD = 0, ACC_ISF = 1 };

static double sinc(double x)
{
    if (fabs(x) < 1e-4) return 1 - x * x / 6;
    return sin(x) / x;
}

/* the time of frame f (the frame index when the trajectory has no times) */
static double traj_time(const tsim_traj *tr, size_t f) { return tr->t ? tr->t[f] : (double)f; }

/* the trajectory's fields checked: dimension, sizes, finite positions, y and times,
 * times increasing (and equally spaced when origins other than the first are used) */
static int traj_check(const tsim_traj *tr, const char *fn, tsim_err *e)
{
    if (!tr || !tr->pos) return tsim_err_set(e, TSIM_EINVAL, "%s: trajectory and its positions must not be NULL", fn);
    int dim = tr->dim;
    if (dim != 2 && dim != 3) return tsim_err_set(e, TSIM_EINVAL, "%s: dim must be 2 or 3, got %d", fn, dim);
    size_t nf = tr->nframes, n = tr->n;
    if (nf < 1) return tsim_err_set(e, TSIM_EINVAL, "%s: frames must not be empty", fn);
    if (n < 1) return tsim_err_set(e, TSIM_EINVAL, "%s: frames must hold at least 1 cell", fn);
    if (!isfinite(tr->shear_rate)) return tsim_err_set(e, TSIM_EINVAL, "%s: shear_rate must be finite, got %g", fn, tr->shear_rate);
    for (size_t q = 0; q < nf * n * (size_t)dim; q++)
        if (!isfinite(tr->pos[q])) {
            size_t f = q / (n * (size_t)dim), i = (q / (size_t)dim) % n;
            return tsim_err_set(e, TSIM_EINVAL, "%s: frames[%zu][%zu] component %d must be finite, got %g", fn,
                                f + 1, i + 1, (int)(q % (size_t)dim) + 1, tr->pos[q]);
        }
    if (tr->y)
        for (size_t q = 0; q < nf * n; q++)
            if (!isfinite(tr->y[q]))
                return tsim_err_set(e, TSIM_EINVAL, "%s: y[%zu][%zu] must be finite, got %g", fn, q / n + 1,
                                    q % n + 1, tr->y[q]);
    if (tr->t) {
        for (size_t f = 0; f < nf; f++) {
            if (!isfinite(tr->t[f])) return tsim_err_set(e, TSIM_EINVAL, "%s: times[%zu] must be finite", fn, f + 1);
            if (f && !(tr->t[f] > tr->t[f - 1]))
                return tsim_err_set(e, TSIM_EINVAL, "%s: times must increase strictly, got times[%zu] = %g after %g",
                                    fn, f + 1, tr->t[f], tr->t[f - 1]);
        }
    }
    if (tr->origin_stride && nf > 2) {
        double dt0 = traj_time(tr, 1) - traj_time(tr, 0);
        for (size_t f = 2; f < nf; f++) {
            double df = traj_time(tr, f) - traj_time(tr, f - 1);
            if (fabs(df - dt0) > 1e-6 * fabs(dt0))
                return tsim_err_set(e, TSIM_EINVAL,
                                    "%s: origins other than the first frame need equally spaced times (times[%zu] - times[%zu] = %g, first spacing %g)",
                                    fn, f + 1, f, df, dt0);
        }
    }
    return TSIM_OK;
}

/* the affine advection's integral I[f n + i] = ∫0^t(f) y_i dt (trapezoids), so that
 * the shear's part of x_i(b) - x_i(a) is shear_rate (I(b) - I(a)); *out NULL when the
 * trajectory has no shear */
static int traj_affine_integral(const tsim_traj *tr, const char *fn, double **out, tsim_err *e)
{
    size_t nf = tr->nframes, n = tr->n, dim = (size_t)tr->dim;
    *out = NULL;
    if (tr->shear_rate == 0) return TSIM_OK;
    double *I = malloc(nf * n * sizeof(double));
    if (!I) return tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory (%zu frames x %zu cells)", fn, nf, n);
    for (size_t i = 0; i < n; i++) I[i] = 0;
    for (size_t f = 1; f < nf; f++) {
        double dt = traj_time(tr, f) - traj_time(tr, f - 1);
        for (size_t i = 0; i < n; i++) {
            double y0 = tr->y ? tr->y[(f - 1) * n + i] : tr->pos[((f - 1) * n + i) * dim + 1];
            double y1 = tr->y ? tr->y[f * n + i] : tr->pos[(f * n + i) * dim + 1];
            I[f * n + i] = I[(f - 1) * n + i] + 0.5 * dt * (y0 + y1);
        }
    }
    *out = I;
    return TSIM_OK;
}

/* one cell's term between origin frame a and frame b: its squared displacement
 * (with the components into cs) or its self-intermediate scattering term */
static double traj_term(const tsim_traj *tr, const double *I, int what, double k, int mode, size_t a, size_t b,
                        size_t i, double cs[3])
{
    int dim = tr->dim;
    size_t n = tr->n;
    const double *ra = tr->pos + (a * n + i) * (size_t)dim;
    const double *rb = tr->pos + (b * n + i) * (size_t)dim;
    double d[3] = {0, 0, 0};
    for (int c = 0; c < dim; c++) d[c] = rb[c] - ra[c];
    if (I) d[0] -= tr->shear_rate * (I[b * n + i] - I[a * n + i]);
    if (what == ACC_MSD) {
        double r2 = 0;
        for (int c = 0; c < dim; c++) { r2 += d[c] * d[c]; cs[c] += d[c] * d[c]; }
        return r2;
    }
    if (mode == TSIM_ISF_AXES) {
        double v = 0;
        for (int c = 0; c < dim; c++) v += cos(k * d[c]);
        return v / dim;
    }
    double rr = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    return dim == 3 ? sinc(k * rr) : gsl_sf_bessel_J0(k * rr);
}

static int traj_loop(const tsim_traj *tr, const char *fn, int what, double k, int mode,
                     double *lag_t, double *acc, double *comp, double *count, tsim_err *e)
{
    gsl_set_error_handler_off();
    if (!tr || !tr->pos) return tsim_err_set(e, TSIM_EINVAL, "%s: trajectory and its positions must not be NULL", fn);
    if (!lag_t || !acc) return tsim_err_set(e, TSIM_EINVAL, "%s: output arrays must not be NULL", fn);
    int rc = traj_check(tr, fn, e);
    if (rc) return rc;
    double *I;
    rc = traj_affine_integral(tr, fn, &I, e);
    if (rc) return rc;
    size_t nf = tr->nframes, n = tr->n, dim = (size_t)tr->dim;
    size_t step = tr->origin_stride ? tr->origin_stride : nf; /* stride 0: origin 0 only */
    for (size_t lag = 0; lag < nf; lag++) {
        lag_t[lag] = traj_time(tr, lag) - traj_time(tr, 0);
        double sum = 0, cs[3] = {0, 0, 0}, cnt = 0;
        for (size_t a = 0; a + lag < nf; a += step)
            for (size_t i = 0; i < n; i++) {
                sum += traj_term(tr, I, what, k, mode, a, a + lag, i, cs);
                cnt += 1;
            }
        acc[lag] = sum / cnt;
        if (comp)
            for (size_t c = 0; c < dim; c++) comp[lag * dim + c] = cs[c] / cnt;
        if (count) count[lag] = cnt;
    }
    free(I);
    return TSIM_OK;
}

int tsim_msd(const tsim_traj *tr, double *lag_t, double *msd, double *msd_comp, double *count,
             tsim_err *e)
{
    return traj_loop(tr, "tsim_msd", ACC_MSD, 0, 0, lag_t, msd, msd_comp, count, e);
}

int tsim_isf(const tsim_traj *tr, double k, int mode, double *lag_t, double *fs, tsim_err *e)
{
    if (!(k > 0) || !isfinite(k))
        return tsim_err_set(e, TSIM_EINVAL, "tsim_isf: k must be a finite wave number > 0 (1/µm), got %g", k);
    if (mode != TSIM_ISF_SPHERE && mode != TSIM_ISF_AXES)
        return tsim_err_set(e, TSIM_EINVAL, "tsim_isf: mode must be 0 (sphere) or 1 (axes), got %d", mode);
    return traj_loop(tr, "tsim_isf", ACC_ISF, k, mode, lag_t, fs, NULL, NULL, e);
}

int tsim_diffusion(const double *t, const double *msd, size_t n, int dim, double t_lo,
                   double t_hi, double *D, double *D_se, double *intercept, tsim_err *e)
{
    const char *fn = "tsim_diffusion";
    if (!t || !msd || !D) return tsim_err_set(e, TSIM_EINVAL, "%s: t, msd and D must not be NULL", fn);
    if (dim < 1 || dim > 3) return tsim_err_set(e, TSIM_EINVAL, "%s: dim must be 1, 2 or 3, got %d", fn, dim);
    if (n < 2) return tsim_err_set(e, TSIM_EINVAL, "%s: need at least 2 points, got %zu", fn, n);
    for (size_t i = 0; i < n; i++)
        if (!isfinite(t[i]) || !isfinite(msd[i]))
            return tsim_err_set(e, TSIM_EINVAL, "%s: t[%zu] and msd[%zu] must be finite", fn, i + 1, i + 1);
    if (isnan(t_lo)) t_lo = 0.5 * t[n - 1];
    if (isnan(t_hi)) t_hi = t[n - 1];
    double sx = 0, sy = 0, m = 0;
    for (size_t i = 0; i < n; i++)
        if (t[i] >= t_lo && t[i] <= t_hi) { sx += t[i]; sy += msd[i]; m += 1; }
    if (m < 2)
        return tsim_err_set(e, TSIM_EINVAL, "%s: fewer than 2 points with t in [t_min, t_max] = [%g, %g] s", fn,
                            t_lo, t_hi);
    double mx = sx / m, my = sy / m, sxx = 0, sxy = 0;
    for (size_t i = 0; i < n; i++)
        if (t[i] >= t_lo && t[i] <= t_hi) {
            sxx += (t[i] - mx) * (t[i] - mx);
            sxy += (t[i] - mx) * (msd[i] - my);
        }
    if (!(sxx > 0)) return tsim_err_set(e, TSIM_ESINGULAR, "%s: all selected times are equal", fn);
    double slope = sxy / sxx, a = my - slope * mx, ssr = 0;
    for (size_t i = 0; i < n; i++)
        if (t[i] >= t_lo && t[i] <= t_hi) {
            double r = msd[i] - a - slope * t[i];
            ssr += r * r;
        }
    *D = slope / (2.0 * dim);
    if (D_se) *D_se = m > 2 ? sqrt(ssr / (m - 2) / sxx) / (2.0 * dim) : NAN;
    if (intercept) *intercept = a;
    return TSIM_OK;
}

int tsim_tau_alpha(const double *t, const double *fs, size_t n, double level, double *tau,
                   tsim_err *e)
{
    const char *fn = "tsim_tau_alpha";
    if (!t || !fs || !tau) return tsim_err_set(e, TSIM_EINVAL, "%s: t, fs and tau must not be NULL", fn);
    *tau = NAN;
    if (n < 1) return tsim_err_set(e, TSIM_EINVAL, "%s: fs must not be empty", fn);
    if (isnan(level)) level = exp(-1.0);
    if (!isfinite(level)) return tsim_err_set(e, TSIM_EINVAL, "%s: level must be finite, got %g", fn, level);
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(t[i]) || !isfinite(fs[i]))
            return tsim_err_set(e, TSIM_EINVAL, "%s: t[%zu] and fs[%zu] must be finite", fn, i + 1, i + 1);
        if (i && !(t[i] > t[i - 1]))
            return tsim_err_set(e, TSIM_EINVAL, "%s: t must increase strictly (t[%zu] = %g after %g)", fn, i + 1,
                                t[i], t[i - 1]);
    }
    for (size_t i = 0; i < n; i++)
        if (fs[i] <= level) {
            if (i == 0) { *tau = t[0]; return TSIM_OK; }
            double f0 = fs[i - 1], f1 = fs[i];
            *tau = t[i - 1] + (t[i] - t[i - 1]) * (f0 - level) / (f0 - f1);
            return TSIM_OK;
        }
    return tsim_err_set(e, TSIM_ENOCONV, "%s: F_s never drops to %.4g within the times given (last %g at t = %g s)",
                        fn, level, fs[n - 1], t[n - 1]);
}
