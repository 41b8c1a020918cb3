/* neighbour.h — the neighbour list: its state, its narrow input and its entry points
 * (neighbour.c builds it; its layout and the kernels over it: nlist_impl.h; its
 * grid: grid.h).  Not public.
 *
 * Direction: neighbour.c knows nothing of the tissue — it builds from a
 * tsim_nl_input (positions, species, pair constants, inverse friction, box, offset,
 * strain, the displacement bookkeeping) — and tissue_impl.h embeds the list's state.
 * The tissue-level calls (make the list valid for a tissue, resume after a restore)
 * are nlist_tissue.c, which fills the input from the tissue.  tissue.c numbers a new
 * tissue's cells with the grid's order (grid.h), not by building a list. */
#ifndef TSIM_NEIGHBOUR_H
#define TSIM_NEIGHBOUR_H
#include <stdint.h>

#include "grid.h"
#include "tsim.h"

typedef struct tsim_nlist {
    tsim_nl_mode mode; /* grid.h: cell list, all pairs, or all pairs over several images */
    int valid;         /* 0: must rebuild before next use                            */
    double skin, rc;   /* rc = 2 Rmax + skin (cell size); pair (i,j) is listed when  */
                       /* |r_ij| < R_i + R_j + skin                                  */
    double strain_at_build;
    long rebuilds;
    long pairs;        /* listed pairs i < j                                         */
    struct tsim_nldata *d; /* the list itself (sliced ELLPACK), nlist_impl.h        */
} tsim_nlist;

/* What a build reads (and the displacement it resets): no tissue. */
typedef struct tsim_nl_input {
    int n;
    double L, invL, Rmax;   /* cubic box; largest radius                                */
    double strain, delta;   /* accumulated γ and the Lees–Edwards offset δ              */
    const double *pos;      /* 4n: x, y, z, R, wrapped into [0, L)                       */
    const uint16_t *species;
    const double *pair_c;   /* TSIM_MAX_TYPES²: c_ab of the Hertz law (hertz.h)          */
    const double *inv_alpha; /* n: 1/α_i                                                 */
    double *disp;           /* 3n: non-affine displacement since the build (reset by it) */
} tsim_nl_input;

/* Build the list for `in` (expand > 0: after a restore, list every pair within
 * R_i + R_j + skin + expand and keep disp and strain_at_build, so that the rebuild
 * schedule of the interrupted run continues unchanged). */
int tsim_nlist_build_(tsim_nlist *nl, const tsim_nl_input *in, double expand, tsim_err *e);
/* Must the list be rebuilt, with max_i |disp_i|² = maxd2 and an extra displacement
 * still to come (µm)?  (docs/model.md §neighbour list) */
int tsim_nlist_stale_(const tsim_nlist *nl, double strain, double maxd2, double extra);
double tsim_nlist_max_disp2_(const double *disp, int n);
void tsim_nlist_free_(tsim_nlist *nl);

/* nlist_tissue.c: the same for a tissue */
int tsim_nlist_ensure_(tsim_tissue *t, tsim_err *e);
/* the same with a known max_i |disp_i|² (from the integrator's update) */
int tsim_nlist_ensure_known_(tsim_tissue *t, double maxd2, tsim_err *e);
void tsim_nlist_invalidate_(tsim_tissue *t);
int tsim_nlist_needs_rebuild_(const tsim_tissue *t, double extra_disp);
/* after a restore (checkpoint.c): rebuild with the margin of the saved state */
int tsim_nlist_resume_(tsim_tissue *t, tsim_err *e);
#endif
