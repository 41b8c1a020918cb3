/* geometry — selectors that choose cells to receive a type: a random subset, a
 * sphere, a shell, a slab, everything, and their combinations (and, or, not).
 * Nodes are reference counted so that a Lua object can hold a combination whose
 * parts are also held elsewhere. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rng.h"
#include "tissue_impl.h"

typedef enum { G_ALL, G_RANDOM, G_SPHERE, G_SHELL, G_SLAB, G_AND, G_OR, G_NOT } gkind;

struct tsim_geometry {
    int refs;
    gkind kind;
    long count;        /* random: exact count, or -1 for fraction */
    double fraction;
    uint64_t seed;
    int has_seed;
    double r_in, r_out; /* sphere: r_out = radius; shell: both */
    double centre[3];
    int has_centre;
    int axis;
    double lo, hi;
    tsim_geometry *a, *b;
};

static tsim_geometry *node(gkind k, const char *fn, tsim_err *e)
{
    tsim_geometry *g = calloc(1, sizeof *g);
    if (g) { g->refs = 1; g->kind = k; }
    else tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory", fn);
    return g;
}

/* The constructors' argument checks: NULL (with e set) when a value is out of range. */
#define BAD(cond, ...) \
    do { if (!(cond)) { tsim_err_set(e, TSIM_EINVAL, __VA_ARGS__); return NULL; } } while (0)

tsim_geometry *tsim_geometry_all(tsim_err *e) { return node(G_ALL, "tsim_geometry_all", e); }

tsim_geometry *tsim_geometry_random(long count, double fraction, uint64_t seed, int has_seed, tsim_err *e)
{
    const char *fn = "tsim_geometry_random";
    BAD(count >= -1, "%s: count must be >= 0 (cells), or -1 to use fraction, got %ld", fn, count);
    if (count < 0)
        BAD(fraction >= 0 && fraction <= 1, "%s: fraction must be in [0, 1], got %g", fn, fraction);
    tsim_geometry *g = node(G_RANDOM, fn, e);
    if (g) { g->count = count; g->fraction = fraction; g->seed = seed; g->has_seed = has_seed != 0; }
    return g;
}

static int set_centre(tsim_geometry *g, const double *c, const char *fn, tsim_err *e)
{
    if (!c) return TSIM_OK;
    for (int k = 0; k < 3; k++)
        if (!isfinite(c[k]))
            return tsim_err_set(e, TSIM_EINVAL, "%s: centre[%d] must be finite (µm), got %g", fn, k, c[k]);
    memcpy(g->centre, c, sizeof g->centre);
    g->has_centre = 1;
    return TSIM_OK;
}

static tsim_geometry *round_node(gkind k, double r_in, double r_out, const double *centre,
                                 const char *fn, tsim_err *e)
{
    tsim_geometry *g = node(k, fn, e);
    if (!g) return NULL;
    g->r_in = r_in;
    g->r_out = r_out;
    if (set_centre(g, centre, fn, e)) { free(g); return NULL; }
    return g;
}

tsim_geometry *tsim_geometry_sphere(double radius, const double *centre, tsim_err *e)
{
    const char *fn = "tsim_geometry_sphere";
    BAD(isfinite(radius) && radius >= 0, "%s: radius must be finite and >= 0 (µm), got %g", fn, radius);
    return round_node(G_SPHERE, -1, radius, centre, fn, e);
}

tsim_geometry *tsim_geometry_shell(double r_in, double r_out, const double *centre, tsim_err *e)
{
    const char *fn = "tsim_geometry_shell";
    BAD(isfinite(r_in) && r_in >= 0, "%s: r_in must be finite and >= 0 (µm), got %g", fn, r_in);
    BAD(isfinite(r_out) && r_out > r_in, "%s: r_out must be finite and > r_in = %g (µm), got %g", fn, r_in,
        r_out);
    return round_node(G_SHELL, r_in, r_out, centre, fn, e);
}

tsim_geometry *tsim_geometry_slab(int axis, double lo, double hi, tsim_err *e)
{
    const char *fn = "tsim_geometry_slab";
    BAD(axis >= 0 && axis <= 2, "%s: axis must be 0, 1 or 2 (x, y, z), got %d", fn, axis);
    BAD(!isnan(lo), "%s: lo must be a number (µm), got %g", fn, lo);
    BAD(!isnan(hi) && hi > lo, "%s: hi must be > lo = %g (µm), got %g", fn, lo, hi);
    tsim_geometry *g = node(G_SLAB, fn, e);
    if (g) { g->axis = axis; g->lo = lo; g->hi = hi; }
    return g;
}

tsim_geometry *tsim_geometry_ref(tsim_geometry *g)
{
    if (g) g->refs++;
    return g;
}

static tsim_geometry *combine(gkind k, tsim_geometry *a, tsim_geometry *b, const char *fn, tsim_err *e)
{
    BAD(a, "%s: first geometry is NULL", fn);
    BAD(b || k == G_NOT, "%s: second geometry is NULL", fn);
    tsim_geometry *g = node(k, fn, e);
    if (g) { g->a = tsim_geometry_ref(a); g->b = tsim_geometry_ref(b); }
    return g;
}
#undef BAD

