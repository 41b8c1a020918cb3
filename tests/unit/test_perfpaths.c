/* Correctness of the fast paths (not their speed): every vector kernel path this CPU
 * runs (kernels.h: avx512, avx2, neon) equals the scalar reference bit for bit —
 * forces, stress, stability, the list, the noise and whole trajectories; run under
 * qemu (tests/system/test_qemu.lua) for the paths this CPU lacks; the trajectory does not depend on the skin, on when the
 * list is rebuilt, on the thread count or on a checkpoint/restart; the random
 * numbers (own Philox, ln, sincos, batched Box–Muller) are the reference Philox
 * words and exact Gaussians. */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <Random123/philox.h>

#include <math.h>
#include <stdatomic.h>

#include "check.h"
#include "core/kernels.h"
#include "core/nlist_impl.h"
#include "core/tissue_impl.h"
#include "core/parallel.h"
#include "core/rng.h"
#include "core/tsim.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ---- random numbers --------------------------------------------------- */

static void test_philox(void)
{
    int bad = 0;
    for (uint32_t i = 0; i < 200000; i++) {
        philox4x32_ctr_t c = {{i * 2654435761u, i, i ^ 0x9e3779b9u, (3u << 24) ^ (i & 255)}};
        philox4x32_key_t k = {{0x12345678u ^ (i * 77u), 99u + i}};
        philox4x32_ctr_t r = philox4x32(c, k);
        tsim_philox_out o = tsim_philox_(c.v[0], c.v[1], c.v[2], c.v[3], k.v[0], k.v[1]);
        for (int q = 0; q < 4; q++) bad += r.v[q] != o.v[q];
    }
    CHECK(bad == 0, "own Philox4x32-10 gives Random123's words (2e5 counters)");
}

static void test_log_sincos(void)
{
    double el = 0, ec = 0;
    for (long i = 1; i < 1000000; i++) {
        double u = tsim_u01_((uint32_t)(i * 2654435761u), (uint32_t)(i * 40503u));
        double l = tsim_log_(u), L = log(u);
        if (fabs(l - L) / fabs(L) > el) el = fabs(l - L) / fabs(L);
        double c, s;
        tsim_sincos2pi_(u, &c, &s);
        double e1 = fabs(c - cos(2 * M_PI * u)), e2 = fabs(s - sin(2 * M_PI * u)), e3 = fabs(c * c + s * s - 1);
        if (e1 > ec) ec = e1;
        if (e2 > ec) ec = e2;
        if (e3 > ec) ec = e3;
    }
    for (long i = 1; i < 100000; i++) { /* near 1, where ln u is small */
        double u = 1.0 - (double)i * 0x1p-52;
        double l = tsim_log_(u), L = log(u);
        if (fabs(l - L) / fabs(L) > el) el = fabs(l - L) / fabs(L);
    }
    char name[128];
    snprintf(name, sizeof name, "own ln within 2 ulp of libm (max rel %.2g)", el);
    check_report_(el <= 4.5e-16, name, "%g", el);
    snprintf(name, sizeof name, "own sincos(2πu) within 2e-15 of libm (max abs %.2g)", ec);
    check_report_(ec <= 2e-15, name, "%g", ec);
}

/* The kernel paths this CPU runs, from tsim_simd_available() ("avx512, avx2, scalar"). */
/* TSIM_PATHS_ONLY=1 (the runs under qemu, tests/system/test_qemu.lua): only the path
 * comparisons, on smaller cases (emulation is ~100x slower). */
static int small(void)
{
    const char *v = getenv("TSIM_PATHS_ONLY");
    return v && *v == '1';
}

static int paths(char names[8][16])
{
    const char *a = tsim_simd_available();
    int n = 0;
    while (*a && n < 8) {
        int k = 0;
        while (*a && *a != ',' && k < 15) names[n][k++] = *a++;
        names[n++][k] = 0;
        while (*a == ',' || *a == ' ') a++;
    }
    return n;
}

/* Every path's batched Gaussians against the per-cell scalar tsim_gauss3_, bit for bit:
 * every block length 1 .. 64 (vector bodies and scalar tails), 2e5 cells in all. */
