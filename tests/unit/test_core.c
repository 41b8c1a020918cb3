/* Core physics tests: neighbour-list forces and stress against brute force under
 * Lees–Edwards offsets, the two-cell closed form and Euler–Maruyama's order,
 * advection across the sheared boundary, free diffusion, determinism. */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "core/tsim.h"

static tsim_tissue *make_tissue(int n, double phi, double poly, uint64_t seed, int two_types)
{
    tsim_tissue_params p;
    tsim_tissue_params_default(&p);
    p.n = n;
    p.phi = phi;
    p.polydispersity = poly;
    p.seed = seed;
    tsim_err e;
    tsim_tissue *t = tsim_tissue_new(&p, &e);
    if (!t) { printf("# %s\n", e.msg); return NULL; }
    if (two_types) {
        tsim_celltype B = p.type;
        strcpy(B.name, "B");
        B.E = 5e-3;
        B.nu = 0.4;
        tsim_geometry *g = tsim_geometry_random(-1, 0.4, 7, 1, NULL);
        unsigned char *mask = malloc((size_t)n);
        tsim_geometry_select(g, t, mask, &e);
        tsim_tissue_assign(t, &B, mask, &e);
        free(mask);
        tsim_geometry_free(g);
    }
    return t;
}

static void compare_forces(tsim_tissue *t, const char *label)
{
    int n = tsim_tissue_n(t);
    double *f = malloc(3 * (size_t)n * sizeof(double)), *fb = malloc(3 * (size_t)n * sizeof(double));
    double s[6], sb[6];
    tsim_err e;
    tsim_forces(t, f, &e);
    tsim_stress(t, s, &e);
    tsim_forces_brute(t, fb, sb);
    double fmax = 0, err = 0;
    for (int i = 0; i < 3 * n; i++) {
        if (fabs(fb[i]) > fmax) fmax = fabs(fb[i]);
        if (fabs(f[i] - fb[i]) > err) err = fabs(f[i] - fb[i]);
    }
    char name[160];
    snprintf(name, sizeof name, "forces = brute force (%s), max|F| = %.3g µN", label, fmax);
    check_report_(fmax > 0 && err <= 1e-12 * fmax, name, "max abs err %.3g vs max|F| %.3g", err, fmax);
    double smax = 0, serr = 0;
    for (int c = 0; c < 6; c++) {
        if (fabs(sb[c]) > smax) smax = fabs(sb[c]);
        if (fabs(s[c] - sb[c]) > serr) serr = fabs(s[c] - sb[c]);
    }
    snprintf(name, sizeof name, "stress = brute force (%s)", label);
    check_report_(smax > 0 && serr <= 1e-12 * smax, name, "max abs err %.3g vs %.3g", serr, smax);
    /* energy and contact count against an independent sum over all pairs, one
     * minimum image each (the boxes here are wider than twice the largest
     * contact distance): U = Σ (2/5) c_ij h^{5/2} / √(1/R_i + 1/R_j) */
    double *p = malloc(3 * (size_t)n * sizeof(double)), *R = malloc((size_t)n * sizeof(double));
    int *sp = malloc((size_t)n * sizeof(int));
    tsim_tissue_positions(t, p);
    tsim_tissue_radii(t, R);
    tsim_tissue_species(t, sp);
    double L = tsim_tissue_box(t), delta = tsim_tissue_le_offset(t), U = 0;
    long nc = 0;
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++) {
            double d[3] = {p[3 * i] - p[3 * j], p[3 * i + 1] - p[3 * j + 1], p[3 * i + 2] - p[3 * j + 2]};
            double ny = nearbyint(d[1] / L);
            d[1] -= ny * L;
            d[0] -= ny * delta;
            d[0] -= nearbyint(d[0] / L) * L;
            d[2] -= nearbyint(d[2] / L) * L;
            double h = R[i] + R[j] - sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            if (h <= 0) continue;
            const tsim_celltype *a = tsim_tissue_type(t, sp[i]), *b = tsim_tissue_type(t, sp[j]);
            double c = 1.0 / (0.75 * ((1 - a->nu * a->nu) / a->E + (1 - b->nu * b->nu) / b->E));
            U += 0.4 * c / sqrt(1 / R[i] + 1 / R[j]) * h * h * sqrt(h);
            nc++;
        }
    double Ut = tsim_energy(t);
    long nct = tsim_contacts(t);
    snprintf(name, sizeof name, "energy and contacts = all-pairs sum (%s): %ld contacts", label, nc);
    check_report_(nc > 0 && nct == nc && fabs(Ut - U) <= 1e-12 * U, name, "energy %.17g vs %.17g, contacts %ld vs %ld",
                  Ut, U, nct, nc);
    free(p);
    free(R);
    free(sp);
    free(f);
    free(fb);
}

