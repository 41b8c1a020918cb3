/* d2min — neighbour search (cell list, minimum image with an optional Lees–Edwards
 * offset) and the Falk–Langer D²min with the best local affine map J = Y X⁻¹.
 * See analysis.h and docs/analysis.md. */
#include "analysis.h"
#include "core/minimage.h"

#include <gsl/gsl_eigen.h>
#include <gsl/gsl_errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---------------------------------------------------------------- cell list ---- */

typedef struct grid {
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
} grid;

static void grid_free(grid *g)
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

/* Smallest perpendicular width of the (possibly sheared) periodic cell. */
static double min_width(const tsim_geom *g)
{
    double Lx = g->box[0], Ly = g->box[1];
    double o = g->offset - Lx * floor(g->offset / Lx + 0.5); /* reduce into [-Lx/2, Lx/2] */
    double wx = Lx * Ly / sqrt(Ly * Ly + o * o);
    double w = wx < Ly ? wx : Ly;
    if (g->dim == 3 && g->box[2] < w) w = g->box[2];
    return w;
}

static int check_geom(const char *fn, const tsim_geom *g, tsim_err *e)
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

static int check_finite(const char *fn, const char *what, const double *v, size_t n, int dim,
                        tsim_err *e)
{
    for (size_t i = 0; i < n * (size_t)dim; i++)
        if (!isfinite(v[i]))
            return tsim_err_set(e, TSIM_EINVAL, "%s: %s[%zu] component %d must be finite, got %g", fn,
                                what, i / (size_t)dim + 1, (int)(i % (size_t)dim) + 1, v[i]);
    return TSIM_OK;
}

static int grid_build(grid *g, const double *pos, size_t n, const tsim_geom *geo, double rc,
                      const char *fn, tsim_err *e)
{
    memset(g, 0, sizeof *g);
    g->pos = pos;
    g->n = n;
    g->dim = geo->dim;
    g->periodic = geo->periodic;
    g->rc2 = rc * rc;
    g->nc[0] = g->nc[1] = g->nc[2] = 1;
    int d = geo->dim;
    /* cap the number of cells at max(64, 4n) */
    double cap = 4.0 * (double)n;
    if (cap < 64) cap = 64;
    if (geo->periodic) {
        for (int a = 0; a < 3; a++) {
            g->L[a] = a < d ? geo->box[a] : 1.0;
            g->invL[a] = 1.0 / g->L[a];
        }
        g->off = geo->offset;
        double w = min_width(geo);
        if (!(rc < 0.5 * w))
            return tsim_err_set(e, TSIM_EINVAL,
                                "%s: cutoff must be < half the smallest box width (%g µm), got %g µm",
                                fn, 0.5 * w, rc);
        double o = fabs(g->off - g->L[0] * floor(g->off / g->L[0] + 0.5));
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
                break;
            }
            s *= 1.5;
        }
    } else {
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
    size_t ncell = (size_t)g->nc[0] * (size_t)g->nc[1] * (size_t)g->nc[2];
    g->start = calloc(ncell + 1, sizeof(size_t));
    g->item = malloc((n ? n : 1) * sizeof(size_t));
    g->cellof = malloc((n ? n : 1) * sizeof(size_t));
    if (!g->start || !g->item || !g->cellof) {
        grid_free(g);
        return tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory for the cell list (%zu cells)", fn, ncell);
    }
    for (size_t i = 0; i < n; i++) {
        const double *r = pos + i * (size_t)d;
        int c[3] = {0, 0, 0};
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
        size_t ci = ((size_t)c[2] * (size_t)g->nc[1] + (size_t)c[1]) * (size_t)g->nc[0] + (size_t)c[0];
        g->cellof[i] = ci;
        g->start[ci + 1]++;
    }
    for (size_t c = 0; c < ncell; c++) g->start[c + 1] += g->start[c];
    size_t *fill = malloc((ncell ? ncell : 1) * sizeof(size_t));
    if (!fill) {
        grid_free(g);
        return tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory for the cell list", fn);
    }
    memcpy(fill, g->start, ncell * sizeof(size_t));
    for (size_t i = 0; i < n; i++) g->item[fill[g->cellof[i]]++] = i;
    free(fill);
    return TSIM_OK;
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
static int grid_visit(const grid *g, size_t j, tsim_pair_fn fn, void *ctx)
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
    int s = check_geom(fn_name, geo, e);
    if (s) return s;
    if (!pos || !fn) return tsim_err_set(e, TSIM_EINVAL, "%s: pos and fn must not be NULL", fn_name);
    if (!(rc > 0) || !isfinite(rc))
        return tsim_err_set(e, TSIM_EINVAL, "%s: rc must be a finite length > 0 µm, got %g", fn_name, rc);
    if ((s = check_finite(fn_name, "pos", pos, n, geo->dim, e))) return s;
    if (n == 0) return TSIM_OK;
    grid g;
    if ((s = grid_build(&g, pos, n, geo, rc, fn_name, e))) return s;
    int r = 0;
    for (size_t j = 0; j < n && !r; j++) r = grid_visit(&g, j, fn, ctx);
    grid_free(&g);
    return r;
}

