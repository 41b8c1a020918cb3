/* fit — least-squares fits of the paper's model curves.  See fit.h, docs/analysis.md.
 *
 * Each model is one descriptor (MODELS[] below): its name, parameter names, value and
 * gradient, which parameter may be held fixed, and its "linearisation" — the exact
 * weighted linear least squares (gsl_multifit_wlinear) where the model is linear in its
 * free parameters in the fit space (line; power law, Herschel–Bulkley and the small-x
 * form with the exponent fixed; log-space power laws and log-space stretched
 * exponentials with the exponent fixed), otherwise a closed-form or grid-searched
 * initial guess for a trust-region Levenberg–Marquardt (gsl_multifit_nlinear).
 * Adding a model = one eval, one linearisation, one row of MODELS[].  */
#include "fit.h"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* the model table MODELS[] is defined after the solvers that use it */
static double model_value(int model, double x, const double *p, double *g);
static int model_np(int model);

void tsim_fit_opts_init(tsim_fit_opts *o)
{
    memset(o, 0, sizeof *o);
    o->fixed = NAN;
    o->xmin = NAN;
    o->xmax = NAN;
}

typedef double (*model_eval_fn)(double x, const double *p, double *g);

/* ----------------------------------------------------------- data selection ---- */

typedef struct pts {
    size_t n;
    double *x, *y, *Y, *S; /* raw x, raw y, fit-space y, fit-space sigma */
    int logspace, weighted;
} pts;

static void pts_free(pts *P)
{
    free(P->x);
    P->x = P->y = P->Y = P->S = NULL;
}

static int select_points(const char *fn, const char *xn, const char *yn, const double *x,
                         const double *y, size_t n, const tsim_fit_opts *o, int need_xpos, pts *P,
                         tsim_err *e)
{
    memset(P, 0, sizeof *P);
    if (!x || !y) return tsim_err_set(e, TSIM_EINVAL, "%s: %s and %s must not be NULL", fn, xn, yn);
    if (n < 1) return tsim_err_set(e, TSIM_EINVAL, "%s: %s must not be empty", fn, xn);
    if (o->logspace != 0 && o->logspace != 1)
        return tsim_err_set(e, TSIM_EINVAL, "%s: logspace must be 0 or 1, got %d", fn, o->logspace);
    P->x = malloc(4 * n * sizeof(double));
    if (!P->x) return tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory", fn);
    P->y = P->x + n;
    P->Y = P->y + n;
    P->S = P->Y + n;
    P->logspace = o->logspace;
    P->weighted = o->sigma != NULL;
    size_t m = 0;
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(x[i])) {
            pts_free(P);
            return tsim_err_set(e, TSIM_EINVAL, "%s: %s[%zu] must be finite, got %g", fn, xn, i + 1, x[i]);
        }
        if (!isfinite(y[i])) {
            pts_free(P);
            return tsim_err_set(e, TSIM_EINVAL, "%s: %s[%zu] must be finite, got %g", fn, yn, i + 1, y[i]);
        }
        double s = 1;
        if (o->sigma) {
            s = o->sigma[i];
            if (!(s > 0) || !isfinite(s)) {
                pts_free(P);
                return tsim_err_set(e, TSIM_EINVAL, "%s: sigma[%zu] must be a finite number > 0, got %g", fn, i + 1, s);
            }
        }
        if (!isnan(o->xmin) && x[i] < o->xmin) continue;
        if (!isnan(o->xmax) && x[i] > o->xmax) continue;
        if (need_xpos && !(x[i] > 0)) {
            pts_free(P);
            return tsim_err_set(e, TSIM_EINVAL, "%s: %s[%zu] must be > 0 for this model, got %g", fn, xn, i + 1, x[i]);
        }
        double Y = y[i], S = s;
        if (o->logspace) {
            if (!(y[i] > 0)) {
                if (o->drop_nonpositive) continue;
                pts_free(P);
                return tsim_err_set(e, TSIM_EINVAL,
                                    "%s: %s[%zu] must be > 0 for a log-space fit, got %g (set drop_zeros to skip such points)",
                                    fn, yn, i + 1, y[i]);
            }
            Y = log(y[i]);
            S = s / y[i];
        }
        P->x[m] = x[i];
        P->y[m] = y[i];
        P->Y[m] = Y;
        P->S[m] = S;
        m++;
    }
    P->n = m;
    return TSIM_OK;
}

/* ------------------------------------------------------ linear least squares ---- */

/* Y_i - off(x_i) = Σ_k c_k b_k(x_i), weights 1/S_i².  cov = (XᵀWX)⁻¹.  */
typedef void (*basis_fn)(double x, double *b, double *off, const void *ctx);

