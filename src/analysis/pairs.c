/* pairs — the neighbour (pair) search the analyses share: a cell list (O(n)) over
 * open space or a periodic box with a Lees–Edwards offset, pairs found with the one
 * minimum-image rule (core/minimage.h).  Used by d2min.c and rdf.c.  See pairs.h. */
#include "pairs.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/minimage.h"

/* ---------------------------------------------------------------- cell list ---- */

typedef tsim_pair_grid grid;

void tsim_pair_grid_free(grid *g)
{
    free(g->start);
    free(g->item);
    free(g->cellof);
    g->start = g->item = g->cellof = NULL;
}

static double wrap01(double u)
{
    u -= floor(u);
    if (u >= 1.0) u = 0.0; /* rounding */
    return u;
}

double tsim_geom_min_width(const tsim_geom *g)
{
    double Lx = g->box[0], Ly = g->box[1];
    double o = g->offset - Lx * tsim_image_round(g->offset / Lx); /* reduce into [-Lx/2, Lx/2] */
    double wx = Lx * Ly / sqrt(Ly * Ly + o * o);
    double w = wx < Ly ? wx : Ly;
    if (g->dim == 3 && g->box[2] < w) w = g->box[2];
    return w;
}

int tsim_geom_check(const char *fn, const tsim_geom *g, tsim_err *e)
{
    if (!g) return tsim_err_set(e, TSIM_EINVAL, "%s: geometry must not be NULL", fn);
    if (g->dim != 2 && g->dim != 3)
        return tsim_err_set(e, TSIM_EINVAL, "%s: dim must be 2 or 3, got %d", fn, g->dim);
    if (g->periodic != 0 && g->periodic != 1)
        return tsim_err_set(e, TSIM_EINVAL, "%s: periodic must be 0 or 1, got %d", fn, g->periodic);
    if (g->periodic) {
        for (int a = 0; a < g->dim; a++)
            if (!(g->box[a] > 0) || !isfinite(g->box[a]))
                return tsim_err_set(e, TSIM_EINVAL, "%s: box[%d] must be a finite length > 0 µm, got %g",
                                    fn, a + 1, g->box[a]);
        if (!isfinite(g->offset))
            return tsim_err_set(e, TSIM_EINVAL, "%s: offset must be finite, got %g", fn, g->offset);
    }
    return TSIM_OK;
}

int tsim_points_check_finite(const char *fn, const char *what, const double *v, size_t n, int dim,
                             tsim_err *e)
{
    for (size_t i = 0; i < n * (size_t)dim; i++)
        if (!isfinite(v[i]))
            return tsim_err_set(e, TSIM_EINVAL, "%s: %s[%zu] component %d must be finite, got %g", fn,
                                what, i / (size_t)dim + 1, (int)(i % (size_t)dim) + 1, v[i]);
    return TSIM_OK;
}

/* the cells of a periodic box: at least rc wide across the sheared x faces, at most cap */
static int periodic_cells(grid *g, const tsim_geom *geo, double rc, double cap, const char *fn, tsim_err *e)
{
    int d = geo->dim;
    for (int a = 0; a < 3; a++) {
        g->L[a] = a < d ? geo->box[a] : 1.0;
        g->invL[a] = 1.0 / g->L[a];
    }
    g->off = geo->offset;
    double w = tsim_geom_min_width(geo);
    if (!(rc < 0.5 * w))
        return tsim_err_set(e, TSIM_EINVAL,
                            "%s: cutoff must be < half the smallest box width (%g µm), got %g µm",
                            fn, 0.5 * w, rc);
    double o = fabs(g->off - g->L[0] * tsim_image_round(g->off / g->L[0]));
    double s = 1.0;
    for (;;) {
        double ncx = floor(g->L[0] / (s * rc * (1.0 + o / g->L[1])));
        double ncy = floor(g->L[1] / (s * rc));
        double ncz = d == 3 ? floor(g->L[2] / (s * rc)) : 1.0;
        if (ncx < 1) ncx = 1;
        if (ncy < 1) ncy = 1;
        if (ncz < 1) ncz = 1;
        if (ncx * ncy * ncz <= cap) {
            g->nc[0] = (int)ncx; g->nc[1] = (int)ncy; g->nc[2] = (int)ncz;
            return 0;
        }
        s *= 1.5;
    }
}

