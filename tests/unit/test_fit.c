/* test_fit — every fit recovers the parameters of synthetic data drawn from its own
 * model within a few of its reported standard errors; closed-form cross-checks; the
 * reported standard errors match the scatter of repeated fits; the GMM recovers a
 * two-component mixture; bad input is refused with a message naming the field. */
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/analysis.h"
#include "check.h"
#include "analysis/fit.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static gsl_rng *rng;

static double gauss(double s) { return gsl_ran_gaussian(rng, s); }

/* |p - want| <= k se for every parameter that is not fixed */
static void check_params(const tsim_fit *r, const double *want, double k, const char *what)
{
    char name[200];
    for (int i = 0; i < r->np; i++) {
        if (r->fixed[i]) continue;
        double z = fabs(r->p[i] - want[i]) / r->se[i];
        snprintf(name, sizeof name, "%s: %s = %.6g +- %.3g recovers %.6g (%.2f se)", what, r->name[i], r->p[i], r->se[i],
                 want[i], z);
        CHECK(r->se[i] > 0 && z <= k, name);
    }
}

static void test_line(void)
{
    enum { N = 50 };
    double x[N], y[N];
    for (int i = 0; i < N; i++) { x[i] = 0.1 * i; y[i] = 2.0 + 3.0 * x[i] + gauss(0.5); }
    tsim_fit r;
    tsim_err e;
    int s = tsim_fit_line(x, y, N, NULL, &r, &e);
    CHECK(s == 0 && r.linear, "line: closed form");
    double want[2] = {2.0, 3.0};
    check_params(&r, want, 4, "line");
    /* closed form slope */
    double mx = 0, my = 0, sxx = 0, sxy = 0;
    for (int i = 0; i < N; i++) { mx += x[i] / N; my += y[i] / N; }
    for (int i = 0; i < N; i++) { sxx += (x[i] - mx) * (x[i] - mx); sxy += (x[i] - mx) * (y[i] - my); }
    CHECK_REL(r.p[1], sxy / sxx, 1e-10, "line: slope = Sxy/Sxx");
    CHECK(r.r2 > 0.9 && r.r2 < 1, "line: R^2 in (0.9, 1)");
    CHECK_REL(tsim_fit_eval(&r, 2.0), r.p[0] + 2 * r.p[1], 1e-14, "line: eval");
}

static void test_power_law(void)
{
    enum { N = 40 };
    double x[N], y[N], sg[N];
    double a = 2.5, beta = 0.75;
    for (int i = 0; i < N; i++) {
        x[i] = 0.5 * pow(1.15, i); /* E-like spread over two decades */
        double f = a * pow(x[i], beta);
        sg[i] = 0.03 * f;
        y[i] = f + gauss(sg[i]);
    }
    tsim_fit_opts o;
    tsim_fit_opts_init(&o);
    o.sigma = sg;
    tsim_fit r;
    tsim_err e;
    int s = tsim_fit_power_law(x, y, N, &o, &r, &e);
    CHECK(s == 0 && !r.linear, "power law (beta free): nonlinear fit ok");
    double want[2] = {a, beta};
    check_params(&r, want, 4, "power law (weighted)");
    CHECK(r.chi2_dof > 0.5 && r.chi2_dof < 1.6, "power law: chi2/dof ~ 1 with the true sigmas");
    o.fixed = 0.75;
    s = tsim_fit_power_law(x, y, N, &o, &r, &e);
    CHECK(s == 0 && r.linear && r.fixed[1] && r.se[1] == 0 && r.p[1] == 0.75, "power law (beta fixed 3/4): closed form");
    check_params(&r, want, 4, "power law beta fixed");
    /* closed form: a = Σ w z y / Σ w z², z = x^β */
    double num = 0, den = 0;
    for (int i = 0; i < N; i++) {
        double z = pow(x[i], 0.75), w = 1 / (sg[i] * sg[i]);
        num += w * z * y[i];
        den += w * z * z;
    }
    CHECK_REL(r.p[0], num / den, 1e-10, "power law beta fixed: a = Σwzy/Σwz²");
    CHECK_REL(r.se[0], 1 / sqrt(den), 1e-8, "power law beta fixed: se(a) = 1/sqrt(Σwz²) (absolute sigma)");
    /* log space */
    tsim_fit_opts_init(&o);
    o.logspace = 1;
    s = tsim_fit_power_law(x, y, N, &o, &r, &e);
    CHECK(s == 0 && r.linear, "power law logspace: closed form");
    check_params(&r, want, 4, "power law logspace");
    /* bad input */
    x[3] = -1;
    s = tsim_fit_power_law(x, y, N, NULL, &r, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "tsim_fit_power_law") && strstr(e.msg, "x[4]"), "power law error: x <= 0 named");
    x[3] = 1;
    y[5] = -2;
    s = tsim_fit_power_law(x, y, N, &o, &r, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "y[6]") && strstr(e.msg, "log-space"), "power law error: non-positive y for a log fit");
    o.drop_nonpositive = 1;
    s = tsim_fit_power_law(x, y, N, &o, &r, &e);
    CHECK(s == 0 && r.n == N - 1, "power law logspace drop_zeros: the point is skipped");
    y[5] = NAN;
    s = tsim_fit_power_law(x, y, N, NULL, &r, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "y[6]") && strstr(e.msg, "finite"), "power law error: NaN named");
}