tsim_geometry *tsim_geometry_and(tsim_geometry *a, tsim_geometry *b, tsim_err *e)
{
    return combine(G_AND, a, b, "tsim_geometry_and", e);
}
tsim_geometry *tsim_geometry_or(tsim_geometry *a, tsim_geometry *b, tsim_err *e)
{
    return combine(G_OR, a, b, "tsim_geometry_or", e);
}
tsim_geometry *tsim_geometry_not(tsim_geometry *a, tsim_err *e) { return combine(G_NOT, a, NULL, "tsim_geometry_not", e); }

void tsim_geometry_free(tsim_geometry *g)
{
    if (!g || --g->refs > 0) return;
    tsim_geometry_free(g->a);
    tsim_geometry_free(g->b);
    free(g);
}

/* Minimum-image distance² from the centre, in the unsheared box frame (the
 * selection is a property of the current wrapped configuration). */
static double dist2(const tsim_tissue *t, int i, const double c[3])
{
    double dx = t->pos[4 * i] - c[0], dy = t->pos[4 * i + 1] - c[1], dz = t->pos[4 * i + 2] - c[2];
    tsim_min_image_(&dx, &dy, &dz, t->L, t->invL, tsim_le_offset_(t));
    return dx * dx + dy * dy + dz * dz;
}

static long select_rec(const tsim_geometry *g, const tsim_tissue *t, unsigned char *mask, tsim_err *e)
{
    const int n = t->n;
    const double L = t->L;
    switch (g->kind) {
    case G_ALL:
        memset(mask, 1, (size_t)n);
        return n;
    case G_RANDOM: {
        long k = g->count >= 0 ? g->count : (long)floor(g->fraction * n + 0.5);
        if (k > n)
            return -tsim_err_set(e, TSIM_EINVAL, "geometry.random: field 'count' must be <= the number of cells (%d), got %ld", n, k);
        uint64_t seed = g->has_seed ? g->seed : t->seed ^ 0x9e3779b97f4a7c15ULL;
        int *idx = malloc((size_t)n * sizeof(int));
        if (!idx) return -tsim_err_set(e, TSIM_ENOMEM, "geometry.random: out of memory");
        for (int i = 0; i < n; i++) idx[i] = i;
        /* partial Fisher–Yates with counter-based uniforms: the first k are chosen */
        for (long s = 0; s < k; s++) {
            double u = tsim_uniform_(seed, (uint32_t)s, TSIM_STREAM_SELECT, 0);
            long r = s + (long)(u * (double)(n - s));
            if (r >= n) r = n - 1;
            int tmp = idx[s]; idx[s] = idx[r]; idx[r] = tmp;
        }
        memset(mask, 0, (size_t)n);
        for (long s = 0; s < k; s++) mask[idx[s]] = 1;
        free(idx);
        return k;
    }
    case G_SPHERE:
    case G_SHELL: {
        double c[3] = {L / 2, L / 2, L / 2};
        if (g->has_centre) memcpy(c, g->centre, sizeof c);
        const char *nm = g->kind == G_SPHERE ? "geometry.sphere" : "geometry.shell";
        if (g->r_out > L / 2)
            return -tsim_err_set(e, TSIM_EINVAL,
                                 "%s: field 'radius' must be <= half the box (%g µm) so the sphere does not "
                                 "overlap its periodic image, got %g µm (use more cells or a smaller radius)",
                                 nm, L / 2, g->r_out);
        long cnt = 0;
        double ro2 = g->r_out * g->r_out, ri2 = g->r_in > 0 ? g->r_in * g->r_in : -1;
        for (int i = 0; i < n; i++) {
            double d2 = dist2(t, i, c);
            mask[i] = (unsigned char)(g->kind == G_SPHERE ? d2 <= ro2 : (d2 >= ri2 && d2 < ro2));
            cnt += mask[i];
        }
        return cnt;
    }
    case G_SLAB: {
        long cnt = 0;
        for (int i = 0; i < n; i++) {
            double x = t->pos[4 * i + g->axis];
            mask[i] = (unsigned char)(x >= g->lo && x < g->hi);
            cnt += mask[i];
        }
        return cnt;
    }
    case G_AND:
    case G_OR:
    case G_NOT: {
        long r = select_rec(g->a, t, mask, e);
        if (r < 0) return r;
        if (g->kind == G_NOT) {
            long cnt = 0;
            for (int i = 0; i < n; i++) { mask[i] = !mask[i]; cnt += mask[i]; }
            return cnt;
        }
        unsigned char *m2 = malloc((size_t)n);
        if (!m2) return -tsim_err_set(e, TSIM_ENOMEM, "geometry: out of memory");
        r = select_rec(g->b, t, m2, e);
        if (r < 0) { free(m2); return r; }
        long cnt = 0;
        for (int i = 0; i < n; i++) {
            mask[i] = (unsigned char)(g->kind == G_AND ? (mask[i] && m2[i]) : (mask[i] || m2[i]));
            cnt += mask[i];
        }
        free(m2);
        return cnt;
    }
    }
    return -tsim_err_set(e, TSIM_EINVAL, "geometry: unknown kind");
}

long tsim_geometry_select(const tsim_geometry *g, const tsim_tissue *t, unsigned char *mask, tsim_err *e)
{
    if (!g || !t || !mask)
        return -tsim_err_set(e, TSIM_EINVAL, "tsim_geometry_select: %s is NULL",
                             !g ? "the geometry" : !t ? "the tissue" : "mask");
    return select_rec(g, t, mask, e);
}
