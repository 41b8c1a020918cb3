/* test_rdf — g(r) and its landmarks (src/analysis/rdf.c): the ideal gas (g = 1) and a
 * synthetic g(r) with known peak and minimum.  Every check can fail (known answers,
 * brute force). */
#include <gsl/gsl_math.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/rdf.h"
#include "check.h"

static gsl_rng *rng;

static double urand(double a, double b) { return a + (b - a) * gsl_rng_uniform(rng); }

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

int main(void)
{
    rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 12345);
    test_rdf_ideal_gas();
    test_rdf_landmarks_synthetic();
    gsl_rng_free(rng);
    CHECK_DONE();
}
