/* tissue_state.h — the core's interface for saving and restoring a whole tissue
 * (used by src/io/checkpoint.c, which sees no field of the tissue itself).
 *
 * tsim_tissue_alloc_ is the one constructor of a tissue's storage (tissue.c): every
 * per-cell array allocated, zeroed, no types, no neighbour list.  A tsim_state_
 * lists the saved scalars in fixed-width types and points at the saved per-cell
 * arrays of one tissue; tsim_state_get_ fills it from a tissue (writing a
 * checkpoint), tsim_state_put_ takes the scalars back and rebuilds everything that
 * is derived from the saved state (reading one).  Not installed.
 */
#ifndef TSIM_TISSUE_STATE_H
#define TSIM_TISSUE_STATE_H
#include <stddef.h>
#include <stdint.h>

#include "tsim.h"

typedef struct tsim_state_ {
    int32_t n, ntypes;
    double L, strain, time;
    int64_t step;
    uint64_t seed;
    double skin, strain_at_build;
    int32_t nl_valid, sub_m, sub_policy, sub_valid, has_orient;
    double sub_dt, sub_limit;
    int64_t rebuilds;
    /* the tissue's own arrays (n cells; types: TSIM_MAX_TYPES slots) */
    tsim_celltype *types;
    double *pos;      /* 4n: x, y, z, R */
    int32_t *img;     /* 3n */
    uint16_t *species; /* n */
    double *disp;     /* 3n */
    double *orient;   /* 3n, NULL unless has_orient (tsim_state_orient_ allocates it) */
} tsim_state_;

tsim_tissue *tsim_tissue_alloc_(int n, tsim_err *e);           /* tissue.c */
/* The scalars of t and pointers to its arrays (writing: read them only). */
void tsim_state_get_(const tsim_tissue *t, tsim_state_ *s);
/* Allocate t's ABP directions (for a restore with has_orient); s->orient points at them. */
int tsim_state_orient_(tsim_tissue *t, tsim_state_ *s, tsim_err *e);
/* After the arrays were filled through s: check the saved values (types, species,
 * box, sub-stepping), take the scalars of s into t and rebuild what derives from
 * them (pair table, radii bounds, friction, the neighbour list if it was valid).
 * fn names the caller in messages. */
int tsim_state_put_(tsim_tissue *t, const tsim_state_ *s, const char *fn, tsim_err *e);
#endif
