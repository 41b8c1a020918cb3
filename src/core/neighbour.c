/* neighbour — Verlet list with skin, built from a cell list that is correct
 * under any Lees–Edwards offset.  Layout and determinism: nlist_impl.h.
 *
 * The list is full (each cell sees all its neighbours), each row sorted by cell
 * id, so the force on a cell is a sum in a fixed order that depends neither on how
 * cells are split between threads nor on the skin or the time of the build.  The
 * list stores only pairs; the image is re-derived at every use by the
 * minimum-image rule (tissue_impl.h), which is unique because the cell size rc
 * is below L/2.
 *
 * Listed pairs: |r_ij| < R_i + R_j + skin (a per-pair cutoff: at Σ = 8.5 % it
 * lists ~40 % fewer pairs than the uniform 2 R_max + skin).
 *
 * Rebuild criterion (docs/model.md §neighbour list): a pair (i, j) absent from the
 * list was farther than R_i + R_j + skin at the build.  Its separation obeys
 * d'(t) = γ̇ y_ij x̂ + (non-affine relative velocity), so |d| can shrink by at most
 * |Δu_i| + |Δu_j| + |Δγ| |d| (Δu: non-affine displacement since the build, Δγ:
 * strain since the build), and the pair cannot touch while
 *     2 max_i |Δu_i| + |Δγ| rc < skin,   rc = 2 R_max + skin.
 *
 * Build, O(n): cells are counting-sorted into grid cells (grid.h; the stencil's
 * reach is the kernel's choice, kernels.h stencil_reach) of edge >= rc (ids
 * ascending within a grid cell) and their coordinates copied in that order; the
 * candidates of a cell are the members of the 27 (36 next to the sheared
 * boundary) stencil cells, which are a few contiguous runs of the sorted arrays,
 * filtered by the dispatched kernel (kernels.h).  Each row is then sorted by id (rank sort:
 * branch-free, vectorised) and written into its slice.  Slices are built in
 * parallel, each thread into its own storage chunk.
 *
 * Cell list across the sheared boundary: the images of the cells in the row just
 * above (below) the box are shifted by +δ (−δ) in x, so for those rows the x-range
 * of neighbour cells is recomputed from the shifted interval (4 cells instead of 3).
 */
#include <stdlib.h>
#include <string.h>

#include "grid.h"
#include "hertz.h"
#include "kernels.h"
#include "nlist_impl.h"

static void free_chunks(tsim_nldata *d)
{
    for (int c = 0; c < d->nchunks; c++) {
        free(d->chunks[c].ent);
        free(d->chunks[c].pref);
        free(d->chunks[c].qbuf);
        free(d->chunks[c].rowp);
        free(d->chunks[c].rowc);
    }
    free(d->chunks);
    d->chunks = NULL;
    d->nchunks = 0;
}

void tsim_nlist_free_(tsim_nlist *nl)
{
    tsim_nldata *d = nl->d;
    if (!d) return;
    free_chunks(d);
    free(d->rowid);
    free(d->rslot);
    free(d->spos);
    free(d->rlen);
    free(d->gw);
    free(d->gent);
    free(d->gpref);
    tsim_grid_free_(&d->g);
    free(d->cellof);
    free(d->fx);
    free(d->fy);
    free(d->fz);
    free(d->fR);
    free(d->sinvR);
    free(d->sia);
    free(d->sid);
    free(d->rowof);
    free(d->ssp);
    free(d->fscratch);
    free(d->part);
    free(d);
    nl->d = NULL;
}

double tsim_nlist_max_disp2_(const double *d, int n)
{
    double m2 = 0;
    for (int i = 0; i < n; i++) {
        double s = d[3 * i] * d[3 * i] + d[3 * i + 1] * d[3 * i + 1] + d[3 * i + 2] * d[3 * i + 2];
        m2 = s > m2 ? s : m2;
    }
    return m2;
}

int tsim_nlist_stale_(const tsim_nlist *nl, double strain, double m2, double extra)
{
    if (!nl->valid) return 1;
    if (nl->mode == TSIM_NL_MULTI_IMAGE) return 0;
    double dg = fabs(strain - nl->strain_at_build);
    return 2.0 * (sqrt(m2) + extra) + dg * nl->rc >= nl->skin;
}