static int wlin(const char *fn, const pts *P, int nb, basis_fn bf, const void *ctx, double *c,
                double *cov, double *chisq, tsim_err *e)
{
    if (P->n < (size_t)nb)
        return tsim_err_set(e, TSIM_EINVAL, "%s: need at least %d points in the fit range, got %zu", fn, nb, P->n);
    gsl_matrix *X = gsl_matrix_alloc(P->n, (size_t)nb);
    gsl_vector *w = gsl_vector_alloc(P->n), *yv = gsl_vector_alloc(P->n), *cv = gsl_vector_alloc((size_t)nb);
    gsl_matrix *C = gsl_matrix_alloc((size_t)nb, (size_t)nb);
    gsl_multifit_linear_workspace *ws = gsl_multifit_linear_alloc(P->n, (size_t)nb);
    int s = TSIM_OK;
    if (!X || !w || !yv || !cv || !C || !ws) { s = tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory", fn); goto out; }
    for (size_t i = 0; i < P->n; i++) {
        double b[TSIM_FIT_MAXP], off = 0;
        bf(P->x[i], b, &off, ctx);
        for (int k = 0; k < nb; k++) gsl_matrix_set(X, i, (size_t)k, b[k]);
        gsl_vector_set(yv, i, P->Y[i] - off);
        gsl_vector_set(w, i, 1.0 / (P->S[i] * P->S[i]));
    }
    size_t rank;
    double cs;
    if (gsl_multifit_wlinear_tsvd(X, w, yv, 1e-14, cv, C, &cs, &rank, ws) != GSL_SUCCESS || rank < (size_t)nb) {
        s = tsim_err_set(e, TSIM_ESINGULAR, "%s: the data do not determine the %d parameters (rank %zu; all x equal?)",
                         fn, nb, rank);
        goto out;
    }
    for (int k = 0; k < nb; k++) {
        c[k] = gsl_vector_get(cv, (size_t)k);
        for (int l = 0; l < nb; l++) cov[k * nb + l] = gsl_matrix_get(C, (size_t)k, (size_t)l);
    }
    if (chisq) *chisq = cs;
out:
    if (X) gsl_matrix_free(X);
    if (w) gsl_vector_free(w);
    if (yv) gsl_vector_free(yv);
    if (cv) gsl_vector_free(cv);
    if (C) gsl_matrix_free(C);
    if (ws) gsl_multifit_linear_free(ws);
    return s;
}

typedef struct bctx { double e; int kind; } bctx;
/* kinds: 0 line {1,x}; 1 {x^e}; 2 {1, x^e}; 3 {1, ln x} (log power);
 *        4 {1} with off = e ln x; 5 {1, -|x|^e} (log stretched) */
static void basis(double x, double *b, double *off, const void *ctx)
{
    const bctx *c = ctx;
    *off = 0;
    switch (c->kind) {
    case 0: b[0] = 1; b[1] = x; break;
    case 1: b[0] = pow(x, c->e); break;
    case 2: b[0] = 1; b[1] = pow(x, c->e); break;
    case 3: b[0] = 1; b[1] = log(x); break;
    case 4: b[0] = 1; *off = c->e * log(x); break;
    case 5: b[0] = 1; b[1] = x != 0 ? -pow(fabs(x), c->e) : 0.0; break;
    }
}

/* ------------------------------------------------------------- LM (nlinear) ---- */

typedef struct lmctx {
    int model;
    const pts *P;
    int nfree;
    int freeidx[TSIM_FIT_MAXP];
    double pfull[TSIM_FIT_MAXP];
} lmctx;

static void unpack(const lmctx *c, const gsl_vector *v, double *p)
{
    memcpy(p, c->pfull, sizeof c->pfull);
    for (int k = 0; k < c->nfree; k++) p[c->freeidx[k]] = gsl_vector_get(v, (size_t)k);
}

static double resid(const lmctx *c, size_t i, const double *p, double *g)
{
    const pts *P = c->P;
    double v = model_value(c->model, P->x[i], p, g);
    double F = v;
    if (P->logspace) {
        F = v > 0 ? log(v) : NAN;
        if (g) for (int k = 0; k < TSIM_FIT_MAXP; k++) g[k] = v > 0 ? g[k] / v : 0.0;
    }
    return (F - P->Y[i]) / P->S[i];
}

static int lm_f(const gsl_vector *v, void *params, gsl_vector *f)
{
    lmctx *c = params;
    double p[TSIM_FIT_MAXP];
    unpack(c, v, p);
    for (size_t i = 0; i < c->P->n; i++) {
        double r = resid(c, i, p, NULL);
        gsl_vector_set(f, i, isfinite(r) ? r : 1e100);
    }
    return GSL_SUCCESS;
}

static int lm_df(const gsl_vector *v, void *params, gsl_matrix *J)
{
    lmctx *c = params;
    double p[TSIM_FIT_MAXP];
    unpack(c, v, p);
    for (size_t i = 0; i < c->P->n; i++) {
        double g[TSIM_FIT_MAXP] = {0, 0, 0, 0};
        resid(c, i, p, g);
        for (int k = 0; k < c->nfree; k++) {
            double d = g[c->freeidx[k]] / c->P->S[i];
            gsl_matrix_set(J, i, (size_t)k, isfinite(d) ? d : 0.0);
        }
    }
    return GSL_SUCCESS;
}

/* chi2 of the full parameter vector p */
static double chi2_of(int model, const pts *P, const double *p)
{
    lmctx c;
    memset(&c, 0, sizeof c);
    c.model = model;
    c.P = P;
    double s = 0;
    for (size_t i = 0; i < P->n; i++) {
        double r = resid(&c, i, p, NULL);
        s += r * r;
    }
    return isfinite(s) ? s : INFINITY;
}

static int run_lm(const char *fn, int model, const pts *P, const int *fixed, double *p,
                  int max_iter, double *covfree, int *iters, tsim_err *e)
{
    lmctx c;
    memset(&c, 0, sizeof c);
    c.model = model;
    c.P = P;
    memcpy(c.pfull, p, sizeof c.pfull);
    int np = model_np(model);
    for (int k = 0; k < np; k++)
        if (!fixed[k]) c.freeidx[c.nfree++] = k;
    size_t nf = (size_t)c.nfree;
    if (P->n < nf)
        return tsim_err_set(e, TSIM_EINVAL, "%s: need at least %zu points in the fit range, got %zu", fn, nf, P->n);
    if (!isfinite(chi2_of(model, P, p)))
        return tsim_err_set(e, TSIM_ENOCONV, "%s: the initial guess gives a non-finite residual", fn);
    gsl_multifit_nlinear_parameters prm = gsl_multifit_nlinear_default_parameters();
    prm.scale = gsl_multifit_nlinear_scale_more;
    gsl_multifit_nlinear_workspace *w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &prm, P->n, nf);
    gsl_vector *x0 = gsl_vector_alloc(nf);
    gsl_matrix *cov = gsl_matrix_alloc(nf, nf);
    int s = TSIM_OK;
    if (!w || !x0 || !cov) { s = tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory", fn); goto out; }
    for (size_t k = 0; k < nf; k++) gsl_vector_set(x0, k, p[c.freeidx[k]]);
    gsl_multifit_nlinear_fdf fdf;
    memset(&fdf, 0, sizeof fdf);
    fdf.f = lm_f;
    fdf.df = lm_df;
    fdf.fvv = NULL;
    fdf.n = P->n;
    fdf.p = nf;
    fdf.params = &c;
    if (gsl_multifit_nlinear_init(x0, &fdf, w) != GSL_SUCCESS) {
        s = tsim_err_set(e, TSIM_ENOCONV, "%s: the solver could not start", fn);
        goto out;
    }
    int info = 0;
    int st = gsl_multifit_nlinear_driver((size_t)max_iter, 1e-12, 1e-12, 1e-14, NULL, NULL, &info, w);
    *iters = (int)gsl_multifit_nlinear_niter(w);
    if (st != GSL_SUCCESS && st != GSL_ENOPROG) {
        s = tsim_err_set(e, TSIM_ENOCONV, "%s: the fit did not converge in %d iterations (%s)", fn, max_iter,
                         gsl_strerror(st));
        goto out;
    }
    double pf[TSIM_FIT_MAXP];
    unpack(&c, gsl_multifit_nlinear_position(w), pf);
    if (!isfinite(chi2_of(model, P, pf))) {
        s = tsim_err_set(e, TSIM_ENOCONV, "%s: the fit ended at a non-finite residual", fn);
        goto out;
    }
    memcpy(p, pf, sizeof pf);
    gsl_multifit_nlinear_covar(gsl_multifit_nlinear_jac(w), 0.0, cov);
    for (size_t k = 0; k < nf; k++)
        for (size_t l = 0; l < nf; l++) covfree[k * nf + l] = gsl_matrix_get(cov, k, l);
out:
    if (w) gsl_multifit_nlinear_free(w);
    if (x0) gsl_vector_free(x0);
    if (cov) gsl_matrix_free(cov);
    return s;
}

/* --------------------------------------------------------------- finishing ---- */

static void finish(tsim_fit *r, const pts *P, const double *covfree)
{
    int np = r->np, fi[TSIM_FIT_MAXP], nf = 0;
    for (int k = 0; k < np; k++)
        if (!r->fixed[k]) fi[nf++] = k;
    r->n = P->n;
    r->chi2 = chi2_of(r->model, P, r->p);
    r->dof = (double)P->n - nf;
    r->chi2_dof = r->dof > 0 ? r->chi2 / r->dof : NAN;
    double sw = 0, swy = 0;
    for (size_t i = 0; i < P->n; i++) {
        double w = 1 / (P->S[i] * P->S[i]);
        sw += w;
        swy += w * P->Y[i];
    }
    double ym = swy / sw, sst = 0;
    for (size_t i = 0; i < P->n; i++) {
        double d = (P->Y[i] - ym) / P->S[i];
        sst += d * d;
    }
    r->r2 = sst > 0 ? 1 - r->chi2 / sst : NAN;
    double scale = P->weighted ? 1.0 : r->chi2_dof;
    memset(r->cov, 0, sizeof r->cov);
    for (int k = 0; k < np; k++) r->se[k] = 0;
    for (int a = 0; a < nf; a++)
        for (int b = 0; b < nf; b++)
            r->cov[fi[a] * TSIM_FIT_MAXP + fi[b]] = covfree[a * nf + b] * scale;
    for (int a = 0; a < nf; a++) {
        double v = r->cov[fi[a] * TSIM_FIT_MAXP + fi[a]];
        r->se[fi[a]] = v >= 0 ? sqrt(v) : NAN;
    }
    r->logspace = P->logspace;
    r->weighted = P->weighted;
}

/* log-space linear stretched fit (ln A, B) at exponent ex over positive-y points */
static int stretched_init(const pts *P, double ex, double *A, double *B, double *ss)
{
    double s1 = 0, su = 0, sy = 0, suu = 0, suy = 0, m = 0;
    for (size_t i = 0; i < P->n; i++) {
        if (!(P->y[i] > 0)) continue;
        double u = P->x[i] != 0 ? pow(fabs(P->x[i]), ex) : 0.0, ly = log(P->y[i]);
        s1 += 1; su += u; sy += ly; suu += u * u; suy += u * ly; m++;
    }
    double det = s1 * suu - su * su;
    if (m < 2 || !(fabs(det) > 1e-300)) return -1;
    double slope = (s1 * suy - su * sy) / det, icpt = (sy - slope * su) / s1;
    *A = exp(icpt);
    *B = -slope;
    if (ss) {
        double t = 0;
        for (size_t i = 0; i < P->n; i++) {
            if (!(P->y[i] > 0)) continue;
            double u = P->x[i] != 0 ? pow(fabs(P->x[i]), ex) : 0.0, r = log(P->y[i]) - icpt - slope * u;
            t += r * r;
        }
        *ss = t;
    }
    return 0;
}


/* start of a·x^b: the log-log line through the positive points (else the mean, b = 0) */
static void loglog_start(const pts *P, double *a0, double *b0)
{
    double s1 = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    *a0 = 0; *b0 = 0;
    for (size_t i = 0; i < P->n; i++)
        if (P->y[i] > 0) {
            double lx = log(P->x[i]), ly = log(P->y[i]);
            s1++; sx += lx; sy += ly; sxx += lx * lx; sxy += lx * ly;
        }
    double det = s1 * sxx - sx * sx;
    if (s1 >= 2 && fabs(det) > 1e-300) { *b0 = (s1 * sxy - sx * sy) / det; *a0 = exp((sy - *b0 * sx) / s1); }
    else { double m = 0; for (size_t i = 0; i < P->n; i++) m += P->y[i]; *a0 = m / P->n; *b0 = 0; }
}


/* ------------------------------------------------------------ the models ---- */

/* Each eval returns the model at x and, if g is not NULL, its gradient with respect to
 * every parameter. */
static double eval_line(double x, const double *p, double *g)
{
    if (g) { g[0] = 1; g[1] = x; }
    return p[0] + p[1] * x;
}

static double eval_power_law(double x, const double *p, double *g)
{
    double u = pow(x, p[1]), f = p[0] * u;
    if (g) { g[0] = u; g[1] = f * log(x); }
    return f;
}

static double eval_hb(double x, const double *p, double *g)
{
    double u = pow(x, p[2]);
    if (g) { g[0] = 1; g[1] = u; g[2] = p[1] * u * log(x); }
    return p[0] + p[1] * u;
}

static double eval_gaussian(double x, const double *p, double *g)
{
    double d = x - p[1], s2 = p[2] * p[2];
    double E = exp(-d * d / (2 * s2)), f = p[0] * E;
    if (g) { g[0] = E; g[1] = f * d / s2; g[2] = f * d * d / (s2 * p[2]); }
    return f;
}

static double eval_stretched(double x, const double *p, double *g)
{
    double ax = fabs(x);
    double u = ax > 0 ? pow(ax, p[2]) : 0.0;
    double E = exp(-p[1] * u), f = p[0] * E;
    if (g) { g[0] = E; g[1] = -p[0] * u * E; g[2] = ax > 0 ? -p[0] * p[1] * u * log(ax) * E : 0.0; }
    return f;
}

static double eval_d2min_small(double x, const double *p, double *g)
{
    double u = pow(x, 0.5 * p[1] - 1), f = p[0] * u;
    if (g) { g[0] = u; g[1] = 0.5 * f * log(x); }
    return f;
}

static double eval_d2min_large(double x, const double *p, double *g)
{
    double u = pow(x, 0.5 * p[2]);
    double E = exp(-p[1] * u), f = p[0] * E;
    if (g) { g[0] = E; g[1] = -p[0] * u * E; g[2] = -0.5 * p[0] * p[1] * u * log(x) * E; }
    return f;
}

/* What a linearisation sees and sets. */
typedef struct fit_start {
    const char *fn;
    const pts *P;        /* the points in the fit space */
    const pts *Q;        /* the same points in linear space (starts of log-space fits) */
    const int *fixed;    /* fixed[k]: parameter k is held at p[k] */
    double *p;           /* in: the fixed values; out: the solution or the start */
    double *covfree;     /* out, when linear: covariance of the free parameters */
    int linear;          /* out: 1 if p is the exact least-squares solution (no LM) */
} fit_start;

/* a·x^b in log space is the line ln a + b ln x; in linear space with b fixed the
 * one-parameter basis x^b.  Shared by power_law (b = beta) and d2min_small
 * (b = Ng/2 − 1, Ng = 2(b + 1)): jb is d(parameter 1)/db. */
static int lin_power(fit_start *s, int sm, tsim_err *e)
{
    const pts *P = s->P;
    double *p = s->p, *covfree = s->covfree, c[TSIM_FIT_MAXP], cc[TSIM_FIT_MAXP * TSIM_FIT_MAXP];
    double beta_fix = s->fixed[1] ? (sm ? 0.5 * p[1] - 1 : p[1]) : NAN, tb = sm ? 2.0 : 1.0;
    bctx bc = {0, 0};
    int st;
    if (P->logspace) {
        if (s->fixed[1]) {
            bc.kind = 4; bc.e = beta_fix;
            if ((st = wlin(s->fn, P, 1, basis, &bc, c, cc, NULL, e))) return st;
            p[0] = exp(c[0]);
            covfree[0] = p[0] * p[0] * cc[0];
        } else {
            bc.kind = 3;
            if ((st = wlin(s->fn, P, 2, basis, &bc, c, cc, NULL, e))) return st;
            p[0] = exp(c[0]);
            p[1] = sm ? 2 * (c[1] + 1) : c[1];
            double t[2] = {p[0], tb};
            for (int a = 0; a < 2; a++)
                for (int b = 0; b < 2; b++) covfree[a * 2 + b] = t[a] * t[b] * cc[a * 2 + b];
        }
        s->linear = 1;
    } else if (s->fixed[1]) {
        bc.kind = 1; bc.e = beta_fix;
        if ((st = wlin(s->fn, P, 1, basis, &bc, c, cc, NULL, e))) return st;
        p[0] = c[0];
        covfree[0] = cc[0];
        s->linear = 1;
    } else {
        double a0, b0;
        loglog_start(P, &a0, &b0);
        p[0] = a0;
        p[1] = sm ? 2 * (b0 + 1) : b0;
    }
    return TSIM_OK;
}

static int lin_line(fit_start *s, tsim_err *e)
{
    double c[TSIM_FIT_MAXP], cc[TSIM_FIT_MAXP * TSIM_FIT_MAXP];
    bctx bc = {0, 0};
    int st = wlin(s->fn, s->Q, 2, basis, &bc, c, cc, NULL, e);
    if (st) return st;
    s->p[0] = c[0]; s->p[1] = c[1];
    if (!s->P->logspace) { s->linear = 1; memcpy(s->covfree, cc, 4 * sizeof(double)); }
    return TSIM_OK;
}

static int lin_power_law(fit_start *s, tsim_err *e) { return lin_power(s, 0, e); }
static int lin_d2min_small(fit_start *s, tsim_err *e) { return lin_power(s, 1, e); }

static int lin_hb(fit_start *s, tsim_err *e)
{
    const pts *P = s->P;
    double *p = s->p, c[TSIM_FIT_MAXP], cc[TSIM_FIT_MAXP * TSIM_FIT_MAXP];
    bctx bc = {0, 0};
    int st;
    if (s->fixed[0]) { /* sigma0 held (at the bound 0 of nonnegative): K γ̇^n */
        if (s->fixed[2]) {
            bc.kind = 1; bc.e = p[2];
            if ((st = wlin(s->fn, s->Q, 1, basis, &bc, c, cc, NULL, e))) return st;
            p[1] = c[0];
            if (!P->logspace) { s->linear = 1; s->covfree[0] = cc[0]; }
        } else {
            double a0, b0;
            loglog_start(P, &a0, &b0);
            p[1] = a0; p[2] = b0 > 0 ? b0 : 0.5;
        }
        return TSIM_OK;
    }
    if (s->fixed[2]) {
        bc.kind = 2; bc.e = p[2];
        if ((st = wlin(s->fn, s->Q, 2, basis, &bc, c, cc, NULL, e))) return st;
        p[0] = c[0]; p[1] = c[1];
        if (!P->logspace) { s->linear = 1; memcpy(s->covfree, cc, 4 * sizeof(double)); }
        return TSIM_OK;
    }
    /* grid over n of the linear solutions (in linear space), then LM */
    double best = INFINITY, pb[3] = {NAN, NAN, NAN};
    for (int k = 1; k <= 60; k++) {
        double nn = 0.05 * k, cs;
        bc.kind = 2; bc.e = nn;
        tsim_err e2;
        if (wlin(s->fn, s->Q, 2, basis, &bc, c, cc, &cs, &e2)) continue;
        double pt[3] = {c[0], c[1], nn};
        double ch = P->logspace ? chi2_of(TSIM_FIT_HERSCHEL_BULKLEY, P, pt) : cs;
        if (ch < best) { best = ch; memcpy(pb, pt, sizeof pb); }
    }
    if (!isfinite(best)) return tsim_err_set(e, TSIM_ESINGULAR, "%s: no initial guess (all rates equal?)", s->fn);
    memcpy(p, pb, sizeof pb);
    return TSIM_OK;
}

static int lin_gaussian(fit_start *s, tsim_err *e)
{
    const pts *P = s->P;
    double sw = 0, swx = 0, ymax = -INFINITY;
    for (size_t i = 0; i < P->n; i++) {
        double w = P->y[i] > 0 ? P->y[i] : 0;
        sw += w; swx += w * P->x[i];
        if (P->y[i] > ymax) ymax = P->y[i];
    }
    if (!(sw > 0)) return tsim_err_set(e, TSIM_EINVAL, "%s: y must have positive values for a Gaussian", s->fn);
    double m = swx / sw, v = 0;
    for (size_t i = 0; i < P->n; i++) {
        double w = P->y[i] > 0 ? P->y[i] : 0;
        v += w * (P->x[i] - m) * (P->x[i] - m);
    }
    v /= sw;
    if (!(v > 0)) v = 1e-6 * (fabs(m) + 1);
    s->p[0] = ymax; s->p[1] = m; s->p[2] = sqrt(v);
    return TSIM_OK;
}

/* A exp(−B|x|^a): shared by stretched_exp (a = alpha) and d2min_large (a = alpha/2) */
static int lin_stretched_common(fit_start *s, int lg, tsim_err *e)
{
    const pts *P = s->P;
    double *p = s->p, A, B, c[TSIM_FIT_MAXP], cc[TSIM_FIT_MAXP * TSIM_FIT_MAXP];
    int model = lg ? TSIM_FIT_D2MIN_LARGE : TSIM_FIT_STRETCHED_EXP, st;
    if (s->fixed[2]) {
        double ex = lg ? 0.5 * p[2] : p[2];
        if (P->logspace) {
            bctx bc = {ex, 5};
            if ((st = wlin(s->fn, P, 2, basis, &bc, c, cc, NULL, e))) return st;
            p[0] = exp(c[0]); p[1] = c[1];
            double t[2] = {p[0], 1};
            for (int a = 0; a < 2; a++)
                for (int b = 0; b < 2; b++) s->covfree[a * 2 + b] = t[a] * t[b] * cc[a * 2 + b];
            s->linear = 1;
        } else if (stretched_init(P, ex, &A, &B, NULL) == 0) {
            p[0] = A; p[1] = B;
        } else {
            double ym = 0, xm = 0;
            for (size_t i = 0; i < P->n; i++) { if (P->y[i] > ym) ym = P->y[i]; xm += fabs(P->x[i]); }
            xm /= P->n;
            p[0] = ym; p[1] = xm > 0 ? 1 / pow(xm, ex) : 1;
        }
        return TSIM_OK;
    }
    double best = INFINITY;
    for (int k = 0; k <= 190; k++) {
        double al = 0.2 + 0.02 * k, ss;
        if (stretched_init(P, al, &A, &B, &ss)) continue;
        double pt[3] = {A, B, al};
        double ch = P->logspace ? ss : chi2_of(model, P, pt);
        if (ch < best) { best = ch; p[0] = A; p[1] = B; p[2] = al; }
    }
    if (!isfinite(best)) {
        double ym = 0, xm = 0;
        for (size_t i = 0; i < P->n; i++) { if (P->y[i] > ym) ym = P->y[i]; xm += fabs(P->x[i]); }
        xm /= P->n;
        p[0] = ym; p[2] = 1.5; p[1] = xm > 0 ? 1 / pow(xm, 1.5) : 1;
    }
    return TSIM_OK;
}

static int lin_stretched(fit_start *s, tsim_err *e) { return lin_stretched_common(s, 0, e); }
static int lin_d2min_large(fit_start *s, tsim_err *e) { return lin_stretched_common(s, 1, e); }

static void tidy_gaussian(double *p) { p[2] = fabs(p[2]); }

/* Herschel–Bulkley: τ_c = (K/σ0)^(1/n), the inverse of the rate γ̇_c = (σ0/K)^(1/n) at
 * which the rate-dependent part K γ̇ⁿ equals the yield stress; its se by the delta
 * method with the full covariance.  NaN when σ0 ≤ 0 or K ≤ 0 (the note says which). */
static void derived_hb(tsim_fit *r)
{
    double s0 = r->p[0], K = r->p[1], n = r->p[2];
    if (s0 > 0 && K > 0 && n != 0) {
        double tau = pow(K / s0, 1 / n);
        double g[3] = {-tau / (n * s0), tau / (n * K), -tau * log(K / s0) / (n * n)};
        double v = 0;
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) v += g[a] * g[b] * r->cov[a * TSIM_FIT_MAXP + b];
        r->tau_c = tau;
        r->tau_c_se = v >= 0 ? sqrt(v) : NAN;
    } else if (s0 < 0) {
        r->tau_c_note = "tau_c = (K/sigma0)^(1/n) is undefined (NaN): sigma0 < 0";
    } else if (s0 == 0) {
        r->tau_c_note = "tau_c = (K/sigma0)^(1/n) is undefined (NaN): sigma0 = 0, no yield stress, "
                        "so no crossover rate";
    } else {
        r->tau_c_note = "tau_c = (K/sigma0)^(1/n) is undefined (NaN): K <= 0";
    }
    if (s0 < 0 && !r->at_bound)
        r->warning = "sigma0 < 0: the fit extrapolates to a negative yield stress (not physical); "
                     "refit with nonnegative = true to constrain sigma0 >= 0";
}

