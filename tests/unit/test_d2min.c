/* test_d2min — D²min (src/analysis/d2min.c): affine maps recovered exactly, simple shear
 * across the periodic boundary, hand-computed and brute-force D²min, a lattice with one
 * moved cell, invalid cells and errors, the cutoff from g(r).  Every check can fail
 * (known answers, brute force). */
#include <gsl/gsl_multifit.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/d2min.h"
#include "check.h"

static gsl_rng *rng;

static double urand(double a, double b) { return a + (b - a) * gsl_rng_uniform(rng); }

/* random 3x3 (or 2x2) matrix near the identity */
static void random_J(int dim, double *J)
{
    for (int a = 0; a < dim; a++)
        for (int c = 0; c < dim; c++) J[a * dim + c] = (a == c ? 1.0 : 0.0) + urand(-0.3, 0.3);
}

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
    test_default_cutoff();
    gsl_rng_free(rng);
    CHECK_DONE();
}