/* Neighbour cells of home cell (cx, cy, cz), sorted and deduplicated. */
static int cmp_int(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    return (x > y) - (x < y);
}

static int stencil(const int *colidx, int m, double cs, double delta, int cx, int cy, int cz, int *out)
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
                out[k++] = colidx[wx * m + jy] * m + wz;
            }
        }
    }
    qsort(out, (size_t)k, sizeof(int), cmp_int);
    int u = 0;
    for (int i = 0; i < k; i++)
        if (u == 0 || out[i] != out[u - 1]) out[u++] = out[i];
    return u;
}

/* Runs [a, b) of sorted slots covering the stencil of grid cell c: all grid cells
 * within ±k cells (cells of edge >= rc/k), the x-range of rows across the sheared
 * boundary recomputed from the shifted interval (2k+2 cells, 2k+3 at a rounding
 * edge).  With m >= 2k+3 no grid cell appears twice; otherwise (k = 1, m < 5) the
 * cells are deduplicated. */
#define MAX_RUNS 128
#define WIN 4 /* slices per sorting window */
typedef tsim_run run_t; /* sorted slots [a, b); r_i − r_j + o is the separation from j's image */

/* Runs of the stencil of grid cell c; returns their number, or −(number) when
 * the image offsets are unknown (m = 1 or the deduplicated small-m stencil): the
 * filter then takes the minimum image itself. */
static int stencil_runs(const tsim_nldata *d, stencil_cache *sc, int k, double cs, double L, double delta, int c, run_t *ru)
{
    int m = d->g.m;
    if (m == 1) {
        ru[0] = (run_t){0, d->g.cstart[1], 0, 0, 0};
        return -1;
    }
    int cz = c % m, col0 = c / m, cx = d->g.colx[col0], cy = d->g.coly[col0];
    int nr = 0;
    if (m < 2 * k + 3) {
        int st[64];
        int ns = stencil(d->g.colidx, m, cs, delta, cx, cy, cz, st);
        for (int s = 0; s < ns;) {
            int e = s;
            while (e + 1 < ns && st[e + 1] == st[e] + 1) e++;
            int a = d->g.cstart[st[s]], b = d->g.cstart[st[e] + 1];
            if (b > a) ru[nr++] = (run_t){a, b, 0, 0, 0};
            s = e + 1;
        }
        return -nr;
    }
    /* the stencil's (x, y) columns depend on the home column only: cached */
    if (sc->col != col0 || sc->delta != delta) {
        int nc = 0;
        for (int dy = -k; dy <= k; dy++) {
            int jy = cy + dy, iy = 0;
            double shift = 0;
            if (jy < 0) { jy += m; shift = -delta; iy = -1; }
            else if (jy >= m) { jy -= m; shift = delta; iy = 1; }
            int x0, x1;
            if (shift == 0) { x0 = cx - k; x1 = cx + k; }
            else {
                /* widened by 1e-9 cs against rounding: at most 2k+3 <= m distinct cells */
                x0 = (int)floor(((cx - k) * cs - shift) / cs - 1e-9);
                x1 = (int)floor(((cx + k + 1) * cs - shift) / cs + 1e-9);
            }
            int wx = ((x0 % m) + m) % m; /* the shift may be up to ±L: wrap once, then step */
            int ix = (x0 - wx) / m;
            for (int jx = x0; jx <= x1; jx++) {
                sc->base[nc] = d->g.colidx[wx * m + jy] * m;
                sc->ox[nc] = (float)(-(iy * delta + ix * L));
                sc->oy[nc] = (float)(-iy * L);
                nc++;
                if (++wx == m) { wx = 0; ix++; }
            }
        }
        sc->n = nc;
        sc->col = col0;
        sc->delta = delta;
    }
    /* the z-range cz-k .. cz+k in at most three pieces (wrapped below, inside,
     * wrapped above) with their image offsets */
    int za[3], zb[3], np = 0;
    float oz[3];
    int z0 = cz - k, z1 = cz + k;
    if (z0 < 0) { za[np] = z0 + m; zb[np] = m - 1; oz[np] = (float)L; np++; z0 = 0; }
    if (z1 >= m) { za[np] = 0; zb[np] = z1 - m; oz[np] = (float)-L; np++; z1 = m - 1; }
    za[np] = z0; zb[np] = z1; oz[np] = 0.0f; np++;
    const int *cst = d->g.cstart;
    for (int q = 0; q < sc->n; q++) {
        const int base = sc->base[q];
        for (int p = 0; p < np; p++) {
            int a = cst[base + za[p]], b = cst[base + zb[p] + 1];
            if (b > a) ru[nr++] = (run_t){a, b, sc->ox[q], sc->oy[q], oz[p]};
        }
    }
    return nr;
}