/* ------------------------------------------------------------------- D²min ---- */

void tsim_d2min_opts_init(tsim_d2min_opts *o, int dim)
{
    memset(o, 0, sizeof *o);
    o->geom.dim = dim;
    o->cutoff = NAN;
}

typedef struct nbuf {
    double *dref, *dcur; /* 3 per neighbour */
    size_t len, cap;
    const double *cur;
    int dim;
    double Ly, strain;
    int periodic;
    int oom;
} nbuf;

static int collect(size_t j, size_t i, const double *d, const double *shift, void *ctx)
{
    nbuf *b = ctx;
    if (b->len == b->cap) {
        size_t nc = b->cap ? 2 * b->cap : 64;
        double *a = realloc(b->dref, nc * 3 * sizeof(double));
        if (!a) { b->oom = 1; return 1; }
        b->dref = a;
        a = realloc(b->dcur, nc * 3 * sizeof(double));
        if (!a) { b->oom = 1; return 1; }
        b->dcur = a;
        b->cap = nc;
    }
    int dim = b->dim;
    const double *ci = b->cur + i * (size_t)dim, *cj = b->cur + j * (size_t)dim;
    double *dr = b->dref + 3 * b->len, *dc = b->dcur + 3 * b->len;
    for (int a = 0; a < 3; a++) {
        dr[a] = d[a];
        dc[a] = a < dim ? ci[a] - cj[a] - shift[a] : 0.0;
    }
    if (b->periodic && b->strain != 0.0) {
        double sy = tsim_image_round(shift[1] / b->Ly); /* shift[1] = s_y L_y exactly */
        dc[0] -= sy * b->strain * b->Ly;
    }
    b->len++;
    return 0;
}

