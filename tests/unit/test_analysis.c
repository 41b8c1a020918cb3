/* test_analysis — known answers for D²min, neighbour search, g(r), MSD, F_s, τ_α, D,
 * histograms, Q/χ4, rheology and track reading.  Every check can fail. */
#include <gsl/gsl_multifit.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/analysis.h"
#include "check.h"

static gsl_rng *rng;

static double urand(double a, double b) { return a + (b - a) * gsl_rng_uniform(rng); }

/* random 3x3 (or 2x2) matrix near the identity */
static void random_J(int dim, double *J)
{
    for (int a = 0; a < dim; a++)
        for (int c = 0; c < dim; c++) J[a * dim + c] = (a == c ? 1.0 : 0.0) + urand(-0.3, 0.3);
}


/* ---------------------------------------------------------------- D²min ---- */

static void test_affine_random_J(int dim)
{
    size_t n = 400;
    double L = 60;
    double *ref = malloc(n * dim * sizeof(double)), *cur = malloc(n * dim * sizeof(double));
    double J0[9], t0[3] = {3.0, -2.0, 7.5};
    random_J(dim, J0);
    for (size_t i = 0; i < n; i++)
        for (int c = 0; c < dim; c++) ref[i * dim + c] = urand(0, L);
    for (size_t i = 0; i < n; i++)
        for (int a = 0; a < dim; a++) {
            double v = t0[a];
            for (int c = 0; c < dim; c++) v += J0[a * dim + c] * ref[i * dim + c];
            cur[i * dim + a] = v;
        }
    tsim_d2min_opts o;
    tsim_d2min_opts_init(&o, dim);
    o.cutoff = dim == 3 ? 14.0 : 9.0;
    double *d2 = malloc(n * sizeof(double)), *J = malloc(n * 9 * sizeof(double)), *na = malloc(n * 3 * sizeof(double));
    int *valid = malloc(n * sizeof(int)), *nb = malloc(n * sizeof(int));
    tsim_d2min_out out = {d2, J, na, valid, nb, 0, 0, 0};
    tsim_err e;
    int s = tsim_d2min(ref, cur, n, &o, &out, &e);
    char name[128];
    snprintf(name, sizeof name, "d2min %dD random affine J: status ok", dim);
    CHECK(s == 0, name);
    double md = 0, mj = 0, mna = 0;
    size_t nv = 0;
    for (size_t i = 0; i < n; i++) {
        if (!valid[i]) continue;
        nv++;
        if (d2[i] > md) md = d2[i];
        for (int k = 0; k < dim * dim; k++) {
            double dj = fabs(J[i * dim * dim + k] - J0[k]);
            if (dj > mj) mj = dj;
        }
        for (int k = 0; k < dim; k++)
            if (fabs(na[i * dim + k]) > mna) mna = fabs(na[i * dim + k]);
    }
    snprintf(name, sizeof name, "d2min %dD random affine J: most cells valid (%zu of %zu)", dim, nv, n);
    CHECK(nv > n * 9 / 10 && nv == out.n_valid, name);
    snprintf(name, sizeof name, "d2min %dD random affine J: max D2min <= 1e-10", dim);
    CHECK_ABS(md, 0, 1e-10, name);
    snprintf(name, sizeof name, "d2min %dD random affine J: J recovered to 1e-10", dim);
    CHECK_ABS(mj, 0, 1e-10, name);
    snprintf(name, sizeof name, "d2min %dD random affine J: non-affine displacement 0", dim);
    CHECK_ABS(mna, 0, 1e-10, name);
    free(ref); free(cur); free(d2); free(J); free(na); free(valid); free(nb);
}

/* Simple shear to strain gamma in a periodic box, optionally starting from a reference
 * that is itself sheared by gamma0 (Lees–Edwards offset gamma0*L, positions wrapped). */
static void test_shear_periodic(double gamma0, double gamma)
{
    size_t n = 1500;
    int dim = 3;
    double L = 50;
    double *ref = malloc(n * 3 * sizeof(double)), *cur = malloc(n * 3 * sizeof(double));
    for (size_t i = 0; i < n; i++) {
        double x = urand(0, L), y = urand(0, L), z = urand(0, L);
        x += gamma0 * y;             /* affine to gamma0 ...           */
        x -= L * floor(x / L);       /* ... wrapped in x (LE box)       */
        ref[3 * i] = x; ref[3 * i + 1] = y; ref[3 * i + 2] = z;
        cur[3 * i] = x + gamma * y;  /* unwrapped continuation         */
        cur[3 * i + 1] = y; cur[3 * i + 2] = z;
    }
    tsim_d2min_opts o;
    tsim_d2min_opts_init(&o, dim);
    o.cutoff = 9.0;
    o.geom.periodic = 1;
    o.geom.box[0] = o.geom.box[1] = o.geom.box[2] = L;
    o.geom.offset = gamma0 * L;
    o.strain = gamma;
    double *d2 = malloc(n * sizeof(double)), *J = malloc(n * 9 * sizeof(double));
    int *valid = malloc(n * sizeof(int));
    tsim_d2min_out out = {d2, J, NULL, valid, NULL, 0, 0, 0};
    tsim_err e;
    int s = tsim_d2min(ref, cur, n, &o, &out, &e);
    char name[160];
    snprintf(name, sizeof name, "d2min shear gamma0=%g -> +%g periodic: status ok", gamma0, gamma);
    CHECK(s == 0, name);
    double md = 0, mj = 0;
    double J0[9] = {1, gamma, 0, 0, 1, 0, 0, 0, 1};
    for (size_t i = 0; i < n; i++) {
        if (!valid[i]) continue;
        if (d2[i] > md) md = d2[i];
        for (int k = 0; k < 9; k++)
            if (fabs(J[9 * i + k] - J0[k]) > mj) mj = fabs(J[9 * i + k] - J0[k]);
    }
    snprintf(name, sizeof name, "d2min shear gamma0=%g -> +%g: all %zu cells valid", gamma0, gamma, n);
    CHECK(out.n_valid == n, name);
    snprintf(name, sizeof name, "d2min shear gamma0=%g -> +%g: max D2min <= 1e-10", gamma0, gamma);
    CHECK_ABS(md, 0, 1e-10, name);
    snprintf(name, sizeof name, "d2min shear gamma0=%g -> +%g: J = simple shear to 1e-10", gamma0, gamma);
    CHECK_ABS(mj, 0, 1e-10, name);
    /* Without telling D²min the strain, the pairs across the gradient boundary look
     * non-affine: this shows the check above can fail. */
    o.strain = 0;
    s = tsim_d2min(ref, cur, n, &o, &out, &e);
    md = 0;
    for (size_t i = 0; i < n; i++)
        if (valid[i] && d2[i] > md) md = d2[i];
    snprintf(name, sizeof name, "d2min shear gamma0=%g -> +%g without strain: boundary cells non-affine", gamma0, gamma);
    CHECK(s == 0 && md > 1.0, name);
    free(ref); free(cur); free(d2); free(J); free(valid);
}