static void test_gauss_batch(void)
{
    char names[8][16];
    int np = paths(names);
    for (int p = 0; p < np; p++) {
        CHECK(tsim_kern_use_(names[p]) == 0, "kernel path selectable");
        long bad = 0, cells = 0;
        for (int rep = 0; rep < (small() ? 6 : 60); rep++)
            for (int count = 1; count <= 64; count++) {
                double gx[64], gy[64], gz[64];
                uint64_t seed = 0xabcdef12345ull * (uint64_t)(rep + 1);
                uint32_t id0 = 1000u * (uint32_t)rep + 7u * (uint32_t)count;
                tsim_kern_()->gauss3(seed, id0, count, 77 + rep, TSIM_STREAM_NOISE, (uint32_t)count, gx, gy, gz);
                for (int l = 0; l < count; l++) {
                    double g[3];
                    tsim_gauss3_(seed, id0 + (uint32_t)l, 77 + rep, TSIM_STREAM_NOISE, (uint32_t)count, g);
                    bad += memcmp(&g[0], &gx[l], 8) || memcmp(&g[1], &gy[l], 8) || memcmp(&g[2], &gz[l], 8);
                    cells++;
                }
            }
        char name[256];
        snprintf(name, sizeof name, "%s: batched Gaussians equal the scalar tsim_gauss3_ bit for bit (%ld cells)",
                 names[p], cells);
        CHECK(bad == 0, name);
    }
    tsim_kern_use_(names[0]);
}

/* Moments and tails of 3e6 normals (1e6 cells × 3), and correlations between the
 * components of one cell, neighbouring cells and consecutive steps. */
static void test_gauss_stats(void)
{
    const int ncell = 1000000;
    double s1 = 0, s2 = 0, s4 = 0, tail = 0;
    double cxy = 0, cxz = 0, cnb = 0, cst = 0;
    double prev = 0;
    for (int b = 0; b < ncell / 64; b++) {
        double gx[64], gy[64], gz[64], hx[64], hy[64], hz[64];
        tsim_gauss3_batch_(12345, (uint32_t)(64 * b), 64, 9, TSIM_STREAM_NOISE, 0, gx, gy, gz);
        tsim_gauss3_batch_(12345, (uint32_t)(64 * b), 64, 10, TSIM_STREAM_NOISE, 0, hx, hy, hz);
        for (int l = 0; l < 64; l++) {
            double g[3] = {gx[l], gy[l], gz[l]};
            for (int k = 0; k < 3; k++) {
                double x = g[k];
                s1 += x; s2 += x * x; s4 += x * x * x * x;
                tail += fabs(x) > 3;
            }
            cxy += gx[l] * gy[l];
            cxz += gx[l] * gz[l];
            cnb += gx[l] * prev;
            prev = gx[l];
            cst += gx[l] * hx[l] + gy[l] * hy[l] + gz[l] * hz[l];
        }
    }
    double N = 3.0 * (ncell / 64 * 64), Nc = ncell / 64 * 64;
    double mean = s1 / N, var = s2 / N - mean * mean, kurt = s4 / N / (var * var);
    double p3 = erfc(3 / sqrt(2.0)), pt = tail / N;
    char name[160];
    snprintf(name, sizeof name, "Gaussian mean %.2e (5 sigma = %.1e)", mean, 5 / sqrt(N));
    check_report_(fabs(mean) < 5 / sqrt(N), name, "%g", mean);
    snprintf(name, sizeof name, "Gaussian variance %.5f (5 sigma = %.1e)", var, 5 * sqrt(2 / N));
    check_report_(fabs(var - 1) < 5 * sqrt(2 / N), name, "%g", var);
    snprintf(name, sizeof name, "Gaussian kurtosis %.4f vs 3 (5 sigma = %.3f)", kurt, 5 * sqrt(96 / N));
    check_report_(fabs(kurt - 3) < 5 * sqrt(96 / N), name, "%g", kurt);
    double se = sqrt(p3 * (1 - p3) / N);
    snprintf(name, sizeof name, "P(|g| > 3) = %.6f vs erfc(3/sqrt2) = %.6f (5 sigma = %.1e)", pt, p3, 5 * se);
    check_report_(fabs(pt - p3) < 5 * se, name, "%g", pt);
    double lim = 5 / sqrt(Nc);
    snprintf(name, sizeof name, "independent components, cells and steps (|rho| < %.1e: %.1e %.1e %.1e %.1e)", lim,
             cxy / Nc, cxz / Nc, cnb / Nc, cst / (3 * Nc));
    check_report_(fabs(cxy / Nc) < lim && fabs(cxz / Nc) < lim && fabs(cnb / Nc) < lim &&
                      fabs(cst / (3 * Nc)) < lim / sqrt(3.0), name, "correlated");
}

