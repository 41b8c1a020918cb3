/* tissue — construction, cell types, accessors and wrapping of a tissue.
 * Conventions (units, Lees–Edwards image rule, unwrapped coordinates) are in
 * docs/model.md. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rng.h"
#include "neighbour.h"
#include "tissue_impl.h"

static const double PI = 3.14159265358979323846;

void tsim_celltype_default(tsim_celltype *ct)
{
    memset(ct, 0, sizeof *ct);
    strcpy(ct->name, "default");
    ct->E = 1e-3;
    ct->nu = 0.5;
    ct->mu = 0.045;
    ct->eta = 0.005;
    /* ±10 % uniform per-cell η: the group's code (Das et al., eLife 2024; docs/model.md) */
    ct->eta_spread = 0.1;
}

int tsim_celltype_check(const tsim_celltype *ct, const char *fn, tsim_err *e)
{
#define BAD(cond, field, range, v)                                                           \
    if (!(cond))                                                                             \
    return tsim_err_set(e, TSIM_EINVAL, "%s: field '%s' must be %s, got %g", fn, field, range, \
                        (double)(v))
    BAD(isfinite(ct->E) && ct->E > 0, "E", "> 0 (MPa)", ct->E);
    BAD(isfinite(ct->nu) && ct->nu > -1 && ct->nu <= 0.5, "nu", "in (-1, 0.5]", ct->nu);
    BAD(isfinite(ct->mu) && ct->mu >= 0, "mu", ">= 0 (µm/√s)", ct->mu);
    BAD(isfinite(ct->eta) && ct->eta > 0, "eta", "> 0 (µN·s/µm²)", ct->eta);
    BAD(isfinite(ct->eta_spread) && ct->eta_spread >= 0 && ct->eta_spread < 1, "eta_spread",
        "in [0, 1)", ct->eta_spread);
    BAD(isfinite(ct->v0) && ct->v0 >= 0, "v0", ">= 0 (µm/s)", ct->v0);
    BAD(isfinite(ct->Dr) && ct->Dr >= 0, "Dr", ">= 0 (1/s)", ct->Dr);
#undef BAD
    return TSIM_OK;
}

void tsim_tissue_params_default(tsim_tissue_params *p)
{
    memset(p, 0, sizeof *p);
    p->n = 1000;
    p->phi = 0.77;
    p->radius = 8.5; /* µm, the group's R̄ (Das et al., eLife 2024; docs/model.md) */
    p->polydispersity = 0.085;
    p->seed = 1;
    p->skin = 5.0; /* best measured cost at N = 1000-5000 (docs/performance.md) */
    tsim_celltype_default(&p->type);
}

static tsim_tissue *alloc_tissue(int n, tsim_err *e)
{
    tsim_tissue *t = calloc(1, sizeof *t);
    if (!t) goto oom;
    t->n = n;
    size_t nn = (size_t)n;
    t->pos = aligned_alloc(64, ((4 * nn * sizeof(double) + 63) / 64) * 64);
    t->img = calloc(3 * nn, sizeof(int32_t));
    t->species = calloc(nn, sizeof(uint16_t));
    t->inv_alpha = malloc(nn * sizeof(double));
    t->force = calloc(3 * nn, sizeof(double));
    t->disp = calloc(3 * nn, sizeof(double));
    if (!t->pos || !t->img || !t->species || !t->inv_alpha || !t->force || !t->disp) goto oom;
    memset(t->pos, 0, 4 * nn * sizeof(double));
    return t;
oom:
    tsim_tissue_free(t);
    tsim_err_set(e, TSIM_ENOMEM, "tsim_tissue_new: out of memory for %d cells", n);
    return NULL;
}

/* The one constructor of a tissue's storage (tissue_state.h): also for checkpoint restore. */
tsim_tissue *tsim_tissue_alloc_(int n, tsim_err *e) { return alloc_tissue(n, e); }