/* Square neighbourhood, centre moved by delta: D²min = |delta|², J = I, u_NA = delta;
 * the corner-less outer cells have one neighbour each -> invalid. */
static void test_hand_square(void)
{
    double ref[10] = {0, 0, 1, 0, -1, 0, 0, 1, 0, -1};
    double cur[10];
    memcpy(cur, ref, sizeof ref);
    double dx = 0.1, dy = -0.05;
    cur[0] += dx; cur[1] += dy;
    tsim_d2min_opts o;
    tsim_d2min_opts_init(&o, 2);
    o.cutoff = 1.2;
    double d2[5], J[20], na[10];
    int valid[5], nb[5];
    tsim_d2min_out out = {d2, J, na, valid, nb, 0, 0, 0};
    tsim_err e;
    int s = tsim_d2min(ref, cur, 5, &o, &out, &e);
    CHECK(s == 0, "d2min square: status ok");
    CHECK(valid[0] && nb[0] == 4, "d2min square: centre valid with 4 neighbours");
    CHECK_REL(d2[0], dx * dx + dy * dy, 1e-12, "d2min square: D2min = |delta|^2");
    CHECK_ABS(J[0] - 1, 0, 1e-12, "d2min square: J_xx = 1");
    CHECK_ABS(J[1], 0, 1e-12, "d2min square: J_xy = 0");
    CHECK_ABS(J[3] - 1, 0, 1e-12, "d2min square: J_yy = 1");
    CHECK_REL(na[0], dx, 1e-12, "d2min square: u_NA,x = delta_x");
    CHECK_REL(na[1], dy, 1e-12, "d2min square: u_NA,y = delta_y");
    CHECK(!valid[1] && !valid[2] && isnan(d2[1]) && nb[1] == 1, "d2min square: outer cells invalid, NaN, 1 neighbour");
    CHECK(out.n_valid == 1, "d2min square: n_valid = 1");
}

/* Brute force: neighbours by O(N²) search, J by a row-wise least squares (QR/SVD of the
 * design matrix, not X⁻¹), D²min and u_NA from the residuals. */
static void brute_d2min(const double *ref, const double *cur, size_t n, int dim, double rc, double *d2,
                        double *na, int *nbc)
{
    for (size_t j = 0; j < n; j++) {
        size_t idx[256], m = 0;
        for (size_t i = 0; i < n; i++) {
            if (i == j) continue;
            double r2 = 0;
            for (int c = 0; c < dim; c++) {
                double d = ref[i * dim + c] - ref[j * dim + c];
                r2 += d * d;
            }
            if (r2 < rc * rc && m < 256) idx[m++] = i;
        }
        nbc[j] = (int)m;
        if (m < (size_t)dim + 1) { d2[j] = NAN; continue; }
        gsl_matrix *A = gsl_matrix_alloc(m, dim), *C = gsl_matrix_alloc(dim, dim);
        gsl_vector *b = gsl_vector_alloc(m), *x = gsl_vector_alloc(dim);
        gsl_multifit_linear_workspace *w = gsl_multifit_linear_alloc(m, dim);
        double Jm[3][3];
        for (size_t k = 0; k < m; k++)
            for (int c = 0; c < dim; c++)
                gsl_matrix_set(A, k, c, ref[idx[k] * dim + c] - ref[j * dim + c]);
        for (int a = 0; a < dim; a++) {
            for (size_t k = 0; k < m; k++) gsl_vector_set(b, k, cur[idx[k] * dim + a] - cur[j * dim + a]);
            double chisq;
            gsl_multifit_linear(A, b, x, C, &chisq, w);
            for (int c = 0; c < dim; c++) Jm[a][c] = gsl_vector_get(x, c);
        }
        double sum = 0, mr[3] = {0, 0, 0};
        for (size_t k = 0; k < m; k++)
            for (int a = 0; a < dim; a++) {
                double r = cur[idx[k] * dim + a] - cur[j * dim + a];
                for (int c = 0; c < dim; c++) r -= Jm[a][c] * (ref[idx[k] * dim + c] - ref[j * dim + c]);
                sum += r * r;
                mr[a] += r;
            }
        d2[j] = sum / m;
        for (int a = 0; a < dim; a++) na[j * dim + a] = -mr[a] / m;
        gsl_matrix_free(A); gsl_matrix_free(C); gsl_vector_free(b); gsl_vector_free(x);
        gsl_multifit_linear_free(w);
    }
}

