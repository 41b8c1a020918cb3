/* gmm — 1D Gaussian mixtures by EM (exposed to Lua as tsim.fit.gmm).
 * Conventions of every analysis (units, array layout, errors): analysis.h; the
 * reference is docs/analysis.md. */
#ifndef TSIM_ANALYSIS_GMM_H
#define TSIM_ANALYSIS_GMM_H
#include "core/api.h"
#include <stddef.h>

#include "core/err.h"

/* ------------------------------------------------------------------------------------
 * Gaussian mixture (1D, EM).  With log = 1 the mixture is fitted to ln x (x > 0 required);
 * means and sds are then in ln units and the density in x is
 *   p(x) = Σ w_k N(ln x; m_k, s_k) / x.
 * loglik, bic, aic are of the fitted (transformed) data; loglik_data = loglik − Σ ln x_i
 * (log) is the log-likelihood of the original x.  bic = −2 loglik + (3K−1) ln n.
 * Several starts (k-means++-style seeding from a seeded RNG); the best loglik is kept.
 * Components are returned sorted by mean.
 * ---------------------------------------------------------------------------------- */
#define TSIM_GMM_MAXK 16
typedef struct tsim_gmm_opts {
    int k;               /* 1..TSIM_GMM_MAXK */
    int log;
    unsigned long seed;
    int n_starts;        /* 0 -> 10 */
    int max_iter;        /* 0 -> 2000 */
    double tol;          /* stop when |Δ loglik| per value < tol; 0 -> 1e-8 */
} tsim_gmm_opts;
TSIM_API void tsim_gmm_opts_init(tsim_gmm_opts *o);
typedef struct tsim_gmm {
    int k, log;
    double weights[TSIM_GMM_MAXK], means[TSIM_GMM_MAXK], sds[TSIM_GMM_MAXK];
    double loglik, loglik_data, bic, aic;
    size_t n;
    int iterations, converged;
} tsim_gmm;
TSIM_API int tsim_gmm_fit(const double *x, size_t n, const tsim_gmm_opts *o, tsim_gmm *g,
                 tsim_err *e);
/* Density at x in the original space (0 for x <= 0 when log). */
TSIM_API double tsim_gmm_density(const tsim_gmm *g, double x);

#endif