void tsim_tissue_free(tsim_tissue *t)
{
    if (!t) return;
    free(t->pos);
    free(t->img);
    free(t->species);
    free(t->inv_alpha);
    free(t->force);
    free(t->disp);
    free(t->orient);
    free(t->pos2);
    free(t->force2);
    tsim_nlist_free_(&t->nl);
    free(t);
}

void tsim_refresh_pair_table_(tsim_tissue *t)
{
    int T = t->ntypes;
    t->any_abp = 0;
    for (int a = 0; a < T; a++) {
        if (t->types[a].v0 > 0) t->any_abp = 1;
        double ka = (1 - t->types[a].nu * t->types[a].nu) / t->types[a].E;
        for (int b = 0; b < T; b++) {
            double kb = (1 - t->types[b].nu * t->types[b].nu) / t->types[b].E;
            t->pair_c[a * TSIM_MAX_TYPES + b] = 1.0 / (0.75 * (ka + kb));
        }
    }
}

void tsim_refresh_friction_(tsim_tissue *t)
{
    for (int i = 0; i < t->n; i++) {
        const tsim_celltype *ct = &t->types[t->species[i]];
        double eta = ct->eta;
        if (ct->eta_spread > 0) {
            double u = tsim_uniform_(t->seed, (uint32_t)i, TSIM_STREAM_ETA, 0);
            eta *= 1.0 + ct->eta_spread * (2.0 * u - 1.0);
        }
        t->inv_alpha[i] = 1.0 / (6.0 * PI * eta * t->pos[4 * i + 3]);
    }
}

/* Initial ABP directions, uniform on the sphere, keyed by cell id. */
static int ensure_orient(tsim_tissue *t, tsim_err *e)
{
    if (!t->any_abp || t->orient) return TSIM_OK;
    t->orient = malloc(3 * (size_t)t->n * sizeof(double));
    if (!t->orient) return tsim_err_set(e, TSIM_ENOMEM, "tsim: out of memory for ABP directions");
    for (int i = 0; i < t->n; i++) {
        double u = tsim_uniform_(t->seed, (uint32_t)i, TSIM_STREAM_ORIENT0, 0);
        double v = tsim_uniform_(t->seed, (uint32_t)i, TSIM_STREAM_ORIENT0, 1);
        double cz = 2 * u - 1, sz = sqrt(1 - cz * cz), ph = 2 * PI * v;
        t->orient[3 * i] = sz * cos(ph);
        t->orient[3 * i + 1] = sz * sin(ph);
        t->orient[3 * i + 2] = cz;
    }
    return TSIM_OK;
}

void tsim_refresh_radius_stats_(tsim_tissue *t)
{
    double rmax = 0, rsum = 0;
    for (int i = 0; i < t->n; i++) {
        double R = t->pos[4 * i + 3];
        if (R > rmax) rmax = R;
        rsum += R;
    }
    t->Rmax = rmax;
    t->Rmean = rsum / t->n;
}

/* Number the cells of a new tissue in the neighbour list's slot order (columns
 * of the cell grid in tiles, z fastest; grid.h), so that cells close in
 * space are close in memory.  The set of cells is the one drawn above (cell k of
 * the draw keeps its radius and position, only its id changes); the per-cell
 * quantities keyed by id afterwards (η spread, ABP directions, noise) are drawn
 * for the new ids.  With ids in space order, the per-step gather of positions
 * into slot order, the scatter of forces and the update run over nearly
 * contiguous memory, and threads write disjoint cache lines.  The order is kept
 * under shear: the slot order runs along y in rows of tiles (grid.h), and
 * shear moves cells along x within their y layer, so a range of slots keeps a
 * range of ids.  Tissues from explicit cells keep the caller's ids. */
