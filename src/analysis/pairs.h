/* pairs — the neighbour (pair) search the analyses share: geometry (open or periodic
 * with a Lees–Edwards offset), the cell list and the minimum image (core/minimage.h).
 * Conventions of every analysis (units, array layout, errors): analysis.h; the
 * reference is docs/analysis.md. */
#ifndef TSIM_ANALYSIS_PAIRS_H
#define TSIM_ANALYSIS_PAIRS_H
#include "core/api.h"
#include <stddef.h>

#include "core/err.h"

/* ------------------------------------------------------------------------------------
 * Geometry shared by the neighbour-based analyses (D²min, g(r)).
 *   periodic = 0: open space (no images).
 *   periodic = 1: orthogonal periodic box of edges box[0..dim-1] (µm), optionally with
 *   a Lees–Edwards offset: the image of a cell at y + L_y sits at x + offset (µm).
 *   The minimum image is: s_y = round(dy/L_y); dy -= s_y L_y; dx -= s_y offset;
 *   s_x = round(dx/L_x); dx -= s_x L_x; s_z likewise (tsim_le_min_image of
 *   core/minimage.h, the engine's rule: round = nearest, ties to even).  A tie
 *   (|d_a| = L_a/2) never decides a reported pair: the search needs rc below half
 *   the smallest width, so such a pair lies beyond rc in either image.
 * ---------------------------------------------------------------------------------- */
typedef struct tsim_geom {
    int dim;        /* 2 or 3 */
    int periodic;   /* 0 or 1 */
    double box[3];  /* µm, > 0 when periodic (box[2] unused in 2D) */
    double offset;  /* µm, Lees–Edwards offset (flow x, gradient y); 0 for a plain box */
} tsim_geom;

/* For each cell j (0..n-1, in order) report every other cell i with |r_i - r_j| < rc
 * (minimum image when periodic): fn(j, i, d, shift, ctx) with d = r_i - r_j (image
 * chosen) and shift the image vector subtracted from r_i - r_j (zero when open).
 * A cell list makes this O(n).  rc must be > 0 and, when periodic, smaller than half
 * the smallest perpendicular width of the (sheared) cell.  fn returns 0 to continue,
 * non-zero to stop (that value is returned). */
typedef int (*tsim_pair_fn)(size_t j, size_t i, const double *d, const double *shift,
                            void *ctx);
TSIM_API int tsim_neighbours_foreach(const double *pos, size_t n, const tsim_geom *g, double rc,
                            tsim_pair_fn fn, void *ctx, tsim_err *e);

/* Smallest perpendicular width of the (possibly sheared) periodic cell (µm): the
 * x-width Lx Ly / sqrt(Ly² + o²) (o the offset reduced into [−Lx/2, Lx/2]), Ly and,
 * in 3D, Lz.  Searches need rc < width / 2 for a unique minimum image. */
TSIM_API double tsim_geom_min_width(const tsim_geom *g);
/* Checks of the arguments shared by the analyses, with fn naming the caller in the
 * message: the geometry (dim, periodic, box, offset); finite coordinates of the n
 * points v[n*dim] ("<fn>: <what>[i] component c must be finite, got x"). */
TSIM_API int tsim_geom_check(const char *fn, const tsim_geom *g, tsim_err *e);
TSIM_API int tsim_points_check_finite(const char *fn, const char *what, const double *v, size_t n, int dim,
                             tsim_err *e);

/* The cell list behind tsim_neighbours_foreach, for analyses that visit the
 * neighbours of one cell at a time (d2min.c).  Build over pos (kept, not copied)
 * with cutoff rc (errors name fn), visit the neighbours i of cell j within rc
 * (fn(j, i, d, shift, ctx) as above; returns fn's first non-zero value, or 0), free. */
typedef struct tsim_pair_grid {
    const double *pos;
    size_t n;
    int dim, periodic;
    double L[3], invL[3], off;
    double rc2;
    int nc[3];
    double lo[3], cw[3]; /* open: origin and cell width per axis */
    size_t *start;       /* [ncell+1] */
    size_t *item;        /* [n]       */
    size_t *cellof;      /* [n]       */
} tsim_pair_grid;
TSIM_API int tsim_pair_grid_build(tsim_pair_grid *g, const double *pos, size_t n, const tsim_geom *geo, double rc,
                         const char *fn, tsim_err *e);
TSIM_API int tsim_pair_grid_visit(const tsim_pair_grid *g, size_t j, tsim_pair_fn fn, void *ctx);
TSIM_API void tsim_pair_grid_free(tsim_pair_grid *g);

#endif
