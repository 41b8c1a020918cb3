/* grid — the cell grid of the neighbour-list build (grid.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "grid.h"

tsim_nl_mode tsim_grid_shape_(double L, double rc, int *m, int *k)
{
    *m = (int)floor(L / rc);
    *k = 1;
    if (L < 2 * rc) return TSIM_NL_MULTI_IMAGE;
    if (*m < 3) { *m = 1; return TSIM_NL_ALL_PAIRS; }
    const int m2 = (int)floor(2 * L / rc);
    if (m2 >= 7) { *k = 2; *m = m2; }
    return TSIM_NL_CELLS;
}

#define TILE 4
static int set_columns(tsim_grid *g, int m)
{
    if (g->ncol_m == m) return 0;
    free(g->colidx);
    free(g->colx);
    free(g->coly);
    size_t mm = (size_t)m * m;
    g->colidx = malloc(mm * sizeof(int));
    g->colx = malloc(mm * sizeof(int));
    g->coly = malloc(mm * sizeof(int));
    if (!g->colidx || !g->colx || !g->coly) { g->ncol_m = 0; return -1; }
    int q = 0;
    for (int ty = 0; ty < m; ty += TILE)
        for (int tx = 0; tx < m; tx += TILE)
            for (int y = ty; y < ty + TILE && y < m; y++)
                for (int x = tx; x < tx + TILE && x < m; x++) {
                    g->colidx[x * m + y] = q;
                    g->colx[q] = x;
                    g->coly[q] = y;
                    q++;
                }
    g->ncol_m = m;
    return 0;
}

static int cell_of(const tsim_grid *g, const double *p, double invcs)
{
    const int m = g->m;
    if (m == 1) return 0;
    int cx = (int)(p[0] * invcs), cy = (int)(p[1] * invcs), cz = (int)(p[2] * invcs);
    if (cx >= m) cx = m - 1;
    if (cy >= m) cy = m - 1;
    if (cz >= m) cz = m - 1;
    return g->colidx[cx * m + cy] * m + cz;
}

int tsim_grid_sort_(tsim_grid *g, int m, int k, const double *pos, int n, double L, int *cellof, int *sid)
{
    const long nc = (long)m * m * m;
    if (nc > g->ncell_cap) {
        free(g->cstart);
        g->cstart = malloc(((size_t)nc + 1) * sizeof(int));
        if (!g->cstart) { g->ncell_cap = 0; return -1; }
        g->ncell_cap = nc;
    }
    g->m = m;
    g->k = k;
    if (set_columns(g, m)) return -1;
    g->ncell = nc;
    const double invcs = 1.0 / (L / m);
    int *cnt = g->cstart;
    memset(cnt, 0, ((size_t)nc + 1) * sizeof(int));
    for (int i = 0; i < n; i++) {
        const int c = cell_of(g, pos + 4 * (size_t)i, invcs);
        cellof[i] = c;
        cnt[c + 1]++;
    }
    for (long c = 0; c < nc; c++) cnt[c + 1] += cnt[c];
    int *cur = malloc((size_t)nc * sizeof(int));
    if (!cur) return -1;
    memcpy(cur, cnt, (size_t)nc * sizeof(int));
    for (int i = 0; i < n; i++) sid[cur[cellof[i]]++] = i;
    free(cur);
    return 0;
}

void tsim_grid_free_(tsim_grid *g)
{
    free(g->cstart);
    free(g->colidx);
    free(g->colx);
    free(g->coly);
    memset(g, 0, sizeof *g);
}

int tsim_grid_order_(const double *pos, int n, double L, double rc, int *order)
{
    int m, k;
    for (int i = 0; i < n; i++) order[i] = i;
    if (tsim_grid_shape_(L, rc, &m, &k) != TSIM_NL_CELLS) return 0;
    tsim_grid g = {0};
    int *cellof = malloc((size_t)n * sizeof(int));
    int st = cellof ? tsim_grid_sort_(&g, m, k, pos, n, L, cellof, order) : -1;
    free(cellof);
    tsim_grid_free_(&g);
    return st;
}