typedef struct model_desc {
    const char *name;
    int np;
    const char *pname[TSIM_FIT_MAXP];
    int fixable;          /* index of the parameter opts.fixed may hold, or -1 */
    int fix_positive;     /* a fixed value must be > 0 */
    int fix_required;     /* opts.fixed must be given */
    int x_positive;       /* every x must be > 0 */
    int bounded;          /* index of the parameter opts.nonnegative keeps >= 0, or -1 */
    model_eval_fn eval;
    int (*linearise)(fit_start *s, tsim_err *e);
    void (*tidy)(double *p);        /* after the solve, before the statistics, or NULL */
    void (*derived)(tsim_fit *r);   /* derived quantities after the statistics, or NULL */
} model_desc;

static const model_desc MODELS[] = {
    [TSIM_FIT_LINE] = {"line", 2, {"a", "b"}, -1, 0, 0, 0, -1, eval_line, lin_line, NULL, NULL},
    [TSIM_FIT_POWER_LAW] = {"power_law", 2, {"a", "beta"}, 1, 0, 0, 1, -1, eval_power_law, lin_power_law, NULL, NULL},
    [TSIM_FIT_HERSCHEL_BULKLEY] = {"herschel_bulkley", 3, {"sigma0", "K", "n"}, 2, 1, 0, 1, 0, eval_hb, lin_hb, NULL,
                                   derived_hb},
    [TSIM_FIT_GAUSSIAN] = {"gaussian", 3, {"A", "mean", "sd"}, -1, 0, 0, 0, -1, eval_gaussian, lin_gaussian,
                           tidy_gaussian, NULL},
    [TSIM_FIT_STRETCHED_EXP] = {"stretched_exp", 3, {"A", "B", "alpha"}, 2, 1, 0, 0, -1, eval_stretched,
                                lin_stretched, NULL, NULL},
    [TSIM_FIT_D2MIN_SMALL] = {"d2min_small", 2, {"C1", "Ng"}, 1, 1, 0, 1, -1, eval_d2min_small, lin_d2min_small,
                              NULL, NULL},
    [TSIM_FIT_D2MIN_LARGE] = {"d2min_large", 3, {"C2", "D", "alpha"}, 2, 1, 1, 1, -1, eval_d2min_large,
                              lin_d2min_large, NULL, NULL},
};
#define NMODELS ((int)(sizeof MODELS / sizeof MODELS[0]))

