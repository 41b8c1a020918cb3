/* oscillatory — moduli and harmonics of an oscillatory shear test (SAOS/LAOS) from any
 * sampled series (a tsim run or a rheometer's data).  Plain C, no Lua.
 *
 * Cycles: windows [t_s, t_s + T) with t_s = start + (skip + k)·T, k = 0, 1, …, kept
 * while the series reaches t_s + T (a partial last cycle is dropped).  In each cycle the
 * strain and the stress are fitted by least squares (exact for any sampling, uniform or
 * not) with a constant and the harmonics j = 1 … H, H = min(9, (m − 1)/2) for the
 * smallest sample count m of the cycles used:
 *     γ(t) = c + Σ_j a_j sin(jωτ) + b_j cos(jωτ),  τ = t − t_s,  ω = 2π/T.
 * The strain's first harmonic gives γ0 and its phase φ (γ ≈ γ0 sin(ωτ + φ)); the stress
 * harmonics are taken in that phase, θ = ωτ + φ:
 *     σ(t) = γ0 Σ_n [G′_n sin(nθ) + G″_n cos(nθ)]        (Ewoldt, Hosoi, McKinley 2008)
 * storage = G′_1, loss = G″_1, modulus = |G*_1|, tan_delta = G″_1/G′_1,
 * harmonics I_n/I_1 = |G*_n|/|G*_1| (n = 3, 5, 7), Chebyshev coefficients
 * e_n = G′_n (−1)^((n−1)/2) (stress units) and v_n = G″_n/ω (stress units × s), and
 *     GM = Σ n G′_n,  GL = Σ G′_n (−1)^((n−1)/2),
 *     ηM = (1/ω) Σ n G″_n (−1)^((n−1)/2),  ηL = (1/ω) Σ G″_n      (odd n ≤ H).
 * detrend = 1 adds a term linear in τ to both fits (H then min(9, (m − 2)/2)): a strain
 * that drifts within a cycle (creep under stress control) would otherwise leak into the
 * first harmonic's phase.
 *
 * Means and errors.  Quantities linear in the harmonics (G′_n, G″_n, e_n, v_n, GM, GL,
 * ηM, ηL, γ0) are means over the cycles.  Ratios are taken of the means, never averaged:
 * modulus = |Ḡ*_1|, tan_delta = Ḡ″_1/Ḡ′_1 and I_n/I_1 = |Ḡ*_n|/|Ḡ*_1| from the mean
 * complex harmonics (Ḡ: mean over cycles).  Standard errors: sd/√cycles for the means;
 * for a ratio f(x̄) the delta method, se² = Σ_k (∇f·(x_k − x̄))² / (K (K − 1)) over the
 * per-cycle vectors x_k (the covariances of the parts included).  One cycle: NaN.
 * Quantities of a harmonic above H are NaN.
 *
 * Noise floor: the even harmonics n = 2, 4 (zero for a material symmetric under γ → −γ,
 * so what remains is noise and start-up transient), floor = rms of Ī_2/Ī_1 and Ī_4/Ī_1
 * (of those fitted).  I_n/I_1 below 2·floor is marked unresolved (resolved[q] = 0).
 *
 * Per-cycle trend: the least-squares slope of the cycles' G′_1 and G″_1 against the
 * cycle index, with its standard error from the residuals (K ≥ 3); `drifting` when
 * either |slope| > t·se, t the two-sided 5 % quantile of Student's t with K − 2 degrees
 * of freedom (12.7 for 3 cycles, 2.31 for 10): the cycles are not stationary. */
#ifndef TSIM_OSCILLATORY_H
#define TSIM_OSCILLATORY_H
#include "core/api.h"
#include <stddef.h>

#include "core/err.h"

#define TSIM_OSC_NODD 4 /* odd harmonics n = 1, 3, 5, 7: index (n − 1)/2 */

/* one cycle; every member a double, so that means and errors are taken member-wise */
typedef struct tsim_osc_cycle {
    double start;        /* t_s (s) */
    double samples;      /* samples in the cycle */
    double amplitude;    /* γ0 */
    double phase;        /* φ of the strain (rad) */
    double storage, loss, modulus, tan_delta;
    double Gp[TSIM_OSC_NODD], Gpp[TSIM_OSC_NODD]; /* G′_n, G″_n, n = 1, 3, 5, 7 */
    double harmonics[TSIM_OSC_NODD];             /* I_n/I_1 (1 for n = 1) */
    double e[TSIM_OSC_NODD], v[TSIM_OSC_NODD];
    double GM, GL, etaM, etaL;
    double Gp_even[2], Gpp_even[2];              /* G′_n, G″_n, n = 2, 4 (noise floor) */
} tsim_osc_cycle;

typedef struct tsim_osc_opts {
    double period; /* T (s), > 0 */
    double skip;   /* cycles skipped at the start, >= 0 (may be fractional); default 1 */
    double start;  /* time of the start of the oscillation (s); NaN: time[0] */
    int detrend;   /* 1: a linear term per cycle in both fits (a drifting strain, e.g. under stress control) */
} tsim_osc_opts;
TSIM_API void tsim_osc_opts_init(tsim_osc_opts *o);

typedef struct tsim_osc {
    tsim_osc_cycle mean, se; /* over the cycles */
    size_t ncycles;
    int nharm;               /* H */
    double omega;            /* 2π/T (1/s) */
    double even[2];          /* Ī_2/Ī_1, Ī_4/Ī_1 from the mean harmonics (NaN: not fitted) */
    double floor;            /* rms of even[] (NaN when neither is fitted) */
    int resolved[TSIM_OSC_NODD]; /* I_n/I_1 >= 2 floor (1 for n = 1; 0 when not fitted) */
    double trend[2], trend_se[2]; /* slope of G′_1, G″_1 per cycle (Pa per cycle), K >= 3 */
    int drifting;            /* |trend| > 2 trend_se for G′_1 or G″_1 */
} tsim_osc;

/* The number of whole cycles the series holds after skip (for sizing cycles[]). */
TSIM_API size_t tsim_oscillatory_count(const double *time, size_t n, const tsim_osc_opts *o);

/* cycles: [tsim_oscillatory_count(...)] per-cycle results, or NULL.  stress in any
 * unit (tsim: −σxy, Pa); strain dimensionless; time s, increasing. */
TSIM_API int tsim_oscillatory(const double *time, const double *strain, const double *stress, size_t n,
                     const tsim_osc_opts *o, tsim_osc *out, tsim_osc_cycle *cycles, tsim_err *e);
#endif
