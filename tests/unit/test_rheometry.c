/* test_rheometry — the analyses of a rheometer's tests against closed forms:
 * oscillatory moduli, harmonics and Chebyshev coefficients of synthetic LAOS signals
 * (uniform and jittered sampling, partial last cycle, fractional skip) to 1e-9;
 * a Maxwell G(t); a Kelvin–Voigt J(t) and a Maxwell creep rate; a sawtooth with known
 * stress drops (forward and reverse). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/avalanches.h"
#include "analysis/creep.h"
#include "analysis/oscillatory.h"
#include "analysis/relaxation.h"
#include "check.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* G′_n, G″_n for n = 1, 3, 5, 7 (Pa) and an even harmonic the analysis must ignore */
static const double GP[4] = {250.0, -31.0, 7.5, -2.25}, GPP[4] = {80.0, 12.0, -4.0, 1.5};
static const double G0 = 0.2, PHI0 = 0.7, GOFF = 0.03, SOFF = 4.0, T = 40.0;

static double strain_at(double t) { return GOFF + G0 * sin(2 * M_PI * t / T + PHI0); }
static double stress_at(double t)
{
    double th = 2 * M_PI * t / T + PHI0, s = SOFF + 3.0 * sin(2 * th + 0.3);
    for (int q = 0; q < 4; q++) {
        int n = 2 * q + 1;
        s += G0 * (GP[q] * sin(n * th) + GPP[q] * cos(n * th));
    }
    return s;
}

