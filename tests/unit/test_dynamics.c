/* test_dynamics — MSD, F_s, D and τ_α (src/analysis/dynamics.c): free diffusion against
 * its closed forms, pure shear advection removed exactly, τ_α errors.  Every check can
 * fail (known answers, brute force). */
#include <gsl/gsl_randist.h>
#include <gsl/gsl_math.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/dynamics.h"
#include "check.h"

static gsl_rng *rng;

static double urand(double a, double b) { return a + (b - a) * gsl_rng_uniform(rng); }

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

int main(void)
{
    rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 12345);
    test_free_diffusion();
    test_shear_advection();
    test_tau_errors();
    gsl_rng_free(rng);
    CHECK_DONE();
}