/* ---- kernels: SIMD = scalar ------------------------------------------------ */

static tsim_tissue *make(int n, double phi, uint64_t seed, int kinds, double skin)
{
    tsim_tissue_params p;
    tsim_tissue_params_default(&p);
    p.n = n;
    p.phi = phi;
    p.seed = seed;
    p.skin = skin;
    p.polydispersity = 0.12;
    tsim_err e;
    tsim_tissue *t = tsim_tissue_new(&p, &e);
    if (!t) return NULL;
    if (kinds) {
        tsim_celltype B = p.type;
        strcpy(B.name, "B");
        B.E = 5e-3;
        B.nu = 0.4;
        B.mu = 0.07;
        B.eta_spread = 0.3;
        tsim_geometry *g = tsim_geometry_random(-1, 0.35, 7, 1, NULL);
        unsigned char *mask = malloc((size_t)n);
        tsim_geometry_select(g, t, mask, &e);
        tsim_tissue_assign(t, &B, mask, &e);
        free(mask);
        tsim_geometry_free(g);
    }
    tsim_relax_params q;
    tsim_relax_params_default(t, &q);
    q.max_iter = 400;
    tsim_relax(t, &q, NULL, &e);
    return t;
}

static int same(const double *a, const double *b, size_t n)
{
    return memcmp(a, b, n * sizeof(double)) == 0;
}

/* The list's content, independent of its layout: for each cell id in turn, its row
 * length, then its partners' cell ids and prefactors in the row's order (the layout —
 * slots, slices — depends on the build's grid, which each kernel chooses: kernels.h,
 * stencil_reach). */
static long flat_list(const tsim_nldata *d, int32_t **E, double **P)
{
    long ent = 0, o = 0;
    for (int g = 0; g < d->ngroups; g++) ent += TSIM_SLICE * (long)d->gw[g];
    *E = malloc(4 * ((size_t)ent + (size_t)d->n) + 4);
    *P = malloc(8 * ((size_t)ent + (size_t)d->n) + 8);
    for (int i = 0; i < d->n; i++) {
        const int r = d->rowof[i], g = r / TSIM_SLICE, l = r % TSIM_SLICE;
        (*E)[o] = d->rlen[r];
        (*P)[o] = 0;
        o++;
        for (int k = 0; k < d->rlen[r]; k++, o++) {
            (*E)[o] = d->sid[d->gent[g][TSIM_SLICE * k + l]];
            (*P)[o] = d->gpref[g][TSIM_SLICE * k + l];
        }
    }
    return o;
}

typedef struct {
    double *f, st[6], s;
    int imax;
    int32_t *E;
    double *P;
    long ent;
} kernel_out;

/* Forces, stress, stability and the list of t at strain g with kernel path `name`
 * (the list rebuilt by that path's filter). */
static void eval_path(tsim_tissue *t, const char *name, double g, kernel_out *o)
{
    tsim_err e;
    int n = tsim_tissue_n(t);
    tsim_kern_use_(name);
    tsim_tissue_set_strain(t, g, &e);
    tsim_tissue_set_skin(t, 4.0, &e); /* rebuild with this path's filter */
    o->f = malloc(24 * (size_t)n);
    tsim_forces(t, o->f, &e);
    tsim_stress(t, o->st, &e);
    o->s = tsim_forces_stab_(t, t->pos, tsim_le_offset_(t), o->f, 10.0, &o->imax);
    o->ent = t->nl.mode == TSIM_NL_MULTI_IMAGE ? 0 : flat_list(t->nl.d, &o->E, &o->P);
}

static int same_out(const kernel_out *a, const kernel_out *b, int n, int *lists)
{
    *lists = a->ent == b->ent && (a->ent == 0 || (!memcmp(a->E, b->E, 4 * (size_t)a->ent) &&
                                                  !memcmp(a->P, b->P, 8 * (size_t)a->ent)));
    return same(a->f, b->f, 3 * (size_t)n) && same(a->st, b->st, 6) && a->s == b->s && a->imax == b->imax && a->s > 0;
}

static void free_out(kernel_out *o)
{
    free(o->f);
    if (o->ent) { free(o->E); free(o->P); }
}