/* the cells over the points' bounding box in open space: at least rc wide, at most cap */
static void open_cells(grid *g, const double *pos, size_t n, int d, double rc, double cap)
{
    double hi[3] = {0, 0, 0};
    for (int a = 0; a < 3; a++) g->lo[a] = 0;
    for (int a = 0; a < d; a++) { g->lo[a] = pos[a]; hi[a] = pos[a]; }
    for (size_t i = 1; i < n; i++)
        for (int a = 0; a < d; a++) {
            double x = pos[i * (size_t)d + (size_t)a];
            if (x < g->lo[a]) g->lo[a] = x;
            if (x > hi[a]) hi[a] = x;
        }
    double s = rc;
    for (;;) {
        double tot = 1;
        for (int a = 0; a < d; a++) tot *= floor((hi[a] - g->lo[a]) / s) + 1;
        if (tot <= cap) break;
        s *= 1.5;
    }
    for (int a = 0; a < 3; a++) {
        g->cw[a] = s;
        g->nc[a] = a < d ? (int)(floor((hi[a] - g->lo[a]) / s) + 1) : 1;
    }
}

/* the index of the cell that holds point r */
static size_t cell_of(const grid *g, const double *r)
{
    int d = g->dim, c[3] = {0, 0, 0};
    if (g->periodic) {
        double u[3];
        u[1] = r[1] / g->L[1];
        u[0] = (r[0] - g->off * u[1]) / g->L[0];
        u[2] = d == 3 ? r[2] / g->L[2] : 0.0;
        for (int a = 0; a < 3; a++) {
            c[a] = (int)(wrap01(u[a]) * g->nc[a]);
            if (c[a] >= g->nc[a]) c[a] = g->nc[a] - 1;
        }
    } else {
        for (int a = 0; a < d; a++) {
            c[a] = (int)((r[a] - g->lo[a]) / g->cw[a]);
            if (c[a] >= g->nc[a]) c[a] = g->nc[a] - 1;
            if (c[a] < 0) c[a] = 0;
        }
    }
    return ((size_t)c[2] * (size_t)g->nc[1] + (size_t)c[1]) * (size_t)g->nc[0] + (size_t)c[0];
}

/* the points sorted into their cells: start[c] .. start[c + 1] index item[] */
static int fill_cells(grid *g, const char *fn, tsim_err *e)
{
    size_t n = g->n, ncell = (size_t)g->nc[0] * (size_t)g->nc[1] * (size_t)g->nc[2];
    g->start = calloc(ncell + 1, sizeof(size_t));
    g->item = malloc((n ? n : 1) * sizeof(size_t));
    g->cellof = malloc((n ? n : 1) * sizeof(size_t));
    if (!g->start || !g->item || !g->cellof) {
        tsim_pair_grid_free(g);
        return tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory for the cell list (%zu cells)", fn, ncell);
    }
    for (size_t i = 0; i < n; i++) {
        size_t ci = cell_of(g, g->pos + i * (size_t)g->dim);
        g->cellof[i] = ci;
        g->start[ci + 1]++;
    }
    for (size_t c = 0; c < ncell; c++) g->start[c + 1] += g->start[c];
    size_t *fill = malloc((ncell ? ncell : 1) * sizeof(size_t));
    if (!fill) {
        tsim_pair_grid_free(g);
        return tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory for the cell list", fn);
    }
    memcpy(fill, g->start, ncell * sizeof(size_t));
    for (size_t i = 0; i < n; i++) g->item[fill[g->cellof[i]]++] = i;
    free(fill);
    return TSIM_OK;
}

int tsim_pair_grid_build(grid *g, const double *pos, size_t n, const tsim_geom *geo, double rc,
                         const char *fn, tsim_err *e)
{
    memset(g, 0, sizeof *g);
    g->pos = pos;
    g->n = n;
    g->dim = geo->dim;
    g->periodic = geo->periodic;
    g->rc2 = rc * rc;
    g->nc[0] = g->nc[1] = g->nc[2] = 1;
    /* cap the number of cells at max(64, 4n) */
    double cap = 4.0 * (double)n;
    if (cap < 64) cap = 64;
    if (geo->periodic) {
        int s = periodic_cells(g, geo, rc, cap, fn, e);
        if (s) return s;
    } else {
        open_cells(g, pos, n, geo->dim, rc, cap);
    }
    return fill_cells(g, fn, e);
}

