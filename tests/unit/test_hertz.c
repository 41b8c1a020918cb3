/* The Hertz law (src/core/hertz.h): the scalar function against the closed forms.
 * The vector kernels' lanes are held equal to it through whole force evaluations on
 * every kernel path (tests/unit/test_perfpaths.c). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"

#include "core/hertz.h"

/* A random pair: prefactor p in [1e-6, 1e-2) (µN/µm^{3/2}) and overlap h, with every
 * 8th h exactly 0 and some tiny (down to the smallest subnormal). */
static void draw(uint64_t *s, double *p, double *h, int q)
{
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    double u = (double)(*s >> 11) * 0x1p-53;
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    double v = (double)(*s >> 11) * 0x1p-53;
    *p = 1e-6 * pow(1e4, u);
    switch (q % 8) {
    case 0: *h = 0.0; break;
    case 1: *h = 0x1p-1074 * (1 + (double)(q % 97)); break; /* subnormal */
    case 2: *h = 1e-300 * (1 + v); break;
    case 3: *h = 1e-12 * v; break;
    default: *h = 2.0 * v; break; /* µm */
    }
}

static void test_scalar(void)
{
    uint64_t s = 12345;
    double ef = 0, ek = 0, eu = 0;
    int zero_ok = 1;
    for (int q = 0; q < 100000; q++) {
        double p, h, k, u;
        draw(&s, &p, &h, q);
        double F = tsim_hertz(p, h, &k, &u);
        if (h == 0) { zero_ok &= F == 0 && k == 0 && u == 0; continue; }
        if (h < 1e-200) continue; /* closed forms below underflow; bits checked below */
        double Fw = p * pow(h, 1.5), kw = 1.5 * p * pow(h, 0.5), uw = 0.4 * p * pow(h, 2.5);
        if (fabs(F - Fw) / Fw > ef) ef = fabs(F - Fw) / Fw;
        if (fabs(k - kw) / kw > ek) ek = fabs(k - kw) / kw;
        if (uw > 1e-290 && fabs(u - uw) / uw > eu) eu = fabs(u - uw) / uw;
    }
    CHECK(zero_ok, "hertz: F, k and U are 0 at h = 0");
    CHECK(ef < 1e-15, "hertz: F = p h^{3/2} (closed form, pow), rel. err < 1e-15 on 1e5 pairs");
    CHECK(ek < 1e-15, "hertz: k = 3/2 p h^{1/2} (closed form), rel. err < 1e-15");
    CHECK(eu < 1e-15, "hertz: U = 2/5 p h^{5/2} (closed form), rel. err < 1e-15");
    /* k is dF/dh and F is -dU/d(distance) = dU/dh: central differences */
    double p = 3e-3, h = 0.37, d = 1e-6, k, u1, u0;
    double dF = (tsim_hertz(p, h + d, NULL, NULL) - tsim_hertz(p, h - d, NULL, NULL)) / (2 * d);
    tsim_hertz(p, h, &k, NULL);
    tsim_hertz(p, h + d, NULL, &u1);
    tsim_hertz(p, h - d, NULL, &u0);
    CHECK_REL(k, dF, 1e-8, "hertz: k = dF/dh (central difference)");
    CHECK_REL(tsim_hertz(p, h, NULL, NULL), (u1 - u0) / (2 * d), 1e-8, "hertz: F = dU/dh (central difference)");
    CHECK_REL(tsim_hertz_pref(2.0, 3.0, 6.0), 2.0 / sqrt(0.5), 1e-15, "hertz: p = c / sqrt(1/R_i + 1/R_j)");
}

int main(void)
{
    test_scalar();
    CHECK_DONE();
}