static void check_osc(const double *t, size_t n, double skip, size_t want_cycles, const char *what)
{
    double *g = malloc(n * sizeof(double)), *s = malloc(n * sizeof(double));
    for (size_t i = 0; i < n; i++) { g[i] = strain_at(t[i]); s[i] = stress_at(t[i]); }
    tsim_osc_opts o;
    tsim_osc_opts_init(&o);
    o.period = T;
    o.skip = skip;
    tsim_osc r;
    tsim_err e;
    size_t K = tsim_oscillatory_count(t, n, &o);
    tsim_osc_cycle *cyc = malloc((K ? K : 1) * sizeof *cyc);
    int st = tsim_oscillatory(t, g, s, n, &o, &r, cyc, &e);
    char nm[200];
    snprintf(nm, sizeof nm, "%s: ok, %zu whole cycles (got %zu), 9 harmonics", what, want_cycles, r.ncycles);
    CHECK(st == 0 && r.ncycles == want_cycles && K == want_cycles && r.nharm == 9, nm);
    double w = 2 * M_PI / T;
#define C9(got, want, lab) do { snprintf(nm, sizeof nm, "%s: %s", what, lab); CHECK_REL(got, want, 1e-9, nm); } while (0)
    C9(r.mean.storage, GP[0], "G' = G'_1");
    C9(r.mean.loss, GPP[0], "G'' = G''_1");
    C9(r.mean.modulus, hypot(GP[0], GPP[0]), "|G*|");
    C9(r.mean.tan_delta, GPP[0] / GP[0], "tan delta");
    C9(r.mean.amplitude, G0, "strain amplitude");
    C9(r.mean.harmonics[1], hypot(GP[1], GPP[1]) / hypot(GP[0], GPP[0]), "I3/I1");
    C9(r.mean.harmonics[2], hypot(GP[2], GPP[2]) / hypot(GP[0], GPP[0]), "I5/I1");
    C9(r.mean.harmonics[3], hypot(GP[3], GPP[3]) / hypot(GP[0], GPP[0]), "I7/I1");
    C9(r.mean.e[1], -GP[1], "e3 = -G'_3");
    C9(r.mean.v[1], GPP[1] / w, "v3 = G''_3/omega");
    C9(r.mean.e[2], GP[2], "e5 = G'_5");
    C9(r.mean.v[3], GPP[3] / w, "v7 = G''_7/omega");
    /* From the closed forms, independently of the harmonic bookkeeping: the odd part
     * σ_o(θ) = [σ(θ) − σ(θ + π)]/2 (drops the offset and the even harmonic), its elastic
     * and viscous projections σ′(θ) = [σ_o(θ) + σ_o(π − θ)]/2 (a function of γ = γ0 sin θ)
     * and σ″(θ) = [σ_o(θ) − σ_o(π − θ)]/2 (of γ̇ = γ0 ω cos θ); then GL = σ′/γ at γ0,
     * GM = dσ′/dγ at 0, ηL = σ″/γ̇ at the largest rate, ηM = dσ″/dγ̇ at γ̇ = 0. */
    double h = 1e-4;
#define TH(th) (((th) - PHI0) / w)
#define SO(th) (0.5 * (stress_at(TH(th)) - stress_at(TH((th) + M_PI))))
#define SE(th) (0.5 * (SO(th) + SO(M_PI - (th))))
#define SV(th) (0.5 * (SO(th) - SO(M_PI - (th))))
    double GL = SE(M_PI / 2) / G0;
    double GM = (SE(h) - SE(-h)) / (G0 * (sin(h) - sin(-h)));
    double etaL = SV(0.0) / (G0 * w);
    double etaM = (SV(M_PI / 2 + h) - SV(M_PI / 2 - h)) / (G0 * w * (cos(M_PI / 2 + h) - cos(M_PI / 2 - h)));
    snprintf(nm, sizeof nm, "%s: GL = sigma/gamma at gamma0 (closed form)", what);
    CHECK_REL(r.mean.GL, GL, 1e-9, nm);
    snprintf(nm, sizeof nm, "%s: GM = dsigma/dgamma at gamma = 0 (finite difference)", what);
    CHECK_REL(r.mean.GM, GM, 1e-6, nm);
    snprintf(nm, sizeof nm, "%s: etaL = sigma/rate at the largest rate (closed form)", what);
    CHECK_REL(r.mean.etaL, etaL, 1e-9, nm);
    snprintf(nm, sizeof nm, "%s: etaM = dsigma/drate at rate 0 (finite difference)", what);
    CHECK_REL(r.mean.etaM, etaM, 1e-6, nm);
    snprintf(nm, sizeof nm, "%s: standard errors over cycles ~ 0 for an exact signal", what);
    CHECK(r.se.storage < 1e-9 * GP[0] && r.se.harmonics[1] < 1e-9, nm);
    snprintf(nm, sizeof nm, "%s: per-cycle starts = start + (skip + k) T", what);
    CHECK(fabs(cyc[0].start - (t[0] + skip * T)) < 1e-9 && fabs(cyc[K - 1].start - (t[0] + (skip + K - 1) * T)) < 1e-9, nm);
    free(cyc);
    free(g);
    free(s);
}

static void test_oscillatory(void)
{
    enum { PER = 64 };
    size_t n = (size_t)(5.37 * PER) + 1;
    double *t = malloc(n * sizeof(double));
    for (size_t i = 0; i < n; i++) t[i] = 12.5 + T * (double)i / PER;
    check_osc(t, n, 1, 4, "uniform, 5.37 cycles, skip 1");
    check_osc(t, n, 0.5, 4, "uniform, skip 0.5");
    srand(7);
    for (size_t i = 1; i + 1 < n; i++) t[i] = 12.5 + T * ((double)i + 0.45 * (rand() / (double)RAND_MAX - 0.5)) / PER;
    check_osc(t, n, 1, 4, "jittered sampling");
    /* a period that does not divide the sampling: 37.3 samples per cycle */
    size_t m = 300;
    double *t2 = malloc(m * sizeof(double));
    for (size_t i = 0; i < m; i++) t2[i] = T * (double)i / 37.3;
    check_osc(t2, m, 1, 7, "37.3 samples per cycle");
    /* errors */
    double g[4] = {0, 1, 0, -1}, s[4] = {0, 1, 0, -1}, tt[4] = {0, 1, 2, 3};
    tsim_osc_opts o;
    tsim_osc_opts_init(&o);
    o.period = 10;
    tsim_osc r;
    tsim_err e;
    int st = tsim_oscillatory(tt, g, s, 4, &o, &r, NULL, &e);
    CHECK(st == TSIM_EINVAL && strstr(e.msg, "no whole cycle"), "oscillatory: too short a series is refused");
    o.period = -1;
    st = tsim_oscillatory(tt, g, s, 4, &o, &r, NULL, &e);
    CHECK(st == TSIM_EINVAL && strstr(e.msg, "period"), "oscillatory: period <= 0 named");
    o.period = 4;
    o.skip = 0;
    tt[2] = 0.5;
    st = tsim_oscillatory(tt, g, s, 4, &o, &r, NULL, &e);
    CHECK(st == TSIM_EINVAL && strstr(e.msg, "increase"), "oscillatory: time not increasing named");
    free(t);
    free(t2);
}