static double model_value(int model, double x, const double *p, double *g) { return MODELS[model].eval(x, p, g); }
static int model_np(int model) { return MODELS[model].np; }

const char *tsim_fit_model_name(int model)
{
    return model >= 0 && model < NMODELS ? MODELS[model].name : "unknown";
}

double tsim_fit_eval(const tsim_fit *r, double x)
{
    if (!r || r->model < 0 || r->model >= NMODELS) return NAN;
    return MODELS[r->model].eval(x, r->p, NULL);
}

/* ------------------------------------------------------------------ driver ---- */

static void init_result(tsim_fit *r, int model)
{
    memset(r, 0, sizeof *r);
    r->model = model;
    r->np = MODELS[model].np;
    for (int k = 0; k < r->np; k++) r->name[k] = MODELS[model].pname[k];
    for (int k = 0; k < TSIM_FIT_MAXP; k++) r->p[k] = r->se[k] = NAN;
    r->tau_c = r->tau_c_se = r->upper = NAN;
}

/* linearise, then LM unless the linearisation solved it; fills r on success */
static int solve(const char *fn, const model_desc *M, int model, pts *P, pts *Q, const int *fixed, int max_iter,
                 tsim_fit *r, tsim_err *e)
{
    double covfree[TSIM_FIT_MAXP * TSIM_FIT_MAXP] = {0};
    fit_start st = {fn, P, Q, fixed, r->p, covfree, 0};
    int s = M->linearise(&st, e);
    if (!s && !st.linear) s = run_lm(fn, model, P, fixed, r->p, max_iter, covfree, &r->iterations, e);
    if (s) return s;
    if (M->tidy) M->tidy(r->p);
    for (int k = 0; k < r->np; k++) r->fixed[k] = fixed[k];
    r->linear = st.linear;
    finish(r, P, covfree);
    return TSIM_OK;
}

