/* bond_order — Steinhardt bond-orientational order (Steinhardt, Nelson, Ronchetti
 * 1983) of a 3D configuration in a periodic box with the Lees–Edwards image rule
 * (core/minimage.h).  Plain C, no Lua.
 *
 * Bonds: each cell i to its k nearest cells (default 12; minimum images, so the box's
 * smallest edge must exceed twice the k-th neighbour distance for the bonds to be
 * unique).  For a bond of direction r̂, Y_lm(r̂) the spherical harmonics:
 *     q_lm(i) = (1/k) Σ_{j ∈ N(i)} Y_lm(r̂_ij),
 *     q_l(i)  = √(4π/(2l+1) Σ_m |q_lm(i)|²)                (local; q6 is their mean)
 *     Q_lm    = (1/(N k)) Σ_i Σ_{j ∈ N(i)} Y_lm(r̂_ij),
 *     Q_l     = √(4π/(2l+1) Σ_m |Q_lm|²)                   (global)
 * Closed forms: fcc (k = 12) q4 = Q4 = 0.19094, q6 = Q6 = 0.57452; bcc (k = 8)
 * q4 = 0.50918, q6 = 0.62854; an ideal gas ⟨q_l²⟩ = 1/k (the k directions are
 * independent and uniform) and Q_l → 0 as 1/√N. */
#ifndef TSIM_BOND_ORDER_H
#define TSIM_BOND_ORDER_H
#include "core/api.h"
#include <stddef.h>

#include "core/err.h"

#define TSIM_BOND_KMAX 64

typedef struct tsim_bond_order_result {
    double q4, q6;   /* mean local q_l over the cells */
    double q4_se, q6_se; /* sd/√N of the local values (cells are not independent: a guide) */
    double Q4, Q6;   /* global */
    double q6_sq;    /* mean of q6² over the cells (1/k for an ideal gas) */
    int k;
} tsim_bond_order_result;

/* pos: [3n] (x, y, z per cell, µm); box: edges [3] (> 0); offset: Lees–Edwards δ (µm);
 * k: neighbours per cell, 1 … min(TSIM_BOND_KMAX, n − 1) */
TSIM_API int tsim_bond_order(const double *pos, size_t n, const double box[3], double offset, int k, tsim_bond_order_result *out,
                    tsim_err *e);
#endif
