/* test_relax — the minimisers of tsim_relax (src/core/relax.c, minimise_fire.c,
 * minimise_cg.c): FIRE 2.0, CG and classic FIRE reach the known minima of two- and
 * three-cell periodic chains (closed form: equal gaps, by symmetry), the CG line
 * search never raises the energy, max_iter stops without converging, bad input is
 * refused by name.  Agreement between methods and with LAMMPS on larger tissues:
 * tests/unit/test_relax.lua and tests/system/test_lammps_protocols.lua. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "core/minimise.h"

static const tsim_minimiser_type *methods[3];

/* A chain of n cells along x (y = z = L/2) in a periodic box of edge L. */
static tsim_tissue *chain(int n, double L, const double *x, const double *R)
{
    tsim_celltype ct;
    tsim_celltype_default(&ct);
    double xyz[9];
    int ty[3] = {0, 0, 0};
    for (int i = 0; i < n; i++) { xyz[3 * i] = x[i]; xyz[3 * i + 1] = L / 2; xyz[3 * i + 2] = L / 2; }
    tsim_err e;
    tsim_tissue *t = tsim_tissue_from_cells(n, L, xyz, R, ty, &ct, 1, 1, 3.0, &e);
    if (!t) printf("# chain: %s\n", e.msg);
    return t;
}

/* Largest deviation of the periodic gaps x_{i+1} − x_i from L/n, and of y, z from L/2. */
static double gap_error(tsim_tissue *t, int n, double L, double *yz_err)
{
    double p[9], worst = 0;
    tsim_tissue_positions(t, p);
    *yz_err = 0;
    for (int i = 0; i < n; i++) {
        double g = fmod(p[3 * ((i + 1) % n)] - p[3 * i] + 2 * L, L);
        worst = fmax(worst, fabs(g - L / n));
        *yz_err = fmax(*yz_err, fmax(fabs(p[3 * i + 1] - L / 2), fabs(p[3 * i + 2] - L / 2)));
    }
    return worst;
}

/* Two cells (R = 10, 8) in a box of 30: they touch both ways round; the minimum has
 * the two gaps equal, 15 (overlap 3 each side).  Three equal cells (R = 10) in a box
 * of 50: gaps 50/3.  ftol = 1e-9 µN: the gaps are exact to ~ftol/k ~ 1e-8 µm. */
static void test_chains(void)
{
    const double x2[2] = {5, 23.5}, R2[2] = {10, 8};
    const double x3[3] = {3, 18, 39}, R3[3] = {10, 10, 10};
    for (int m = 0; m < 3; m++)
        for (int n = 2; n <= 3; n++) {
            double L = n == 2 ? 30 : 50;
            tsim_tissue *t = chain(n, L, n == 2 ? x2 : x3, n == 2 ? R2 : R3);
            tsim_relax_params p;
            tsim_relax_params_default(t, &p);
            p.method = methods[m];
            p.ftol = 1e-9;
            p.max_iter = 100000;
            tsim_relax_result r;
            tsim_err e = {0};
            int st = tsim_relax(t, &p, &r, &e);
            double yz, g = gap_error(t, n, L, &yz);
            char name[160];
            snprintf(name, sizeof name, "%s: %d-cell chain converges to max|F| <= 1e-9 uN (%ld iterations, %ld evaluations)",
                     tsim_minimiser_name(methods[m]), n, r.iterations, r.evaluations);
            CHECK(st == 0 && r.converged && r.max_force <= 1e-9, name);
            snprintf(name, sizeof name, "%s: %d-cell chain: every gap = L/%d within 1e-6 um (closed form by symmetry)",
                     tsim_minimiser_name(methods[m]), n, n);
            check_report_(g < 1e-6 && yz < 1e-12, name, "gap error %.3g um, y/z drift %.3g um", g, yz);
            tsim_tissue_free(t);
        }
}

/* ---- the CG line search never raises the energy ---------------------------- */
static long tr_iter = -1, tr_trials, tr_rejected, tr_rises;
static double tr_best, tr_worst_rise;
static void trace(tsim_tissue *t, long iter, int trial, double alpha, double E, int accepted)
{
    (void)t; (void)alpha;
    (void)trial; /* a new line search starts from the last one's best: tr_best carries on */
    tr_iter = iter;
    tr_trials++;
    if (!accepted) { tr_rejected++; return; }
    double rise = E - tr_best;
    if (rise > 0) tr_worst_rise = fmax(tr_worst_rise, rise / fabs(tr_best));
    if (rise > 1e-13 * fabs(tr_best)) tr_rises++;
    tr_best = E;
}

