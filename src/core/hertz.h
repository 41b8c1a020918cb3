/* hertz.h — the Hertz contact law, once (paper, Methods; docs/model.md).
 *
 * For a pair at overlap h = R_i + R_j − |r_ij| > 0:
 *   F   = p h^{3/2}          force magnitude (µN), along r̂_ij (from j to i)
 *   k   = dF/dh = 3/2 p √h   contact stiffness (µN/µm; stability number, integrate.c)
 *   U   = 2/5 p h^{5/2}      elastic energy (µN·µm)
 * with the pair prefactor p = c_ij / √(1/R_i + 1/R_j),
 *   c_ij = 1/(¾((1−ν_i²)/E_i + (1−ν_j²)/E_j))  (tissue.c: the pair table).
 *
 * Every scalar use in the core calls these functions (force.c, kernels_scalar.c; the
 * list build in neighbour.c stores p per listed pair).  The vector force kernel
 * (kernels.c, rows_force) writes the same IEEE operations in the same order per lane
 * (F = (p h) √h, k = (1.5 p) √h; no FMA: -ffp-contract=off), so every target gives
 * the same bits (tests/unit/test_perfpaths.c holds them equal).
 */
#ifndef TSIM_HERTZ_H
#define TSIM_HERTZ_H
#include <math.h>

/* p = c / √(1/R_i + 1/R_j) (c from the pair table, radii in µm); _inv takes 1/R_i, 1/R_j. */
static inline double tsim_hertz_pref_inv(double c, double invRi, double invRj)
{
    return c / sqrt(invRi + invRj);
}
static inline double tsim_hertz_pref(double c, double Ri, double Rj)
{
    return tsim_hertz_pref_inv(c, 1 / Ri, 1 / Rj);
}

/* The force magnitude F = p h √h at overlap h >= 0 with prefactor p; also the
 * stiffness k = 1.5 p √h and the energy U = 0.4 p h h √h when the pointer is not
 * NULL (inlined: unused outputs cost nothing). */
static inline double tsim_hertz(double p, double h, double *k, double *u)
{
    const double sh = sqrt(h);
    if (k) *k = 1.5 * p * sh;
    if (u) *u = 0.4 * p * h * h * sh;
    return p * h * sh;
}

#endif