static void hb_data(double *rate, double *sig, int n, double s0, double K, double nn, double noise)
{
    for (int i = 0; i < n; i++) {
        rate[i] = 1e-7 * pow(10.0, 3.0 * i / (n - 1)); /* 1e-7 .. 1e-4 1/s */
        sig[i] = s0 + K * pow(rate[i], nn) + gauss(noise);
    }
}

static void test_herschel_bulkley(void)
{
    enum { N = 16 };
    double rate[N], sig[N];
    double s0 = 100, K = 2e4, nn = 0.4; /* Pa, Pa s^n */
    hb_data(rate, sig, N, s0, K, nn, 2.0);
    tsim_fit r;
    tsim_err e;
    int s = tsim_fit_herschel_bulkley(rate, sig, N, NULL, &r, &e);
    CHECK(s == 0 && !r.linear, "HB (n free): ok");
    double want[3] = {s0, K, nn};
    check_params(&r, want, 4, "HB n free");
    double tc = pow(K / s0, 1 / nn);
    CHECK(fabs(r.tau_c - tc) <= 4 * r.tau_c_se, "HB: tau_c = (K/sigma0)^(1/n) within 4 se");
    CHECK_REL(r.tau_c, pow(r.p[1] / r.p[0], 1 / r.p[2]), 1e-12, "HB: tau_c from the fitted parameters");
    printf("# HB n free: sigma0 = %.3f +- %.3f, K = %.1f +- %.1f, n = %.4f +- %.4f, tau_c = %.4g +- %.2g s (true %.4g)\n",
           r.p[0], r.se[0], r.p[1], r.se[1], r.p[2], r.se[2], r.tau_c, r.tau_c_se, tc);
    /* n fixed: the hand-solved linear least squares */
    tsim_fit_opts o;
    tsim_fit_opts_init(&o);
    o.fixed = 0.4;
    s = tsim_fit_herschel_bulkley(rate, sig, N, &o, &r, &e);
    double S = N, Sz = 0, Szz = 0, Sy = 0, Szy = 0;
    for (int i = 0; i < N; i++) {
        double z = pow(rate[i], 0.4);
        Sz += z; Szz += z * z; Sy += sig[i]; Szy += z * sig[i];
    }
    double det = S * Szz - Sz * Sz, Kh = (S * Szy - Sz * Sy) / det, s0h = (Sy - Kh * Sz) / S, ssr = 0;
    for (int i = 0; i < N; i++) {
        double d = sig[i] - s0h - Kh * pow(rate[i], 0.4);
        ssr += d * d;
    }
    double s2 = ssr / (N - 2);
    CHECK(s == 0 && r.linear && r.p[2] == 0.4 && r.se[2] == 0, "HB n fixed: closed form");
    CHECK_REL(r.p[0], s0h, 1e-10, "HB n fixed: sigma0 = hand-solved least squares");
    CHECK_REL(r.p[1], Kh, 1e-10, "HB n fixed: K = hand-solved least squares");
    CHECK_REL(r.se[1], sqrt(s2 * S / det), 1e-8, "HB n fixed: se(K) = sqrt(s^2 N / det)");
    CHECK_REL(r.se[0], sqrt(s2 * Szz / det), 1e-8, "HB n fixed: se(sigma0) = sqrt(s^2 Szz / det)");
    CHECK_REL(r.chi2, ssr, 1e-10, "HB n fixed: chi2 = residual sum of squares");
    check_params(&r, want, 4, "HB n fixed");
    /* Monte Carlo: the reported se(n) matches the scatter of n over repeated data sets */
    int M = 200;
    double sn = 0, sn2 = 0, sse = 0;
    int ok = 0;
    for (int m = 0; m < M; m++) {
        hb_data(rate, sig, N, s0, K, nn, 2.0);
        if (tsim_fit_herschel_bulkley(rate, sig, N, NULL, &r, &e)) continue;
        ok++;
        sn += r.p[2]; sn2 += r.p[2] * r.p[2]; sse += r.se[2];
    }
    double mean = sn / ok, sd = sqrt(sn2 / ok - mean * mean), mse = sse / ok;
    printf("# HB Monte Carlo (%d fits): mean n = %.4f, sd(n) = %.4f, mean reported se(n) = %.4f\n", ok, mean, sd, mse);
    CHECK(ok == M, "HB Monte Carlo: all fits succeed");
    CHECK(fabs(mean - nn) < 4 * sd / sqrt(ok), "HB Monte Carlo: n unbiased");
    CHECK(fabs(mse / sd - 1) < 0.2, "HB Monte Carlo: reported se(n) = scatter of n within 20%");
    /* bad input */
    rate[2] = 0;
    s = tsim_fit_herschel_bulkley(rate, sig, N, NULL, &r, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "tsim_fit_herschel_bulkley") && strstr(e.msg, "rate[3]"), "HB error: rate <= 0 named");
    rate[2] = 1e-6;
    o.fixed = -0.4;
    s = tsim_fit_herschel_bulkley(rate, sig, N, &o, &r, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "fixed n"), "HB error: fixed n <= 0");
    s = tsim_fit_herschel_bulkley(rate, sig, 1, NULL, &r, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "at least 3"), "HB error: too few points");
}