static void test_hand_random(int dim)
{
    enum { N = 12 };
    double ref[N * 3], cur[N * 3];
    for (int i = 0; i < N; i++)
        for (int c = 0; c < dim; c++) {
            ref[i * dim + c] = urand(0, 4);
            cur[i * dim + c] = ref[i * dim + c] + 0.2 * ref[i * dim + (c + 1) % dim] + urand(-0.3, 0.3);
        }
    tsim_d2min_opts o;
    tsim_d2min_opts_init(&o, dim);
    o.cutoff = 2.6;
    double d2[N], J[N * 9], na[N * 3], bd2[N], bna[N * 3];
    int valid[N], nb[N], bnb[N];
    tsim_d2min_out out = {d2, J, na, valid, nb, 0, 0, 0};
    tsim_err e;
    int s = tsim_d2min(ref, cur, N, &o, &out, &e);
    brute_d2min(ref, cur, N, dim, 2.6, bd2, bna, bnb);
    char name[128];
    snprintf(name, sizeof name, "d2min %dD hand-sized random: status ok", dim);
    CHECK(s == 0, name);
    int nbok = 1, valok = 1;
    double md = 0, mu = 0, dsum = 0;
    for (int j = 0; j < N; j++) {
        if (nb[j] != bnb[j]) nbok = 0;
        if (isnan(bd2[j]) != !valid[j]) valok = 0;
        if (!valid[j] || isnan(bd2[j])) continue;
        dsum += bd2[j];
        double r = fabs(d2[j] - bd2[j]) / (bd2[j] + 1e-300);
        if (r > md) md = r;
        for (int a = 0; a < dim; a++)
            if (fabs(na[j * dim + a] - bna[j * dim + a]) > mu) mu = fabs(na[j * dim + a] - bna[j * dim + a]);
    }
    snprintf(name, sizeof name, "d2min %dD hand-sized random: neighbour counts = brute force", dim);
    CHECK(nbok, name);
    snprintf(name, sizeof name, "d2min %dD hand-sized random: validity = brute force", dim);
    CHECK(valok && out.n_valid >= 3, name);
    snprintf(name, sizeof name, "d2min %dD hand-sized random: D2min = row-wise least squares (rel 1e-9)", dim);
    CHECK(md < 1e-9 && dsum > 1e-3, name);
    snprintf(name, sizeof name, "d2min %dD hand-sized random: u_NA = least squares residual mean (1e-12)", dim);
    CHECK_ABS(mu, 0, 1e-12, name);
}

/* one-cell perturbation in a bigger lattice: only the cell and its neighbours change */
static void test_lattice_one_cell(void)
{
    int m = 8;
    size_t n = (size_t)m * m * m;
    double a = 10, L = m * a;
    double *ref = malloc(n * 3 * sizeof(double)), *cur = malloc(n * 3 * sizeof(double));
    size_t q = 0;
    for (int i = 0; i < m; i++)
        for (int j = 0; j < m; j++)
            for (int k = 0; k < m; k++, q++) {
                ref[3 * q] = (i + 0.5) * a; ref[3 * q + 1] = (j + 0.5) * a; ref[3 * q + 2] = (k + 0.5) * a;
            }
    memcpy(cur, ref, n * 3 * sizeof(double));
    size_t c0 = 0; /* a corner cell: its neighbours reach across all periodic faces */
    double dl[3] = {0.3, -0.4, 0.5};
    for (int c = 0; c < 3; c++) cur[3 * c0 + c] += dl[c];
    tsim_d2min_opts o;
    tsim_d2min_opts_init(&o, 3);
    o.cutoff = 1.2 * a; /* 6 nearest neighbours, symmetric */
    o.geom.periodic = 1;
    o.geom.box[0] = o.geom.box[1] = o.geom.box[2] = L;
    double *d2 = malloc(n * sizeof(double)), *na = malloc(n * 3 * sizeof(double));
    int *nb = malloc(n * sizeof(int));
    tsim_d2min_out out = {d2, NULL, na, NULL, nb, 0, 0, 0};
    tsim_err e;
    int s = tsim_d2min(ref, cur, n, &o, &out, &e);
    CHECK(s == 0 && out.n_valid == n, "d2min lattice: all cells valid");
    CHECK(nb[c0] == 6 && nb[n - 1] == 6, "d2min lattice: 6 neighbours through the periodic faces");
    double d2want = dl[0] * dl[0] + dl[1] * dl[1] + dl[2] * dl[2];
    CHECK_REL(d2[c0], d2want, 1e-10, "d2min lattice: perturbed cell D2min = |delta|^2");
    CHECK_REL(na[3 * c0 + 2], dl[2], 1e-10, "d2min lattice: perturbed cell u_NA,z = delta_z");
    /* The +x neighbour of c0: its 6 neighbours sit at ±a e_x, ±a e_y, ±a e_z and the one
     * at -a e_x (c0) moved by δ.  X = 2a² I, Y = X - δ⊗(a e_x), J = I - δ e_xᵀ/(2a);
     * the residuals are δ/2 for the two x-neighbours and 0 otherwise, so
     * D²min = 2 |δ/2|² / 6 = |δ|²/12 and u_NA = -(δ/2 + δ/2)/6 = -δ/6. */
    size_t nx = (size_t)1 * m * m; /* i = 1, j = 0, k = 0 */
    CHECK_REL(d2[nx], d2want / 12, 1e-10, "d2min lattice: neighbour D2min = |delta|^2/12 (closed form)");
    CHECK_REL(na[3 * nx], -dl[0] / 6, 1e-10, "d2min lattice: neighbour u_NA = -delta/6 (closed form)");
    size_t far = (size_t)4 * m * m + 4 * m + 4;
    CHECK_ABS(d2[far], 0, 1e-20, "d2min lattice: far cell untouched, D2min = 0");
    free(ref); free(cur); free(d2); free(na); free(nb);
}