/* r_i - r_j with the minimum image; shift receives the image vector subtracted. */
static void min_image(const grid *g, const double *ri, const double *rj, double *d, double *shift)
{
    int dim = g->dim;
    for (int a = 0; a < 3; a++) { d[a] = a < dim ? ri[a] - rj[a] : 0.0; shift[a] = 0.0; }
    if (!g->periodic) return;
    double s[3];
    tsim_le_min_image(d, g->L, g->invL, g->off, s); /* in 2D d[2] = 0 gives s[2] = 0 */
    shift[0] = s[0] * g->L[0] + s[1] * g->off;
    shift[1] = s[1] * g->L[1];
    shift[2] = s[2] * g->L[2];
}

/* Call fn(j, i, d, shift, ctx) for every neighbour i of j within rc. */
int tsim_pair_grid_visit(const grid *g, size_t j, tsim_pair_fn fn, void *ctx)
{
    int dim = g->dim;
    size_t cj = g->cellof[j];
    int c[3];
    c[0] = (int)(cj % (size_t)g->nc[0]);
    c[1] = (int)((cj / (size_t)g->nc[0]) % (size_t)g->nc[1]);
    c[2] = (int)(cj / ((size_t)g->nc[0] * (size_t)g->nc[1]));
    int offs[3][3], noff[3];
    for (int a = 0; a < 3; a++) {
        int nca = g->nc[a];
        if (nca == 1) { offs[a][0] = 0; noff[a] = 1; }
        else if (g->periodic && nca == 2) { offs[a][0] = 0; offs[a][1] = 1; noff[a] = 2; }
        else { offs[a][0] = -1; offs[a][1] = 0; offs[a][2] = 1; noff[a] = 3; }
    }
    const double *rj = g->pos + j * (size_t)dim;
    for (int oz = 0; oz < noff[2]; oz++)
        for (int oy = 0; oy < noff[1]; oy++)
            for (int ox = 0; ox < noff[0]; ox++) {
                int cc[3] = {c[0] + offs[0][ox], c[1] + offs[1][oy], c[2] + offs[2][oz]};
                int skip = 0;
                for (int a = 0; a < 3; a++) {
                    if (g->periodic) cc[a] = ((cc[a] % g->nc[a]) + g->nc[a]) % g->nc[a];
                    else if (cc[a] < 0 || cc[a] >= g->nc[a]) skip = 1;
                }
                if (skip) continue;
                size_t ci = ((size_t)cc[2] * (size_t)g->nc[1] + (size_t)cc[1]) * (size_t)g->nc[0] + (size_t)cc[0];
                for (size_t k = g->start[ci]; k < g->start[ci + 1]; k++) {
                    size_t i = g->item[k];
                    if (i == j) continue;
                    double d[3], sh[3];
                    min_image(g, g->pos + i * (size_t)dim, rj, d, sh);
                    double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                    if (r2 < g->rc2) {
                        int s = fn(j, i, d, sh, ctx);
                        if (s) return s;
                    }
                }
            }
    return 0;
}

int tsim_neighbours_foreach(const double *pos, size_t n, const tsim_geom *geo, double rc,
                            tsim_pair_fn fn, void *ctx, tsim_err *e)
{
    const char *fn_name = "tsim_neighbours_foreach";
    int s = tsim_geom_check(fn_name, geo, e);
    if (s) return s;
    if (!pos || !fn) return tsim_err_set(e, TSIM_EINVAL, "%s: pos and fn must not be NULL", fn_name);
    if (!(rc > 0) || !isfinite(rc))
        return tsim_err_set(e, TSIM_EINVAL, "%s: rc must be a finite length > 0 µm, got %g", fn_name, rc);
    if ((s = tsim_points_check_finite(fn_name, "pos", pos, n, geo->dim, e))) return s;
    if (n == 0) return TSIM_OK;
    grid g;
    if ((s = tsim_pair_grid_build(&g, pos, n, geo, rc, fn_name, e))) return s;
    int r = 0;
    for (size_t j = 0; j < n && !r; j++) r = tsim_pair_grid_visit(&g, j, fn, ctx);
    tsim_pair_grid_free(&g);
    return r;
}