static int spatial_ids(tsim_tissue *t, tsim_err *e)
{
    size_t nn = (size_t)t->n;
    int *order = malloc(nn * sizeof(int));
    double *p = malloc(4 * nn * sizeof(double));
    if (!order || !p) {
        free(order);
        free(p);
        return tsim_err_set(e, TSIM_ENOMEM, "tsim_tissue_new: out of memory for %d cells", t->n);
    }
    int rc = tsim_grid_order_(t->pos, t->n, t->L, 2 * t->Rmax + t->nl.skin, order) == 0
                 ? TSIM_OK
                 : tsim_err_set(e, TSIM_ENOMEM, "tsim_tissue_new: out of memory for %d cells", t->n);
    if (rc == TSIM_OK) {
        memcpy(p, t->pos, 4 * nn * sizeof(double));
        for (size_t s = 0; s < nn; s++) memcpy(t->pos + 4 * s, p + 4 * (size_t)order[s], 4 * sizeof(double));
    }
    free(order);
    free(p);
    return rc;
}

tsim_tissue *tsim_tissue_new(const tsim_tissue_params *p, tsim_err *e)
{
    const char *fn = "tsim_tissue_new";
    if (p->n < 1 || p->n > 100000000) {
        tsim_err_set(e, TSIM_EINVAL, "%s: field 'n' must be in [1, 1e8], got %d", fn, p->n);
        return NULL;
    }
    if (!(p->phi > 0 && p->phi < 1)) {
        tsim_err_set(e, TSIM_EINVAL, "%s: field 'phi' must be in (0, 1), got %g", fn, p->phi);
        return NULL;
    }
    if (!(p->radius >= 1e-100 && p->radius <= 1e100)) { /* so that n·R³ and the box stay finite, non-zero */
        tsim_err_set(e, TSIM_EINVAL, "%s: field 'radius' must be in [1e-100, 1e100] (µm), got %g", fn, p->radius);
        return NULL;
    }
    if (!(p->polydispersity >= 0 && p->polydispersity <= 0.3)) {
        tsim_err_set(e, TSIM_EINVAL, "%s: field 'polydispersity' must be in [0, 0.3], got %g", fn,
                     p->polydispersity);
        return NULL;
    }
    if (!(p->skin > 0 && isfinite(p->skin))) {
        tsim_err_set(e, TSIM_EINVAL, "%s: field 'skin' must be > 0 (µm), got %g", fn, p->skin);
        return NULL;
    }
    if (tsim_celltype_check(&p->type, fn, e)) return NULL;
    tsim_tissue *t = alloc_tissue(p->n, e);
    if (!t) return NULL;
    t->seed = p->seed;
    t->nl.skin = p->skin;
    t->ntypes = 1;
    t->types[0] = p->type;
    tsim_refresh_pair_table_(t);

    /* radii: R ~ N(R̄, Σ R̄) truncated at ±3Σ (diameters d = 2R share Σ) */
    double vol = 0, s = p->polydispersity;
    for (int i = 0; i < t->n; i++) {
        double g = 0, g1;
        for (uint32_t k = 0; k < 1000; k++) {
            tsim_gauss2_(t->seed, (uint32_t)i, 0, TSIM_STREAM_RADIUS, k, &g, &g1);
            if (fabs(g) <= 3.0) break;
        }
        double R = p->radius * (1.0 + s * g);
        t->pos[4 * i + 3] = R;
        vol += 4.0 / 3.0 * PI * R * R * R;
    }
    t->L = cbrt(vol / p->phi);
    t->invL = 1.0 / t->L;
    for (int i = 0; i < t->n; i++)
        for (int c = 0; c < 3; c++)
            t->pos[4 * i + c] = t->L * tsim_uniform_(t->seed, (uint32_t)i, TSIM_STREAM_PLACE, (uint32_t)c);
    tsim_refresh_radius_stats_(t);
    tsim_refresh_friction_(t); /* read by the list build; redrawn for the new ids below */
    if (spatial_ids(t, e)) { tsim_tissue_free(t); return NULL; }
    tsim_refresh_friction_(t);
    if (ensure_orient(t, e)) { tsim_tissue_free(t); return NULL; }
    tsim_nlist_invalidate_(t);
    return t;
}

