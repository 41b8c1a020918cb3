/* neighbour — Verlet list with skin, built from a linked-cell list that is
 * correct under any Lees–Edwards offset.
 *
 * The list is a full list in CSR form (each cell sees all its neighbours), so the
 * force on a cell is a sum in a fixed order that does not depend on how cells are
 * split between threads.  The list stores only pairs; the image is re-derived at
 * every use by the minimum-image rule (tissue_impl.h), which is unique because
 * the list cutoff rc is below L/2.
 *
 * Rebuild criterion (docs/model.md §neighbour list): a pair (i, j) absent from the
 * list was farther than rc = 2Rmax + skin at the build.  Its separation obeys
 * d'(t) = γ̇ y_ij x̂ + (non-affine relative velocity), so |d| can shrink by at most
 * |Δu_i| + |Δu_j| + Δγ·rc (Δu: non-affine displacement since the build, Δγ: strain
 * since the build, to first order in Δγ).  The list stays exact while
 *     2 max_i |Δu_i| + |Δγ| rc < skin.
 *
 * Cell list across the sheared boundary: the images of the cells in the row just
 * above (below) the box are shifted by +δ (−δ) in x, so for those rows the x-range
 * of neighbour cells is recomputed from the shifted interval (4 cells instead of 3).
 */
#include <stdlib.h>
#include <string.h>

#include "tissue_impl.h"

void tsim_nlist_free_(tsim_nlist *nl)
{
    free(nl->start);
    free(nl->nbr);
    free(nl->pref);
    free(nl->head);
    free(nl->next);
    nl->start = nl->nbr = NULL;
    nl->pref = NULL;
    nl->head = nl->next = NULL;
    nl->cap = nl->ncell_cap = 0;
}

void tsim_nlist_invalidate_(tsim_tissue *t) { t->nl.valid = 0; }

int tsim_tissue_set_skin(tsim_tissue *t, double skin, tsim_err *e)
{
    if (!(skin > 0 && isfinite(skin)))
        return tsim_err_set(e, TSIM_EINVAL, "set_skin: skin must be > 0 (µm), got %g", skin);
    t->nl.skin = skin;
    tsim_nlist_invalidate_(t);
    return TSIM_OK;
}

void tsim_nlist_info_get(const tsim_tissue *t, tsim_nlist_info *info)
{
    info->pairs = t->nl.start && t->nl.mode != 2 ? t->nl.start[t->n] / 2 : 0;
    info->rebuilds = t->nl.rebuilds;
    info->skin = t->nl.skin;
    info->cutoff = 2 * t->Rmax + t->nl.skin;
    info->mode = t->nl.mode;
}

int tsim_nlist_needs_rebuild_(const tsim_tissue *t, double extra)
{
    const tsim_nlist *nl = &t->nl;
    if (!nl->valid) return 1;
    if (nl->mode == 2) return 0;
    double m2 = 0;
    const double *d = t->disp;
    for (int i = 0; i < t->n; i++) {
        double s = d[3 * i] * d[3 * i] + d[3 * i + 1] * d[3 * i + 1] + d[3 * i + 2] * d[3 * i + 2];
        if (s > m2) m2 = s;
    }
    double dg = fabs(t->strain - nl->strain_at_build);
    return 2.0 * (sqrt(m2) + extra) + dg * nl->rc >= nl->skin;
}

static int push_pair(tsim_nlist *nl, long *k, int j, double pref)
{
    if (*k >= nl->cap) {
        long nc = nl->cap ? 2 * nl->cap : 1024;
        int *nb = realloc(nl->nbr, (size_t)nc * sizeof(int));
        if (!nb) return -1;
        nl->nbr = nb;
        double *pr = realloc(nl->pref, (size_t)nc * sizeof(double));
        if (!pr) return -1;
        nl->pref = pr;
        nl->cap = nc;
    }
    nl->nbr[*k] = j;
    nl->pref[*k] = pref;
    (*k)++;
    return 0;
}

static inline double pair_pref(const tsim_tissue *t, int i, int j)
{
    double Ri = t->pos[4 * i + 3], Rj = t->pos[4 * j + 3];
    return t->pair_c[t->species[i] * TSIM_MAX_TYPES + t->species[j]] / sqrt(1.0 / Ri + 1.0 / Rj);
}

static int cmp_int(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    return (x > y) - (x < y);
}

/* Neighbour cells of home cell (cx, cy, cz): at most 3·(3+4+4)... deduplicated. */
static int stencil(int m, double cs, double delta, int cx, int cy, int cz, int *out)
{
    int k = 0;
    for (int dy = -1; dy <= 1; dy++) {
        int jy = cy + dy;
        double shift = 0;
        if (jy < 0) { jy += m; shift = -delta; }       /* images below: x - δ */
        else if (jy >= m) { jy -= m; shift = delta; }  /* images above: x + δ */
        int x0, x1;
        if (shift == 0) { x0 = cx - 1; x1 = cx + 1; }
        else {
            /* neighbour x_j (wrapped) with x_j + shift within [cx·cs − cs, (cx+2)·cs) */
            x0 = (int)floor(((cx - 1) * cs - shift) / cs);
            x1 = (int)floor(((cx + 2) * cs - shift) / cs);
        }
        for (int jx = x0; jx <= x1; jx++) {
            int wx = ((jx % m) + m) % m;
            for (int dz = -1; dz <= 1; dz++) {
                int wz = ((cz + dz) % m + m) % m;
                out[k++] = (wx * m + jy) * m + wz;
            }
        }
    }
    qsort(out, (size_t)k, sizeof(int), cmp_int);
    int u = 0;
    for (int i = 0; i < k; i++)
        if (u == 0 || out[i] != out[u - 1]) out[u++] = out[i];
    return u;
}