static void test_d2min_invalid_and_errors(void)
{
    /* collinear neighbourhood in 2D: X singular -> invalid */
    double line[12] = {0, 0, 1, 0, 2, 0, 3, 0, 4, 0, 5, 0};
    double d2[6];
    int valid[6];
    tsim_d2min_opts o;
    tsim_d2min_opts_init(&o, 2);
    o.cutoff = 2.5;
    tsim_d2min_out out = {d2, NULL, NULL, valid, NULL, 0, 0, 0};
    tsim_err e;
    int s = tsim_d2min(line, line, 6, &o, &out, &e);
    int all = 1;
    for (int i = 0; i < 6; i++) if (valid[i] || !isnan(d2[i])) all = 0;
    CHECK(s == 0 && all && out.n_valid == 0, "d2min collinear: X singular -> invalid, NaN (never 0)");

    s = tsim_d2min(line, line, 2, &o, &out, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "tsim_d2min") && strstr(e.msg, "min_neighbours"),
          "d2min error: fewer cells than neighbours needed");
    double bad[12];
    memcpy(bad, line, sizeof bad);
    bad[5] = NAN;
    s = tsim_d2min(line, bad, 6, &o, &out, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "cur[3]"), "d2min error: NaN in cur names cur[3]");
    o.geom.periodic = 1;
    o.geom.box[0] = o.geom.box[1] = 4.0;
    s = tsim_d2min(line, line, 6, &o, &out, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "cutoff") && strstr(e.msg, "half"), "d2min error: cutoff >= half box");
    o.geom.box[1] = -1;
    s = tsim_d2min(line, line, 6, &o, &out, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "box[2]"), "d2min error: negative box names box[2]");
    tsim_d2min_opts_init(&o, 4);
    s = tsim_d2min(line, line, 6, &o, &out, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "dim"), "d2min error: dim 4");
}

static int counter(size_t j, size_t i, const double *d, const double *sh, void *c)
{
    (void)j; (void)i; (void)d; (void)sh;
    (*(long *)c)++;
    return 0;
}

/* neighbour search (cell list, LE offset) = brute force */
static void test_neighbours_bruteforce(void)
{
    size_t n = 800;
    double L[3] = {40, 30, 35}, off = 13.7, rc = 6.5;
    double *p = malloc(n * 3 * sizeof(double));
    for (size_t i = 0; i < n; i++) {
        p[3 * i] = urand(-50, 90); p[3 * i + 1] = urand(-20, 60); p[3 * i + 2] = urand(0, 35);
    }
    for (int per = 0; per < 2; per++) {
        tsim_geom g = {3, per, {L[0], L[1], L[2]}, per ? off : 0};
        long cnt = 0;
        tsim_err e;
        int s = tsim_neighbours_foreach(p, n, &g, rc, counter, &cnt, &e);
        long bf = 0;
        for (size_t j = 0; j < n; j++)
            for (size_t i = 0; i < n; i++) {
                if (i == j) continue;
                double d[3];
                for (int c = 0; c < 3; c++) d[c] = p[3 * i + c] - p[3 * j + c];
                if (per) {
                    double sy = round(d[1] / L[1]);
                    d[1] -= sy * L[1]; d[0] -= sy * off;
                    d[0] -= L[0] * round(d[0] / L[0]);
                    d[2] -= L[2] * round(d[2] / L[2]);
                }
                if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < rc * rc) bf++;
            }
        CHECK(s == 0 && cnt == bf && bf > 1000,
              per ? "neighbours: cell list with LE offset = brute force pair count"
                  : "neighbours: open cell list = brute force pair count");
    }
    free(p);
}

static void test_default_cutoff(void)
{
    int m = 7;
    size_t n = (size_t)m * m * m;
    double a = 9.0, L = m * a;
    double *p = malloc(n * 3 * sizeof(double));
    size_t q = 0;
    for (int i = 0; i < m; i++)
        for (int j = 0; j < m; j++)
            for (int k = 0; k < m; k++, q++) {
                p[3 * q] = i * a + 0.4 * gsl_ran_gaussian(rng, 1);
                p[3 * q + 1] = j * a + 0.4 * gsl_ran_gaussian(rng, 1);
                p[3 * q + 2] = k * a + 0.4 * gsl_ran_gaussian(rng, 1);
            }
    tsim_d2min_opts o;
    tsim_d2min_opts_init(&o, 3);
    o.geom.periodic = 1;
    o.geom.box[0] = o.geom.box[1] = o.geom.box[2] = L;
    double *d2 = malloc(n * sizeof(double));
    int *nb = malloc(n * sizeof(int));
    tsim_d2min_out out = {d2, NULL, NULL, NULL, nb, 0, 0, 0};
    tsim_err e;
    int s = tsim_d2min(p, p, n, &o, &out, &e);
    printf("# default cutoff from g(r) of a jittered cubic lattice (a = %g): %.3f um\n", a, out.cutoff);
    CHECK(s == 0 && out.cutoff_from_rdf == 1, "d2min default cutoff: taken from g(r)");
    CHECK(out.cutoff > 1.1 * a && out.cutoff < 1.4 * a, "d2min default cutoff: between 1st and 2nd shell of a cubic lattice");
    double mnb = 0;
    for (size_t i = 0; i < n; i++) mnb += nb[i];
    CHECK_ABS(mnb / n, 6.0, 0.05, "d2min default cutoff: ~6 neighbours per cell");
    free(p); free(d2); free(nb);
}

/* --------------------------------------------------------------- g(r) ---- */

