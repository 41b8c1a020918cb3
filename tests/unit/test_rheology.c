/* test_rheology — yield point, steady state and viscosity (src/analysis/rheology.c) on
 * synthetic curves with known answers.  Every check can fail (known answers, brute
 * force). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/rheology.h"
#include "check.h"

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

int main(void)
{
    test_rheology();
    CHECK_DONE();
}