/* the profile χ² with parameter b held at u (the others refitted); NaN on failure */
static double profile_chi2(const char *fn, const model_desc *M, int model, pts *P, pts *Q, const int *fixed,
                           int max_iter, const tsim_fit *r, int b, double u)
{
    tsim_fit t = *r;
    tsim_err e = {0};
    t.p[b] = u;
    return solve(fn, M, model, P, Q, fixed, max_iter, &t, &e) ? NAN : t.chi2;
}

/* at the bound: the one-sided upper bound of parameter b (see fit.h), by doubling then
 * bisection on the profile χ²; its se is NaN and a warning says so */
static void profile_upper(const char *fn, const model_desc *M, int model, pts *P, pts *Q, const int *fixed,
                          int max_iter, tsim_fit *r)
{
    int b = M->bounded;
    double d = r->weighted ? 1.0 : r->chi2_dof, c0 = r->chi2, ymax = 0;
    r->se[b] = NAN;
    r->warning = "sigma0 is held at its bound 0 (nonnegative): no symmetric error; upper is a one-sided bound "
                 "(profile chi2 + 1); the data do not resolve a yield stress";
    for (size_t i = 0; i < P->n; i++) ymax = fmax(ymax, fabs(P->y[i]));
    if (!(d > 0) || !(ymax > 0)) return;
    double lo = 0, hi = 1e-6 * ymax, ch = NAN;
    for (int k = 0; k < 60; k++, lo = hi, hi *= 2)
        if (!((ch = profile_chi2(fn, M, model, P, Q, fixed, max_iter, r, b, hi)) - c0 < d)) break;
    if (!(ch - c0 >= d)) return;
    for (int k = 0; k < 50; k++) {
        double mid = 0.5 * (lo + hi);
        if (profile_chi2(fn, M, model, P, Q, fixed, max_iter, r, b, mid) - c0 < d) lo = mid;
        else hi = mid;
    }
    r->upper = 0.5 * (lo + hi);
}