static void test_rdf_ideal_gas(void)
{
    size_t n = 4000;
    double L = 100;
    double *p = malloc(n * 3 * sizeof(double));
    for (size_t i = 0; i < 3 * n; i++) p[i] = urand(0, L);
    tsim_rdf_opts o;
    tsim_rdf_opts_init(&o, 3);
    o.geom.periodic = 1;
    o.geom.box[0] = o.geom.box[1] = o.geom.box[2] = L;
    o.rmax = 20;
    o.nbins = 20;
    double r[20], g[20];
    tsim_err e;
    int s = tsim_rdf(p, n, &o, r, g, NULL, &e);
    CHECK(s == 0, "rdf ideal gas: status ok");
    double worst = 0, mean = 0;
    double npairs = 0.5 * n * (n - 1.0);
    for (int b = 0; b < 20; b++) {
        double r1 = b * 1.0, r2 = r1 + 1.0;
        double expct = npairs * 4.0 / 3.0 * M_PI * (r2 * r2 * r2 - r1 * r1 * r1) / (L * L * L);
        if (expct < 200) continue;
        double z = fabs(g[b] - 1) * sqrt(expct);
        if (z > worst) worst = z;
        mean += g[b];
    }
    CHECK(worst < 5, "rdf ideal gas: g(r) = 1 within 5 sigma in every bin");
    CHECK_ABS(g[19], 1, 0.02, "rdf ideal gas: g(19.5) = 1 within 0.02");
    CHECK_ABS(r[3], 3.5, 1e-12, "rdf: bin centres");
    /* an ideal gas has no first peak -> landmarks report it */
    double rp, gp, rm;
    s = tsim_rdf_landmarks(r, g, 20, 1, &rp, &gp, &rm, &e);
    CHECK(s == TSIM_ENOCONV && isnan(rm) && strstr(e.msg, "peak"), "rdf landmarks: ideal gas has no peak");
    /* open system with the volume given: same answer for the inner bins */
    tsim_rdf_opts_init(&o, 3);
    o.rmax = 5;
    o.nbins = 5;
    o.volume = L * L * L;
    s = tsim_rdf(p, n, &o, r, g, NULL, &e);
    CHECK(s == 0 && fabs(g[4] - 1) < 0.1, "rdf open with volume: g(4.5) ~ 1 (edge deficit < 10%)");
    free(p);
}

static void test_rdf_landmarks_synthetic(void)
{
    /* synthetic g with a peak at 9 and a minimum at 13 */
    enum { NB = 100 };
    double r[NB], g[NB];
    for (int i = 0; i < NB; i++) {
        r[i] = 0.2 * i + 0.1;
        double x = r[i];
        g[i] = x < 7 ? 0 : 1 + 2.0 * exp(-(x - 9) * (x - 9) / 0.8) - 0.5 * exp(-(x - 13) * (x - 13) / 2.0);
    }
    double rp, gp, rm;
    tsim_err e;
    int s = tsim_rdf_landmarks(r, g, NB, 0, &rp, &gp, &rm, &e);
    CHECK(s == 0, "rdf landmarks synthetic: status ok");
    CHECK_ABS(rp, 9.0, 0.02, "rdf landmarks synthetic: r_max = 9");
    CHECK_ABS(rm, 13.0, 0.15, "rdf landmarks synthetic: first minimum = 13");
}

/* --------------------------------------------------------------- dynamics ---- */

static void test_free_diffusion(void)
{
    size_t n = 3000, nf = 21;
    double mu = 0.3, dt = 10, k = 2 * M_PI / 9.0;
    double *pos = malloc(nf * n * 3 * sizeof(double)), *t = malloc(nf * sizeof(double));
    for (size_t i = 0; i < n; i++)
        for (int c = 0; c < 3; c++) pos[i * 3 + c] = urand(0, 80);
    for (size_t f = 1; f < nf; f++)
        for (size_t i = 0; i < n; i++)
            for (int c = 0; c < 3; c++)
                pos[(f * n + i) * 3 + c] = pos[((f - 1) * n + i) * 3 + c] + mu * sqrt(dt) * gsl_ran_gaussian(rng, 1);
    for (size_t f = 0; f < nf; f++) t[f] = dt * f;
    tsim_traj tr = {pos, nf, n, 3, t, 0, NULL, 0};
    double lag[21], msd[21], comp[63], cnt[21];
    tsim_err e;
    int s = tsim_msd(&tr, lag, msd, comp, cnt, &e);
    CHECK(s == 0, "msd free diffusion: status ok");
    double worst = 0;
    for (size_t f = 1; f < nf; f++) {
        double want = 3 * mu * mu * lag[f], sem = want * sqrt(6.0 / 9.0 / n);
        double z = fabs(msd[f] - want) / sem;
        if (z > worst) worst = z;
    }
    printf("# free diffusion: worst |MSD - 3 mu^2 t| = %.2f sem; MSD(200 s) = %.5f (want %.5f)\n", worst, msd[20], 3 * mu * mu * 200);
    CHECK(worst < 4.5, "msd free diffusion: MSD = 3 mu^2 t within 4.5 standard errors at every lag");
    CHECK_ABS(msd[0], 0, 0, "msd: zero at lag 0");
    CHECK(cnt[5] == (double)n, "msd origin 0: n samples per lag");
    CHECK_REL(comp[20 * 3 + 1], mu * mu * 200, 4 * sqrt(2.0 / n), "msd free diffusion: y component = mu^2 t");
    tr.origin_stride = 1;
    s = tsim_msd(&tr, lag, msd, NULL, cnt, &e);
    CHECK(s == 0 && cnt[5] == (double)n * 16, "msd all origins: (nframes - lag) n samples");
    double D, Dse, icpt;
    s = tsim_diffusion(lag, msd, nf, 3, NAN, NAN, &D, &Dse, &icpt, &e);
    CHECK(s == 0, "diffusion: status ok");
    printf("# diffusion: D = %.5f +- %.5f um^2/s (want %.5f)\n", D, Dse, 0.5 * mu * mu);
    CHECK_REL(D, 0.5 * mu * mu, 0.06, "diffusion: D = mu^2/2 within 6%");
    /* F_s: both direction averages equal exp(-k² µ² t / 2) for Gaussian steps */
    double fs[21], fa[21];
    tr.origin_stride = 0;
    s = tsim_isf(&tr, k, TSIM_ISF_SPHERE, lag, fs, &e);
    int s2 = tsim_isf(&tr, k, TSIM_ISF_AXES, lag, fa, &e);
    CHECK(s == 0 && s2 == 0, "isf: status ok");
    double wz = 0, wa = 0;
    for (size_t f = 1; f < nf; f++) {
        double a = k * k * mu * mu * lag[f];
        double want = exp(-0.5 * a);
        double var1 = 0.5 * (1 + exp(-2 * a)) - exp(-a); /* var of cos(k Δx) */
        double sem = sqrt(var1 / n);
        if (fabs(fs[f] - want) / sem > wz) wz = fabs(fs[f] - want) / sem;
        if (fabs(fa[f] - want) / (sem / sqrt(3.0)) > wa) wa = fabs(fa[f] - want) / (sem / sqrt(3.0));
    }
    printf("# isf: worst deviation %.2f sem (sphere), %.2f sem (axes)\n", wz, wa);
    CHECK(wz < 4.5, "isf sphere: F_s = exp(-k^2 mu^2 t/2) within 4.5 sem at every lag");
    CHECK(wa < 4.5, "isf axes: F_s = exp(-k^2 mu^2 t/2) within 4.5 sem at every lag");
    CHECK(fs[nf - 1] < 0.2, "isf: decays well below 1/e in the window");
    double tau;
    s = tsim_tau_alpha(lag, fs, nf, NAN, &tau, &e);
    CHECK(s == 0, "tau_alpha: status ok");
    printf("# tau_alpha = %.2f s (want %.2f)\n", tau, 2.0 / (k * k * mu * mu));
    CHECK_REL(tau, 2.0 / (k * k * mu * mu), 0.05, "tau_alpha = 2/(k^2 mu^2) within 5%");
    free(pos); free(t);
}

