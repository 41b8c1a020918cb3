/* nlist_impl.h — the neighbour list's private layout and the kernels over it
 * (neighbour.c builds it; force.c and integrate.c read it).  Not public.
 *
 * Layout: a full Verlet list (each cell sees all its neighbours) in sliced
 * ELLPACK form with slices of 8 rows (SELL-8).  Rows are cells in traversal
 * order (cell-list order, for memory locality), so row r is cell rowid[r]; a
 * slice g holds rows 8g..8g+7 as a column-major block of width gw[g]: entry k of
 * lane l is at gent[g][8k + l] (its neighbour's cell id) and gpref[g][8k + l]
 * (the Hertz prefactor c_ij / √(1/R_i + 1/R_j)).  Lanes past their row length
 * rlen[r] are padding and never read as contacts.
 *
 * Determinism: within a row the neighbours are sorted by cell id, and every
 * kernel adds a row's contributions one by one in that order (lane l of a SIMD
 * register accumulates row l sequentially), so a cell's force is the sum of its
 * contacts in increasing partner id whatever the traversal order, the skin, the
 * time of the last build or the number of threads.  Sums over cells (stress,
 * energy) are formed per row and then added in cell-id order.
 */
#ifndef TSIM_NLIST_IMPL_H
#define TSIM_NLIST_IMPL_H
#include <stdint.h>

#include "grid.h"
#include "neighbour.h"
#include "parallel.h"

#define TSIM_SLICE 8

/* The (x, y) columns of the last home column's stencil (one per build chunk). */
typedef struct stencil_cache {
    int col, n;
    double delta;
    int base[64];
    float ox[64], oy[64];
} stencil_cache;

typedef struct tsim_nlchunk {
    int32_t *ent;
    double *pref;
    long len, cap;      /* entries                                                   */
    int *qbuf;          /* row-build scratch                                         */
    long qcap;
    long pairs2;        /* real (non-padding) entries                                */
    double *rowp, *rowc; /* one row's 1/R and c_ij terms before the slice transpose   */
    int rowcap;
    stencil_cache sc;   /* the last home column's stencil columns                    */
} tsim_nlchunk;

typedef struct tsim_nldata {
    int n, ngroups;         /* rows; slices = ceil(n / 8)                             */
    int *rowid;             /* 8·ngroups: cell id of row r (−1: padding row)          */
    int *rslot;             /* 8·ngroups: sorted slot of row r                        */
    int *rlen;              /* 8·ngroups: row lengths                                 */
    int *gw;                /* ngroups: slice width                                   */
    int32_t **gent;         /* ngroups: slice entries                                 */
    double **gpref;         /* ngroups: slice prefactors                              */
    int nchunks;            /* storage chunks (one per thread of the last build)      */
    tsim_nlchunk *chunks;
    tsim_grid g;            /* cell grid of the last build (grid.h)                   */
    int *cellof;            /* n: grid cell of each cell id                           */
    float *fx, *fy, *fz, *fR; /* positions and radii sorted by cell (float: the       */
                            /* build's filter has a margin for the rounding)          */
    double *sinvR;          /* 1/R at each sorted slot                                */
    double *sia;            /* 1/α at each sorted slot (friction changes invalidate)  */
    int *sid;               /* cell id at each sorted slot                            */
    int *rowof;             /* n: row (= sorted slot) of each cell id                 */
    int32_t *ssp;           /* species at each sorted slot                            */
    double *spos;           /* 4n: positions (x, y, z, R) in slot order, copied at    */
                            /* each force call: the kernel's gathers stay local       */
    /* scratch */
    double *fscratch;       /* 3n: forces of tsim_stability_number                    */
    double *part;           /* 8n: per-row stress/energy partials                     */
} tsim_nldata;


/* force.c: forces at pos (stride 4) and LE offset delta into f (3n, id order).
 * If stab_dt > 0 also the stability number max_i dt·2/α_i Σ_j k_ij (returned,
 * its cell in *imax, −1 if 0); otherwise returns 0. */
double tsim_forces_stab_(tsim_tissue *t, const double *pos, double delta, double *f, double stab_dt,
                         int *imax);
/* The same at the current state (t->pos, δ(t)) and, in the same pass, the stress
 * of tsim_stress (the same bits) into s (Pa); *sn the stability number.  For the
 * stress control of tsim_advance.  Returns a TSIM_* status (the message in e). */
int tsim_forces_stab_stress_(tsim_tissue *t, double *f, double stab_dt, int *imax, double *sn, double s[6],
                             tsim_err *e);
/* The stiffest contact partner of cell i (argmax_j k_ij, first in id order), −1 if none. */
int tsim_stiffest_partner_(tsim_tissue *t, int i);
#endif