static int do_fit(const char *fn, int model, const char *xn, const char *yn, const double *x,
                  const double *y, size_t n, const tsim_fit_opts *oin, tsim_fit *r, tsim_err *e)
{
    gsl_set_error_handler_off();
    if (!r) return tsim_err_set(e, TSIM_EINVAL, "%s: result must not be NULL", fn);
    init_result(r, model);
    const model_desc *M = &MODELS[model];
    tsim_fit_opts od;
    tsim_fit_opts_init(&od);
    const tsim_fit_opts *o = oin ? oin : &od;
    int max_iter = o->max_iter > 0 ? o->max_iter : 500;
    int fx = M->fixable;
    double fixv = o->fixed;
    if (fx < 0 && !isnan(fixv))
        return tsim_err_set(e, TSIM_EINVAL, "%s: this model has no fixable parameter (fixed must be NaN)", fn);
    if (fx >= 0 && !isnan(fixv)) {
        int need_pos = M->fix_positive;
        if (!isfinite(fixv) || (need_pos && !(fixv > 0)))
            return tsim_err_set(e, TSIM_EINVAL, "%s: fixed %s must be a finite number%s, got %g", fn, M->pname[fx],
                                need_pos ? " > 0" : "", fixv);
    }
    if (M->fix_required && isnan(fixv))
        return tsim_err_set(e, TSIM_EINVAL,
                            "%s: alpha is required (the exponent from the stretched-exponential fit of P(x_NA)), "
                            "a finite number > 0", fn);
    if (o->nonnegative != 0 && o->nonnegative != 1)
        return tsim_err_set(e, TSIM_EINVAL, "%s: nonnegative must be 0 or 1, got %d", fn, o->nonnegative);
    if (o->nonnegative && M->bounded < 0)
        return tsim_err_set(e, TSIM_EINVAL, "%s: this model has no parameter that nonnegative can bound", fn);
    pts P;
    int s = select_points(fn, xn, yn, x, y, n, o, M->x_positive, &P, e);
    if (s) return s;
    int fixed[TSIM_FIT_MAXP] = {0, 0, 0, 0};
    double *p = r->p;
    if (fx >= 0 && !isnan(fixv)) { fixed[fx] = 1; p[fx] = fixv; }
    int nfree = r->np - (fx >= 0 && !isnan(fixv));
    if (P.n < (size_t)nfree) {
        pts_free(&P);
        return tsim_err_set(e, TSIM_EINVAL, "%s: need at least %d points (with x in [xmin, xmax]), got %zu", fn, nfree,
                            P.n);
    }
    /* Q: the same points in linear space (for initial guesses of log-space fits) */
    pts Q = P;
    double *Sl = malloc((P.n ? P.n : 1) * sizeof(double));
    if (!Sl) {
        pts_free(&P);
        return tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory", fn);
    }
    for (size_t i = 0; i < P.n; i++) Sl[i] = P.logspace ? P.S[i] * P.y[i] : P.S[i];
    Q.Y = P.y;
    Q.S = Sl;
    Q.logspace = 0;
    s = solve(fn, M, model, &P, &Q, fixed, max_iter, r, e);
    /* nonnegative: a least-squares minimum below the bound moves onto it (the sum of
     * squares restricted to the bound has its minimum there); refit with it held at 0 */
    int b = M->bounded;
    if (!s && o->nonnegative && b >= 0 && r->p[b] < 0) {
        double keep[TSIM_FIT_MAXP];
        memcpy(keep, p, sizeof keep);
        init_result(r, model);
        memcpy(p, keep, sizeof keep);
        fixed[b] = 1;
        p[b] = 0;
        s = solve(fn, M, model, &P, &Q, fixed, max_iter, r, e);
        r->fixed[b] = 0; /* not fixed by the caller: held by the bound (at_bound) */
        r->at_bound = 1;
        if (!s) profile_upper(fn, M, model, &P, &Q, fixed, max_iter, r);
    }
    if (!s && M->derived) M->derived(r);
    free(Sl);
    pts_free(&P);
    return s;
}

