/* minimage.h — the Lees–Edwards minimum image, once (docs/model.md, "Image rule").
 *
 * Flow x, gradient y: the image of the box one period up in y sits at +δ in x.
 * For d = r_i − r_j:
 *   n_y = round(d_y/L_y); d_y −= n_y L_y; d_x −= n_y δ;
 *   n_x = round(d_x/L_x); d_x −= n_x L_x;  n_z = round(d_z/L_z); d_z −= n_z L_z,
 * so the image vector taken off is (n_x L_x + n_y δ, n_y L_y, n_z L_z).  round is
 * tsim_image_round: nearest integer, ties to even (nearbyint in the default rounding
 * mode), of d·(1/L).  The result is unique while the true separation is below half
 * the box's smallest width, so the rounding of an exact tie (a separation of exactly
 * L/2) is a convention; this is the one used everywhere (the engine: force.c,
 * geometry.c; the analyses: pairs.c).  The neighbour list's build filter applies
 * the same rule in float (tsim_le_min_image_f: the scalar reference,
 * kernels_scalar.c; its vector form, kernels.c) with a safety margin.
 */
#ifndef TSIM_MINIMAGE_H
#define TSIM_MINIMAGE_H
#include <math.h>
#include <stddef.h>

/* The image count for u = d/L: nearest integer, ties to even. */
static inline double tsim_image_round(double u) { return nearbyint(u); }

/* d[0..2] = r_i − r_j becomes its minimum image in the box of edges L[0..2]
 * (invL[a] = 1/L[a]) with the Lees–Edwards offset delta (µm; 0: a plain box).
 * n (may be NULL) receives the image counts (n_x, n_y, n_z). */
static inline void tsim_le_min_image(double d[3], const double L[3], const double invL[3], double delta,
                                     double n[3])
{
    const double ny = tsim_image_round(d[1] * invL[1]);
    d[1] -= ny * L[1];
    d[0] -= ny * delta;
    const double nx = tsim_image_round(d[0] * invL[0]);
    d[0] -= nx * L[0];
    const double nz = tsim_image_round(d[2] * invL[2]);
    d[2] -= nz * L[2];
    if (n) { n[0] = nx; n[1] = ny; n[2] = nz; }
}

/* Minimum-image separation r_i - r_j under Lees–Edwards in the cubic box (edge L,
 * invL = 1/L): tsim_le_min_image above, the one image rule.  Valid for any
 * positions (wrapped or not) as long as the true separation is below L/2. */
static inline void tsim_min_image_(double *dx, double *dy, double *dz, double L, double invL,
                                   double delta)
{
    const double Lv[3] = {L, L, L}, iv[3] = {invL, invL, invL};
    double d[3] = {*dx, *dy, *dz};
    tsim_le_min_image(d, Lv, iv, delta, NULL);
    *dx = d[0];
    *dy = d[1];
    *dz = d[2];
}

/* The same rule in float for a cubic box of edge L (the list build's filter). */
static inline void tsim_le_min_image_f(float *dx, float *dy, float *dz, float L, float invL, float delta)
{
    const float ny = nearbyintf(*dy * invL);
    *dy = *dy - ny * L;
    *dx = *dx - ny * delta;
    *dx = *dx - nearbyintf(*dx * invL) * L;
    *dz = *dz - nearbyintf(*dz * invL) * L;
}
#endif
