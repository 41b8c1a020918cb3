/* gmm — 1D Gaussian mixture by expectation–maximisation with several seeded starts,
 * optionally on ln x.  See gmm.h and docs/analysis.md. */
#include "gmm.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

void tsim_gmm_opts_init(tsim_gmm_opts *o)
{
    memset(o, 0, sizeof *o);
    o->k = 2;
    o->seed = 1;
}

typedef struct mix { double w[TSIM_GMM_MAXK], m[TSIM_GMM_MAXK], v[TSIM_GMM_MAXK]; } mix;

/* log-likelihood of z under the mixture; if acc != NULL also accumulate the M-step sums */
static double estep(const double *z, size_t n, int k, const mix *q, double *N, double *S1, double *S2)
{
    double lw[TSIM_GMM_MAXK], lr[TSIM_GMM_MAXK];
    for (int c = 0; c < k; c++) {
        lw[c] = log(q->w[c]) - 0.5 * log(2 * M_PI * q->v[c]);
        if (N) N[c] = S1[c] = S2[c] = 0;
    }
    double ll = 0;
    for (size_t i = 0; i < n; i++) {
        double mx = -INFINITY;
        for (int c = 0; c < k; c++) {
            double d = z[i] - q->m[c];
            lr[c] = lw[c] - 0.5 * d * d / q->v[c];
            if (lr[c] > mx) mx = lr[c];
        }
        double s = 0;
        for (int c = 0; c < k; c++) s += exp(lr[c] - mx);
        double li = mx + log(s);
        ll += li;
        if (N)
            for (int c = 0; c < k; c++) {
                double r = exp(lr[c] - li);
                N[c] += r;
                S1[c] += r * z[i];
                S2[c] += r * z[i] * z[i];
            }
    }
    return ll;
}

static void seed_means(const double *z, size_t n, int k, gsl_rng *rng, double *d2, mix *q)
{
    q->m[0] = z[gsl_rng_uniform_int(rng, n)];
    for (int c = 1; c < k; c++) {
        double tot = 0;
        for (size_t i = 0; i < n; i++) {
            double best = INFINITY;
            for (int a = 0; a < c; a++) {
                double d = z[i] - q->m[a];
                if (d * d < best) best = d * d;
            }
            d2[i] = best;
            tot += best;
        }
        size_t pick = gsl_rng_uniform_int(rng, n);
        if (tot > 0) {
            double u = gsl_rng_uniform(rng) * tot, acc = 0;
            for (size_t i = 0; i < n; i++) {
                acc += d2[i];
                if (acc >= u) { pick = i; break; }
            }
        }
        q->m[c] = z[pick];
    }
    for (int c = 0; c < k; c++) { q->w[c] = 1.0 / k; q->v[c] = 1.0; }
}

static int check_fit_args(const char *fn, const double *x, size_t n, const tsim_gmm_opts *o, tsim_err *e)
{
    int k = o->k;
    if (k < 1 || k > TSIM_GMM_MAXK)
        return tsim_err_set(e, TSIM_EINVAL, "%s: k must be an integer in [1, %d], got %d", fn, TSIM_GMM_MAXK, k);
    if (o->log != 0 && o->log != 1) return tsim_err_set(e, TSIM_EINVAL, "%s: log must be 0 or 1, got %d", fn, o->log);
    if (n < (size_t)(2 * k))
        return tsim_err_set(e, TSIM_EINVAL, "%s: data must have at least 2k = %d values, got %zu", fn, 2 * k, n);
    if (o->n_starts < 0 || o->max_iter < 0 || !(o->tol >= 0))
        return tsim_err_set(e, TSIM_EINVAL, "%s: starts, max_iter and tol must be >= 0", fn);
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(x[i])) return tsim_err_set(e, TSIM_EINVAL, "%s: data[%zu] must be finite, got %g", fn, i + 1, x[i]);
        if (o->log && !(x[i] > 0))
            return tsim_err_set(e, TSIM_EINVAL, "%s: data[%zu] must be > 0 for log = true, got %g", fn, i + 1, x[i]);
    }
    return 0;
}

/* z = the data (or their logs) standardised to mean 0, variance 1; 0 when all are equal */
static int standardise(const double *x, size_t n, int uselog, double *z, double *mu_out, double *sd_out,
                       double *sumlog_out)
{
    double sumlog = 0, mu = 0, var = 0;
    for (size_t i = 0; i < n; i++) {
        z[i] = uselog ? log(x[i]) : x[i];
        if (uselog) sumlog += z[i];
        mu += z[i];
    }
    mu /= (double)n;
    for (size_t i = 0; i < n; i++) var += (z[i] - mu) * (z[i] - mu);
    var /= (double)n;
    if (!(var > 0)) return 0;
    double sd = sqrt(var);
    for (size_t i = 0; i < n; i++) z[i] = (z[i] - mu) / sd; /* standardised */
    *mu_out = mu;
    *sd_out = sd;
    *sumlog_out = sumlog;
    return 1;
}