static void test_forces_vs_brute(void)
{
    tsim_tissue *t = make_tissue(400, 0.77, 0.15, 3, 1);
    tsim_err e;
    double strains[4] = {0, 0.3, 1.7, 25};
    for (int k = 0; k < 4; k++) {
        tsim_tissue_set_strain(t, strains[k], &e);
        char label[64];
        snprintf(label, sizeof label, "random placement, strain %g", strains[k]);
        compare_forces(t, label);
    }
    /* after sheared active dynamics: cells wrapped through the sheared boundary */
    tsim_run_params rp;
    tsim_run_params_default(&rp);
    rp.steps = 200;
    rp.dt = 10;
    rp.rate = 1e-3;
    tsim_relax_params q;
    tsim_relax_params_default(t, &q);
    q.max_iter = 300;
    tsim_relax(t, &q, NULL, &e);
    int st = tsim_advance(t, &rp, NULL, &e);
    CHECK(st == TSIM_OK, "sheared run of 200 steps succeeds");
    compare_forces(t, "after shear to strain 27");
    /* a small box (several images in range) and a mid-size box (all-pairs mode) */
    tsim_tissue *s = make_tissue(3, 0.6, 0.1, 5, 0);
    tsim_tissue_set_strain(s, 0.37, &e);
    tsim_nlist_info info;
    tsim_forces(s, NULL == s ? NULL : (double[9]){0}, &e);
    tsim_nlist_info_get(s, &info);
    CHECK(info.mode == 2, "N = 3 at phi = 0.6 uses the multi-image mode");
    tsim_tissue_free(s);
    s = make_tissue(40, 0.5, 0.1, 5, 1);
    tsim_tissue_set_strain(s, 0.61, &e);
    compare_forces(s, "N = 40 (all-pairs mode), strain 0.61");
    tsim_tissue_free(s);
    tsim_tissue_free(t);
}

/* Two equal cells, no noise: dh/dt = -c h^{3/2}, c = (2/α)·pref, so
 * h(t) = h0 / (1 + c sqrt(h0) t / 2)². */
static double two_cell_h_int(double dt, double T, double *h_exact, tsim_integrator integ)
{
    tsim_celltype ct;
    tsim_celltype_default(&ct);
    ct.mu = 0;
    ct.eta_spread = 0; /* two equal cells: equal frictions, as the closed form assumes */
    double R = 5.0, L = 100, h0 = 2.0;
    double xyz[6] = {50 - (R - h0 / 2), 50, 50, 50 + (R - h0 / 2), 50, 50};
    double Rs[2] = {R, R};
    int ty[2] = {0, 0};
    tsim_err e;
    tsim_tissue *t = tsim_tissue_from_cells(2, L, xyz, Rs, ty, &ct, 1, 1, 3.0, &e);
    tsim_run_params rp;
    tsim_run_params_default(&rp);
    rp.dt = dt;
    rp.steps = (long)llround(T / dt);
    rp.noise = 0;
    rp.stability = TSIM_STAB_IGNORE;
    rp.integrator = integ;
    tsim_advance(t, &rp, NULL, &e);
    double p[6];
    tsim_tissue_positions(t, p);
    double alpha2[2];
    tsim_tissue_friction(t, alpha2);
    double alpha = alpha2[0];
    double kappa = (1 - ct.nu * ct.nu) / ct.E;
    double pref = 1.0 / (0.75 * 2 * kappa) / sqrt(2.0 / R);
    double c = 2.0 / alpha * pref;
    double s = 1 + c * sqrt(h0) * T / 2;
    *h_exact = h0 / (s * s);
    tsim_tissue_free(t);
    return 2 * R - (p[3] - p[0]);
}