/* Every vector path against scalar on forces, stress, stability and the list. */
static void test_simd_equals_scalar(void)
{
    const char *what[] = {"N = 1200, one type", "N = 1200, two types + eta spread", "N = 40 (all pairs)"};
    int ns[] = {1200, 1200, 40}, kinds[] = {0, 1, 1};
    if (small()) { ns[0] = ns[1] = 400; what[0] = "N = 400, one type"; what[1] = "N = 400, two types + eta spread"; }
    char names[8][16];
    int np = paths(names);
    for (int p = 0; p < np; p++) {
        if (strcmp(names[p], "scalar") == 0) continue;
        for (int c = 0; c < 3; c++) {
            tsim_tissue *t = make(ns[c], c == 2 ? 0.5 : 0.8, 21 + c, kinds[c], 4.0);
            double strains[] = {0, 0.3, 1.7, 25};
            int ok = 1, lists = 1;
            for (int k = 0; k < (small() ? 2 : 4); k++) {
                kernel_out v, r;
                int l1;
                eval_path(t, names[p], strains[k], &v);
                eval_path(t, "scalar", strains[k], &r);
                ok &= same_out(&v, &r, tsim_tissue_n(t), &l1);
                lists &= l1;
                free_out(&v);
                free_out(&r);
            }
            char name[256];
            snprintf(name, sizeof name, "%s forces, stress and stability = scalar, bitwise (%s, strains 0..25)", names[p], what[c]);
            CHECK(ok, name);
            snprintf(name, sizeof name, "%s list build = scalar build (%s)", names[p], what[c]);
            CHECK(lists, name);
            tsim_tissue_free(t);
        }
    }
    if (np == 1) printf("ok - vector paths = scalar # SKIP this CPU runs the scalar path only (qemu runs the others)\n");
    tsim_kern_use_(names[0]);
}

/* Every path's whole trajectory (Euler and Heun, shear, noise, two types) equals the
 * scalar one bit for bit. */
static double *run(tsim_tissue *t, long steps, int integ, double dt, double rate, int chop);
static void test_trajectories(void)
{
    char names[8][16];
    int np = paths(names);
    const long steps = small() ? 30 : 150;
    tsim_tissue *base = make(small() ? 300 : 600, 0.78, 5, 1, 4.0);
    int n = tsim_tissue_n(base);
    tsim_err e;
    for (int integ = 0; integ < 2; integ++) {
        tsim_kern_use_("scalar");
        tsim_tissue *t0 = tsim_tissue_clone(base, &e);
        double *ref = run(t0, steps, integ ? TSIM_HEUN : TSIM_EULER, 10.0, 1e-3, 0);
        for (int p = 0; p < np; p++) {
            if (strcmp(names[p], "scalar") == 0) continue;
            tsim_kern_use_(names[p]);
            tsim_tissue *t1 = tsim_tissue_clone(base, &e);
            double *u = run(t1, steps, integ ? TSIM_HEUN : TSIM_EULER, 10.0, 1e-3, 0);
            char name[256];
            snprintf(name, sizeof name, "%s trajectory = scalar, bitwise (N = %d, %s, %ld steps at 1e-3/s with noise)",
                     names[p], n, integ ? "Heun" : "Euler", steps);
            CHECK(same(u, ref, 3 * (size_t)n + 6), name);
            free(u);
            tsim_tissue_free(t1);
        }
        free(ref);
        tsim_tissue_free(t0);
    }
    tsim_tissue_free(base);
    tsim_kern_use_(names[0]);
}

/* ---- trajectory invariance ------------------------------------------------- */

static long substeps_seen;

static double *run(tsim_tissue *t, long steps, int integ, double dt, double rate, int chop)
{
    tsim_run_params rp;
    tsim_run_params_default(&rp);
    rp.dt = dt;
    rp.rate = rate;
    rp.integrator = integ;
    tsim_err e;
    tsim_run_stats stats = {0};
    int st = TSIM_OK;
    if (chop) { /* one step per call, list thrown away before every step */
        rp.steps = 1;
        for (long s = 0; s < steps && st == TSIM_OK; s++) {
            tsim_tissue_set_skin(t, t->nl.skin, &e);
            st = tsim_advance(t, &rp, &stats, &e);
        }
    } else {
        rp.steps = steps;
        st = tsim_advance(t, &rp, &stats, &e);
    }
    if (st) printf("# advance: %s\n", e.msg);
    substeps_seen = stats.substeps;
    int n = tsim_tissue_n(t);
    double *u = malloc(24 * (size_t)n + 48);
    tsim_tissue_unwrapped(t, u);
    tsim_stress(t, u + 3 * n, &e);
    return u;
}

