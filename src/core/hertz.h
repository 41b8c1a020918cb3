/* hertz.h — the Hertz contact law, once (paper, Methods; docs/model.md).
 *
 * For a pair at overlap h = R_i + R_j − |r_ij| > 0:
 *   F   = p h^{3/2}          force magnitude (µN), along r̂_ij (from j to i)
 *   k   = dF/dh = 3/2 p √h   contact stiffness (µN/µm; stability number, integrate.c)
 *   U   = 2/5 p h^{5/2}      elastic energy (µN·µm)
 * with the pair prefactor p = c_ij / √(1/R_i + 1/R_j),
 *   c_ij = 1/(¾((1−ν_i²)/E_i + (1−ν_j²)/E_j))  (tissue.c: the pair table).
 *
 * Every scalar use in the core calls these functions (force.c; the list build in
 * neighbour.c stores p per listed pair).  The AVX-512 force kernel (force.c,
 * slice_avx512_) calls tsim_hertz8_ below, the vector twin of tsim_hertz: the same
 * IEEE operations in the same order (no FMA: -ffp-contract=off), so both give the
 * same bits lane by lane (tests/unit/test_hertz.c holds them equal).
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

#if defined(__AVX512F__) && defined(__AVX512VL__)
#include <immintrin.h>
/* The vector twin of tsim_hertz for the lanes in the contact mask c: F = p h √h
 * (0 in the other lanes), *k = 1.5 p √h (meaningful in the lanes of c only). */
static inline __attribute__((always_inline)) __m512d tsim_hertz8_(__mmask8 c, __m512d p, __m512d h, __m512d *k)
{
    const __m512d sh = _mm512_maskz_sqrt_pd(c, h);
    *k = _mm512_mul_pd(_mm512_mul_pd(_mm512_set1_pd(1.5), p), sh);
    return _mm512_maskz_mul_pd(c, _mm512_mul_pd(p, h), sh);
}
#endif
#endif