/* expand > 0 (restore from a checkpoint): keep disp and strain_at_build and list
 * every pair within rc + expand, so that the list contains every pair the
 * interrupted run's list had and the rebuild schedule continues unchanged. */
static int build(tsim_tissue *t, double expand, tsim_err *e)
{
    tsim_nlist *nl = &t->nl;
    int n = t->n;
    double L = t->L, invL = t->invL, delta = tsim_le_offset_(t);
    nl->rc = 2 * t->Rmax + nl->skin;
    double rcl = nl->rc + expand;
    double rc2 = rcl * rcl;
    int m = (int)floor(L / rcl);
    if (L < 2 * rcl) nl->mode = 2;
    else if (m < 3) nl->mode = 1;
    else nl->mode = 0;
    nl->m = m;
    if (!nl->start) {
        nl->start = malloc(((size_t)n + 1) * sizeof(int));
        if (!nl->start) goto oom;
    }
    long k = 0;
    nl->start[0] = 0;
    const double *p = t->pos;
    if (nl->mode == 2) {
        for (int i = 0; i <= n; i++) nl->start[i] = 0;
    } else if (nl->mode == 1) {
        for (int i = 0; i < n; i++) {
            for (int j = 0; j < n; j++) {
                if (j == i) continue;
                double dx = p[4 * i] - p[4 * j], dy = p[4 * i + 1] - p[4 * j + 1], dz = p[4 * i + 2] - p[4 * j + 2];
                tsim_min_image_(&dx, &dy, &dz, L, invL, delta);
                if (dx * dx + dy * dy + dz * dz < rc2)
                    if (push_pair(nl, &k, j, pair_pref(t, i, j))) goto oom;
            }
            nl->start[i + 1] = (int)k;
        }
    } else {
        long nc = (long)m * m * m;
        if (nc > nl->ncell_cap) {
            free(nl->head);
            nl->head = malloc((size_t)nc * sizeof(int));
            if (!nl->head) goto oom;
            nl->ncell_cap = nc;
        }
        if (!nl->next) {
            nl->next = malloc((size_t)n * sizeof(int));
            if (!nl->next) goto oom;
        }
        double cs = L / m, invcs = 1.0 / cs;
        for (long c = 0; c < nc; c++) nl->head[c] = -1;
        int *cell_of = malloc((size_t)n * sizeof(int));
        if (!cell_of) goto oom;
        /* insert in reverse so each cell's chain runs in increasing cell index */
        for (int i = n - 1; i >= 0; i--) {
            int cx = (int)(p[4 * i] * invcs), cy = (int)(p[4 * i + 1] * invcs), cz = (int)(p[4 * i + 2] * invcs);
            if (cx >= m) cx = m - 1;
            if (cy >= m) cy = m - 1;
            if (cz >= m) cz = m - 1;
            int c = (cx * m + cy) * m + cz;
            cell_of[i] = c;
            nl->next[i] = nl->head[c];
            nl->head[c] = i;
        }
        int st[64];
        int last_cell = -1, ns = 0;
        for (int i = 0; i < n; i++) {
            int c = cell_of[i];
            if (c != last_cell) {
                int cz = c % m, cy = (c / m) % m, cx = c / (m * m);
                ns = stencil(m, cs, delta, cx, cy, cz, st);
                last_cell = c;
            }
            double xi = p[4 * i], yi = p[4 * i + 1], zi = p[4 * i + 2];
            for (int s = 0; s < ns; s++) {
                for (int j = nl->head[st[s]]; j >= 0; j = nl->next[j]) {
                    if (j == i) continue;
                    double dx = xi - p[4 * j], dy = yi - p[4 * j + 1], dz = zi - p[4 * j + 2];
                    tsim_min_image_(&dx, &dy, &dz, L, invL, delta);
                    if (dx * dx + dy * dy + dz * dz < rc2)
                        if (push_pair(nl, &k, j, 0.0)) { free(cell_of); goto oom; }
                }
            }
            /* canonical order: increasing j, so the force on i is summed in the same
             * order whatever the cell traversal, the skin or the time of the build */
            qsort(nl->nbr + nl->start[i], (size_t)(k - nl->start[i]), sizeof(int), cmp_int);
            for (long q = nl->start[i]; q < k; q++) nl->pref[q] = pair_pref(t, i, nl->nbr[q]);
            nl->start[i + 1] = (int)k;
        }
        free(cell_of);
    }
    if (expand == 0) {
        memset(t->disp, 0, 3 * (size_t)n * sizeof(double));
        nl->strain_at_build = t->strain;
        nl->rebuilds++;
    }
    nl->valid = 1;
    return TSIM_OK;
oom:
    return tsim_err_set(e, TSIM_ENOMEM, "neighbour list: out of memory (%d cells)", n);
}

int tsim_nlist_ensure_(tsim_tissue *t, tsim_err *e)
{
    if (tsim_nlist_needs_rebuild_(t, 0.0)) return build(t, 0.0, e);
    return TSIM_OK;
}

int tsim_nlist_resume_(tsim_tissue *t, tsim_err *e)
{
    double m2 = 0;
    for (int i = 0; i < t->n; i++) {
        const double *d = &t->disp[3 * i];
        double s = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        if (s > m2) m2 = s;
    }
    double rc = 2 * t->Rmax + t->nl.skin;
    double expand = 2 * sqrt(m2) + fabs(t->strain - t->nl.strain_at_build) * rc + 1e-9 * rc;
    return build(t, expand, e);
}