static void test_shear_advection(void)
{
    /* cells without noise carried by the shear flow: x(t) = x0 + rate ∫ y dt.  Cell 1
     * also drifts in y at constant speed v (trapezoid rule exact for linear y). */
    size_t n = 2, nf = 11;
    double rate = 1e-3, v = 0.02, dt = 7;
    double pos[11 * 2 * 3];
    for (size_t f = 0; f < nf; f++) {
        double t = dt * f;
        double y0 = 40, y1 = -15 + v * t;
        pos[(f * n + 0) * 3 + 0] = 5 + rate * y0 * t;
        pos[(f * n + 0) * 3 + 1] = y0;
        pos[(f * n + 0) * 3 + 2] = 3;
        pos[(f * n + 1) * 3 + 0] = 1 + rate * (-15 * t + 0.5 * v * t * t);
        pos[(f * n + 1) * 3 + 1] = y1;
        pos[(f * n + 1) * 3 + 2] = 9;
    }
    double t[11];
    for (size_t f = 0; f < nf; f++) t[f] = dt * f;
    tsim_traj tr = {pos, nf, n, 3, t, rate, NULL, 0};
    double lag[11], msd[11], comp[33];
    tsim_err e;
    int s = tsim_msd(&tr, lag, msd, comp, NULL, &e);
    double T = lag[10];
    CHECK(s == 0, "msd shear advection: status ok");
    CHECK_ABS(comp[10 * 3 + 0], 0, 1e-20, "msd shear advection: non-affine x-MSD = 0");
    CHECK_REL(msd[10], 0.5 * v * v * T * T, 1e-10, "msd shear advection: only the y drift remains (v^2 t^2 / 2)");
    tr.shear_rate = 0;
    s = tsim_msd(&tr, lag, msd, comp, NULL, &e);
    CHECK(s == 0 && comp[30] > 1e-3, "msd without the affine correction: x-MSD > 0 (check can fail)");
    /* a separate y history that is wrong gives a non-zero x-MSD */
    double yh[22];
    for (size_t f = 0; f < nf; f++) { yh[2 * f] = 0; yh[2 * f + 1] = 0; }
    tr.shear_rate = rate;
    tr.y = yh;
    s = tsim_msd(&tr, lag, msd, comp, NULL, &e);
    CHECK(s == 0 && comp[30] > 1e-3, "msd with y history: the given y is used");
    tr.y = NULL;
    tr.origin_stride = 1;
    s = tsim_msd(&tr, lag, msd, comp, NULL, &e);
    CHECK(s == 0 && fabs(comp[5 * 3]) < 1e-20, "msd shear advection, all origins: non-affine x-MSD = 0");
    double tb[11];
    memcpy(tb, t, sizeof t);
    tb[4] += 1.0;
    tr.t = tb;
    s = tsim_msd(&tr, lag, msd, comp, NULL, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "equally spaced"), "msd error: all origins need equal spacing");
    tb[4] = tb[3];
    s = tsim_msd(&tr, lag, msd, comp, NULL, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "times[5]"), "msd error: non-increasing times named");
    tr.t = t;
    pos[7] = NAN;
    s = tsim_msd(&tr, lag, msd, comp, NULL, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "frames[2][1]"), "msd error: NaN position named frames[2][1]");
}

static void test_tau_errors(void)
{
    double t[4] = {0, 1, 2, 3}, f[4] = {1, 0.9, 0.8, 0.7}, tau;
    tsim_err e;
    int s = tsim_tau_alpha(t, f, 4, NAN, &tau, &e);
    CHECK(s == TSIM_ENOCONV && isnan(tau) && strstr(e.msg, "never"), "tau_alpha: not reached -> ENOCONV, NaN");
    double f2[4] = {1, 0.5, 0.2, 0.1};
    s = tsim_tau_alpha(t, f2, 4, 0.3, &tau, &e);
    CHECK(s == 0 && fabs(tau - (1 + 2.0 / 3.0)) < 1e-12, "tau_alpha: linear interpolation between samples");
}

/* --------------------------------------------------------------- histogram ---- */