static void test_relaxation(void)
{
    enum { N = 80 };
    double t[N], s[N], G[N], tau = 3.7, Gm = 120.0, g0 = 0.05, tau_e;
    for (int i = 0; i < N; i++) { t[i] = 0.01 * pow(1.1, i); s[i] = g0 * Gm * exp(-t[i] / tau); }
    tsim_err e;
    int st = tsim_relaxation(t, s, NULL, g0, N, 0, G, &tau_e, &e);
    CHECK(st == 0, "relaxation: ok");
    double worst = 0;
    for (int i = 0; i < N; i++) worst = fmax(worst, fabs(G[i] / (Gm * exp(-t[i] / tau)) - 1));
    CHECK(worst < 1e-13, "relaxation: G(t) = Maxwell G exp(-t/tau) exactly");
    /* G falls to G(t1)/e at t1 + tau */
    CHECK_REL(tau_e, t[0] + tau, 1e-12, "relaxation: tau_e = t1 + tau for a Maxwell G(t) (log interpolation)");
    double gg[N];
    for (int i = 0; i < N; i++) gg[i] = g0;
    gg[5] = 0;
    st = tsim_relaxation(t, s, gg, 0, N, 0, G, &tau_e, &e);
    CHECK(st == TSIM_EINVAL && strstr(e.msg, "strain[6]"), "relaxation: a zero strain is refused, named");
}

static void test_creep(void)
{
    enum { N = 200 };
    double t[N], g[N], J[N], s0 = 10.0, G = 500.0, eta = 2e4, tauk = 1.0;
    for (int i = 0; i < N; i++) { t[i] = 0.25 * i; g[i] = 0.1 + s0 * (1 - exp(-t[i] / tauk)) / G; }
    tsim_creep c;
    tsim_err e;
    int st = tsim_creep_analysis(t, g, NULL, s0, N, NAN, NAN, J, &c, &e);
    double worst = 0;
    for (int i = 0; i < N; i++) worst = fmax(worst, fabs(J[i] - (1 - exp(-t[i] / tauk)) / G));
    CHECK(st == 0 && worst < 1e-15, "creep: J(t) = Kelvin-Voigt (1 - exp(-t/tau))/G exactly");
    CHECK(fabs(c.rate) < 1e-7, "creep: Kelvin-Voigt long-time rate ~ 0");
    for (int i = 0; i < N; i++) g[i] = s0 / G + s0 * t[i] / eta; /* Maxwell: elastic jump + flow */
    double sig[N];
    for (int i = 0; i < N; i++) sig[i] = s0 + 0.5 * sin(i); /* controller noise around s0 */
    double mean = 0;
    for (int i = 0; i < N; i++) mean += sig[i] / N;
    st = tsim_creep_analysis(t, g, sig, 0, N, NAN, NAN, J, &c, &e);
    CHECK(st == 0 && c.stress == mean, "creep: the applied stress is the mean of the stress series");
    CHECK_REL(c.rate, s0 / eta, 1e-12, "creep: Maxwell long-time rate = sigma0/eta");
    CHECK_REL(c.viscosity, mean * eta / s0, 1e-12, "creep: viscosity = sigma0/rate");
    CHECK(c.nfit == 100 && c.from == 0.5 * t[N - 1], "creep: default fit range = last half of the times");
    st = tsim_creep_analysis(t, g, NULL, 0, N, NAN, NAN, J, &c, &e);
    CHECK(st == TSIM_EINVAL && strstr(e.msg, "!= 0"), "creep: zero stress is refused");
}