static void test_cg_monotone(void)
{
    tsim_tissue_params tp;
    tsim_tissue_params_default(&tp);
    tp.n = 300;
    tp.phi = 0.75;
    tp.seed = 5;
    tsim_err e = {0};
    tsim_tissue *t = tsim_tissue_new(&tp, &e);
    tsim_relax_params p;
    tsim_relax_params_default(t, &p);
    p.method = tsim_minimiser_cg;
    p.max_iter = 400;
    tr_best = tsim_energy(t);
    double E0 = tr_best;
    tsim_min_trace_ = trace;
    tsim_relax_result r;
    int st = tsim_relax(t, &p, &r, &e);
    tsim_min_trace_ = NULL;
    printf("# cg from random placement (N = 300, phi = 0.75): %ld line searches, %ld trials, %ld rejected, E %.6g -> %.6g, largest accepted rise %.3g (relative)\n",
           r.iterations, tr_trials, tr_rejected, E0, r.energy, tr_worst_rise);
    CHECK(st == 0 && r.iterations > 50 && tr_trials > r.iterations, "cg line search: many line searches of several trials ran");
    check_report_(tr_rises == 0, "cg line search: no accepted trial raises the energy (beyond 1e-13 of it, the sum's round-off)",
                  "%ld rises", tr_rises);
    CHECK(r.energy <= E0 && fabs(r.energy - tr_best) <= 1e-12 * fabs(tr_best), "cg: the final energy is the last accepted one, below the start");
    /* on to max|F| <= 1e-10 uN: energy changes reach the round-off of the sum */
    p.ftol = 1e-10;
    p.max_iter = 2000;
    p.max_step = 1.0; /* long first trials: some overshoot and must be rejected */
    long t0 = tr_trials, j0 = tr_rejected;
    tsim_min_trace_ = trace;
    st = tsim_relax(t, &p, &r, &e);
    tsim_min_trace_ = NULL;
    printf("# cg on to 1e-10 uN: %ld line searches, %ld trials, %ld rejected, converged %d, max|F| %.3g\n",
           r.iterations, tr_trials - t0, tr_rejected - j0, r.converged, r.max_force);
    check_report_(st == 0 && tr_rises == 0, "cg line search near the minimum: still no accepted rise", "%ld rises", tr_rises);
    tsim_tissue_free(t);
}

/* ---- max_iter, names, bad input --------------------------------------------- */
static void test_limits(void)
{
    tsim_tissue_params tp;
    tsim_tissue_params_default(&tp);
    tp.n = 200;
    tp.phi = 0.8;
    tsim_err e = {0};
    tsim_tissue *t = tsim_tissue_new(&tp, &e);
    tsim_relax_params p;
    tsim_relax_params_default(t, &p);
    for (int m = 0; m < 3; m++) {
        p.method = methods[m];
        p.max_iter = 5;
        tsim_relax_result r;
        int st = tsim_relax(t, &p, &r, &e);
        char name[120];
        snprintf(name, sizeof name, "%s: max_iter = 5 stops after 5 iterations, not converged, status ok", tsim_minimiser_name(methods[m]));
        CHECK(st == 0 && r.iterations == 5 && !r.converged && r.max_force > p.ftol, name);
    }
    CHECK(tsim_minimiser_by_name("fire") == tsim_minimiser_fire && tsim_minimiser_by_name("cg") == tsim_minimiser_cg &&
              tsim_minimiser_by_name("fire1") == tsim_minimiser_fire1 && !tsim_minimiser_by_name("lbfgs") && !tsim_minimiser_by_name(NULL),
          "minimisers by name");
    p.max_iter = 10;
    p.dt = -1;
    int st = tsim_relax(t, &p, NULL, &e);
    CHECK(st == TSIM_EINVAL && strstr(e.msg, "'dt'"), "relax: dt < 0 refused, naming the field");
    p.dt = 0;
    p.ftol = NAN;
    st = tsim_relax(t, &p, NULL, &e);
    CHECK(st == TSIM_EINVAL && strstr(e.msg, "'ftol'"), "relax: ftol NaN refused, naming the field");
    tsim_tissue_free(t);
}

int main(void)
{
    methods[0] = tsim_minimiser_fire;
    methods[1] = tsim_minimiser_cg;
    methods[2] = tsim_minimiser_fire1;
    test_chains();
    test_cg_monotone();
    test_limits();
    printf("# %d checks, %d failed\n", check_count_, check_failures_);
    return check_failures_ > 100 ? 100 : check_failures_;
}