tsim_tissue *tsim_tissue_from_cells(int n, double L, const double *xyz, const double *R,
                                    const int *type_index, const tsim_celltype *types,
                                    int ntypes, uint64_t seed, double skin, tsim_err *e)
{
    const char *fn = "tsim_tissue_from_cells";
    if (n < 1) { tsim_err_set(e, TSIM_EINVAL, "%s: need at least 1 cell, got %d", fn, n); return NULL; }
    if (!(L > 0 && isfinite(L))) { tsim_err_set(e, TSIM_EINVAL, "%s: field 'box' must be > 0 (µm), got %g", fn, L); return NULL; }
    if (ntypes < 1 || ntypes > TSIM_MAX_TYPES) {
        tsim_err_set(e, TSIM_EINVAL, "%s: between 1 and %d cell types are allowed, got %d", fn, TSIM_MAX_TYPES, ntypes);
        return NULL;
    }
    if (!(skin > 0 && isfinite(skin))) { tsim_err_set(e, TSIM_EINVAL, "%s: field 'skin' must be > 0 (µm), got %g", fn, skin); return NULL; }
    for (int k = 0; k < ntypes; k++)
        if (tsim_celltype_check(&types[k], fn, e)) return NULL;
    for (int i = 0; i < n; i++) {
        if (!(R[i] > 0 && isfinite(R[i]) && R[i] < L / 2)) {
            tsim_err_set(e, TSIM_EINVAL, "%s: cells[%d].R must be in (0, box/2 = %g) µm, got %g", fn, i + 1, L / 2, R[i]);
            return NULL;
        }
        for (int c = 0; c < 3; c++)
            if (!isfinite(xyz[3 * i + c])) {
                tsim_err_set(e, TSIM_EINVAL, "%s: cells[%d] has a non-finite coordinate", fn, i + 1);
                return NULL;
            }
        if (type_index[i] < 0 || type_index[i] >= ntypes) {
            tsim_err_set(e, TSIM_EINVAL, "%s: cells[%d] has type index %d outside [0, %d)", fn, i + 1, type_index[i], ntypes);
            return NULL;
        }
    }
    tsim_tissue *t = alloc_tissue(n, e);
    if (!t) return NULL;
    t->seed = seed;
    t->L = L;
    t->invL = 1.0 / L;
    t->nl.skin = skin;
    t->ntypes = ntypes;
    memcpy(t->types, types, (size_t)ntypes * sizeof *types);
    tsim_refresh_pair_table_(t);
    for (int i = 0; i < n; i++) {
        for (int c = 0; c < 3; c++) t->pos[4 * i + c] = xyz[3 * i + c];
        t->pos[4 * i + 3] = R[i];
        t->species[i] = (uint16_t)type_index[i];
        tsim_wrap_cell_(t, i);
    }
    tsim_refresh_radius_stats_(t);
    tsim_refresh_friction_(t);
    if (ensure_orient(t, e)) { tsim_tissue_free(t); return NULL; }
    tsim_nlist_invalidate_(t);
    return t;
}

#define DUP(field, count)                                                                   \
    do {                                                                                    \
        if (src->field) {                                                                   \
            size_t bytes_ = (count) * sizeof *src->field;                                   \
            c->field = malloc(bytes_ ? bytes_ : 1);                                         \
            if (!c->field) goto oom;                                                        \
            memcpy(c->field, src->field, bytes_);                                           \
        }                                                                                   \
    } while (0)

