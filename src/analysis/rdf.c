/* rdf — the pair correlation g(r) over the shared pair search (pairs.c) and its
 * landmarks (first peak, first minimum).  See rdf.h and docs/analysis.md. */
#include "rdf.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pairs.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ------------------------------------------------------------------- g(r) ---- */

void tsim_rdf_opts_init(tsim_rdf_opts *o, int dim)
{
    memset(o, 0, sizeof *o);
    o->geom.dim = dim;
}

typedef struct rdf_ctx {
    double *count;
    size_t nbins;
    double dr;
} rdf_ctx;

static int rdf_pair(size_t j, size_t i, const double *d, const double *shift, void *ctx)
{
    (void)shift;
    if (i <= j) return 0; /* each unordered pair once */
    rdf_ctx *c = ctx;
    double r = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    size_t b = (size_t)(r / c->dr);
    if (b < c->nbins) c->count[b] += 1.0;
    return 0;
}

int tsim_rdf(const double *pos, size_t n, const tsim_rdf_opts *o, double *r, double *g,
             double *rmax_used, tsim_err *e)
{
    const char *fn = "tsim_rdf";
    if (!o || !pos || !r || !g) return tsim_err_set(e, TSIM_EINVAL, "%s: pos, opts, r and g must not be NULL", fn);
    int dim = o->geom.dim;
    if (dim != 2 && dim != 3) return tsim_err_set(e, TSIM_EINVAL, "%s: dim must be 2 or 3, got %d", fn, dim);
    if (n < 2) return tsim_err_set(e, TSIM_EINVAL, "%s: need at least 2 cells, got %zu", fn, n);
    size_t nb = o->nbins ? o->nbins : 60;
    int s = tsim_points_check_finite(fn, "pos", pos, n, dim, e);
    if (s) return s;
    double V;
    if (o->geom.periodic) {
        for (int a = 0; a < dim; a++)
            if (!(o->geom.box[a] > 0) || !isfinite(o->geom.box[a]))
                return tsim_err_set(e, TSIM_EINVAL, "%s: box[%d] must be a finite length > 0 µm, got %g", fn,
                                    a + 1, o->geom.box[a]);
        V = 1;
        for (int a = 0; a < dim; a++) V *= o->geom.box[a];
    } else if (o->volume > 0) {
        V = o->volume;
    } else {
        V = 1;
        for (int a = 0; a < dim; a++) {
            double lo = pos[a], hi = pos[a];
            for (size_t i = 1; i < n; i++) {
                double x = pos[i * (size_t)dim + (size_t)a];
                if (x < lo) lo = x;
                if (x > hi) hi = x;
            }
            V *= hi - lo;
        }
        if (!(V > 0))
            return tsim_err_set(e, TSIM_EINVAL, "%s: the positions span no volume (all in a plane?); pass volume", fn);
    }
    double rmax = o->rmax;
    if (!(rmax > 0)) {
        rmax = 3.0 * pow(V / (double)n, 1.0 / dim);
        if (o->geom.periodic) {
            double h = 0.5 * tsim_geom_min_width(&o->geom) * (1 - 1e-9);
            if (rmax > h) rmax = h;
        }
    }
    if (!isfinite(rmax)) return tsim_err_set(e, TSIM_EINVAL, "%s: rmax must be finite, got %g", fn, rmax);
    if (rmax_used) *rmax_used = rmax;
    double *cnt = calloc(nb, sizeof(double));
    if (!cnt) return tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory", fn);
    rdf_ctx c = {cnt, nb, rmax / (double)nb};
    tsim_err e2;
    s = tsim_neighbours_foreach(pos, n, &o->geom, rmax, rdf_pair, &c, &e2);
    if (s) {
        free(cnt);
        return tsim_err_set(e, s, "%s: %s", fn, e2.msg);
    }
    double npairs = 0.5 * (double)n * (double)(n - 1);
    for (size_t b = 0; b < nb; b++) {
        double r1 = b * c.dr, r2 = (b + 1) * c.dr;
        double shell = dim == 3 ? 4.0 / 3.0 * M_PI * (r2 * r2 * r2 - r1 * r1 * r1) : M_PI * (r2 * r2 - r1 * r1);
        r[b] = 0.5 * (r1 + r2);
        g[b] = cnt[b] / (npairs * shell / V);
    }
    free(cnt);
    return TSIM_OK;
}