static double two_cell_h(double dt, double T, double *h_exact)
{
    return two_cell_h_int(dt, T, h_exact, TSIM_EULER);
}

static void test_two_cells(void)
{
    double T = 2000, he, errs[3], dts[3] = {40, 20, 10};
    for (int k = 0; k < 3; k++) {
        double h = two_cell_h(dts[k], T, &he);
        errs[k] = fabs(h - he);
    }
    double hfine = two_cell_h(0.01, T, &he);
    CHECK_REL(hfine, he, 1e-4, "two cells: h(T) at dt = 0.01 s matches the closed form");
    double o1 = log(errs[0] / errs[1]) / log(2), o2 = log(errs[1] / errs[2]) / log(2);
    char name[128];
    snprintf(name, sizeof name, "Euler–Maruyama order on the two-cell closed form: %.3f, %.3f", o1, o2);
    check_report_(fabs(o1 - 1) < 0.1 && fabs(o2 - 1) < 0.1, name, "orders %g %g (errors %g %g %g)", o1, o2, errs[0], errs[1], errs[2]);
    for (int k = 0; k < 3; k++) {
        double h = two_cell_h_int(dts[k], T, &he, TSIM_HEUN);
        errs[k] = fabs(h - he);
    }
    o1 = log(errs[0] / errs[1]) / log(2);
    o2 = log(errs[1] / errs[2]) / log(2);
    snprintf(name, sizeof name, "stochastic Heun order on the two-cell closed form: %.3f, %.3f", o1, o2);
    check_report_(fabs(o1 - 2) < 0.15 && fabs(o2 - 2) < 0.15, name, "orders %g %g (errors %g %g %g)", o1, o2, errs[0], errs[1], errs[2]);
}

/* A free cell advected by the flow across the x boundary many times. */
static void test_advection(void)
{
    tsim_celltype ct;
    tsim_celltype_default(&ct);
    ct.mu = 0;
    double L = 40, x0 = 3.0, y0 = 0.9 * L, z0 = 7;
    double xyz[3] = {x0, y0, z0}, R = 4;
    int ty = 0;
    tsim_err e;
    tsim_tissue *t = tsim_tissue_from_cells(1, L, xyz, &R, &ty, &ct, 1, 1, 3.0, &e);
    tsim_run_params rp;
    tsim_run_params_default(&rp);
    rp.dt = 10;
    rp.steps = 5000;
    rp.rate = 1e-3;
    tsim_advance(t, &rp, NULL, &e);
    double T = rp.dt * rp.steps, want = x0 + rp.rate * y0 * T;
    double p[3], u[3];
    tsim_tissue_positions(t, p);
    tsim_tissue_unwrapped(t, u);
    CHECK_REL(u[0], want, 1e-12, "free cell: unwrapped x = x0 + rate*y0*t after 50 box crossings");
    CHECK_ABS(p[0], fmod(want, L), 1e-9, "free cell: wrapped x = (x0 + rate*y0*t) mod L");
    CHECK(p[1] == y0 && p[2] == z0, "free cell: y and z unchanged");
    tsim_tissue_free(t);
}

/* Two cells pushing apart across the sheared y boundary, against an independent
 * integration in unbounded space with the same flow. */
