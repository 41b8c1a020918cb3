/* grid.h — the cell grid of the neighbour-list build: its shape for a box and a
 * cut-off, the tiled numbering of its (x, y) columns, and the counting sort of cells
 * into it (grid.c).  Used by neighbour.c (every build) and tissue.c (the spatial
 * numbering of a new tissue), so both share one order.  Not public.
 *
 * Grid cells are numbered column by column, c = column(x, y)·m + z, so that a
 * stencil's z-range is a contiguous run of sorted slots; the (x, y) columns are
 * numbered in tiles of 4 × 4, so that rows traversed in slot order sweep the box
 * tile by tile and the neighbours they touch stay in cache (a slab of whole layers
 * would not fit the L2 cache beyond N ~ 1e5).  The tiles run along x within a row
 * of tiles, and the rows of tiles along y (the gradient): since shear moves cells
 * along x but not across y-layers, the cells of a slot range keep a contiguous range
 * of ids in a long run (docs/performance.md, "After a long shear"; x-major tiles lost
 * that within a strain of ~1). */
#ifndef TSIM_GRID_H
#define TSIM_GRID_H

typedef enum {
    TSIM_NL_CELLS = 0,      /* cell list (m >= 3 grid cells per edge) + Verlet list         */
    TSIM_NL_ALL_PAIRS = 1,  /* one grid cell: all pairs, minimum image                      */
    TSIM_NL_MULTI_IMAGE = 2 /* box below two cut-offs: all pairs over several images (brute) */
} tsim_nl_mode;

typedef struct tsim_grid {
    int m, k;             /* grid cells per edge; stencil ±k cells                      */
    long ncell, ncell_cap;
    int *cstart;          /* ncell + 1: first sorted slot of each grid cell              */
    int *colidx, *colx, *coly; /* (x, y) column numbering (tiles), and its inverse       */
    int ncol_m;           /* m of the column tables                                      */
} tsim_grid;

/* The mode and grid (*m cells per edge, stencil ±*k) for a cubic box of edge L and
 * cut-off rc (the new tissue's spatial numbering always uses this one; a list build
 * may take ±1 cells of edge >= rc instead when its kernel's filter prefers long runs:
 * kernels.h, stencil_reach): cells of edge >= rc with ±1, or >= rc/2 with ±2 when that gives at
 * least 7 per edge (2.5× less stencil volume). */
tsim_nl_mode tsim_grid_shape_(double L, double rc, int *m, int *k);
/* Counting sort of n cells (pos stride 4, wrapped into [0, L)) into g's m³ cells,
 * ids ascending within a cell: cellof[i], g->cstart, sid[slot] = id.  Allocates the
 * grid's tables on first use (or when m grows); returns 0 or −1 (out of memory). */
int tsim_grid_sort_(tsim_grid *g, int m, int k, const double *pos, int n, double L, int *cellof, int *sid);
void tsim_grid_free_(tsim_grid *g);
/* The slot order of a build with cut-off rc: order[s] = id at slot s (the identity
 * unless the box holds a cell list).  Returns 0 or −1 (out of memory). */
int tsim_grid_order_(const double *pos, int n, double L, double rc, int *order);
#endif