tsim_tissue *tsim_tissue_clone(const tsim_tissue *src, tsim_err *e)
{
    tsim_tissue *c = alloc_tissue(src->n, e);
    if (!c) return NULL;
    size_t n = (size_t)src->n;
    double *pos = c->pos;
    int32_t *img = c->img;
    uint16_t *sp = c->species;
    double *ia = c->inv_alpha, *f = c->force, *d = c->disp;
    *c = *src;
    c->pos = pos; c->img = img; c->species = sp; c->inv_alpha = ia; c->force = f; c->disp = d;
    c->orient = c->pos2 = c->force2 = NULL;
    memset(&c->nl, 0, sizeof c->nl);
    c->nl.skin = src->nl.skin;
    memcpy(c->pos, src->pos, 4 * n * sizeof(double));
    memcpy(c->img, src->img, 3 * n * sizeof(int32_t));
    memcpy(c->species, src->species, n * sizeof(uint16_t));
    memcpy(c->inv_alpha, src->inv_alpha, n * sizeof(double));
    memcpy(c->disp, src->disp, 3 * n * sizeof(double));
    DUP(orient, 3 * n);
    tsim_nlist_invalidate_(c);
    return c;
oom:
    tsim_tissue_free(c);
    tsim_err_set(e, TSIM_ENOMEM, "tsim_tissue_clone: out of memory");
    return NULL;
}

int tsim_tissue_n(const tsim_tissue *t) { return t->n; }
double tsim_tissue_box(const tsim_tissue *t) { return t->L; }
double tsim_tissue_strain(const tsim_tissue *t) { return t->strain; }
double tsim_tissue_le_offset(const tsim_tissue *t) { return tsim_le_offset_(t); }
double tsim_tissue_time(const tsim_tissue *t) { return t->time; }
long tsim_tissue_step(const tsim_tissue *t) { return t->step; }
uint64_t tsim_tissue_seed(const tsim_tissue *t) { return t->seed; }
int tsim_tissue_ntypes(const tsim_tissue *t) { return t->ntypes; }
const tsim_celltype *tsim_tissue_type(const tsim_tissue *t, int k)
{
    return (k >= 0 && k < t->ntypes) ? &t->types[k] : NULL;
}

double tsim_tissue_phi(const tsim_tissue *t)
{
    double v = 0;
    for (int i = 0; i < t->n; i++) {
        double R = t->pos[4 * i + 3];
        v += 4.0 / 3.0 * PI * R * R * R;
    }
    return v / (t->L * t->L * t->L);
}

void tsim_tissue_positions(const tsim_tissue *t, double *p)
{
    for (int i = 0; i < t->n; i++)
        for (int c = 0; c < 3; c++) p[3 * i + c] = t->pos[4 * i + c];
}

void tsim_tissue_unwrapped(const tsim_tissue *t, double *p)
{
    double L = t->L, gL = t->strain * t->L;
    for (int i = 0; i < t->n; i++) {
        const int32_t *m = &t->img[3 * i];
        p[3 * i] = t->pos[4 * i] + m[0] * L + m[1] * gL;
        p[3 * i + 1] = t->pos[4 * i + 1] + m[1] * L;
        p[3 * i + 2] = t->pos[4 * i + 2] + m[2] * L;
    }
}

void tsim_tissue_images(const tsim_tissue *t, int *img)
{
    for (int i = 0; i < 3 * t->n; i++) img[i] = t->img[i];
}

void tsim_tissue_radii(const tsim_tissue *t, double *R)
{
    for (int i = 0; i < t->n; i++) R[i] = t->pos[4 * i + 3];
}

void tsim_tissue_species(const tsim_tissue *t, int *s)
{
    for (int i = 0; i < t->n; i++) s[i] = t->species[i];
}

void tsim_tissue_friction(const tsim_tissue *t, double *alpha)
{
    for (int i = 0; i < t->n; i++) alpha[i] = 1.0 / t->inv_alpha[i];
}

/* The list's skin (read by neighbour.c at the next build). */
int tsim_tissue_set_skin(tsim_tissue *t, double skin, tsim_err *e)
{
    if (!(skin > 0 && isfinite(skin)))
        return tsim_err_set(e, TSIM_EINVAL, "set_skin: skin must be > 0 (µm), got %g", skin);
    t->nl.skin = skin;
    tsim_nlist_invalidate_(t);
    return TSIM_OK;
}

/* Wrap cell i into [0,L)³ applying the Lees–Edwards rule, keeping the unwrapped
 * position (tsim_tissue_unwrapped) continuous. */