static int grow_q(tsim_nlchunk *ch, long need)
{
    if (need <= ch->qcap) return 0;
    long nc = ch->qcap ? ch->qcap : 1024;
    while (nc < need) nc *= 2;
    int *q = realloc(ch->qbuf, (size_t)nc * sizeof(int));
    if (!q) return -1;
    ch->qbuf = q;
    ch->qcap = nc;
    return 0;
}

static int grow_row(tsim_nlchunk *ch, int need)
{
    if (need <= ch->rowcap) return 0;
    int nc = need + 64;
    double *p = realloc(ch->rowp, (size_t)nc * sizeof(double));
    if (!p) return -1;
    ch->rowp = p;
    p = realloc(ch->rowc, (size_t)nc * sizeof(double));
    if (!p) return -1;
    ch->rowc = p;
    ch->rowcap = nc;
    return 0;
}

static int grow_ent(tsim_nlchunk *ch, long need)
{
    if (need <= ch->cap) return 0;
    long nc = ch->cap ? ch->cap : 4096;
    while (nc < need) nc *= 2;
    int32_t *e = realloc(ch->ent, (size_t)nc * sizeof(int32_t));
    if (!e) return -1;
    ch->ent = e;
    double *p = realloc(ch->pref, (size_t)nc * sizeof(double));
    if (!p) return -1;
    ch->pref = p;
    ch->cap = nc;
    return 0;
}

/* Candidates of slot r among the stencil runs with |d| < R_r + R_q + sk (in float,
 * sk including a margin that covers float rounding, so that no pair within the
 * exact cutoff is missed; a few pairs just beyond it may be listed, which is
 * harmless), appended to out (capacity >= candidates + 16): the dispatched kernel
 * (kernels.h filter_row).  With known image offsets (nr > 0) the separation is
 * r_i − r_j + o; otherwise (nr < 0) the minimum image is taken. */
static int filter_row(const tsim_nldata *d, int r, const run_t *ru, int nr, float sk, float L, float invL,
                      float delta, int *out)
{
    const tsim_filter_in in = {d->fx, d->fy, d->fz, d->fR, L, invL, delta, sk};
    return tsim_kern_()->filter_row(&in, r, ru, nr, out);
}

typedef struct { int key, q; } kq;
static int cmp_kq(const void *a, const void *b)
{
    int x = ((const kq *)a)->key, y = ((const kq *)b)->key;
    return (x > y) - (x < y);
}

/* Sort slots q[0..k) by cell id (distinct keys): rank sort for short rows. */
static void sort_row(const tsim_nldata *d, int *q, int k, int *tmp)
{
    if (k <= 1) return;
    if (k <= 128) {
        int key[128];
        for (int a = 0; a < k; a++) key[a] = d->sid[q[a]];
        int rank[128];
        tsim_kern_()->rank_keys(key, k, rank); /* vectorised for the target */
        for (int a = 0; a < k; a++) tmp[rank[a]] = q[a];
        memcpy(q, tmp, (size_t)k * sizeof(int));
        return;
    }
    kq *v = malloc((size_t)k * sizeof *v);
    if (!v) { /* fall back to an insertion sort: slow but correct */
        for (int a = 1; a < k; a++) {
            int x = q[a], b = a - 1;
            while (b >= 0 && d->sid[q[b]] > d->sid[x]) { q[b + 1] = q[b]; b--; }
            q[b + 1] = x;
        }
        return;
    }
    for (int a = 0; a < k; a++) { v[a].key = d->sid[q[a]]; v[a].q = q[a]; }
    qsort(v, (size_t)k, sizeof *v, cmp_kq);
    for (int a = 0; a < k; a++) q[a] = v[a].q;
    free(v);
}