/* the M step from the E step's sums; a dead component restarts at a random point */
static void m_step(const double *z, size_t n, int k, gsl_rng *rng, const double *N, const double *S1,
                   const double *S2, mix *q)
{
    const double vfloor = 1e-8; /* in standardised units */
    for (int c = 0; c < k; c++) {
        if (N[c] < 1e-8 * (double)n) { /* dead component: restart it at a random point */
            q->m[c] = z[gsl_rng_uniform_int(rng, n)];
            q->v[c] = 1.0;
            q->w[c] = 1.0 / k;
            continue;
        }
        q->w[c] = N[c] / (double)n;
        q->m[c] = S1[c] / N[c];
        double v = S2[c] / N[c] - q->m[c] * q->m[c];
        q->v[c] = v > vfloor ? v : vfloor;
    }
    double ws = 0;
    for (int c = 0; c < k; c++) ws += q->w[c];
    for (int c = 0; c < k; c++) q->w[c] /= ws;
}

/* one EM run from a k-means++ start; returns its final log-likelihood */
static double em_run(const double *z, size_t n, int k, int maxit, double tol, gsl_rng *rng, double *d2, mix *out,
                     int *iterations, int *converged)
{
    mix q;
    seed_means(z, n, k, rng, d2, &q);
    double N[TSIM_GMM_MAXK], S1[TSIM_GMM_MAXK], S2[TSIM_GMM_MAXK], prev = -INFINITY, ll = -INFINITY;
    int it, conv = 0;
    for (it = 0; it < maxit; it++) {
        ll = estep(z, n, k, &q, N, S1, S2);
        if (it > 0 && fabs(ll - prev) <= tol * (double)n) { conv = 1; break; }
        prev = ll;
        m_step(z, n, k, rng, N, S1, S2, &q);
    }
    *iterations = it;
    *converged = conv;
    *out = q;
    return estep(z, n, k, &q, NULL, NULL, NULL);
}

/* the result in data units, components sorted by mean */
static void put_result(tsim_gmm *g, const mix *best, int k, int uselog, size_t n, double mu, double sd, double ll,
                       double sumlog)
{
    int idx[TSIM_GMM_MAXK];
    for (int c = 0; c < k; c++) idx[c] = c;
    for (int a = 1; a < k; a++)
        for (int b = a; b > 0 && best->m[idx[b]] < best->m[idx[b - 1]]; b--) {
            int t = idx[b]; idx[b] = idx[b - 1]; idx[b - 1] = t;
        }
    memset(g, 0, sizeof *g);
    g->k = k;
    g->log = uselog;
    g->n = n;
    for (int c = 0; c < k; c++) {
        g->weights[c] = best->w[idx[c]];
        g->means[c] = mu + sd * best->m[idx[c]];
        g->sds[c] = sd * sqrt(best->v[idx[c]]);
    }
    g->loglik = ll - (double)n * log(sd);
    g->loglik_data = g->loglik - sumlog;
    int npar = 3 * k - 1;
    g->bic = -2 * g->loglik + npar * log((double)n);
    g->aic = -2 * g->loglik + 2 * npar;
}

int tsim_gmm_fit(const double *x, size_t n, const tsim_gmm_opts *o, tsim_gmm *g, tsim_err *e)
{
    const char *fn = "tsim_gmm_fit";
    gsl_set_error_handler_off();
    if (!x || !o || !g) return tsim_err_set(e, TSIM_EINVAL, "%s: data, options and result must not be NULL", fn);
    int s = check_fit_args(fn, x, n, o, e);
    if (s) return s;
    int k = o->k, starts = o->n_starts > 0 ? o->n_starts : 10, maxit = o->max_iter > 0 ? o->max_iter : 2000;
    double tol = o->tol > 0 ? o->tol : 1e-8;
    double *z = malloc(2 * n * sizeof(double));
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    if (!z || !rng) {
        free(z);
        if (rng) gsl_rng_free(rng);
        return tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory", fn);
    }
    gsl_rng_set(rng, o->seed);
    double *d2 = z + n, sumlog = 0, mu = 0, sd = 1;
    if (!standardise(x, n, o->log, z, &mu, &sd, &sumlog)) {
        free(z);
        gsl_rng_free(rng);
        return tsim_err_set(e, TSIM_ESINGULAR, "%s: all data values are equal; a mixture is undefined", fn);
    }
    mix best;
    double bestll = -INFINITY;
    int bestit = 0, bestconv = 0;
    for (int st = 0; st < starts; st++) {
        mix q;
        int it, conv;
        double ll = em_run(z, n, k, maxit, tol, rng, d2, &q, &it, &conv);
        if (ll > bestll) { bestll = ll; best = q; bestit = it; bestconv = conv; }
    }
    free(z);
    gsl_rng_free(rng);
    if (!isfinite(bestll)) return tsim_err_set(e, TSIM_ENOCONV, "%s: EM gave a non-finite log-likelihood", fn);
    put_result(g, &best, k, o->log, n, mu, sd, bestll, sumlog);
    g->iterations = bestit;
    g->converged = bestconv;
    return TSIM_OK;
}

double tsim_gmm_density(const tsim_gmm *g, double x)
{
    if (!g || g->k < 1) return NAN;
    if (!isfinite(x)) return NAN;
    double z = x;
    if (g->log) {
        if (!(x > 0)) return 0.0;
        z = log(x);
    }
    double p = 0;
    for (int c = 0; c < g->k; c++) {
        double d = (z - g->means[c]) / g->sds[c];
        p += g->weights[c] * exp(-0.5 * d * d) / (sqrt(2 * M_PI) * g->sds[c]);
    }
    return g->log ? p / x : p;
}