static tsim_tissue *copy_with_skin(const tsim_tissue *base, double skin)
{
    tsim_err e;
    tsim_tissue *t = tsim_tissue_clone(base, &e);
    tsim_tissue_set_skin(t, skin, &e);
    return t;
}

static void test_invariance(void)
{
    const int n = 1500;
    /* a stiff second type (5 E0) at dt = 10 s: the run sub-steps */
    tsim_tissue *base = make(n, 0.8, 5, 1, 3.0);
    for (int integ = 0; integ < 2; integ++) {
        const char *iname = integ ? "heun" : "euler";
        double *ref = NULL;
        double skins[] = {3.0, 6.0};
        int ok_skin = 1;
        long sub = 0;
        for (int k = 0; k < 2; k++) {
            tsim_tissue *t = copy_with_skin(base, skins[k]);
            double *u = run(t, 300, integ, 10, 1e-3, 0);
            sub = substeps_seen;
            if (!ref) ref = u;
            else { ok_skin = same(ref, u, 3 * (size_t)n + 6); free(u); }
            tsim_tissue_free(t);
        }
        char name[200];
        snprintf(name, sizeof name, "%s: skins 3 and 6 µm give bitwise identical positions and stress after 300 "
                 "sheared noisy steps (%ld sub-steps)", iname, sub);
        CHECK(ok_skin && sub > 0, name);
        tsim_tissue *t = copy_with_skin(base, 3.0);
        double *u = run(t, 300, integ, 10, 1e-3, 1);
        snprintf(name, sizeof name, "%s: rebuilding the list before every step changes nothing (bitwise)", iname);
        CHECK(same(ref, u, 3 * (size_t)n + 6), name);
        free(u);
        tsim_tissue_free(t);
        int par0 = tsim_par_min_cells_();
        tsim_par_set_min_cells_(1);
        int ok_thr = 1;
        for (int th = 1; th <= 3; th++) {
            tsim_set_threads(th);
            t = copy_with_skin(base, 3.0);
            u = run(t, 300, integ, 10, 1e-3, 0);
            ok_thr &= same(ref, u, 3 * (size_t)n + 6);
            free(u);
            tsim_tissue_free(t);
        }
        tsim_set_threads(0);
        tsim_par_set_min_cells_(par0);
        snprintf(name, sizeof name, "%s: 1, 2 and 3 threads give bitwise identical results", iname);
        CHECK(ok_thr, name);
        free(ref);
    }
    tsim_tissue_free(base);
}


static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* ---- the thread pool -------------------------------------------------- */

typedef struct { atomic_int hits[256]; atomic_int wrong_k; int k; } pool_probe;

static void probe_chunk(void *arg, int c, int k)
{
    pool_probe *p = arg;
    if (k != p->k || c < 0 || c >= k) atomic_fetch_add(&p->wrong_k, 1);
    else atomic_fetch_add(&p->hits[c], 1);
    /* uneven work, so that chunks are taken over from a slower thread */
    volatile double x = 0;
    for (int q = 0; q < (c * 7919 % 13) * 50; q++) x += q;
}

/* Every chunk of every job runs exactly once, whatever the thread count, the
 * chunk count or which thread is late (own chunks first, then the others'). */
static void test_pool(void)
{
    int bad = 0, jobs = 0;
    for (int th = 1; th <= 3; th++) {
        tsim_set_threads(th);
        for (int rep = 0; rep < 4000; rep++) {
            pool_probe p;
            p.k = 1 + (rep * 37 + th) % 96;
            atomic_init(&p.wrong_k, 0);
            for (int c = 0; c < 256; c++) atomic_init(&p.hits[c], 0);
            tsim_par_run_(p.k, probe_chunk, &p);
            for (int c = 0; c < p.k; c++) bad += atomic_load(&p.hits[c]) != 1;
            bad += atomic_load(&p.wrong_k);
            jobs++;
        }
    }
    tsim_set_threads(0);
    char name[160];
    snprintf(name, sizeof name, "thread pool: every chunk of %d jobs (1-96 chunks, 1-3 threads) ran exactly once", jobs);
    CHECK(bad == 0, name);
}