/* Lane l of a slice (entries E, prefactors P, width w): the n1 neighbours q of the
 * row at slot `slot` with their Hertz prefactors, then padding (the row's own slot,
 * prefactor 0). */
static void fill_lane(const tsim_nl_input *in, const tsim_nldata *d, tsim_nlchunk *ch, int32_t *E, double *P, int l,
                      int slot, const int *restrict q, int n1, int w)
{
    if (n1 > 0) {
        const double invRi = d->sinvR[slot];
        const double *restrict crow = in->pair_c + d->ssp[slot] * TSIM_MAX_TYPES;
        const double *restrict sinvR = d->sinvR;
        const int32_t *restrict ssp = d->ssp;
        double *restrict rp = ch->rowp;
        double *restrict rc = ch->rowc;
        /* scalar loads (gathers are slow here), then a vectorised sqrt/div */
        for (int k = 0; k < n1; k++) {
            rc[k] = crow[ssp[q[k]]];
            rp[k] = sinvR[q[k]];
        }
        tsim_kern_()->prefactors(rc, invRi, rp, n1); /* tsim_hertz_pref_inv, vectorised for the target */
        for (int k = 0; k < n1; k++) {
            E[TSIM_SLICE * k + l] = q[k];
            P[TSIM_SLICE * k + l] = rp[k];
        }
    }
    for (int k = n1; k < w; k++) {
        E[TSIM_SLICE * k + l] = slot;
        P[TSIM_SLICE * k + l] = 0.0;
    }
}

/* The slices [gw, ge) of a sorting window from its rows (offsets off, lengths len
 * into ch->qbuf, ord: rows by decreasing length). */
static int write_slices(const tsim_nl_input *in, tsim_nldata *d, tsim_nlchunk *ch, int gw, int ge, const int *off,
                        const int *len, const int *ord, long *goff)
{
    const int s0 = gw * TSIM_SLICE;
    for (int g = gw; g < ge; g++) {
        int w = 0;
        for (int l = 0; l < TSIM_SLICE; l++) {
            int j = ord[(g - gw) * TSIM_SLICE + l], r = g * TSIM_SLICE + l, slot = s0 + j;
            int real = slot < d->n;
            d->rslot[r] = real ? slot : 0;
            d->rowid[r] = real ? d->sid[slot] : -1;
            d->rlen[r] = len[j];
            if (real) d->rowof[d->sid[slot]] = r;
            if (len[j] > w) w = len[j];
        }
        if (grow_ent(ch, ch->len + (long)w * TSIM_SLICE)) return -1;
        if (grow_row(ch, w)) return -1;
        int32_t *E = ch->ent + ch->len;
        double *P = ch->pref + ch->len;
        for (int l = 0; l < TSIM_SLICE; l++) {
            int j = ord[(g - gw) * TSIM_SLICE + l], r = g * TSIM_SLICE + l;
            fill_lane(in, d, ch, E, P, l, d->rslot[r], ch->qbuf + off[j], len[j], w);
        }
        d->gw[g] = w;
        goff[g] = ch->len;
        ch->len += (long)w * TSIM_SLICE;
    }
    return 0;
}

/* Slices [g0, g1) into chunk ch, in windows of WIN slices: the 8·WIN rows of a
 * window (consecutive slots, so neighbouring cells) are built, then ordered by
 * decreasing length before being cut into slices, so that a slice's rows have
 * nearly the same length and little padding (sliced ELLPACK with sorting windows).
 * Returns 0 or -1 (out of memory). */