/* sum of squares of K x^n − y with K at its closed form K(n) = Σ x^n y / Σ x^2n */
static double hb0_ss(const double *x, const double *y, int n, double nn, double *K)
{
    double a = 0, b = 0, ss = 0;
    for (int i = 0; i < n; i++) { double z = pow(x[i], nn); a += z * y[i]; b += z * z; }
    *K = a / b;
    for (int i = 0; i < n; i++) { double d = *K * pow(x[i], nn) - y[i]; ss += d * d; }
    return ss;
}

/* nonnegative = 1: the constrained minimum against a brute-force search; the warning
 * and the tau_c note without it */
static void test_hb_nonnegative(void)
{
    enum { N = 12 };
    double rate[N], sig[N];
    for (int i = 0; i < N; i++) { /* exact data with a negative intercept: sigma0 = -50 */
        rate[i] = 1e-6 * pow(10.0, 2.0 * i / (N - 1));
        sig[i] = -50 + 2e4 * pow(rate[i], 0.4);
    }
    tsim_fit r;
    tsim_err e;
    int s = tsim_fit_herschel_bulkley(rate, sig, N, NULL, &r, &e);
    CHECK(s == 0 && fabs(r.p[0] + 50) < 1e-6 && fabs(r.p[2] - 0.4) < 1e-9, "HB unconstrained: recovers sigma0 = -50 of exact data");
    CHECK(r.warning && strstr(r.warning, "sigma0 < 0") && strstr(r.warning, "nonnegative"), "HB unconstrained: sigma0 < 0 comes with a warning");
    CHECK(isnan(r.tau_c) && r.tau_c_note && strstr(r.tau_c_note, "sigma0 < 0"), "HB: tau_c NaN is explained (sigma0 < 0)");
    CHECK(!r.at_bound, "HB unconstrained: not at the bound");
    tsim_fit_opts o;
    tsim_fit_opts_init(&o);
    o.nonnegative = 1;
    s = tsim_fit_herschel_bulkley(rate, sig, N, &o, &r, &e);
    /* brute force: golden-section search of the profile SS(n) on [0.05, 3] */
    double lo = 0.05, hi = 3, K;
    const double gr = 0.5 * (sqrt(5.0) - 1);
    for (int it = 0; it < 200; it++) {
        double a = hi - gr * (hi - lo), b = lo + gr * (hi - lo), Ka, Kb;
        if (hb0_ss(rate, sig, N, a, &Ka) < hb0_ss(rate, sig, N, b, &Kb)) hi = b; else lo = a;
    }
    double nb = 0.5 * (lo + hi), ssb = hb0_ss(rate, sig, N, nb, &K);
    printf("# HB nonnegative: sigma0 = %g, K = %.8g (brute %.8g), n = %.8g (brute %.8g), chi2 %.6g (brute %.6g)\n",
           r.p[0], r.p[1], K, r.p[2], nb, r.chi2, ssb);
    CHECK(s == 0 && r.at_bound && r.p[0] == 0 && isnan(r.se[0]) && !r.fixed[0],
          "HB nonnegative: sigma0 held at the bound 0, its se NaN (no symmetric error at a bound)");
    CHECK_REL(r.p[2], nb, 1e-6, "HB nonnegative: n = brute-force minimum with sigma0 = 0");
    CHECK_REL(r.p[1], K, 1e-6, "HB nonnegative: K = brute-force minimum with sigma0 = 0");
    CHECK(r.chi2 <= ssb * (1 + 1e-9), "HB nonnegative: chi2 no larger than the brute-force minimum");
    double g0 = 0;
    for (int i = 0; i < N; i++) g0 += tsim_fit_eval(&r, rate[i]) - sig[i];
    CHECK(g0 >= 0, "HB nonnegative: KKT, dSS/dsigma0 >= 0 at the bound");
    CHECK(r.warning && strstr(r.warning, "one-sided") && r.tau_c_note && strstr(r.tau_c_note, "sigma0 = 0"),
          "HB nonnegative: a warning names the one-sided bound, tau_c NaN explained");
    {   /* the one-sided bound by brute force: the profile SS with sigma0 = upper (n by
         * golden section, K in closed form) exceeds the bound's SS by chi2/dof */
        double su[N], a0 = 0.05, b0 = 3, Ku;
        for (int i = 0; i < N; i++) su[i] = sig[i] - r.upper;
        for (int it = 0; it < 200; it++) {
            double a = b0 - gr * (b0 - a0), b = a0 + gr * (b0 - a0), Ka, Kb;
            if (hb0_ss(rate, su, N, a, &Ka) < hb0_ss(rate, su, N, b, &Kb)) b0 = b; else a0 = a;
        }
        double ssu = hb0_ss(rate, su, N, 0.5 * (a0 + b0), &Ku);
        CHECK(r.upper > 0, "HB nonnegative: a one-sided upper bound > 0");
        CHECK_REL(ssu - r.chi2, r.chi2_dof, 1e-4, "HB nonnegative: brute-force profile SS at upper = SS(0) + chi2/dof");
    }
    CHECK(r.dof == N - 2, "HB nonnegative: dof counts the two free parameters");
    /* n fixed and the bound active: K = Σ z y / Σ z², exactly */
    o.fixed = 0.3;
    s = tsim_fit_herschel_bulkley(rate, sig, N, &o, &r, &e);
    double Kf;
    hb0_ss(rate, sig, N, 0.3, &Kf);
    CHECK(s == 0 && r.at_bound && r.linear, "HB nonnegative, n fixed: closed form at the bound");
    CHECK_REL(r.p[1], Kf, 1e-10, "HB nonnegative, n fixed: K = sum(z y)/sum(z^2)");
    /* the bound inactive: identical to the unconstrained fit */
    for (int i = 0; i < N; i++) sig[i] += 100;
    tsim_fit r0;
    o.fixed = NAN;
    tsim_fit_herschel_bulkley(rate, sig, N, NULL, &r0, &e);
    s = tsim_fit_herschel_bulkley(rate, sig, N, &o, &r, &e);
    CHECK(s == 0 && !r.at_bound && r.p[0] == r0.p[0] && r.p[1] == r0.p[1] && r.p[2] == r0.p[2] && r.warning == NULL,
          "HB nonnegative, sigma0 > 0: the unconstrained fit unchanged");
    o.nonnegative = 1;
    s = tsim_fit_line(rate, sig, N, &o, &r, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "nonnegative"), "nonnegative on a model without a bounded parameter: error");
}

