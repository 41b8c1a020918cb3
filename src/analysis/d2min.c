/* d2min — the Falk–Langer D²min with the best local affine map J = Y X⁻¹, over the
 * neighbours of the shared pair search (pairs.c); the default cutoff is the first
 * minimum of g(r) (rdf.c).  See d2min.h and docs/analysis.md. */
#include "d2min.h"

#include <gsl/gsl_eigen.h>
#include <gsl/gsl_errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/minimage.h"
#include "pairs.h"
#include "rdf.h"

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

/* the options and inputs: the minimum neighbour count and condition limit in effect */
static int check_inputs(const char *fn, const double *ref, const double *cur, size_t n, const tsim_d2min_opts *o,
                        int *minnb_out, double *maxc_out, tsim_err *e)
{
    int s = tsim_geom_check(fn, &o->geom, e);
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
    if ((s = tsim_points_check_finite(fn, "ref", ref, n, dim, e))) return s;
    if ((s = tsim_points_check_finite(fn, "cur", cur, n, dim, e))) return s;
    *minnb_out = minnb;
    *maxc_out = maxc;
    return 0;
}

/* the cutoff: the one given, or the first minimum of the reference's g(r) */
static int choose_cutoff(const char *fn, const double *ref, size_t n, const tsim_d2min_opts *o,
                         tsim_d2min_out *out, tsim_err *e)
{
    double rc = o->cutoff;
    out->cutoff_from_rdf = 0;
    if (!(rc > 0)) { /* NaN, 0 or negative: take the first minimum of g(r) */
        tsim_rdf_opts ro;
        tsim_rdf_opts_init(&ro, o->geom.dim);
        ro.geom = o->geom;
        ro.nbins = 80;
        double *rr = malloc(2 * ro.nbins * sizeof(double));
        if (!rr) return tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory", fn);
        tsim_err e2;
        double rpk, gpk, rmin;
        int s = tsim_rdf(ref, n, &ro, rr, rr + ro.nbins, NULL, &e2);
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
    return 0;
}

/* GSL's workspace for the eigen-decomposition of X */
typedef struct eig {
    gsl_eigen_symmv_workspace *ws;
    gsl_matrix *Xm, *V;
    gsl_vector *lam;
} eig;

static int eig_alloc(eig *g, int dim)
{
    g->ws = gsl_eigen_symmv_alloc((size_t)dim);
    g->Xm = gsl_matrix_alloc((size_t)dim, (size_t)dim);
    g->V = gsl_matrix_alloc((size_t)dim, (size_t)dim);
    g->lam = gsl_vector_alloc((size_t)dim);
    return g->ws && g->Xm && g->V && g->lam;
}

static void eig_free(eig *g)
{
    if (g->ws) gsl_eigen_symmv_free(g->ws);
    if (g->Xm) gsl_matrix_free(g->Xm);
    if (g->V) gsl_matrix_free(g->V);
    if (g->lam) gsl_vector_free(g->lam);
}

/* X⁻¹ from X's eigen-decomposition; 0 when X is singular or worse conditioned than maxc */
static int invert_x(eig *g, const double X[3][3], int dim, double maxc, double Xi[3][3])
{
    for (int a = 0; a < dim; a++)
        for (int c = 0; c < dim; c++) gsl_matrix_set(g->Xm, (size_t)a, (size_t)c, X[a][c]);
    if (gsl_eigen_symmv(g->Xm, g->lam, g->V, g->ws) != GSL_SUCCESS) return 0;
    double lmin = INFINITY, lmax = 0;
    for (int a = 0; a < dim; a++) {
        double l = gsl_vector_get(g->lam, (size_t)a);
        if (l < lmin) lmin = l;
        if (l > lmax) lmax = l;
    }
    if (!(lmin > 0) || lmax / lmin > maxc) return 0;
    for (int a = 0; a < dim; a++)
        for (int c = 0; c < dim; c++) {
            double v = 0;
            for (int m = 0; m < dim; m++)
                v += gsl_matrix_get(g->V, (size_t)a, (size_t)m) * gsl_matrix_get(g->V, (size_t)c, (size_t)m) /
                     gsl_vector_get(g->lam, (size_t)m);
            Xi[a][c] = v;
        }
    return 1;
}

/* the best affine map J = Y X⁻¹ of one cell's neighbour vectors; 0 when X is not invertible */
static int local_map(eig *g, const nbuf *b, int dim, double maxc, double J[3][3])
{
    double X[3][3] = {{0}}, Y[3][3] = {{0}}, Xi[3][3] = {{0}};
    for (size_t k = 0; k < b->len; k++) {
        const double *dr = b->dref + 3 * k, *dc = b->dcur + 3 * k;
        for (int a = 0; a < dim; a++)
            for (int c = 0; c < dim; c++) {
                X[a][c] += dr[a] * dr[c];
                Y[a][c] += dc[a] * dr[c];
            }
    }
    if (!invert_x(g, X, dim, maxc, Xi)) return 0;
    for (int a = 0; a < dim; a++)
        for (int c = 0; c < dim; c++) {
            double v = 0;
            for (int m = 0; m < dim; m++) v += Y[a][m] * Xi[m][c];
            J[a][c] = v;
        }
    return 1;
}

/* cell j without a valid map: NaN and not valid */
static void put_invalid(tsim_d2min_out *out, size_t j, int dim)
{
    out->d2min[j] = NAN;
    if (out->valid) out->valid[j] = 0;
    if (out->J) for (int a = 0; a < dim * dim; a++) out->J[j * (size_t)(dim * dim) + (size_t)a] = NAN;
    if (out->nonaffine) for (int a = 0; a < dim; a++) out->nonaffine[j * (size_t)dim + (size_t)a] = NAN;
}

/* cell j's D²min (mean squared residual of J), J and mean non-affine displacement */
static void put_valid(tsim_d2min_out *out, size_t j, const nbuf *b, const double J[3][3], int dim)
{
    size_t nn = b->len;
    double sum = 0, mres[3] = {0, 0, 0};
    for (size_t k = 0; k < nn; k++) {
        const double *dr = b->dref + 3 * k, *dc = b->dcur + 3 * k;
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

int tsim_d2min(const double *ref, const double *cur, size_t n, const tsim_d2min_opts *o,
               tsim_d2min_out *out, tsim_err *e)
{
    const char *fn = "tsim_d2min";
    gsl_set_error_handler_off();
    if (!o || !out || !out->d2min)
        return tsim_err_set(e, TSIM_EINVAL, "%s: options, output and output d2min must not be NULL", fn);
    if (!ref || !cur) return tsim_err_set(e, TSIM_EINVAL, "%s: ref and cur must not be NULL", fn);
    int minnb = 0, dim = o->geom.dim, s;
    double maxc = 0;
    if ((s = check_inputs(fn, ref, cur, n, o, &minnb, &maxc, e))) return s;
    if ((s = choose_cutoff(fn, ref, n, o, out, e))) return s;

    tsim_pair_grid g;
    if ((s = tsim_pair_grid_build(&g, ref, n, &o->geom, out->cutoff, fn, e))) return s;
    nbuf b;
    memset(&b, 0, sizeof b);
    b.cur = cur;
    b.dim = dim;
    b.periodic = o->geom.periodic;
    b.Ly = o->geom.box[1];
    b.strain = o->strain;
    eig w = {0};
    if (!eig_alloc(&w, dim)) {
        s = tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory", fn);
        goto done;
    }
    out->n_valid = 0;
    for (size_t j = 0; j < n; j++) {
        b.len = 0;
        tsim_pair_grid_visit(&g, j, collect, &b);
        if (b.oom) { s = tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory for neighbour lists", fn); goto done; }
        if (out->neighbours) out->neighbours[j] = (int)b.len;
        double J[3][3] = {{0}};
        if (b.len >= (size_t)minnb && local_map(&w, &b, dim, maxc, J)) put_valid(out, j, &b, J, dim);
        else put_invalid(out, j, dim);
    }
    s = TSIM_OK;
done:
    free(b.dref);
    free(b.dcur);
    eig_free(&w);
    tsim_pair_grid_free(&g);
    return s;
}
