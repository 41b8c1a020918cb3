/* fit — least-squares fits of the paper's model curves (GSL multifit_nlinear, or the
 * exact linear least squares where the model is linear in its free parameters).
 *
 * Models (parameters in order; "fixable" = may be held at opts.fixed):
 *   line              y = a + b x                          a, b
 *   power_law         y = a x^beta                         a, beta (fixable)        x > 0
 *   herschel_bulkley  σ = sigma0 + K γ̇^n                   sigma0, K, n (fixable)  γ̇ > 0
 *                     derived: tau_c = (K/sigma0)^(1/n) (s) with its delta-method se: the
 *                     inverse of the rate (sigma0/K)^(1/n) where K γ̇^n equals sigma0;
 *                     NaN when sigma0 <= 0 or K <= 0 (tau_c_note says which).
 *                     opts.nonnegative = 1 constrains sigma0 >= 0 (a minimum below 0 is
 *                     refitted with sigma0 held at 0: at_bound = 1, se(sigma0) NaN (no
 *                     symmetric error exists at a bound), upper = the one-sided bound:
 *                     the sigma0 > 0 where the profile χ² (K, n refitted) exceeds its
 *                     value at 0 by 1 (weighted) or by chi2_dof (unweighted: the errors
 *                     scaled by the residuals), ≈ an 84 % one-sided bound, and `warning`);
 *                     without it a negative sigma0 sets `warning`.
 *   gaussian          y = A exp(-(x-mean)²/(2 sd²))        A, mean, sd
 *   stretched_exp     y = A exp(-B |x|^alpha)              A, B, alpha (fixable)
 *   d2min_small       P = C1 x^(Ng/2 - 1)                  C1, Ng (fixable)         x > 0
 *   d2min_large       P = C2 exp(-D x^(alpha/2))           C2, D, alpha (REQUIRED fixed) x > 0
 *
 * Residuals: r_i = (f(x_i) - y_i)/s_i in linear space, or (ln f(x_i) - ln y_i)/(s_i/y_i)
 * when opts.logspace (y > 0 required).  s_i = opts.sigma[i] if given, else 1.
 * Standard errors: sqrt(diag((JᵀJ)⁻¹)) when sigma is given (absolute errors), else
 * scaled by sqrt(chi2/dof).  chi2 = Σ r_i², dof = n_used − n_free, chi2_dof = chi2/dof,
 * r2 = 1 − Σ r_i² / Σ ((Y_i − Ȳ)/s_i)² with Y the data in the fit space and Ȳ its
 * weighted mean.  Fixed parameters have se = 0.
 */
#ifndef TSIM_FIT_H
#define TSIM_FIT_H
#include "core/api.h"
#include <stddef.h>

#include "core/err.h"

#define TSIM_FIT_MAXP 4

enum {
    TSIM_FIT_LINE = 0,
    TSIM_FIT_POWER_LAW,
    TSIM_FIT_HERSCHEL_BULKLEY,
    TSIM_FIT_GAUSSIAN,
    TSIM_FIT_STRETCHED_EXP,
    TSIM_FIT_D2MIN_SMALL,
    TSIM_FIT_D2MIN_LARGE
};

typedef struct tsim_fit_opts {
    const double *sigma;  /* [n] per-point standard deviations (> 0), or NULL        */
    int logspace;         /* 1: fit ln y (see above)                                  */
    double fixed;         /* value of the fixable parameter; NaN: free (d2min_large: α) */
    double xmin, xmax;    /* only points with x in [xmin, xmax]; NaN: no bound        */
    int drop_nonpositive; /* logspace: skip points with y <= 0 instead of failing    */
    int max_iter;         /* 0 -> 500                                                  */
    int nonnegative;      /* 1: Herschel–Bulkley sigma0 >= 0 (other models: error)     */
} tsim_fit_opts;
TSIM_API void tsim_fit_opts_init(tsim_fit_opts *o);

typedef struct tsim_fit {
    int model;
    int np;                          /* number of parameters (incl. fixed)        */
    const char *name[TSIM_FIT_MAXP]; /* parameter names, e.g. "sigma0"            */
    double p[TSIM_FIT_MAXP], se[TSIM_FIT_MAXP];
    int fixed[TSIM_FIT_MAXP];
    double cov[TSIM_FIT_MAXP * TSIM_FIT_MAXP]; /* of all parameters (0 rows for fixed) */
    size_t n;                        /* points used                               */
    double chi2, dof, chi2_dof, r2;
    int logspace, weighted, iterations, linear; /* linear: solved in closed form  */
    double tau_c, tau_c_se;          /* Herschel–Bulkley only (else NaN)          */
    int at_bound;                    /* the nonnegative bound holds sigma0 at 0   */
    double upper;                    /* at_bound: one-sided upper bound of sigma0, else NaN */
    const char *warning;             /* static text, or NULL: e.g. sigma0 < 0     */
    const char *tau_c_note;          /* static text when tau_c is NaN (HB), or NULL */
} tsim_fit;

TSIM_API int tsim_fit_line(const double *x, const double *y, size_t n, const tsim_fit_opts *o,
                  tsim_fit *r, tsim_err *e);
TSIM_API int tsim_fit_power_law(const double *x, const double *y, size_t n, const tsim_fit_opts *o,
                       tsim_fit *r, tsim_err *e);
TSIM_API int tsim_fit_herschel_bulkley(const double *rate, const double *stress, size_t n,
                              const tsim_fit_opts *o, tsim_fit *r, tsim_err *e);
TSIM_API int tsim_fit_gaussian(const double *x, const double *y, size_t n, const tsim_fit_opts *o,
                      tsim_fit *r, tsim_err *e);
TSIM_API int tsim_fit_stretched_exp(const double *x, const double *y, size_t n,
                           const tsim_fit_opts *o, tsim_fit *r, tsim_err *e);
TSIM_API int tsim_fit_d2min_small(const double *x, const double *p, size_t n, const tsim_fit_opts *o,
                         tsim_fit *r, tsim_err *e);
TSIM_API int tsim_fit_d2min_large(const double *x, const double *p, size_t n, const tsim_fit_opts *o,
                         tsim_fit *r, tsim_err *e);

/* The fitted model at x (NaN if r is NULL). */
TSIM_API double tsim_fit_eval(const tsim_fit *r, double x);
/* The name of a model ("herschel_bulkley", ...). */
TSIM_API const char *tsim_fit_model_name(int model);
#endif