int tsim_fit_line(const double *x, const double *y, size_t n, const tsim_fit_opts *o,
                  tsim_fit *r, tsim_err *e)
{
    return do_fit("tsim_fit_line", TSIM_FIT_LINE, "x", "y", x, y, n, o, r, e);
}
int tsim_fit_power_law(const double *x, const double *y, size_t n, const tsim_fit_opts *o,
                       tsim_fit *r, tsim_err *e)
{
    return do_fit("tsim_fit_power_law", TSIM_FIT_POWER_LAW, "x", "y", x, y, n, o, r, e);
}
int tsim_fit_herschel_bulkley(const double *rate, const double *stress, size_t n,
                              const tsim_fit_opts *o, tsim_fit *r, tsim_err *e)
{
    return do_fit("tsim_fit_herschel_bulkley", TSIM_FIT_HERSCHEL_BULKLEY, "rate", "stress", rate, stress, n, o, r, e);
}
int tsim_fit_gaussian(const double *x, const double *y, size_t n, const tsim_fit_opts *o,
                      tsim_fit *r, tsim_err *e)
{
    return do_fit("tsim_fit_gaussian", TSIM_FIT_GAUSSIAN, "x", "y", x, y, n, o, r, e);
}
int tsim_fit_stretched_exp(const double *x, const double *y, size_t n,
                           const tsim_fit_opts *o, tsim_fit *r, tsim_err *e)
{
    return do_fit("tsim_fit_stretched_exp", TSIM_FIT_STRETCHED_EXP, "x", "p", x, y, n, o, r, e);
}
int tsim_fit_d2min_small(const double *x, const double *p, size_t n, const tsim_fit_opts *o,
                         tsim_fit *r, tsim_err *e)
{
    return do_fit("tsim_fit_d2min_small", TSIM_FIT_D2MIN_SMALL, "x", "p", x, p, n, o, r, e);
}
int tsim_fit_d2min_large(const double *x, const double *p, size_t n, const tsim_fit_opts *o,
                         tsim_fit *r, tsim_err *e)
{
    return do_fit("tsim_fit_d2min_large", TSIM_FIT_D2MIN_LARGE, "x", "p", x, p, n, o, r, e);
}