static void test_avalanches(void)
{
    /* sawtooth: stress = G (γ − γ_k) rising by G·dγ per step, dropping at known steps */
    enum { N = 101 };
    double g[2 * N], s[2 * N], E[2 * N], Gm = 1000.0, dg = 0.001;
    int drop_at[3] = {20, 45, 80};
    double ref = 0; /* γ_k of the current branch */
    double want_size[3], want_strain[3], want_E[3];
    int k = 0;
    for (int i = 0; i < N; i++) {
        g[i] = i * dg;
        if (k < 3 && i == drop_at[k] + 1) { ref = g[i] - 0.004; }
        s[i] = Gm * (g[i] - ref);
        if (k < 3 && i == drop_at[k] + 1) {
            want_size[k] = s[i - 1] - s[i];
            want_strain[k] = g[i - 1];
            k++;
        }
        E[i] = s[i] * s[i] / (2 * Gm);
    }
    for (int q = 0; q < 3; q++) want_E[q] = E[drop_at[q]] - E[drop_at[q] + 1];
    /* reverse branch: strain back down; the stress falls elastically, rises in drops */
    int M = N + 30;
    for (int i = N; i < M; i++) {
        g[i] = g[N - 1] - (i - N + 1) * dg;
        s[i] = s[i - 1] - Gm * dg;
        if (i == N + 15) s[i] = s[i - 1] + 2.5;
        E[i] = s[i] * s[i] / (2 * Gm);
    }
    tsim_drop d[2 * N];
    size_t nd;
    tsim_err e;
    int st = tsim_avalanches(g, s, E, (size_t)M, 0, d, &nd, &e);
    CHECK(st == 0 && nd == 4, "avalanches: the 3 forward drops and 1 reverse drop found");
    int ok = nd == 4;
    for (int q = 0; q < 3 && ok; q++)
        ok = fabs(d[q].size - want_size[q]) < 1e-12 && d[q].strain == want_strain[q] && fabs(d[q].energy - want_E[q]) < 1e-12 &&
             d[q].direction == 1 && d[q].index == (size_t)drop_at[q];
    CHECK(ok, "avalanches: strain, size and energy of each forward drop exact");
    CHECK(nd == 4 && d[3].direction == -1 && fabs(d[3].size - 2.5) < 1e-12 && d[3].index == (size_t)(N + 14),
          "avalanches: the reverse drop (stress rising against the unloading) found with its size");
    st = tsim_avalanches(g, s, NULL, (size_t)M, 3.0, d, &nd, &e);
    CHECK(st == 0 && nd == 3 && isnan(d[0].energy), "avalanches: min_size filters the small drop; no energy -> NaN");
    /* a multi-step avalanche merges */
    double g2[6] = {0, 1, 2, 3, 4, 5}, s2[6] = {0, 1, 0.5, 0.2, 1.2, 2.2};
    st = tsim_avalanches(g2, s2, NULL, 6, 0, d, &nd, &e);
    CHECK(st == 0 && nd == 1 && fabs(d[0].size - 0.8) < 1e-15 && d[0].index == 1 && d[0].end == 3,
          "avalanches: consecutive drop steps form one avalanche");
}

/* a signal whose cycle k has G′ = gp[k], G″ = gpp[k] and, relative to γ0, stress
 * harmonics amp[n] sin(nθ) (n = 2 … 5); 64 samples per cycle, skip 0 */
