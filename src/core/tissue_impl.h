/* tissue_impl.h — the tissue's internal layout, shared by the core's own files
 * (tissue.c, tissue_state.c, neighbour.c, force.c, integrate.c, relax.c; src/io/checkpoint.c
 * goes through tissue_state.h).  Not part
 * of the public interface.
 *
 * Memory layout (bytes per cell, always present): pos 32 (x, y, z, R), img 12,
 * species 2, inv_alpha 8, force 24, disp 24 (non-affine displacement since the
 * last neighbour-list build), plus the neighbour list (4 + 8 bytes per listed
 * neighbour, full list, padded to slices of 8 rows; nlist_impl.h) and the cell
 * list scratch of its build (~40).  Only ABP scenes carry orient (24)
 * and Heun runs carry a predictor copy (pos2 32 + force2 24).
 */
#ifndef TSIM_TISSUE_IMPL_H
#define TSIM_TISSUE_IMPL_H
#include <math.h>
#include <stdint.h>

#include "minimage.h"
#include "neighbour.h"
#include "tsim.h"
#include "tissue_state.h"

struct tsim_tissue {
    int n;
    double L, invL;
    double strain;     /* accumulated γ                                               */
    double time;
    long step;
    uint64_t seed;
    double Rmax, Rmean;

    double *pos;       /* 4n: x, y, z, R (wrapped into [0,L))                         */
    int32_t *img;      /* 3n image counts (see tsim_tissue_unwrapped)                 */
    uint16_t *species; /* n                                                           */
    double *inv_alpha; /* n: 1/(6π η_i R_i)                                           */
    double *force;     /* 3n scratch                                                  */
    double *disp;      /* 3n non-affine displacement since the last list build        */
    double *orient;    /* 3n ABP directions, NULL unless a type has v0 > 0            */
    double *pos2, *force2; /* Heun predictor scratch, NULL until first Heun step     */

    int ntypes;
    tsim_celltype types[TSIM_MAX_TYPES];
    double pair_c[TSIM_MAX_TYPES * TSIM_MAX_TYPES]; /* 1/(3/4 (κ_a + κ_b)), κ=(1-ν²)/E */
    int any_abp;       /* some type has v0 > 0                                        */

    tsim_nlist nl;
    /* sub-stepping state: persists across tsim_advance calls (and checkpoints) so
     * results do not depend on how a run is cut into calls */
    int sub_m;            /* current sub-steps per step (>= 1)                         */
    double sub_dt, sub_limit;
    int sub_policy, sub_valid;
};

/* Lees–Edwards offset δ = γL mod L in [0, L). */
static inline double tsim_le_offset_(const tsim_tissue *t)
{
    double d = fmod(t->strain * t->L, t->L);
    if (d < 0) d += t->L;
    return d;
}

/* Internal helpers of tissue.c and force.c.  The neighbour list's entry points are
 * in neighbour.h. */
void tsim_compute_forces_(tsim_tissue *t, const double *pos, double delta, double *f); /* force.c */
void tsim_refresh_friction_(tsim_tissue *t);               /* tissue.c */
void tsim_refresh_pair_table_(tsim_tissue *t);             /* tissue.c */
void tsim_refresh_radius_stats_(tsim_tissue *t);           /* tissue.c: Rmax, Rmean */
void tsim_wrap_cell_(tsim_tissue *t, int i);               /* tissue.c */
#endif
