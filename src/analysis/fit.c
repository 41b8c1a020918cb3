/* fit — least-squares fits of the paper's model curves.  See fit.h, docs/analysis.md.
 *
 * Where the model is linear in its free parameters in the fit space (line; power law,
 * Herschel–Bulkley and the small-x form with the exponent fixed; log-space power laws and
 * log-space stretched exponentials with the exponent fixed) the weighted linear least
 * squares is solved exactly (gsl_multifit_wlinear).  Otherwise a trust-region
 * Levenberg–Marquardt (gsl_multifit_nlinear) starts from a closed-form or grid-searched
 * initial guess.  */
#include "fit.h"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *const MODEL_NAME[] = {"line", "power_law", "herschel_bulkley", "gaussian",
                                         "stretched_exp", "d2min_small", "d2min_large"};
static const int MODEL_NP[] = {2, 2, 3, 3, 3, 2, 3};
static const char *const PNAME[][TSIM_FIT_MAXP] = {
    {"a", "b", NULL, NULL},         {"a", "beta", NULL, NULL}, {"sigma0", "K", "n", NULL},
    {"A", "mean", "sd", NULL},      {"A", "B", "alpha", NULL}, {"C1", "Ng", NULL, NULL},
    {"C2", "D", "alpha", NULL}};
/* index of the fixable parameter, or -1 */
static const int FIXABLE[] = {-1, 1, 2, -1, 2, 1, 2};

const char *tsim_fit_model_name(int model)
{
    return model >= 0 && model <= TSIM_FIT_D2MIN_LARGE ? MODEL_NAME[model] : "unknown";
}

void tsim_fit_opts_init(tsim_fit_opts *o)
{
    memset(o, 0, sizeof *o);
    o->fixed = NAN;
    o->xmin = NAN;
    o->xmax = NAN;
}

/* value of model at x, gradient wrt all parameters into g (may be NULL) */
static double model_eval(int model, double x, const double *p, double *g)
{
    double f, u, E;
    switch (model) {
    case TSIM_FIT_LINE:
        if (g) { g[0] = 1; g[1] = x; }
        return p[0] + p[1] * x;
    case TSIM_FIT_POWER_LAW:
        u = pow(x, p[1]);
        f = p[0] * u;
        if (g) { g[0] = u; g[1] = f * log(x); }
        return f;
    case TSIM_FIT_HERSCHEL_BULKLEY:
        u = pow(x, p[2]);
        if (g) { g[0] = 1; g[1] = u; g[2] = p[1] * u * log(x); }
        return p[0] + p[1] * u;
    case TSIM_FIT_GAUSSIAN: {
        double d = x - p[1], s2 = p[2] * p[2];
        E = exp(-d * d / (2 * s2));
        f = p[0] * E;
        if (g) { g[0] = E; g[1] = f * d / s2; g[2] = f * d * d / (s2 * p[2]); }
        return f;
    }
    case TSIM_FIT_STRETCHED_EXP: {
        double ax = fabs(x);
        u = ax > 0 ? pow(ax, p[2]) : 0.0;
        E = exp(-p[1] * u);
        f = p[0] * E;
        if (g) { g[0] = E; g[1] = -p[0] * u * E; g[2] = ax > 0 ? -p[0] * p[1] * u * log(ax) * E : 0.0; }
        return f;
    }
    case TSIM_FIT_D2MIN_SMALL:
        u = pow(x, 0.5 * p[1] - 1);
        f = p[0] * u;
        if (g) { g[0] = u; g[1] = 0.5 * f * log(x); }
        return f;
    case TSIM_FIT_D2MIN_LARGE:
        u = pow(x, 0.5 * p[2]);
        E = exp(-p[1] * u);
        f = p[0] * E;
        if (g) { g[0] = E; g[1] = -p[0] * u * E; g[2] = -0.5 * p[0] * p[1] * u * log(x) * E; }
        return f;
    }
    return NAN;
}

double tsim_fit_eval(const tsim_fit *r, double x)
{
    if (!r) return NAN;
    return model_eval(r->model, x, r->p, NULL);
}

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
    double v = model_eval(c->model, P->x[i], p, g);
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
    int np = MODEL_NP[model];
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
    r->tau_c = r->tau_c_se = NAN;
    if (r->model == TSIM_FIT_HERSCHEL_BULKLEY) {
        double s0 = r->p[0], K = r->p[1], n = r->p[2];
        if (s0 > 0 && K > 0 && n != 0) {
            double tau = pow(K / s0, 1 / n);
            double g[3] = {-tau / (n * s0), tau / (n * K), -tau * log(K / s0) / (n * n)};
            double v = 0;
            for (int a = 0; a < 3; a++)
                for (int b = 0; b < 3; b++) v += g[a] * g[b] * r->cov[a * TSIM_FIT_MAXP + b];
            r->tau_c = tau;
            r->tau_c_se = v >= 0 ? sqrt(v) : NAN;
        }
    }
}

/* ------------------------------------------------------------------ driver ---- */