static double parabolic(const double *y, size_t i, size_t n)
{
    if (i == 0 || i + 1 >= n) return 0;
    double den = y[i - 1] - 2 * y[i] + y[i + 1];
    if (den == 0) return 0;
    double d = 0.5 * (y[i - 1] - y[i + 1]) / den;
    if (d > 0.5) d = 0.5;
    if (d < -0.5) d = -0.5;
    return d;
}

int tsim_rdf_landmarks(const double *r, const double *g, size_t nb, int smooth, double *r_peak,
                       double *g_peak, double *r_min, tsim_err *e)
{
    const char *fn = "tsim_rdf_landmarks";
    if (r_peak) *r_peak = NAN;
    if (g_peak) *g_peak = NAN;
    if (r_min) *r_min = NAN;
    if (!r || !g) return tsim_err_set(e, TSIM_EINVAL, "%s: r and g must not be NULL", fn);
    if (nb < 5) return tsim_err_set(e, TSIM_EINVAL, "%s: need at least 5 bins, got %zu", fn, nb);
    if (smooth < 0 || smooth > 100)
        return tsim_err_set(e, TSIM_EINVAL, "%s: smooth must be in [0, 100], got %d", fn, smooth);
    for (size_t i = 0; i < nb; i++)
        if (!isfinite(r[i]) || !isfinite(g[i]))
            return tsim_err_set(e, TSIM_EINVAL, "%s: r[%zu] and g[%zu] must be finite", fn, i + 1, i + 1);
    double *s = malloc(2 * nb * sizeof(double));
    if (!s) return tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory", fn);
    double *t = s + nb;
    memcpy(s, g, nb * sizeof(double));
    for (int k = 0; k < smooth; k++) {
        t[0] = 0.75 * s[0] + 0.25 * s[1];
        t[nb - 1] = 0.75 * s[nb - 1] + 0.25 * s[nb - 2];
        for (size_t i = 1; i + 1 < nb; i++) t[i] = 0.25 * s[i - 1] + 0.5 * s[i] + 0.25 * s[i + 1];
        memcpy(s, t, nb * sizeof(double));
    }
    size_t p = 0;
    for (size_t i = 1; i < nb; i++)
        if (s[i] > s[p]) p = i;
    double h = r[1] - r[0];
    if (!(s[p] > 1.2) || p + 2 >= nb) {
        free(s);
        return tsim_err_set(e, TSIM_ENOCONV,
                            "%s: g(r) has no first peak above 1.2 inside the range (max %.3g at r = %.4g µm)",
                            fn, g[p], r[p]);
    }
    if (r_peak) *r_peak = r[p] + parabolic(s, p, nb) * h;
    if (g_peak) *g_peak = s[p];
    size_t m = p + 1, end = nb;
    int below = 0;
    for (size_t i = p + 1; i < nb; i++) {
        if (s[i] < 1) below = 1;
        if (below && s[i] > 1) { end = i; break; }
        if (s[i] < s[m]) m = i;
    }
    if (!below) { /* never below 1: first local minimum */
        m = 0;
        for (size_t i = p + 1; i + 1 < nb; i++)
            if (s[i] <= s[i - 1] && s[i] < s[i + 1]) { m = i; break; }
        if (!m) {
            free(s);
            return tsim_err_set(e, TSIM_ENOCONV, "%s: g(r) has no minimum after its peak at %.4g µm", fn, r[p]);
        }
    } else if (end == nb && m + 1 >= nb) {
        free(s);
        return tsim_err_set(e, TSIM_ENOCONV,
                            "%s: g(r) keeps falling to the end of the range (%.4g µm); increase rmax", fn,
                            r[nb - 1]);
    }
    if (r_min) *r_min = r[m] + parabolic(s, m, nb) * h;
    free(s);
    return TSIM_OK;
}