static int build_slices(const tsim_nl_input *in, tsim_nldata *d, tsim_nlchunk *ch, int g0, int g1, double sk,
                        double cs, double delta, long *goff)
{
    const double L = in->L, invL = in->invL;
    run_t ru[MAX_RUNS];
    int nr = 0, ncand = 0, last_cell = -1;
    const float fL = (float)L, finvL = (float)invL, fdel = (float)delta;
    const float fsk = (float)sk + (float)(1e-6 * L + 1e-5); /* float rounding margin */
    int tmp[128];
    ch->len = 0;
    ch->pairs2 = 0;
    ch->sc.col = -1; /* a new grid: forget the last stencil */
    for (int gw = g0; gw < g1; gw += WIN) {
        const int ge = gw + WIN < g1 ? gw + WIN : g1, nrow = (ge - gw) * TSIM_SLICE, s0 = gw * TSIM_SLICE;
        int off[WIN * TSIM_SLICE + 1], len[WIN * TSIM_SLICE], ord[WIN * TSIM_SLICE];
        off[0] = 0;
        for (int j = 0; j < nrow; j++) {
            int r = s0 + j, cnt = 0;
            if (r < d->n) {
                int c = d->cellof[d->sid[r]];
                if (c != last_cell) {
                    nr = stencil_runs(d, &ch->sc, d->g.k, cs, L, delta, c, ru);
                    last_cell = c;
                    ncand = 0;
                    for (int q = 0; q < (nr < 0 ? -nr : nr); q++) ncand += ru[q].b - ru[q].a;
                }
                if (grow_q(ch, off[j] + ncand + 16)) return -1;
                cnt = filter_row(d, r, ru, nr, fsk, fL, finvL, fdel, ch->qbuf + off[j]);
                sort_row(d, ch->qbuf + off[j], cnt, tmp);
            }
            len[j] = cnt;
            off[j + 1] = off[j] + cnt;
            ch->pairs2 += cnt;
            /* insertion into ord: decreasing length, ties in slot order */
            int p = j;
            while (p > 0 && len[ord[p - 1]] < cnt) { ord[p] = ord[p - 1]; p--; }
            ord[p] = j;
        }
        if (write_slices(in, d, ch, gw, ge, off, len, ord, goff)) return -1;
    }
    return 0;
}

typedef struct {
    const tsim_nl_input *in;
    tsim_nldata *d;
    double sk, cs, delta;
    long *goff;
    int fail[TSIM_MAX_CHUNKS];
} build_ctx;

/* chunk ranges are whole windows */
static void chunk_groups(long ngroups, int c, int k, long *g0, long *g1)
{
    long nw = (ngroups + WIN - 1) / WIN, w0, w1;
    tsim_par_range_(nw, c, k, &w0, &w1);
    *g0 = w0 * WIN < ngroups ? w0 * WIN : ngroups;
    *g1 = w1 * WIN < ngroups ? w1 * WIN : ngroups;
}

static void build_chunk(void *arg, int c, int k)
{
    build_ctx *b = arg;
    long g0, g1;
    chunk_groups(b->d->ngroups, c, k, &g0, &g1);
    b->fail[c] = build_slices(b->in, b->d, &b->d->chunks[c], (int)g0, (int)g1, b->sk, b->cs, b->delta, b->goff);
}

static int ensure_data(tsim_nlist *nl, int n, int nchunks)
{
    tsim_nldata *d = nl->d;
    if (d && d->n != n) { tsim_nlist_free_(nl); d = NULL; }
    if (!d) {
        d = calloc(1, sizeof *d);
        if (!d) return -1;
        nl->d = d;
        d->n = n;
        d->ngroups = (n + TSIM_SLICE - 1) / TSIM_SLICE;
        size_t nr = (size_t)d->ngroups * TSIM_SLICE;
        d->rowid = malloc(nr * sizeof(int));
        d->rslot = malloc(nr * sizeof(int));
        d->spos = aligned_alloc(64, ((4 * (size_t)n * sizeof(double) + 63) / 64) * 64);
        d->rlen = calloc(nr, sizeof(int));
        d->gw = calloc((size_t)d->ngroups, sizeof(int));
        d->gent = calloc((size_t)d->ngroups, sizeof(int32_t *));
        d->gpref = calloc((size_t)d->ngroups, sizeof(double *));
        d->cellof = malloc((size_t)n * sizeof(int));
        d->fx = malloc((size_t)n * sizeof(float) + 64);
        d->fy = malloc((size_t)n * sizeof(float) + 64);
        d->fz = malloc((size_t)n * sizeof(float) + 64);
        d->fR = malloc((size_t)n * sizeof(float) + 64);
        d->sinvR = malloc((size_t)n * sizeof(double));
        d->sia = malloc((size_t)n * sizeof(double));
        d->sid = malloc((size_t)n * sizeof(int));
        d->rowof = malloc((size_t)n * sizeof(int));
        d->ssp = malloc((size_t)n * sizeof(int32_t));
        if (!d->rowid || !d->rslot || !d->spos || !d->rlen || !d->gw || !d->gent || !d->gpref || !d->cellof || !d->fx || !d->fy ||
            !d->fz || !d->fR || !d->sinvR || !d->sia || !d->sid || !d->rowof || !d->ssp) {
            tsim_nlist_free_(nl); /* no half-allocated list is left behind */
            return -1;
        }
    }
    if (d->nchunks != nchunks) {
        free_chunks(d);
        d->chunks = calloc((size_t)nchunks, sizeof *d->chunks);
        if (!d->chunks) return -1; /* free_chunks left nchunks = 0: the next build retries */
        d->nchunks = nchunks;
    }
    return 0;
}