static void init_result(tsim_fit *r, int model)
{
    memset(r, 0, sizeof *r);
    r->model = model;
    r->np = MODEL_NP[model];
    for (int k = 0; k < r->np; k++) r->name[k] = PNAME[model][k];
    for (int k = 0; k < TSIM_FIT_MAXP; k++) r->p[k] = r->se[k] = NAN;
    r->tau_c = r->tau_c_se = NAN;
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

static int do_fit(const char *fn, int model, const char *xn, const char *yn, const double *x,
                  const double *y, size_t n, const tsim_fit_opts *oin, tsim_fit *r, tsim_err *e)
{
    gsl_set_error_handler_off();
    if (!r) return tsim_err_set(e, TSIM_EINVAL, "%s: result must not be NULL", fn);
    init_result(r, model);
    tsim_fit_opts od;
    tsim_fit_opts_init(&od);
    const tsim_fit_opts *o = oin ? oin : &od;
    int max_iter = o->max_iter > 0 ? o->max_iter : 500;
    int fx = FIXABLE[model];
    double fixv = o->fixed;
    if (fx < 0 && !isnan(fixv))
        return tsim_err_set(e, TSIM_EINVAL, "%s: this model has no fixable parameter (fixed must be NaN)", fn);
    if (fx >= 0 && !isnan(fixv)) {
        int need_pos = model != TSIM_FIT_POWER_LAW;
        if (!isfinite(fixv) || (need_pos && !(fixv > 0)))
            return tsim_err_set(e, TSIM_EINVAL, "%s: fixed %s must be a finite number%s, got %g", fn, PNAME[model][fx],
                                need_pos ? " > 0" : "", fixv);
    }
    if (model == TSIM_FIT_D2MIN_LARGE && isnan(fixv))
        return tsim_err_set(e, TSIM_EINVAL,
                            "%s: alpha is required (the exponent from the stretched-exponential fit of P(x_NA)), "
                            "a finite number > 0", fn);
    int need_xpos = model == TSIM_FIT_POWER_LAW || model == TSIM_FIT_HERSCHEL_BULKLEY ||
                    model == TSIM_FIT_D2MIN_SMALL || model == TSIM_FIT_D2MIN_LARGE;
    pts P;
    int s = select_points(fn, xn, yn, x, y, n, o, need_xpos, &P, e);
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
    double covfree[TSIM_FIT_MAXP * TSIM_FIT_MAXP] = {0}, c[TSIM_FIT_MAXP], cc[TSIM_FIT_MAXP * TSIM_FIT_MAXP];
    int linear = 0, need_lm = 1;
    bctx bc = {0, 0};
    switch (model) {
    case TSIM_FIT_LINE:
        bc.kind = 0;
        if ((s = wlin(fn, &Q, 2, basis, &bc, c, cc, NULL, e))) break;
        p[0] = c[0]; p[1] = c[1];
        if (!P.logspace) { linear = 1; memcpy(covfree, cc, 4 * sizeof(double)); need_lm = 0; }
        break;
    case TSIM_FIT_POWER_LAW:
    case TSIM_FIT_D2MIN_SMALL: {
        /* both are a·x^beta; d2min_small has beta = Ng/2 - 1, Ng = 2(beta + 1) */
        int sm = model == TSIM_FIT_D2MIN_SMALL;
        double beta_fix = fixed[1] ? (sm ? 0.5 * fixv - 1 : fixv) : NAN, tb = sm ? 2.0 : 1.0;
        if (P.logspace) {
            if (fixed[1]) {
                bc.kind = 4; bc.e = beta_fix;
                if ((s = wlin(fn, &P, 1, basis, &bc, c, cc, NULL, e))) break;
                p[0] = exp(c[0]);
                covfree[0] = p[0] * p[0] * cc[0];
            } else {
                bc.kind = 3;
                if ((s = wlin(fn, &P, 2, basis, &bc, c, cc, NULL, e))) break;
                p[0] = exp(c[0]);
                p[1] = sm ? 2 * (c[1] + 1) : c[1];
                double t[2] = {p[0], tb};
                for (int a = 0; a < 2; a++)
                    for (int b = 0; b < 2; b++) covfree[a * 2 + b] = t[a] * t[b] * cc[a * 2 + b];
            }
            linear = 1; need_lm = 0;
        } else if (fixed[1]) {
            bc.kind = 1; bc.e = beta_fix;
            if ((s = wlin(fn, &P, 1, basis, &bc, c, cc, NULL, e))) break;
            p[0] = c[0];
            covfree[0] = cc[0];
            linear = 1; need_lm = 0;
        } else {
            /* initial guess: log-log line through the positive points */
            double a0 = 0, b0 = 0, s1 = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
            for (size_t i = 0; i < P.n; i++)
                if (P.y[i] > 0) {
                    double lx = log(P.x[i]), ly = log(P.y[i]);
                    s1++; sx += lx; sy += ly; sxx += lx * lx; sxy += lx * ly;
                }
            double det = s1 * sxx - sx * sx;
            if (s1 >= 2 && fabs(det) > 1e-300) { b0 = (s1 * sxy - sx * sy) / det; a0 = exp((sy - b0 * sx) / s1); }
            else { double m = 0; for (size_t i = 0; i < P.n; i++) m += P.y[i]; a0 = m / P.n; b0 = 0; }
            p[0] = a0;
            p[1] = sm ? 2 * (b0 + 1) : b0;
        }
        break;
    }
    case TSIM_FIT_HERSCHEL_BULKLEY:
        if (fixed[2]) {
            bc.kind = 2; bc.e = p[2];
            if ((s = wlin(fn, &Q, 2, basis, &bc, c, cc, NULL, e))) break;
            p[0] = c[0]; p[1] = c[1];
            if (!P.logspace) { linear = 1; memcpy(covfree, cc, 4 * sizeof(double)); need_lm = 0; }
        } else {
            /* grid over n of the linear solutions (in linear space), then LM */
            double best = INFINITY, pb[3] = {NAN, NAN, NAN};
            for (int k = 1; k <= 60; k++) {
                double nn = 0.05 * k, cs;
                bc.kind = 2; bc.e = nn;
                tsim_err e2;
                if (wlin(fn, &Q, 2, basis, &bc, c, cc, &cs, &e2)) continue;
                double pt[3] = {c[0], c[1], nn};
                double ch = P.logspace ? chi2_of(model, &P, pt) : cs;
                if (ch < best) { best = ch; memcpy(pb, pt, sizeof pb); }
            }
            if (!isfinite(best)) { s = tsim_err_set(e, TSIM_ESINGULAR, "%s: no initial guess (all rates equal?)", fn); break; }
            memcpy(p, pb, sizeof pb);
        }
        break;
    case TSIM_FIT_GAUSSIAN: {
        double sw = 0, swx = 0, ymax = -INFINITY;
        for (size_t i = 0; i < P.n; i++) {
            double w = P.y[i] > 0 ? P.y[i] : 0;
            sw += w; swx += w * P.x[i];
            if (P.y[i] > ymax) ymax = P.y[i];
        }
        if (!(sw > 0)) { s = tsim_err_set(e, TSIM_EINVAL, "%s: y must have positive values for a Gaussian", fn); break; }
        double m = swx / sw, v = 0;
        for (size_t i = 0; i < P.n; i++) {
            double w = P.y[i] > 0 ? P.y[i] : 0;
            v += w * (P.x[i] - m) * (P.x[i] - m);
        }
        v /= sw;
        if (!(v > 0)) v = 1e-6 * (fabs(m) + 1);
        p[0] = ymax; p[1] = m; p[2] = sqrt(v);
        break;
    }
    case TSIM_FIT_STRETCHED_EXP:
    case TSIM_FIT_D2MIN_LARGE: {
        int lg = model == TSIM_FIT_D2MIN_LARGE;
        double A, B;
        if (fixed[2]) {
            double ex = lg ? 0.5 * p[2] : p[2];
            if (P.logspace) {
                bc.kind = 5; bc.e = ex;
                if ((s = wlin(fn, &P, 2, basis, &bc, c, cc, NULL, e))) break;
                p[0] = exp(c[0]); p[1] = c[1];
                double t[2] = {p[0], 1};
                for (int a = 0; a < 2; a++)
                    for (int b = 0; b < 2; b++) covfree[a * 2 + b] = t[a] * t[b] * cc[a * 2 + b];
                linear = 1; need_lm = 0;
            } else if (stretched_init(&P, ex, &A, &B, NULL) == 0) {
                p[0] = A; p[1] = B;
            } else {
                double ym = 0, xm = 0;
                for (size_t i = 0; i < P.n; i++) { if (P.y[i] > ym) ym = P.y[i]; xm += fabs(P.x[i]); }
                xm /= P.n;
                p[0] = ym; p[1] = xm > 0 ? 1 / pow(xm, ex) : 1;
            }
        } else {
            double best = INFINITY;
            for (int k = 0; k <= 190; k++) {
                double al = 0.2 + 0.02 * k, ss;
                if (stretched_init(&P, al, &A, &B, &ss)) continue;
                double pt[3] = {A, B, al};
                double ch = P.logspace ? ss : chi2_of(model, &P, pt);
                if (ch < best) { best = ch; p[0] = A; p[1] = B; p[2] = al; }
            }
            if (!isfinite(best)) {
                double ym = 0, xm = 0;
                for (size_t i = 0; i < P.n; i++) { if (P.y[i] > ym) ym = P.y[i]; xm += fabs(P.x[i]); }
                xm /= P.n;
                p[0] = ym; p[2] = 1.5; p[1] = xm > 0 ? 1 / pow(xm, 1.5) : 1;
            }
        }
        break;
    }
    }
    if (!s && need_lm) s = run_lm(fn, model, &P, fixed, p, max_iter, covfree, &r->iterations, e);
    if (!s) {
        if (model == TSIM_FIT_GAUSSIAN) p[2] = fabs(p[2]);
        for (int k = 0; k < r->np; k++) r->fixed[k] = fixed[k];
        r->linear = linear;
        finish(r, &P, covfree);
    }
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