static void test_le_crossing(void)
{
    tsim_celltype ct;
    tsim_celltype_default(&ct);
    ct.mu = 0;
    double L = 40, R = 4;
    double xyz[6] = {10, L - 2.5, 20, 10.5, L + 2.5, 20}; /* second is wrapped to y = 2.5 with the LE rule */
    double Rs[2] = {R, R};
    int ty[2] = {0, 0};
    tsim_err e;
    tsim_tissue *t = tsim_tissue_from_cells(2, L, xyz, Rs, ty, &ct, 1, 1, 3.0, &e);
    tsim_tissue_set_strain(t, 0.0, &e);
    double alpha[2];
    tsim_tissue_friction(t, alpha);
    double kappa = (1 - ct.nu * ct.nu) / ct.E, pref = 1.0 / (0.75 * 2 * kappa) / sqrt(2.0 / R);
    double r[6];
    memcpy(r, xyz, sizeof r);
    double rate = 2e-3, dt = 5;
    tsim_run_params rp;
    tsim_run_params_default(&rp);
    rp.dt = dt;
    rp.steps = 1;
    rp.rate = rate;
    rp.noise = 0;
    rp.stability = TSIM_STAB_IGNORE;
    double maxerr = 0;
    /* 300 steps: strain 3 (the offset sweeps the box three times) while the pair's
     * shear-induced x separation (< 25 µm) keeps other images out of contact, so
     * the unbounded reference is the right answer */
    for (int s = 0; s < 300; s++) {
        tsim_advance(t, &rp, NULL, &e);
        /* reference: unbounded space */
        double d[3] = {r[0] - r[3], r[1] - r[4], r[2] - r[5]};
        double dist = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]), h = 2 * R - dist;
        double F = h > 0 ? pref * h * sqrt(h) : 0;
        double y1 = r[1], y2 = r[4];
        for (int c = 0; c < 3; c++) {
            r[c] += F * d[c] / dist / alpha[0] * dt;
            r[3 + c] -= F * d[c] / dist / alpha[1] * dt;
        }
        r[0] += rate * y1 * dt;
        r[3] += rate * y2 * dt;
        double u[6];
        tsim_tissue_unwrapped(t, u);
        for (int c = 0; c < 6; c++)
            if (fabs(u[c] - r[c]) > maxerr) maxerr = fabs(u[c] - r[c]);
    }
    double p[6];
    tsim_tissue_positions(t, p);
    int inside = 1;
    for (int c = 0; c < 6; c++) inside &= p[c] >= 0 && p[c] < L;
    CHECK(inside, "LE crossing: wrapped positions stay inside the box");
    check_report_(maxerr < 1e-9, "LE crossing: unwrapped trajectory equals an unbounded-space integration", "max err %g µm", maxerr);
    tsim_tissue_free(t);
}

static double msd_run(uint64_t seed, double *first_x)
{
    tsim_tissue_params p;
    tsim_tissue_params_default(&p);
    p.n = 2000;
    p.phi = 1e-4;
    p.seed = seed;
    tsim_err e;
    tsim_tissue *t = tsim_tissue_new(&p, &e);
    int n = p.n;
    double *u0 = malloc(3 * (size_t)n * sizeof(double)), *u1 = malloc(3 * (size_t)n * sizeof(double));
    tsim_tissue_unwrapped(t, u0);
    tsim_run_params rp;
    tsim_run_params_default(&rp);
    rp.dt = 10;
    rp.steps = 500;
    tsim_advance(t, &rp, NULL, &e);
    tsim_tissue_unwrapped(t, u1);
    double msd = 0;
    for (int i = 0; i < 3 * n; i++) msd += (u1[i] - u0[i]) * (u1[i] - u0[i]);
    *first_x = u1[0];
    free(u0);
    free(u1);
    tsim_tissue_free(t);
    return msd / n;
}

static void test_free_diffusion(void)
{
    double x1, x2, x3;
    double m1 = msd_run(11, &x1), m2 = msd_run(11, &x2), m3 = msd_run(12, &x3);
    double mu = 0.045, T = 5000, want = 3 * mu * mu * T;
    /* relative standard error of the mean of a chi²(3)/3 variable over 2000 cells */
    double se = sqrt(2.0 / (3 * 2000));
    char name[128];
    snprintf(name, sizeof name, "free cells: MSD = 3 mu^2 t within 4 standard errors (%.4g vs %.4g)", m1, want);
    check_report_(fabs(m1 / want - 1) < 4 * se, name, "rel dev %g > %g", m1 / want - 1, 4 * se);
    CHECK(m1 == m2 && x1 == x2, "same seed gives bitwise identical results");
    CHECK(m1 != m3 && x1 != x3, "another seed gives different results");
}

int main(void)
{
    test_forces_vs_brute();
    test_two_cells();
    test_advection();
    test_le_crossing();
    test_free_diffusion();
    CHECK_DONE();
}