/* The cells' coordinates in slot order (float for the filter), 1/R, 1/α and species. */
static void copy_sorted(tsim_nldata *d, const tsim_nl_input *in)
{
    const double *p = in->pos;
    for (int s = 0; s < in->n; s++) {
        const int i = d->sid[s];
        d->fx[s] = (float)p[4 * i];
        d->fy[s] = (float)p[4 * i + 1];
        d->fz[s] = (float)p[4 * i + 2];
        d->fR[s] = (float)p[4 * i + 3];
        d->sinvR[s] = 1.0 / p[4 * i + 3];
        d->sia[s] = in->inv_alpha[i];
        d->ssp[s] = in->species[i];
    }
}

/* The slices (in parallel, each thread into its own chunk), then their pointers. */
static int build_all_slices(tsim_nlist *nl, const tsim_nl_input *in, int nth, double sk, double cs)
{
    tsim_nldata *d = nl->d;
    long *goff = malloc((size_t)d->ngroups * sizeof(long));
    if (!goff) return -1;
    build_ctx bc = {in, d, sk, cs, in->delta, goff, {0}};
    tsim_par_run_(nth, build_chunk, &bc);
    int fail = 0;
    for (int c = 0; c < nth; c++) fail |= bc.fail[c];
    if (fail) { free(goff); return -1; }
    long pairs2 = 0;
    for (int c = 0; c < nth; c++) {
        long g0, g1;
        chunk_groups(d->ngroups, c, nth, &g0, &g1);
        for (long g = g0; g < g1; g++) {
            d->gent[g] = d->chunks[c].ent + goff[g];
            d->gpref[g] = d->chunks[c].pref + goff[g];
        }
        pairs2 += d->chunks[c].pairs2;
    }
    free(goff);
    nl->pairs = pairs2 / 2;
    return 0;
}

int tsim_nlist_build_(tsim_nlist *nl, const tsim_nl_input *in, double expand, tsim_err *e)
{
    const int n = in->n;
    nl->rc = 2 * in->Rmax + nl->skin;
    int m, k;
    nl->mode = tsim_grid_shape_(in->L, nl->rc + expand, &m, &k);
    if (k > tsim_kern_()->stencil_reach) { /* the wide filters prefer long runs: cells >= rc, ±1 */
        m = (int)floor(in->L / (nl->rc + expand));
        k = 1;
    }
    if (nl->mode != TSIM_NL_MULTI_IMAGE) {
        const int nth = tsim_nthreads_(n);
        if (ensure_data(nl, n, nth)) goto oom;
        tsim_nldata *d = nl->d;
        if (tsim_grid_sort_(&d->g, m, k, in->pos, n, in->L, d->cellof, d->sid)) goto oom;
        copy_sorted(d, in);
        if (build_all_slices(nl, in, nth, nl->skin + expand, in->L / m)) goto oom;
    } else {
        nl->pairs = 0;
    }
    if (expand == 0) {
        memset(in->disp, 0, 3 * (size_t)n * sizeof(double));
        nl->strain_at_build = in->strain;
        nl->rebuilds++;
    }
    nl->valid = 1;
    return TSIM_OK;
oom:
    nl->valid = 0;
    return tsim_err_set(e, TSIM_ENOMEM, "neighbour list: out of memory (%d cells)", n);
}
