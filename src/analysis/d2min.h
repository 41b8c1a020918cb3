/* d2min — Falk–Langer D²min and the non-affine displacement from the best local
 * affine map J = Y X⁻¹ (paper: Methods).
 * Conventions of every analysis (units, array layout, errors): analysis.h; the
 * reference is docs/analysis.md. */
#ifndef TSIM_ANALYSIS_D2MIN_H
#define TSIM_ANALYSIS_D2MIN_H
#include "core/api.h"
#include <stddef.h>

#include "core/err.h"
#include "pairs.h"

/* ------------------------------------------------------------------------------------
 * D²min (Falk–Langer), normalised by the neighbour count NN(j) as in the paper:
 *   neighbours i of j: |Δr_ref| < cutoff in the reference state;
 *   X = Σ Δr_ref ⊗ Δr_ref, Y = Σ Δr_cur ⊗ Δr_ref, J = Y X⁻¹,
 *   D²min_j = (1/NN) Σ |Δr_cur − J Δr_ref|²            (µm²)
 *   u_j^NA  = −(1/NN) Σ (Δr_cur − J Δr_ref)
 *           = (cur_j − c̄) − J (ref_j − r̄),  c̄, r̄ the neighbours' centroids (µm).
 * Positions are UNWRAPPED (continuous trajectories).  When periodic, Δr_ref is the
 * minimum image in the reference frame and Δr_cur the same image carried to the
 * current frame: Δr_cur = (cur_i − cur_j) − shift_ref − s_y·strain·L_y x̂, where strain is
 * the shear strain accumulated between the two frames (0 if the box is not sheared).
 * ---------------------------------------------------------------------------------- */
typedef struct tsim_d2min_opts {
    tsim_geom geom;      /* dim, periodic, box, offset (of the reference frame) */
    double cutoff;       /* µm; <= 0 or NaN: the first minimum of g(r) of ref */
    double strain;       /* shear strain from ref to cur (periodic only); default 0 */
    int min_neighbours;  /* fewer -> invalid; default (0) dim + 1; must be >= dim */
    double max_cond;     /* condition number of X above which the cell is invalid; 0 -> 1e8 */
} tsim_d2min_opts;
TSIM_API void tsim_d2min_opts_init(tsim_d2min_opts *o, int dim);

typedef struct tsim_d2min_out {
    double *d2min;      /* [n] µm²; NaN where invalid (required)           */
    double *J;          /* [n*dim*dim] row-major J per cell, NaN if invalid, or NULL */
    double *nonaffine;  /* [n*dim] u^NA per cell (µm), NaN if invalid, or NULL */
    int *valid;         /* [n] 1/0, or NULL                                 */
    int *neighbours;    /* [n] NN(j), or NULL                               */
    double cutoff;      /* set on return: the cutoff used (µm)              */
    int cutoff_from_rdf;/* set on return: 1 if cutoff came from g(r)        */
    size_t n_valid;     /* set on return                                    */
} tsim_d2min_out;
TSIM_API int tsim_d2min(const double *ref, const double *cur, size_t n, const tsim_d2min_opts *o,
               tsim_d2min_out *out, tsim_err *e);

#endif