static void test_histogram(void)
{
    double x[6] = {1, 2, 2, 3, 3, 3};
    double edges[4], cen[3], cnt[3], den[3];
    tsim_hist h = {edges, cen, cnt, den, 0, 0, 0};
    tsim_hist_opts o = {3, 0, 0.5, 3.5};
    tsim_err e;
    int s = tsim_histogram(x, 6, &o, &h, &e);
    CHECK(s == 0 && cnt[0] == 1 && cnt[1] == 2 && cnt[2] == 3, "histogram: counts 1,2,3");
    CHECK_REL(den[2], 0.5, 1e-12, "histogram: density = count/(n width)");
    CHECK(h.peak == den[2] && h.peak_at == 3.0, "histogram: peak and its centre");
    /* log bins: density integrates to 1 and matches a log-uniform pdf 1/(x ln(b/a)) */
    size_t n = 20000;
    double *y = malloc(n * sizeof(double));
    for (size_t i = 0; i < n; i++) y[i] = exp(urand(0, log(1000.0)));
    double E[21], C[20], N[20], D[20];
    tsim_hist hl = {E, C, N, D, 0, 0, 0};
    tsim_hist_opts ol = {20, 1, 1, 1000};
    s = tsim_histogram(y, n, &ol, &hl, &e);
    double integ = 0, worst = 0;
    for (int k = 0; k < 20; k++) {
        integ += D[k] * (E[k + 1] - E[k]);
        double want = (log(E[k + 1]) - log(E[k])) / log(1000.0) / (E[k + 1] - E[k]);
        double z = fabs(D[k] - want) / (want / sqrt(n / 20.0));
        if (z > worst) worst = z;
    }
    CHECK(s == 0, "histogram log: status ok");
    CHECK_REL(integ, 1.0, 1e-12, "histogram log: density integrates to 1");
    CHECK(worst < 4.5, "histogram log: density = 1/(x ln 1000) within 4.5 sigma");
    CHECK_REL(C[0], sqrt(E[0] * E[1]), 1e-12, "histogram log: geometric centres");
    y[7] = -1;
    s = tsim_histogram(y, n, &ol, &hl, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "data[8]") && strstr(e.msg, "> 0"), "histogram error: non-positive value for log bins");
    y[7] = NAN;
    ol.log = 0;
    s = tsim_histogram(y, n, &ol, &hl, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "data[8]") && strstr(e.msg, "finite"), "histogram error: NaN named");
    free(y);
}

/* --------------------------------------------------------------- Q, χ4 ---- */

static void test_overlap_chi4(void)
{
    double f[6] = {1, 5, 19.9, 20, 25, NAN};
    double q;
    size_t used;
    tsim_err e;
    int s = tsim_overlap(f, 6, 20, &q, &used, &e);
    CHECK(s == 0 && used == 5, "overlap: NaN entries skipped");
    CHECK_REL(q, 0.8, 1e-15, "overlap: Q = 4/5 (D2min <= Dc^2 counts)");
    /* three fields of 10 with Q = 0.2, 0.4, 0.6 -> <Q> = 0.4, chi4 = 10 * 0.08/3 */
    double data[30];
    size_t off[3] = {0, 10, 20}, len[3] = {10, 10, 10};
    for (int fi = 0; fi < 3; fi++)
        for (int i = 0; i < 10; i++) data[fi * 10 + i] = i < 2 * (fi + 1) ? 1.0 : 100.0;
    double qm, chi, qe[3];
    s = tsim_chi4(data, off, len, 3, 20, &qm, &chi, qe, &e);
    CHECK(s == 0 && fabs(qe[1] - 0.4) < 1e-15, "chi4: per-field Q");
    CHECK_REL(qm, 0.4, 1e-14, "chi4: <Q> = 0.4");
    CHECK_REL(chi, 10 * 0.08 / 3, 1e-12, "chi4: N(<Q^2> - <Q>^2) = 0.2667");
    /* independent cells below the cutoff with probability p: chi4 -> p(1-p) */
    size_t M = 3000, N = 100;
    double *big = malloc(M * N * sizeof(double));
    size_t *o2 = malloc(M * sizeof(size_t)), *l2 = malloc(M * sizeof(size_t));
    double pq = 0.3;
    for (size_t m = 0; m < M; m++) {
        o2[m] = m * N;
        l2[m] = N;
        for (size_t i = 0; i < N; i++) big[m * N + i] = gsl_rng_uniform(rng) < pq ? 5.0 : 50.0;
    }
    s = tsim_chi4(big, o2, l2, M, 20, &qm, &chi, NULL, &e);
    double want = pq * (1 - pq);
    CHECK(s == 0 && fabs(qm - pq) < 5 * sqrt(want / (M * N)), "chi4 binomial: <Q> = p");
    CHECK(fabs(chi - want) < 5 * want * sqrt(2.0 / M), "chi4 binomial: chi4 = p(1-p) within 5 sigma");
    double allnan[3] = {NAN, NAN, NAN};
    s = tsim_overlap(allnan, 3, 20, &q, &used, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "no valid"), "overlap error: all NaN");
    s = tsim_overlap(f, 6, -1, &q, &used, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "cutoff"), "overlap error: negative cutoff");
    free(big); free(o2); free(l2);
}

/* --------------------------------------------------------------- rheology ---- */

