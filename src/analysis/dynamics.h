/* dynamics — MSD with the affine part removed, F_s(k,t), D and τ_α (paper Appendix E).
 * Conventions of every analysis (units, array layout, errors): analysis.h; the
 * reference is docs/analysis.md. */
#ifndef TSIM_ANALYSIS_DYNAMICS_H
#define TSIM_ANALYSIS_DYNAMICS_H
#include "core/api.h"
#include <stddef.h>

#include "core/err.h"

/* ------------------------------------------------------------------------------------
 * Dynamics: MSD with the affine part removed, F_s(k,t), D, τ_α (paper Appendix E).
 * Displacement of cell i from frame a to frame b:
 *   Δr_i = r_i(t_b) − r_i(t_a) − γ̇ ∫_{t_a}^{t_b} y_i dt x̂,
 * with the integral by the trapezoid rule over the frames between a and b, and y_i the
 * y of the (unwrapped) frames unless a separate y history is given.
 * Lags: origin_stride = 0 -> the only origin is frame 0, lag k is frame k, lag_t[k] =
 * t[k] − t[0]; origin_stride = s > 0 -> origins 0, s, 2s, ... and every lag k uses all
 * origins a with a + k < nframes (the times must then be equally spaced, rel. 1e-6),
 * lag_t[k] = t[k] − t[0].  MSD is the mean over cells and origins of |Δr|².
 * ---------------------------------------------------------------------------------- */
typedef struct tsim_traj {
    const double *pos;    /* [nframes][n][dim], µm, unwrapped */
    size_t nframes, n;
    int dim;
    const double *t;      /* [nframes] s, strictly increasing; NULL -> 0, 1, 2, ... */
    double shear_rate;    /* 1/s; 0 -> no affine correction */
    const double *y;      /* [nframes][n] µm or NULL (use pos y) */
    size_t origin_stride; /* see above */
} tsim_traj;
/* lag_t, msd: [nframes]; msd_comp: [nframes*dim] or NULL; count: [nframes] samples or NULL */
TSIM_API int tsim_msd(const tsim_traj *tr, double *lag_t, double *msd, double *msd_comp,
             double *count, tsim_err *e);
/* F_s(k, lag) = mean over cells and origins of the direction average of exp(−i k·Δr):
 * mode 0 ("sphere"): the exact isotropic average, sin(k|Δr|)/(k|Δr|) in 3D, J0(k|Δr|) in 2D;
 * mode 1 ("axes"): mean over the dim coordinate axes of cos(k Δr_c).  k in 1/µm. */
enum { TSIM_ISF_SPHERE = 0, TSIM_ISF_AXES = 1 };
TSIM_API int tsim_isf(const tsim_traj *tr, double k, int mode, double *lag_t, double *fs,
             tsim_err *e);
/* D from the long-time slope: least-squares line msd = a + s t over t in [t_lo, t_hi]
 * (NaN: t_lo = half the last time, t_hi = the last time); D = s / (2 dim).  µm²/s. */
TSIM_API int tsim_diffusion(const double *t, const double *msd, size_t n, int dim, double t_lo,
                   double t_hi, double *D, double *D_se, double *intercept, tsim_err *e);
/* τ_α: the first time at which fs drops to `level` (NaN -> 1/e), by linear interpolation
 * between the bracketing samples.  TSIM_ENOCONV (τ = NaN) if it never does. */
TSIM_API int tsim_tau_alpha(const double *t, const double *fs, size_t n, double level, double *tau,
                   tsim_err *e);

#endif