static void test_gaussian(void)
{
    enum { N = 60 };
    double x[N], y[N];
    double A = 3.0, m = 1.2, sd = 0.7;
    for (int i = 0; i < N; i++) {
        x[i] = -1.5 + 0.09 * i;
        y[i] = A * exp(-(x[i] - m) * (x[i] - m) / (2 * sd * sd)) + gauss(0.05);
    }
    tsim_fit r;
    tsim_err e;
    int s = tsim_fit_gaussian(x, y, N, NULL, &r, &e);
    CHECK(s == 0, "gaussian: ok");
    double want[3] = {A, m, sd};
    check_params(&r, want, 4, "gaussian");
}

static void test_stretched_exp(void)
{
    enum { N = 81 };
    double x[N], y[N], yl[N];
    double A = 0.8, B = 1.3, al = 1.5;
    for (int i = 0; i < N; i++) {
        x[i] = -4 + 0.1 * i;
        double f = A * exp(-B * pow(fabs(x[i]), al));
        y[i] = f + gauss(0.004);
        yl[i] = f * exp(gauss(0.05)); /* multiplicative noise for the log-space fit */
    }
    tsim_fit r;
    tsim_err e;
    int s = tsim_fit_stretched_exp(x, y, N, NULL, &r, &e);
    CHECK(s == 0, "stretched exp (alpha free): ok");
    double want[3] = {A, B, al};
    check_params(&r, want, 4, "stretched exp linear space");
    tsim_fit_opts o;
    tsim_fit_opts_init(&o);
    o.logspace = 1;
    s = tsim_fit_stretched_exp(x, yl, N, &o, &r, &e);
    CHECK(s == 0 && r.logspace, "stretched exp logspace: ok");
    check_params(&r, want, 4, "stretched exp logspace");
    o.fixed = 1.5;
    s = tsim_fit_stretched_exp(x, yl, N, &o, &r, &e);
    CHECK(s == 0 && r.linear && r.fixed[2], "stretched exp logspace alpha fixed: closed form");
    check_params(&r, want, 4, "stretched exp logspace alpha fixed");
    /* Monte Carlo on se(alpha) in linear space */
    int M = 200, ok = 0;
    double sa = 0, sa2 = 0, sse = 0;
    for (int mm = 0; mm < M; mm++) {
        for (int i = 0; i < N; i++) y[i] = A * exp(-B * pow(fabs(x[i]), al)) + gauss(0.004);
        if (tsim_fit_stretched_exp(x, y, N, NULL, &r, &e)) continue;
        ok++;
        sa += r.p[2]; sa2 += r.p[2] * r.p[2]; sse += r.se[2];
    }
    double mean = sa / ok, sd = sqrt(sa2 / ok - mean * mean), mse = sse / ok;
    printf("# stretched exp Monte Carlo (%d fits): mean alpha = %.4f, sd = %.4f, mean reported se = %.4f\n", ok, mean, sd,
           mse);
    CHECK(ok == M && fabs(mse / sd - 1) < 0.2, "stretched exp Monte Carlo: reported se(alpha) = scatter within 20%");
}

