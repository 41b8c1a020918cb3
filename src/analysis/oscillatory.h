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
 * Reported values are means over the cycles, standard errors sd/√cycles (NaN for one
 * cycle).  Quantities of a harmonic above H are NaN. */
#ifndef TSIM_OSCILLATORY_H
#define TSIM_OSCILLATORY_H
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
} tsim_osc_cycle;

typedef struct tsim_osc_opts {
    double period; /* T (s), > 0 */
    double skip;   /* cycles skipped at the start, >= 0 (may be fractional); default 1 */
    double start;  /* time of the start of the oscillation (s); NaN: time[0] */
} tsim_osc_opts;
void tsim_osc_opts_init(tsim_osc_opts *o);

typedef struct tsim_osc {
    tsim_osc_cycle mean, se; /* over the cycles */
    size_t ncycles;
    int nharm;               /* H */
    double omega;            /* 2π/T (1/s) */
} tsim_osc;

/* The number of whole cycles the series holds after skip (for sizing cycles[]). */
size_t tsim_oscillatory_count(const double *time, size_t n, const tsim_osc_opts *o);

/* cycles: [tsim_oscillatory_count(...)] per-cycle results, or NULL.  stress in any
 * unit (tsim: −σxy, Pa); strain dimensionless; time s, increasing. */
int tsim_oscillatory(const double *time, const double *strain, const double *stress, size_t n,
                     const tsim_osc_opts *o, tsim_osc *out, tsim_osc_cycle *cycles, tsim_err *e);
#endif