static void test_rheology(void)
{
    enum { N = 401 };
    double g[N], s[N];
    double gp = 0.12, sp = 250.0;
    for (int i = 0; i < N; i++) {
        g[i] = 0.001 * i;
        /* overshoot to sp at gp, then relax to 0.7 sp */
        double x = g[i] / gp;
        s[i] = x <= 1 ? sp * x * (2 - x) : sp * (0.7 + 0.3 * exp(-(x - 1) * (x - 1) * 4));
    }
    double sig, gam, sm[N];
    size_t idx;
    tsim_err e;
    int st = tsim_yield(g, s, N, 1, &sig, &gam, &idx, sm, &e);
    CHECK(st == 0 && idx == 120, "yield: peak at sample 120");
    CHECK_REL(sig, sp, 1e-12, "yield: sigma_P = 250");
    CHECK_REL(gam, gp, 1e-12, "yield: strain at peak = 0.12");
    st = tsim_yield(g, s, N, 5, &sig, &gam, &idx, sm, &e);
    CHECK(st == 0 && sig < sp && sig > 0.99 * sp && idx == 120, "yield smoothed (5): slightly lower peak, same place");
    st = tsim_yield(g, s, N, 4, &sig, &gam, &idx, sm, &e);
    CHECK(st == TSIM_EINVAL && strstr(e.msg, "odd"), "yield error: even window");
    tsim_steady ss;
    st = tsim_steady_state(g, s, N, 0.3, 0.4, 0, &ss, &e);
    double m = 0;
    int c = 0;
    for (int i = 0; i < N; i++)
        if (g[i] >= 0.3 && g[i] <= 0.4) { m += s[i]; c++; }
    CHECK(st == 0 && ss.n == (size_t)c, "steady state: samples in window");
    CHECK_REL(ss.mean, m / c, 1e-12, "steady state: mean over window");
    double cst[100], xx[100];
    for (int i = 0; i < 100; i++) { xx[i] = i; cst[i] = 3.0 + ((i % 2) ? 1 : -1); }
    st = tsim_steady_state(xx, cst, 100, NAN, NAN, 5, &ss, &e);
    CHECK(st == 0 && ss.x_lo == 49.5 && ss.n == 50 && fabs(ss.mean - 3.0) < 1e-12, "steady state default window: last half");
    CHECK_REL(ss.sd, sqrt(50.0 / 49.0), 1e-12, "steady state: sd (n-1)");
    CHECK_ABS(ss.sem_block, 0.0, 1e-12, "steady state: block sem of alternating series = 0");
    double eta[3], st3[3] = {10, 20, 30};
    st = tsim_viscosity(st3, 3, 1e-5, eta, &e);
    CHECK(st == 0 && fabs(eta[1] - 2e6) < 1e-6, "viscosity: eta = sigma / rate");
    st = tsim_viscosity(st3, 3, 0, eta, &e);
    CHECK(st == TSIM_EINVAL && strstr(e.msg, "rate"), "viscosity error: rate 0");
}

/* --------------------------------------------------------------- tracks ---- */

static void test_tracks(void)
{
    const char *path = "build/tests/test_analysis_tracks.csv";
    FILE *f = fopen(path, "w");
    if (!f) { path = "/tmp/test_analysis_tracks.csv"; f = fopen(path, "w"); }
    fprintf(f, "# comment\nframe, id, x, y\n");
    fprintf(f, "0,1,1.0,2.0\n0,2,3.0,4.0\n1,2,3.5,4.5\n1,1,1.5,2.5\n\n1,3,9,9\n2,3,9.5,9.5\n");
    fclose(f);
    tsim_tracks t;
    tsim_err e;
    int s = tsim_tracks_read(path, &t, &e);
    CHECK(s == 0 && t.dim == 2 && t.nrec == 6 && t.nframes == 3, "tracks: header with columns reordered, 6 records, 3 frames");
    CHECK(t.frames[1] == 1 && tsim_tracks_count(&t, 1) == 3, "tracks: frame 1 holds 3 cells");
    double ref[6], cur[6];
    long long ids[3];
    size_t m;
    s = tsim_tracks_pair(&t, 0, 1, ref, cur, ids, &m, &e);
    CHECK(s == 0 && m == 2 && ids[0] == 1 && ids[1] == 2, "tracks pair: cells 1, 2 in both frames 0 and 1");
    CHECK(ref[0] == 1.0 && ref[1] == 2.0 && cur[2] == 3.5 && cur[3] == 4.5, "tracks pair: positions matched by id");
    s = tsim_tracks_pair(&t, 0, 5, ref, cur, ids, &m, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "frame 5"), "tracks pair error: missing frame");
    tsim_tracks_free(&t);
    f = fopen(path, "w");
    fprintf(f, "1,0,1,2,3\n1,1,1,2,x3\n");
    fclose(f);
    s = tsim_tracks_read(path, &t, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "line 2") && strstr(e.msg, "'z'"), "tracks error: bad number names line and field");
    f = fopen(path, "w");
    fprintf(f, "1,0,1,2,3\n1,0,1,2,4\n");
    fclose(f);
    s = tsim_tracks_read(path, &t, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "twice"), "tracks error: duplicate id in a frame");
    f = fopen(path, "w");
    fprintf(f, "1,0,1,2,3\n2,0,1,2,4\n3,1,0,0,0\n");
    fclose(f);
    s = tsim_tracks_read(path, &t, &e);
    CHECK(s == 0 && t.dim == 3 && t.nframes == 2 && t.pos[3 * 1 + 2] == 4, "tracks: headerless 3D");
    tsim_tracks_free(&t);
    s = tsim_tracks_read("/nonexistent/x.csv", &t, &e);
    CHECK(s == TSIM_EIO && strstr(e.msg, "cannot open"), "tracks error: missing file");
    remove(path);
}

int main(void)
{
    rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 12345);
    test_affine_random_J(3);
    test_affine_random_J(2);
    test_shear_periodic(0.0, 1.7);
    test_shear_periodic(0.35, 1.2);
    test_hand_square();
    test_hand_random(2);
    test_hand_random(3);
    test_lattice_one_cell();
    test_d2min_invalid_and_errors();
    test_neighbours_bruteforce();
    test_default_cutoff();
    test_rdf_ideal_gas();
    test_rdf_landmarks_synthetic();
    test_free_diffusion();
    test_shear_advection();
    test_tau_errors();
    test_histogram();
    test_overlap_chi4();
    test_rheology();
    test_tracks();
    gsl_rng_free(rng);
    CHECK_DONE();
}