void tsim_wrap_cell_(tsim_tissue *t, int i)
{
    double L = t->L, *p = &t->pos[4 * i];
    int32_t *m = &t->img[3 * i];
    if (p[1] >= L || p[1] < 0) {
        double ny = floor(p[1] * t->invL);
        double delta = tsim_le_offset_(t);
        double k = floor(t->strain); /* γL = δ + kL */
        p[1] -= ny * L;
        p[0] -= ny * delta;
        m[1] += (int32_t)ny;
        m[0] -= (int32_t)(ny * k);
        if (p[1] >= L) p[1] = 0; /* rounding at the upper edge */
    }
    if (p[0] >= L || p[0] < 0) {
        double nx = floor(p[0] * t->invL);
        p[0] -= nx * L;
        m[0] += (int32_t)nx;
        if (p[0] >= L) p[0] = 0;
    }
    if (p[2] >= L || p[2] < 0) {
        double nz = floor(p[2] * t->invL);
        p[2] -= nz * L;
        m[2] += (int32_t)nz;
        if (p[2] >= L) p[2] = 0;
    }
}

int tsim_tissue_set_position(tsim_tissue *t, int i, const double x[3], tsim_err *e)
{
    if (i < 0 || i >= t->n)
        return tsim_err_set(e, TSIM_EINVAL, "tsim_tissue_set_position: cell %ld outside [1, %d]", (long)i + 1, t->n);
    for (int c = 0; c < 3; c++) {
        if (!isfinite(x[c]))
            return tsim_err_set(e, TSIM_EINVAL, "tsim_tissue_set_position: non-finite coordinate");
        t->pos[4 * i + c] = x[c];
    }
    t->img[3 * i] = t->img[3 * i + 1] = t->img[3 * i + 2] = 0;
    tsim_wrap_cell_(t, i);
    tsim_nlist_invalidate_(t);
    return TSIM_OK;
}

int tsim_tissue_set_strain(tsim_tissue *t, double strain, tsim_err *e)
{
    if (!isfinite(strain))
        return tsim_err_set(e, TSIM_EINVAL, "set_strain: strain must be finite, got %g", strain);
    t->strain = strain;
    tsim_nlist_invalidate_(t);
    return TSIM_OK;
}

int tsim_celltype_equal(const tsim_celltype *a, const tsim_celltype *b)
{
    return strncmp(a->name, b->name, TSIM_NAME_LEN) == 0 && a->E == b->E && a->nu == b->nu &&
           a->mu == b->mu && a->eta == b->eta && a->eta_spread == b->eta_spread &&
           a->v0 == b->v0 && a->Dr == b->Dr;
}

int tsim_tissue_add_type(tsim_tissue *t, const tsim_celltype *ct, tsim_err *e)
{
    int st = tsim_celltype_check(ct, "assign", e);
    if (st) return -st;
    for (int k = 0; k < t->ntypes; k++)
        if (tsim_celltype_equal(&t->types[k], ct)) return k;
    if (t->ntypes >= TSIM_MAX_TYPES)
        return -tsim_err_set(e, TSIM_EINVAL, "assign: at most %d distinct cell types per tissue", TSIM_MAX_TYPES);
    t->types[t->ntypes] = *ct;
    t->ntypes++;
    tsim_refresh_pair_table_(t);
    return t->ntypes - 1;
}

int tsim_tissue_assign(tsim_tissue *t, const tsim_celltype *ct, const unsigned char *mask, tsim_err *e)
{
    int k = tsim_tissue_add_type(t, ct, e);
    if (k < 0) return k;
    int changed = 0;
    for (int i = 0; i < t->n; i++)
        if (mask[i]) {
            t->species[i] = (uint16_t)k;
            changed++;
        }
    tsim_refresh_friction_(t);
    int st = ensure_orient(t, e);
    if (st) return -st;
    tsim_nlist_invalidate_(t);
    return changed;
}
