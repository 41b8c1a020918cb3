/* geometry — selectors that choose cells to receive a type: a random subset, a
 * sphere, a shell, a slab, everything, and their combinations (and, or, not).
 * Nodes are reference counted so that a Lua object can hold a combination whose
 * parts are also held elsewhere. */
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

static tsim_geometry *node(gkind k)
{
    tsim_geometry *g = calloc(1, sizeof *g);
    if (g) { g->refs = 1; g->kind = k; }
    return g;
}

tsim_geometry *tsim_geometry_all(void) { return node(G_ALL); }

tsim_geometry *tsim_geometry_random(long count, double fraction, uint64_t seed, int has_seed)
{
    tsim_geometry *g = node(G_RANDOM);
    if (g) { g->count = count; g->fraction = fraction; g->seed = seed; g->has_seed = has_seed; }
    return g;
}

static void set_centre(tsim_geometry *g, const double *c)
{
    if (c) { memcpy(g->centre, c, sizeof g->centre); g->has_centre = 1; }
}

tsim_geometry *tsim_geometry_sphere(double radius, const double *centre)
{
    tsim_geometry *g = node(G_SPHERE);
    if (g) { g->r_in = -1; g->r_out = radius; set_centre(g, centre); }
    return g;
}

tsim_geometry *tsim_geometry_shell(double r_in, double r_out, const double *centre)
{
    tsim_geometry *g = node(G_SHELL);
    if (g) { g->r_in = r_in; g->r_out = r_out; set_centre(g, centre); }
    return g;
}

tsim_geometry *tsim_geometry_slab(int axis, double lo, double hi)
{
    tsim_geometry *g = node(G_SLAB);
    if (g) { g->axis = axis; g->lo = lo; g->hi = hi; }
    return g;
}

tsim_geometry *tsim_geometry_ref(tsim_geometry *g)
{
    if (g) g->refs++;
    return g;
}

static tsim_geometry *combine(gkind k, tsim_geometry *a, tsim_geometry *b)
{
    tsim_geometry *g = node(k);
    if (g) { g->a = tsim_geometry_ref(a); g->b = tsim_geometry_ref(b); }
    return g;
}

tsim_geometry *tsim_geometry_and(tsim_geometry *a, tsim_geometry *b) { return combine(G_AND, a, b); }
tsim_geometry *tsim_geometry_or(tsim_geometry *a, tsim_geometry *b) { return combine(G_OR, a, b); }
tsim_geometry *tsim_geometry_not(tsim_geometry *a) { return combine(G_NOT, a, NULL); }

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
    if (!g) return -tsim_err_set(e, TSIM_EINVAL, "geometry: NULL selector");
    return select_rec(g, t, mask, e);
}
