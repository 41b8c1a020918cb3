/* neighbour.h — the neighbour list's entry points for the rest of the core
 * (neighbour.c; its layout and kernels: nlist_impl.h).  Not public.
 *
 * Direction: tissue.c uses the list (free, invalidate, the spatial order of a new
 * tissue); neighbour.c reads the tissue's fields (tissue_impl.h) and calls nothing
 * in tissue.c.  This header needs only the types (struct tsim_nlist, tsim_tissue). */
#ifndef TSIM_NEIGHBOUR_H
#define TSIM_NEIGHBOUR_H
#include "tsim.h"

struct tsim_nlist;

int tsim_nlist_ensure_(tsim_tissue *t, tsim_err *e);
void tsim_nlist_free_(struct tsim_nlist *nl);
void tsim_nlist_invalidate_(tsim_tissue *t);
int tsim_nlist_needs_rebuild_(const tsim_tissue *t, double extra_disp);
/* after a restore (checkpoint.c): rebuild with the margin of the saved state */
int tsim_nlist_resume_(tsim_tissue *t, tsim_err *e);
/* the list's slot order of the cells: order[s] = id at slot s (tissue.c numbers a
 * new tissue's cells in it, so that cells close in space are close in memory) */
int tsim_nlist_spatial_order_(tsim_tissue *t, int *order, tsim_err *e);
#endif