/* tsim_tissue_new numbers cells along space: neighbours in id are neighbours in
 * space (for a random order the minimum-image distance of two uniform points
 * of a periodic cube has mean 0.4803 L: a point uniform in [-L/2, L/2]³ from 0), and the cells are the drawn ones
 * (the same multiset of radii as an independent draw of the documented rule). */
static void test_spatial_ids(void)
{
    tsim_tissue_params tp;
    tsim_tissue_params_default(&tp);
    tp.n = 4000;
    tp.phi = 0.7;
    tp.polydispersity = 0.085;
    tp.seed = 77;
    tsim_err e;
    tsim_tissue *t = tsim_tissue_new(&tp, &e);
    if (!t) { CHECK(0, "spatial ids: tissue built"); return; }
    int n = tsim_tissue_n(t);
    double L = tsim_tissue_box(t), *p = malloc(3 * (size_t)n * sizeof(double)), *R = malloc((size_t)n * sizeof(double));
    tsim_tissue_positions(t, p);
    tsim_tissue_radii(t, R);
    double dsum = 0;
    for (int i = 0; i + 1 < n; i++) {
        double d2 = 0;
        for (int c = 0; c < 3; c++) {
            double d = fabs(p[3 * i + c] - p[3 * (i + 1) + c]);
            if (d > L / 2) d = L - d;
            d2 += d * d;
        }
        dsum += sqrt(d2);
    }
    double mean = dsum / (n - 1);
    char name[200];
    snprintf(name, sizeof name, "spatial ids: consecutive ids are %.3f L apart on average (random order: 0.480 L)", mean / L);
    CHECK(mean < 0.2 * L, name);
    /* radii: R̄(1 + Σ g), g the first draw of stream RADIUS within ±3 */
    double *want = malloc((size_t)n * sizeof(double));
    for (int i = 0; i < n; i++) {
        double g = 0, g1;
        for (uint32_t k = 0; k < 1000; k++) {
            tsim_gauss2_(tp.seed, (uint32_t)i, 0, TSIM_STREAM_RADIUS, k, &g, &g1);
            if (fabs(g) <= 3.0) break;
        }
        want[i] = tp.radius * (1.0 + tp.polydispersity * g);
    }
    qsort(want, (size_t)n, sizeof(double), cmp_d);
    qsort(R, (size_t)n, sizeof(double), cmp_d);
    int same_r = 1;
    for (int i = 0; i < n; i++) same_r &= want[i] == R[i];
    CHECK(same_r, "spatial ids: the renumbered cells carry exactly the drawn radii");
    free(want);
    free(p);
    free(R);
    tsim_tissue_free(t);
}

static void test_checkpoint(void)
{
    const int n = 1200;
    char path[64];
    snprintf(path, sizeof path, "/tmp/tsim_perfpaths_%d.ckp", (int)getpid());
    tsim_tissue *a = make(n, 0.8, 9, 1, 4.0);
    double *u0 = run(a, 150, 0, 10, 1e-3, 0);
    free(u0);
    tsim_err e;
    int st = tsim_checkpoint_write(a, path, &e);
    double *ua = run(a, 150, 0, 10, 1e-3, 0);
    tsim_tissue *b = st ? NULL : tsim_checkpoint_read(path, &e);
    double *ub = b ? run(b, 150, 0, 10, 1e-3, 0) : NULL;
    CHECK(b && same(ua, ub, 3 * (size_t)n + 6), "checkpoint mid-run: the restarted run continues bitwise identically");
    remove(path);
    free(ua);
    free(ub);
    tsim_tissue_free(a);
    tsim_tissue_free(b);
}

int main(void)
{
    printf("# kernel paths this CPU runs: %s (CPU features: %s)\n", tsim_simd_available(), tsim_cpu_features());
    if (small()) {
        test_gauss_batch();
        test_simd_equals_scalar();
        test_trajectories();
        CHECK_DONE();
    }
    test_philox();
    test_log_sincos();
    test_gauss_batch();
    test_gauss_stats();
    test_simd_equals_scalar();
    test_trajectories();
    test_invariance();
    test_pool();
    test_spatial_ids();
    test_checkpoint();
    CHECK_DONE();
}