int tsim_d2min(const double *ref, const double *cur, size_t n, const tsim_d2min_opts *o,
               tsim_d2min_out *out, tsim_err *e)
{
    const char *fn = "tsim_d2min";
    gsl_set_error_handler_off();
    if (!o || !out || !out->d2min)
        return tsim_err_set(e, TSIM_EINVAL, "%s: options, output and output d2min must not be NULL", fn);
    if (!ref || !cur) return tsim_err_set(e, TSIM_EINVAL, "%s: ref and cur must not be NULL", fn);
    int s = check_geom(fn, &o->geom, e);
    if (s) return s;
    int dim = o->geom.dim;
    int minnb = o->min_neighbours ? o->min_neighbours : dim + 1;
    if (minnb < dim)
        return tsim_err_set(e, TSIM_EINVAL, "%s: min_neighbours must be >= dim = %d, got %d", fn, dim,
                            o->min_neighbours);
    double maxc = o->max_cond > 0 ? o->max_cond : 1e8;
    if (!(o->max_cond >= 0) || !isfinite(maxc))
        return tsim_err_set(e, TSIM_EINVAL, "%s: max_cond must be a finite number >= 1 (0: default 1e8), got %g",
                            fn, o->max_cond);
    if (!isfinite(o->strain))
        return tsim_err_set(e, TSIM_EINVAL, "%s: strain must be finite, got %g", fn, o->strain);
    if (n < (size_t)minnb + 1)
        return tsim_err_set(e, TSIM_EINVAL,
                            "%s: ref has %zu cells, but at least min_neighbours + 1 = %d are needed", fn,
                            n, minnb + 1);
    if ((s = check_finite(fn, "ref", ref, n, dim, e))) return s;
    if ((s = check_finite(fn, "cur", cur, n, dim, e))) return s;

    double rc = o->cutoff;
    out->cutoff_from_rdf = 0;
    if (!(rc > 0)) { /* NaN, 0 or negative: take the first minimum of g(r) */
        tsim_rdf_opts ro;
        tsim_rdf_opts_init(&ro, dim);
        ro.geom = o->geom;
        ro.nbins = 80;
        double *rr = malloc(2 * ro.nbins * sizeof(double));
        if (!rr) return tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory", fn);
        tsim_err e2;
        double rpk, gpk, rmin;
        s = tsim_rdf(ref, n, &ro, rr, rr + ro.nbins, NULL, &e2);
        if (!s) s = tsim_rdf_landmarks(rr, rr + ro.nbins, ro.nbins, 2, &rpk, &gpk, &rmin, &e2);
        free(rr);
        if (s)
            return tsim_err_set(e, TSIM_EINVAL,
                                "%s: cutoff not given and no first minimum of g(r) of the reference "
                                "was found (%s); pass cutoff (µm)", fn, e2.msg);
        rc = rmin;
        out->cutoff_from_rdf = 1;
    }
    if (!isfinite(rc))
        return tsim_err_set(e, TSIM_EINVAL, "%s: cutoff must be finite, got %g", fn, rc);
    out->cutoff = rc;

    grid g;
    if ((s = grid_build(&g, ref, n, &o->geom, rc, fn, e))) return s;
    nbuf b;
    memset(&b, 0, sizeof b);
    b.cur = cur;
    b.dim = dim;
    b.periodic = o->geom.periodic;
    b.Ly = o->geom.box[1];
    b.strain = o->strain;
    gsl_eigen_symmv_workspace *ws = gsl_eigen_symmv_alloc((size_t)dim);
    gsl_matrix *Xm = gsl_matrix_alloc((size_t)dim, (size_t)dim);
    gsl_matrix *V = gsl_matrix_alloc((size_t)dim, (size_t)dim);
    gsl_vector *lam = gsl_vector_alloc((size_t)dim);
    if (!ws || !Xm || !V || !lam) {
        s = tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory", fn);
        goto done;
    }
    out->n_valid = 0;
    for (size_t j = 0; j < n; j++) {
        b.len = 0;
        grid_visit(&g, j, collect, &b);
        if (b.oom) { s = tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory for neighbour lists", fn); goto done; }
        size_t nn = b.len;
        if (out->neighbours) out->neighbours[j] = (int)nn;
        int ok = nn >= (size_t)minnb;
        double X[3][3] = {{0}}, Y[3][3] = {{0}}, Xi[3][3] = {{0}}, J[3][3] = {{0}};
        if (ok) {
            for (size_t k = 0; k < nn; k++) {
                const double *dr = b.dref + 3 * k, *dc = b.dcur + 3 * k;
                for (int a = 0; a < dim; a++)
                    for (int c = 0; c < dim; c++) {
                        X[a][c] += dr[a] * dr[c];
                        Y[a][c] += dc[a] * dr[c];
                    }
            }
            for (int a = 0; a < dim; a++)
                for (int c = 0; c < dim; c++) gsl_matrix_set(Xm, (size_t)a, (size_t)c, X[a][c]);
            if (gsl_eigen_symmv(Xm, lam, V, ws) != GSL_SUCCESS) ok = 0;
            double lmin = INFINITY, lmax = 0;
            for (int a = 0; a < dim && ok; a++) {
                double l = gsl_vector_get(lam, (size_t)a);
                if (l < lmin) lmin = l;
                if (l > lmax) lmax = l;
            }
            if (ok && (!(lmin > 0) || lmax / lmin > maxc)) ok = 0;
            if (ok) {
                for (int a = 0; a < dim; a++)
                    for (int c = 0; c < dim; c++) {
                        double v = 0;
                        for (int m = 0; m < dim; m++)
                            v += gsl_matrix_get(V, (size_t)a, (size_t)m) * gsl_matrix_get(V, (size_t)c, (size_t)m) /
                                 gsl_vector_get(lam, (size_t)m);
                        Xi[a][c] = v;
                    }
                for (int a = 0; a < dim; a++)
                    for (int c = 0; c < dim; c++) {
                        double v = 0;
                        for (int m = 0; m < dim; m++) v += Y[a][m] * Xi[m][c];
                        J[a][c] = v;
                    }
            }
        }
        if (!ok) {
            out->d2min[j] = NAN;
            if (out->valid) out->valid[j] = 0;
            if (out->J) for (int a = 0; a < dim * dim; a++) out->J[j * (size_t)(dim * dim) + (size_t)a] = NAN;
            if (out->nonaffine) for (int a = 0; a < dim; a++) out->nonaffine[j * (size_t)dim + (size_t)a] = NAN;
            continue;
        }
        double sum = 0, mres[3] = {0, 0, 0};
        for (size_t k = 0; k < nn; k++) {
            const double *dr = b.dref + 3 * k, *dc = b.dcur + 3 * k;
            for (int a = 0; a < dim; a++) {
                double r = dc[a];
                for (int c = 0; c < dim; c++) r -= J[a][c] * dr[c];
                sum += r * r;
                mres[a] += r;
            }
        }
        out->d2min[j] = sum / (double)nn;
        if (out->valid) out->valid[j] = 1;
        if (out->J)
            for (int a = 0; a < dim; a++)
                for (int c = 0; c < dim; c++) out->J[j * (size_t)(dim * dim) + (size_t)(a * dim + c)] = J[a][c];
        if (out->nonaffine)
            for (int a = 0; a < dim; a++) out->nonaffine[j * (size_t)dim + (size_t)a] = -mres[a] / (double)nn;
        out->n_valid++;
    }
    s = TSIM_OK;
done:
    free(b.dref);
    free(b.dcur);
    if (ws) gsl_eigen_symmv_free(ws);
    if (Xm) gsl_matrix_free(Xm);
    if (V) gsl_matrix_free(V);
    if (lam) gsl_vector_free(lam);
    grid_free(&g);
    return s;
}