static void test_d2min_forms(void)
{
    enum { N = 30 };
    double x[N], p[N], sg[N];
    double C1 = 0.05, Ng = 6; /* P = C1 x^2 */
    for (int i = 0; i < N; i++) {
        x[i] = 0.05 + 0.02 * i;
        double f = C1 * pow(x[i], Ng / 2 - 1);
        sg[i] = 0.02 * f;
        p[i] = f + gauss(sg[i]);
    }
    tsim_fit_opts o;
    tsim_fit_opts_init(&o);
    o.sigma = sg;
    tsim_fit r;
    tsim_err e;
    int s = tsim_fit_d2min_small(x, p, N, &o, &r, &e);
    CHECK(s == 0 && !r.fixed[1], "d2min_small (Ng free): ok");
    double want[2] = {C1, Ng};
    check_params(&r, want, 4, "d2min_small Ng free");
    o.fixed = 6;
    s = tsim_fit_d2min_small(x, p, N, &o, &r, &e);
    CHECK(s == 0 && r.linear && r.p[1] == 6, "d2min_small (Ng fixed): closed form, one parameter C1");
    check_params(&r, want, 4, "d2min_small Ng fixed");
    CHECK_REL(tsim_fit_eval(&r, 0.3), r.p[0] * 0.09, 1e-12, "d2min_small: eval C1 x^(Ng/2-1)");
    /* large-x form with alpha given */
    enum { M = 40 };
    double X[M], P[M], S[M];
    double C2 = 0.3, D = 0.9, al = 1.4;
    for (int i = 0; i < M; i++) {
        X[i] = 2 + 0.5 * i;
        double f = C2 * exp(-D * pow(X[i], al / 2));
        S[i] = 0.03 * f;
        P[i] = f + gauss(S[i]);
    }
    tsim_fit_opts_init(&o);
    o.sigma = S;
    o.fixed = al;
    s = tsim_fit_d2min_large(X, P, M, &o, &r, &e);
    CHECK(s == 0 && r.fixed[2] && r.p[2] == al, "d2min_large (alpha given): ok");
    double w2[3] = {C2, D, al};
    check_params(&r, w2, 4, "d2min_large");
    o.logspace = 1;
    s = tsim_fit_d2min_large(X, P, M, &o, &r, &e);
    CHECK(s == 0 && r.linear, "d2min_large logspace: closed form");
    check_params(&r, w2, 4, "d2min_large logspace");
    o.fixed = NAN;
    s = tsim_fit_d2min_large(X, P, M, &o, &r, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "alpha is required"), "d2min_large error: alpha required");
    /* xmin restricts the range */
    tsim_fit_opts_init(&o);
    o.fixed = al;
    o.xmin = 10;
    s = tsim_fit_d2min_large(X, P, M, &o, &r, &e);
    CHECK(s == 0 && r.n == 24, "d2min_large: xmin keeps x >= 10 (24 points)");
}