static int run_cycles(int K, const double *gp, const double *gpp, const double *amp, tsim_osc *r, tsim_osc_cycle *cyc)
{
    enum { PER = 64 };
    size_t n = (size_t)K * PER + 1;
    double *t = malloc(n * sizeof(double)), *g = malloc(n * sizeof(double)), *s = malloc(n * sizeof(double));
    double g0 = 0.05, w = 2 * M_PI / T;
    for (size_t i = 0; i < n; i++) {
        size_t k = i / PER < (size_t)K ? i / PER : (size_t)K - 1;
        t[i] = T * (double)i / PER;
        double th = w * t[i];
        g[i] = g0 * sin(th);
        s[i] = g0 * (gp[k] * sin(th) + gpp[k] * cos(th));
        for (int h = 2; h <= 5; h++) s[i] += g0 * amp[h] * (h == 4 ? cos(h * th) : sin(h * th));
    }
    tsim_osc_opts o;
    tsim_osc_opts_init(&o);
    o.period = T;
    o.skip = 0;
    tsim_err e;
    int st = tsim_oscillatory(t, g, s, n, &o, r, cyc, &e);
    free(t);
    free(g);
    free(s);
    return st;
}

static void test_osc_statistics(void)
{
    tsim_osc r;
    tsim_osc_cycle cyc[8];
    double zero[6] = {0};
    /* ratio of means: tan δ = (1 + 9)/(10 + 30) = 0.25, not the mean ratio (0.1 + 0.3)/2 */
    double gp2[2] = {10, 30}, gpp2[2] = {1, 9};
    CHECK(run_cycles(2, gp2, gpp2, zero, &r, cyc) == 0 && r.ncycles == 2, "ratio of means: two cycles");
    CHECK_REL(r.mean.tan_delta, 0.25, 1e-9, "tan delta = mean G''/mean G' (0.25), not the mean of ratios (0.2)");
    CHECK_REL(0.5 * (cyc[0].tan_delta + cyc[1].tan_delta), 0.2, 1e-9, "per-cycle tan delta still the cycle's own ratio");
    /* delta method, closed form: grad (−b/a², 1/a) at (20, 5), deviations ±(10, 4) → ±0.075, se = 0.075 */
    CHECK_REL(r.se.tan_delta, 0.075, 1e-9, "tan delta se by the delta method (closed form 0.075)");
    CHECK_REL(r.mean.modulus, hypot(20, 5), 1e-9, "|G*| of the mean harmonics");
    /* noise floor: I2/I1 = I4/I1 = 0.01 → floor 0.01; I3/I1 = 0.015 < 2 floor, I5/I1 = 0.05 */
    double gp[5] = {100, 100, 100, 100, 100}, gpp[5] = {0, 0, 0, 0, 0}, amp[6] = {0, 0, 1.0, 1.5, 1.0, 5.0};
    CHECK(run_cycles(3, gp, gpp, amp, &r, cyc) == 0, "noise floor: ok");
    CHECK_REL(r.even[0], 0.01, 1e-9, "noise floor: I2/I1");
    CHECK_REL(r.even[1], 0.01, 1e-9, "noise floor: I4/I1");
    CHECK_REL(r.floor, 0.01, 1e-9, "noise floor: rms of the even harmonics");
    CHECK(!r.resolved[1] && r.resolved[2] && r.resolved[0], "I3/I1 = 1.5 floor unresolved, I5/I1 = 5 floor resolved");
    /* trend: G′ = 100 + 3k drifts; G′ = 100 + small scatter does not (slope −0.055 by hand) */
    double up[5] = {100, 103, 106, 109, 112}, sc[5] = {100.3, 99.8, 100.1, 99.75, 100.05};
    CHECK(run_cycles(5, up, gpp, zero, &r, cyc) == 0 && r.drifting, "trend: G' rising 3 Pa per cycle flagged drifting");
    CHECK_REL(r.trend[0], 3.0, 1e-9, "trend: slope 3 Pa per cycle");
    CHECK(run_cycles(5, sc, gpp, zero, &r, cyc) == 0 && !r.drifting, "trend: scatter without trend not flagged");
    CHECK_REL(r.trend[0], -0.055, 1e-9, "trend: slope of the scatter (-0.055, by hand)");
    CHECK(run_cycles(2, gp2, gpp2, zero, &r, cyc) == 0 && isnan(r.trend[0]) && !r.drifting, "trend: NaN with 2 cycles");
}

int main(void)
{
    test_oscillatory();
    test_osc_statistics();
    test_relaxation();
    test_creep();
    test_avalanches();
    CHECK_DONE();
}