static void test_gmm(void)
{
    size_t n = 6000;
    double *x = malloc(n * sizeof(double));
    double w0 = 0.35, m0 = 0.0, s0 = 0.5, m1 = 2.0, s1 = 0.3;
    for (size_t i = 0; i < n; i++) {
        double z = gsl_rng_uniform(rng) < w0 ? m0 + gauss(s0) : m1 + gauss(s1);
        x[i] = exp(z); /* log-normal mixture, like log D²min */
    }
    tsim_gmm_opts o;
    tsim_gmm_opts_init(&o);
    o.k = 2;
    o.log = 1;
    o.seed = 7;
    tsim_gmm g;
    tsim_err e;
    int s = tsim_gmm_fit(x, n, &o, &g, &e);
    CHECK(s == 0 && g.converged, "gmm k=2 log: converged");
    printf("# gmm: weights %.4f %.4f, means %.4f %.4f, sds %.4f %.4f, loglik %.2f, bic %.2f\n", g.weights[0],
           g.weights[1], g.means[0], g.means[1], g.sds[0], g.sds[1], g.loglik, g.bic);
    double sw = sqrt(w0 * (1 - w0) / n);
    CHECK(fabs(g.weights[0] - w0) < 5 * sw, "gmm: weight recovered (5 sigma)");
    CHECK(fabs(g.means[0] - m0) < 5 * s0 / sqrt(n * w0), "gmm: mean 1 recovered (5 sigma)");
    CHECK(fabs(g.means[1] - m1) < 5 * s1 / sqrt(n * (1 - w0)), "gmm: mean 2 recovered (5 sigma)");
    CHECK(fabs(g.sds[0] - s0) < 5 * s0 / sqrt(2 * n * w0), "gmm: sd 1 recovered (5 sigma)");
    CHECK(fabs(g.sds[1] - s1) < 5 * s1 / sqrt(2 * n * (1 - w0)), "gmm: sd 2 recovered (5 sigma)");
    CHECK_REL(g.weights[0] + g.weights[1], 1.0, 1e-12, "gmm: weights sum to 1");
    /* BIC prefers 2 over 1 and 3 */
    tsim_gmm g1, g3;
    o.k = 1;
    tsim_gmm_fit(x, n, &o, &g1, &e);
    o.k = 3;
    tsim_gmm_fit(x, n, &o, &g3, &e);
    CHECK(g.bic < g1.bic && g.bic < g3.bic, "gmm: BIC(2) < BIC(1), BIC(3)");
    /* k = 1 is the sample mean / sd of ln x */
    double mu = 0, v = 0;
    for (size_t i = 0; i < n; i++) mu += log(x[i]) / n;
    for (size_t i = 0; i < n; i++) v += (log(x[i]) - mu) * (log(x[i]) - mu) / n;
    CHECK_REL(g1.means[0], mu, 1e-10, "gmm k=1: mean = sample mean of ln x");
    CHECK_REL(g1.sds[0], sqrt(v), 1e-8, "gmm k=1: sd = ML sd of ln x");
    CHECK_REL(g1.loglik, -0.5 * n * (log(2 * M_PI * v) + 1), 1e-10, "gmm k=1: loglik closed form");
    double sl = 0;
    for (size_t i = 0; i < n; i++) sl += log(x[i]);
    CHECK_REL(g1.loglik_data, g1.loglik - sl, 1e-12, "gmm: loglik in x includes the Jacobian");
    /* density in x integrates to 1 and equals p(ln x)/x */
    double integ = 0;
    for (int k = 0; k < 20000; k++) {
        double u0 = -6 + k * 0.0007, u1 = u0 + 0.0007, xm = exp(0.5 * (u0 + u1));
        integ += tsim_gmm_density(&g, xm) * (exp(u1) - exp(u0));
    }
    CHECK_REL(integ, 1.0, 1e-4, "gmm: density in x integrates to 1");
    double xx = 3.0, z0 = (log(xx) - g.means[0]) / g.sds[0], z1 = (log(xx) - g.means[1]) / g.sds[1];
    double want = (g.weights[0] * exp(-0.5 * z0 * z0) / g.sds[0] + g.weights[1] * exp(-0.5 * z1 * z1) / g.sds[1]) /
                  sqrt(2 * M_PI) / xx;
    CHECK_REL(tsim_gmm_density(&g, xx), want, 1e-12, "gmm: density = sum w N(ln x)/x");
    /* determinism: same seed, same numbers */
    tsim_gmm g2;
    o.k = 2;
    tsim_gmm_fit(x, n, &o, &g2, &e);
    CHECK(memcmp(g2.means, g.means, sizeof g.means) == 0 && g2.loglik == g.loglik, "gmm: same seed -> identical result");
    /* linear space */
    for (size_t i = 0; i < n; i++) x[i] = gsl_rng_uniform(rng) < 0.5 ? -3 + gauss(1) : 4 + gauss(1);
    o.log = 0;
    s = tsim_gmm_fit(x, n, &o, &g, &e);
    CHECK(s == 0 && fabs(g.means[0] + 3) < 0.1 && fabs(g.means[1] - 4) < 0.1 && fabs(g.weights[0] - 0.5) < 0.03,
          "gmm linear space: two components recovered");
    /* bad input */
    o.k = 0;
    s = tsim_gmm_fit(x, n, &o, &g, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "tsim_gmm_fit") && strstr(e.msg, "k must"), "gmm error: k < 1");
    o.k = 2;
    o.log = 1;
    s = tsim_gmm_fit(x, n, &o, &g, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "> 0"), "gmm error: non-positive data with log");
    o.log = 0;
    x[10] = NAN;
    s = tsim_gmm_fit(x, n, &o, &g, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "data[11]"), "gmm error: NaN named");
    s = tsim_gmm_fit(x, 3, &o, &g, &e);
    CHECK(s == TSIM_EINVAL && strstr(e.msg, "at least"), "gmm error: too few values");
    free(x);
}

int main(void)
{
    rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 2024);
    test_line();
    test_power_law();
    test_herschel_bulkley();
    test_hb_nonnegative();
    test_gaussian();
    test_stretched_exp();
    test_d2min_forms();
    test_gmm();
    gsl_rng_free(rng);
    CHECK_DONE();
}
