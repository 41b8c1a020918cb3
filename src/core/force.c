/* force — Hertz contact forces, the virial stress and the elastic energy.
 *
 * F_ij = c_ij h^{3/2} / sqrt(1/R_i + 1/R_j) along r̂_ij (from j to i), with
 * h = max(0, R_i + R_j − |r_ij|) and c_ij = 1/(¾((1−ν_i²)/E_i + (1−ν_j²)/E_j))
 * (paper, Methods).  Stress σ_ab = (1/L³) Σ_{i<j} r_ij^a F_ij^b, converted to Pa.
 *
 * The force kernel runs over the sliced list (nlist_impl.h) 8 rows at a time: lane
 * l of each AVX-512 register carries row l, so each row's contacts are added one
 * by one in increasing partner id, exactly as the scalar kernel does; both give
 * the same bits (every operation is an IEEE-rounded add, mul, div or sqrt in the
 * same order, no FMA).  Per entry: the minimum image (branch-free, LE shift
 * first), r², the contact test r < R_i + R_j, then for every lane
 * F/r = pref·h·√h / r — computed for all 8 lanes and added under the contact mask,
 * so there is no data-dependent branch.  The kernel can also accumulate the
 * stability number's Σ_j k_ij in the same pass (integrate.c uses it every step).
 */
#include <stdlib.h>
#include <string.h>

#include "nlist_impl.h"

#if defined(__AVX512F__) && defined(__AVX512VL__)
#include <immintrin.h>
#define TSIM_HAVE_AVX512 1
#endif

#define PA_PER_MPA 1e6 /* 1 µN/µm² = 1 MPa = 1e6 Pa */

/* ---- slice kernels ------------------------------------------------------ */

typedef struct { double best; int bid; } stab_acc;

static inline void stab_take(stab_acc *a, double s, int id)
{
    if (s > a->best || (s == a->best && s > 0 && id < a->bid)) { a->best = s; a->bid = id; }
}

/* One slice, scalar: the reference semantics of the SIMD kernel.  pos: the
 * positions in slot order (d->spos); entries are slots, rows' output goes to the
 * cell id. */
static void slice_scalar(const tsim_tissue *t, const tsim_nldata *d, int g, const double *pos, double delta,
                         double *f, double stab_c, stab_acc *sa, double *part)
{
    const double L = t->L, invL = t->invL;
    const int32_t *E = d->gent[g];
    const double *P = d->gpref[g];
    for (int l = 0; l < TSIM_SLICE; l++) {
        int r = g * TSIM_SLICE + l, i = d->rowid[r], si = d->rslot[r];
        if (i < 0) continue;
        const double xi = pos[4 * si], yi = pos[4 * si + 1], zi = pos[4 * si + 2], Ri = pos[4 * si + 3];
        double fx = 0, fy = 0, fz = 0, ks = 0;
        double sxx = 0, syy = 0, szz = 0, sxy = 0, sxz = 0, syz = 0;
        for (int k = 0; k < d->rlen[r]; k++) {
            const int j = E[TSIM_SLICE * k + l];
            double dx = xi - pos[4 * j], dy = yi - pos[4 * j + 1], dz = zi - pos[4 * j + 2];
            tsim_min_image_(&dx, &dy, &dz, L, invL, delta);
            const double r2 = dx * dx + dy * dy + dz * dz, s = Ri + pos[4 * j + 3];
            if (r2 < s * s) {
                const double rr = sqrt(r2), h = s - rr, sh = sqrt(h), pf = P[TSIM_SLICE * k + l];
                const double fr = pf * h * sh / rr;
                const double cx = fr * dx, cy = fr * dy, cz = fr * dz;
                fx += cx;
                fy += cy;
                fz += cz;
                ks += 1.5 * pf * sh;
                if (part) {
                    sxx += dx * cx; syy += dy * cy; szz += dz * cz;
                    sxy += dx * cy; sxz += dx * cz; syz += dy * cz;
                }
            }
        }
        f[3 * i] = fx;
        f[3 * i + 1] = fy;
        f[3 * i + 2] = fz;
        if (stab_c > 0) stab_take(sa, stab_c * d->sia[si] * ks, i);
        if (part) {
            double *pp = part + 8 * (size_t)i;
            pp[0] = sxx; pp[1] = syy; pp[2] = szz; pp[3] = sxy; pp[4] = sxz; pp[5] = syz;
        }
    }
}

#ifdef TSIM_HAVE_AVX512
/* x, y, z, R of the 8 cells idx[0..7] (rows of pos, stride 4) as four vectors. */
static inline void load8(const double *pos, const int32_t *idx, __m512d *X, __m512d *Y, __m512d *Z, __m512d *R)
{
    __m512d z0 = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_loadu_pd(pos + 4 * (long)idx[0])),
                                    _mm256_loadu_pd(pos + 4 * (long)idx[4]), 1);
    __m512d z1 = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_loadu_pd(pos + 4 * (long)idx[1])),
                                    _mm256_loadu_pd(pos + 4 * (long)idx[5]), 1);
    __m512d z2 = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_loadu_pd(pos + 4 * (long)idx[2])),
                                    _mm256_loadu_pd(pos + 4 * (long)idx[6]), 1);
    __m512d z3 = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_loadu_pd(pos + 4 * (long)idx[3])),
                                    _mm256_loadu_pd(pos + 4 * (long)idx[7]), 1);
    __m512d t0 = _mm512_unpacklo_pd(z0, z1), t1 = _mm512_unpackhi_pd(z0, z1);
    __m512d t2 = _mm512_unpacklo_pd(z2, z3), t3 = _mm512_unpackhi_pd(z2, z3);
    const __m512i lo = _mm512_set_epi64(13, 12, 5, 4, 9, 8, 1, 0), hi = _mm512_set_epi64(15, 14, 7, 6, 11, 10, 3, 2);
    *X = _mm512_permutex2var_pd(t0, lo, t2);
    *Z = _mm512_permutex2var_pd(t0, hi, t2);
    *Y = _mm512_permutex2var_pd(t1, lo, t3);
    *R = _mm512_permutex2var_pd(t1, hi, t3);
}

#define RND(v) _mm512_roundscale_pd((v), _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC)

static inline __attribute__((always_inline)) void
slice_avx512_(const tsim_tissue *t, const tsim_nldata *d, int g, const double *pos, double delta, double *f,
              double stab_c, stab_acc *sa, double *part, const int want_stress)
{
    const int32_t *E = d->gent[g];
    const double *P = d->gpref[g];
    const int w = d->gw[g];
    __m512d xi, yi, zi, Ri;
    load8(pos, d->rslot + g * TSIM_SLICE, &xi, &yi, &zi, &Ri);
    const __m256i len = _mm256_loadu_si256((const __m256i *)(d->rlen + g * TSIM_SLICE));
    const __m512d vL = _mm512_set1_pd(t->L), vinvL = _mm512_set1_pd(t->invL), vdel = _mm512_set1_pd(delta);
    const __m512d c15 = _mm512_set1_pd(1.5);
    __m512d fx = _mm512_setzero_pd(), fy = _mm512_setzero_pd(), fz = _mm512_setzero_pd(), ks = _mm512_setzero_pd();
    __m512d sxx = _mm512_setzero_pd(), syy = sxx, szz = sxx, sxy = sxx, sxz = sxx, syz = sxx;
    for (int k = 0; k < w; k++) {
        const int32_t *ej = E + TSIM_SLICE * k;
        __mmask8 m = _mm256_cmpgt_epi32_mask(len, _mm256_set1_epi32(k));
        __m512d xj, yj, zj, Rj;
        load8(pos, ej, &xj, &yj, &zj, &Rj);
        __m512d dx = _mm512_sub_pd(xi, xj), dy = _mm512_sub_pd(yi, yj), dz = _mm512_sub_pd(zi, zj);
        __m512d ny = RND(_mm512_mul_pd(dy, vinvL));
        dy = _mm512_sub_pd(dy, _mm512_mul_pd(ny, vL));
        dx = _mm512_sub_pd(dx, _mm512_mul_pd(ny, vdel));
        dx = _mm512_sub_pd(dx, _mm512_mul_pd(RND(_mm512_mul_pd(dx, vinvL)), vL));
        dz = _mm512_sub_pd(dz, _mm512_mul_pd(RND(_mm512_mul_pd(dz, vinvL)), vL));
        __m512d r2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), _mm512_mul_pd(dz, dz));
        __m512d s = _mm512_add_pd(Ri, Rj);
        __mmask8 c = _mm512_mask_cmp_pd_mask(m, r2, _mm512_mul_pd(s, s), _CMP_LT_OQ);
        if (!c) continue;
        __m512d pf = _mm512_loadu_pd(P + TSIM_SLICE * k);
        __m512d rr = _mm512_maskz_sqrt_pd(c, r2);
        __m512d h = _mm512_sub_pd(s, rr);
        __m512d sh = _mm512_maskz_sqrt_pd(c, h);
        __m512d fr = _mm512_maskz_div_pd(c, _mm512_mul_pd(_mm512_mul_pd(pf, h), sh), rr);
        const __m512d cx = _mm512_mul_pd(fr, dx), cy = _mm512_mul_pd(fr, dy), cz = _mm512_mul_pd(fr, dz);
        fx = _mm512_mask_add_pd(fx, c, fx, cx);
        fy = _mm512_mask_add_pd(fy, c, fy, cy);
        fz = _mm512_mask_add_pd(fz, c, fz, cz);
        if (want_stress) {
            sxx = _mm512_mask_add_pd(sxx, c, sxx, _mm512_mul_pd(dx, cx));
            syy = _mm512_mask_add_pd(syy, c, syy, _mm512_mul_pd(dy, cy));
            szz = _mm512_mask_add_pd(szz, c, szz, _mm512_mul_pd(dz, cz));
            sxy = _mm512_mask_add_pd(sxy, c, sxy, _mm512_mul_pd(dx, cy));
            sxz = _mm512_mask_add_pd(sxz, c, sxz, _mm512_mul_pd(dx, cz));
            syz = _mm512_mask_add_pd(syz, c, syz, _mm512_mul_pd(dy, cz));
        }
        if (stab_c > 0) ks = _mm512_mask_add_pd(ks, c, ks, _mm512_mul_pd(_mm512_mul_pd(c15, pf), sh));
    }
    double ax[8], ay[8], az[8], ak[8];
    _mm512_storeu_pd(ax, fx);
    _mm512_storeu_pd(ay, fy);
    _mm512_storeu_pd(az, fz);
    _mm512_storeu_pd(ak, ks);
    for (int l = 0; l < 8; l++) {
        int i = d->rowid[g * TSIM_SLICE + l];
        if (i < 0) continue;
        f[3 * i] = ax[l];
        f[3 * i + 1] = ay[l];
        f[3 * i + 2] = az[l];
        if (stab_c > 0) stab_take(sa, stab_c * d->sia[d->rslot[g * TSIM_SLICE + l]] * ak[l], i);
    }
    if (want_stress) {
        double q[6][8];
        _mm512_storeu_pd(q[0], sxx);
        _mm512_storeu_pd(q[1], syy);
        _mm512_storeu_pd(q[2], szz);
        _mm512_storeu_pd(q[3], sxy);
        _mm512_storeu_pd(q[4], sxz);
        _mm512_storeu_pd(q[5], syz);
        for (int l = 0; l < 8; l++) {
            int i = d->rowid[g * TSIM_SLICE + l];
            if (i < 0) continue;
            for (int c = 0; c < 6; c++) part[8 * (size_t)i + c] = q[c][l];
        }
    }
}

static void slice_avx512(const tsim_tissue *t, const tsim_nldata *d, int g, const double *pos, double delta,
                         double *f, double stab_c, stab_acc *sa, double *part)
{
    if (part) slice_avx512_(t, d, g, pos, delta, f, stab_c, sa, part, 1);
    else slice_avx512_(t, d, g, pos, delta, f, stab_c, sa, NULL, 0);
}
#endif

/* Visit every contact (i < j, every image) of a small box by brute force.
 * kind: 0 forces (f), 1 stress (s, in MPa units before scaling), 2 energy. */
static double brute(const tsim_tissue *t, const double *pos, double delta, double *f, double *s)
{
    const int n = t->n;
    const double L = t->L;
    int K = (int)ceil(2 * t->Rmax / L) + 1;
    double energy = 0;
    if (f) memset(f, 0, 3 * (size_t)n * sizeof(double));
    if (s) memset(s, 0, 6 * sizeof(double));
    for (int i = 0; i < n; i++) {
        for (int j = i; j < n; j++) {
            double Ri = pos[4 * i + 3], Rj = pos[4 * j + 3], sum = Ri + Rj;
            double c = t->pair_c[t->species[i] * TSIM_MAX_TYPES + t->species[j]] / sqrt(1 / Ri + 1 / Rj);
            double bx = pos[4 * i] - pos[4 * j], by = pos[4 * i + 1] - pos[4 * j + 1], bz = pos[4 * i + 2] - pos[4 * j + 2];
            for (int b = -K; b <= K; b++) {
                double sx = b * delta;
                for (int a = -2 * K - 2; a <= 2 * K + 2; a++) {
                    for (int cz = -K; cz <= K; cz++) {
                        if (i == j && a == 0 && b == 0 && cz == 0) continue;
                        double dx = bx + a * L + sx, dy = by + b * L, dz = bz + cz * L;
                        double r2 = dx * dx + dy * dy + dz * dz;
                        if (r2 >= sum * sum) continue;
                        double r = sqrt(r2), h = sum - r;
                        double F = c * h * sqrt(h);
                        double w = (i == j) ? 0.5 : 1.0; /* self-image pairs are met twice */
                        energy += w * 0.4 * c * h * h * sqrt(h);
                        double fx = F * dx / r, fy = F * dy / r, fz = F * dz / r;
                        if (f && i != j) {
                            f[3 * i] += fx; f[3 * i + 1] += fy; f[3 * i + 2] += fz;
                            f[3 * j] -= fx; f[3 * j + 1] -= fy; f[3 * j + 2] -= fz;
                        }
                        if (s) {
                            s[0] += w * dx * fx; s[1] += w * dy * fy; s[2] += w * dz * fz;
                            s[3] += w * dx * fy; s[4] += w * dx * fz; s[5] += w * dy * fz;
                        }
                    }
                }
            }
        }
    }
    return energy;
}

/* Stability number in the multi-image mode (all j, minimum image: an
 * approximation there, as documented in integrate.c). */
static double stab_mode2(const tsim_tissue *t, const double *pos, double delta, double dt, int *imax)
{
    const double L = t->L, invL = t->invL;
    stab_acc sa = {0, -1};
    for (int i = 0; i < t->n; i++) {
        double ksum = 0;
        for (int j = 0; j < t->n; j++) {
            if (j == i) continue;
            double dx = pos[4 * i] - pos[4 * j], dy = pos[4 * i + 1] - pos[4 * j + 1], dz = pos[4 * i + 2] - pos[4 * j + 2];
            tsim_min_image_(&dx, &dy, &dz, L, invL, delta);
            double r2 = dx * dx + dy * dy + dz * dz, s = pos[4 * i + 3] + pos[4 * j + 3];
            if (r2 >= s * s) continue;
            double h = s - sqrt(r2);
            double pref = t->pair_c[t->species[i] * TSIM_MAX_TYPES + t->species[j]] /
                          sqrt(1 / pos[4 * i + 3] + 1 / pos[4 * j + 3]);
            ksum += 1.5 * pref * sqrt(h);
        }
        stab_take(&sa, dt * 2.0 * t->inv_alpha[i] * ksum, i);
    }
    *imax = sa.bid;
    return sa.best;
}

typedef struct {
    const tsim_tissue *t;
    const tsim_nldata *d;
    const double *pos;
    double delta, stab_c;
    double *f, *part;
    stab_acc acc[256];
} force_ctx;

/* spos[s] = pos[sid[s]]: the positions in slot order for this call */
static void copy_chunk(void *arg, int c, int k)
{
    force_ctx *x = arg;
    const tsim_nldata *d = x->d;
    long s0, s1;
    tsim_par_range_(d->n, c, k, &s0, &s1);
    double *restrict sp = d->spos;
    const double *restrict pos = x->pos;
    const int *restrict sid = d->sid;
    for (long q = s0; q < s1; q++) {
        const double *p = pos + 4 * (size_t)sid[q];
        sp[4 * q] = p[0];
        sp[4 * q + 1] = p[1];
        sp[4 * q + 2] = p[2];
        sp[4 * q + 3] = p[3];
    }
}

static void force_chunk(void *arg, int c, int k)
{
    force_ctx *x = arg;
    long g0, g1;
    tsim_par_range_(x->d->ngroups, c, k, &g0, &g1);
    stab_acc sa = {0, -1};
    for (long g = g0; g < g1; g++) {
#ifdef TSIM_HAVE_AVX512
        if (tsim_simd_enabled_) { slice_avx512(x->t, x->d, (int)g, x->d->spos, x->delta, x->f, x->stab_c, &sa, x->part); continue; }
#endif
        slice_scalar(x->t, x->d, (int)g, x->d->spos, x->delta, x->f, x->stab_c, &sa, x->part);
    }
    x->acc[c] = sa;
}

static double forces_stab_part(tsim_tissue *t, const double *pos, double delta, double *f, double stab_dt, int *imax,
                               double *part);

double tsim_forces_stab_(tsim_tissue *t, const double *pos, double delta, double *f, double stab_dt, int *imax)
{
    return forces_stab_part(t, pos, delta, f, stab_dt, imax, NULL);
}

/* The same, and with part != NULL each row's virial Σ_j r_ij^a F_ij^b (full list:
 * every pair twice) into part[8 i + 0..5]. */
static double forces_stab_part(tsim_tissue *t, const double *pos, double delta, double *f, double stab_dt, int *imax,
                               double *part)
{
    int dummy;
    if (!imax) imax = &dummy;
    *imax = -1;
    if (t->nl.mode == 2) {
        if (f) brute(t, pos, delta, f, NULL);
        return stab_dt > 0 ? stab_mode2(t, pos, delta, stab_dt, imax) : 0.0;
    }
    force_ctx x;
    x.t = t;
    x.d = t->nl.d;
    x.pos = pos;
    x.delta = delta;
    x.stab_c = stab_dt > 0 ? stab_dt * 2.0 : 0.0;
    x.f = f;
    x.part = part;
    int nth = tsim_nthreads_(t->n);
    tsim_par_run_(nth, copy_chunk, &x);
    tsim_par_run_(nth, force_chunk, &x);
    stab_acc tot = {0, -1};
    for (int c = 0; c < nth; c++) stab_take(&tot, x.acc[c].best, x.acc[c].bid);
    *imax = tot.bid;
    return tot.best;
}

void tsim_compute_forces_(tsim_tissue *t, const double *pos, double delta, double *f)
{
    tsim_forces_stab_(t, pos, delta, f, 0.0, NULL);
}

int tsim_stiffest_partner_(tsim_tissue *t, int i)
{
    if (i < 0 || i >= t->n) return -1;
    const double L = t->L, invL = t->invL, delta = tsim_le_offset_(t);
    const double *pos = t->pos;
    double kmax = 0;
    int jmax = -1;
    const tsim_nldata *d = t->nl.d;
    int listed = t->nl.mode != 2 && d;
    int r = listed ? d->rowof[i] : 0, g = r / TSIM_SLICE, l = r % TSIM_SLICE;
    int kn = listed ? d->rlen[r] : t->n;
    for (int k = 0; k < kn; k++) {
        int j = listed ? d->sid[d->gent[g][TSIM_SLICE * k + l]] : k;
        if (j == i) continue;
        double dx = pos[4 * i] - pos[4 * j], dy = pos[4 * i + 1] - pos[4 * j + 1], dz = pos[4 * i + 2] - pos[4 * j + 2];
        tsim_min_image_(&dx, &dy, &dz, L, invL, delta);
        double r2 = dx * dx + dy * dy + dz * dz, s = pos[4 * i + 3] + pos[4 * j + 3];
        if (r2 >= s * s) continue;
        double pref = t->pair_c[t->species[i] * TSIM_MAX_TYPES + t->species[j]] / sqrt(1 / pos[4 * i + 3] + 1 / pos[4 * j + 3]);
        double k1 = 1.5 * pref * sqrt(s - sqrt(r2));
        if (k1 > kmax) { kmax = k1; jmax = j; }
    }
    return jmax;
}

int tsim_forces(tsim_tissue *t, double *f, tsim_err *e)
{
    int st = tsim_nlist_ensure_(t, e);
    if (st) return st;
    tsim_compute_forces_(t, t->pos, tsim_le_offset_(t), f);
    return TSIM_OK;
}

static void scale_stress(const tsim_tissue *t, double s[6])
{
    double k = PA_PER_MPA / (t->L * t->L * t->L);
    for (int c = 0; c < 6; c++) s[c] *= k;
}

int tsim_forces_brute(const tsim_tissue *t, double *f, double s[6])
{
    brute(t, t->pos, tsim_le_offset_(t), f, s);
    if (s) scale_stress(t, s);
    return TSIM_OK;
}

typedef struct {
    const tsim_tissue *t;
    const tsim_nldata *d;
    const double *pos;
    double L, invL, delta;
    double *part;
} pairs_ctx;

/* Per-row energy and contact count of rows of slices in chunk c (the stress has
 * its own pass through the force kernel, tsim_stress). */
static void pairs_chunk(void *arg, int c, int nk)
{
    const pairs_ctx *x = arg;
    const tsim_nldata *d = x->d;
    const double *pos = x->pos, L = x->L, invL = x->invL, delta = x->delta;
    long g0, g1;
    tsim_par_range_(d->ngroups, c, nk, &g0, &g1);
    for (long g = g0; g < g1; g++) {
        const int32_t *E = d->gent[g];
        const double *P = d->gpref[g];
        for (int l = 0; l < TSIM_SLICE; l++) {
            int r = (int)g * TSIM_SLICE + l, i = d->rowid[r];
            if (i < 0) continue;
            const double xi = pos[4 * i], yi = pos[4 * i + 1], zi = pos[4 * i + 2], Ri = pos[4 * i + 3];
            double en = 0;
            long nc = 0;
            for (int k = 0; k < d->rlen[r]; k++) {
                const int j = d->sid[E[TSIM_SLICE * k + l]];
                if (j < i) continue;
                double dx = xi - pos[4 * j], dy = yi - pos[4 * j + 1], dz = zi - pos[4 * j + 2];
                tsim_min_image_(&dx, &dy, &dz, L, invL, delta);
                const double r2 = dx * dx + dy * dy + dz * dz, sum = Ri + pos[4 * j + 3];
                if (r2 >= sum * sum) continue;
                const double pf = P[TSIM_SLICE * k + l];
                const double h = sum - sqrt(r2);
                en += 0.4 * pf * h * h * sqrt(h);
                nc++;
            }
            double *pp = x->part + 8 * (size_t)i;
            pp[6] = en;
            pp[7] = (double)nc;
        }
    }
}

/* Visit each contact once through the full list (pairs i < j); the energy and the
 * contact count.  Per-row partials are stored by cell id and added in id order, so
 * the result does not depend on the traversal order. */
static double list_pairs(tsim_tissue *t, long *ncontact)
{
    tsim_nldata *d = t->nl.d;
    const double L = t->L, invL = t->invL, delta = tsim_le_offset_(t);
    const double *pos = t->pos;
    const int n = t->n;
    if (!d->part) {
        d->part = malloc(8 * (size_t)n * sizeof(double));
        if (!d->part) return NAN;
    }
    double *part = d->part;
    pairs_ctx x = {t, d, pos, L, invL, delta, part};
    tsim_par_run_(tsim_nthreads_(n), pairs_chunk, &x);
    double energy = 0;
    long nc = 0;
    for (int i = 0; i < n; i++) {
        const double *pp = part + 8 * (size_t)i;
        energy += pp[6];
        nc += (long)pp[7];
    }
    if (ncontact) *ncontact = nc;
    return energy;
}

/* The rows' virials (part[8 i + 0..5]) added in cell-id order, halved, in Pa. */
static void sum_part_stress(const tsim_tissue *t, const double *part, double s[6])
{
    double a[6] = {0, 0, 0, 0, 0, 0};
    for (int i = 0; i < t->n; i++)
        for (int c = 0; c < 6; c++) a[c] += part[8 * (size_t)i + c];
    for (int c = 0; c < 6; c++) s[c] = 0.5 * a[c];
    scale_stress(t, s);
}

/* The stress through the force kernel: each row's Σ_j r_ij^a F_ij^b over its
 * contacts in partner-id order (every pair is met twice, from i and from j, with
 * the same product), rows added in cell-id order, halved. */
int tsim_stress(tsim_tissue *t, double s[6], tsim_err *e)
{
    int st = tsim_nlist_ensure_(t, e);
    if (st) return st;
    if (t->nl.mode == 2) {
        brute(t, t->pos, tsim_le_offset_(t), NULL, s);
        scale_stress(t, s);
        return TSIM_OK;
    }
    tsim_nldata *d = t->nl.d;
    const int n = t->n;
    if (!d->part && !(d->part = malloc(8 * (size_t)n * sizeof(double))))
        return tsim_err_set(e, TSIM_ENOMEM, "stress: out of memory");
    if (!d->fscratch && !(d->fscratch = malloc(3 * (size_t)n * sizeof(double))))
        return tsim_err_set(e, TSIM_ENOMEM, "stress: out of memory");
    forces_stab_part(t, t->pos, tsim_le_offset_(t), d->fscratch, 0.0, NULL, d->part);
    sum_part_stress(t, d->part, s);
    return TSIM_OK;
}

int tsim_forces_stab_stress_(tsim_tissue *t, double *f, double stab_dt, int *imax, double *sn, double s[6])
{
    if (t->nl.mode == 2) {
        *sn = tsim_forces_stab_(t, t->pos, tsim_le_offset_(t), f, stab_dt, imax);
        return tsim_stress(t, s, NULL);
    }
    tsim_nldata *d = t->nl.d;
    const int n = t->n;
    if (!d->part && !(d->part = malloc(8 * (size_t)n * sizeof(double)))) return TSIM_ENOMEM;
    *sn = forces_stab_part(t, t->pos, tsim_le_offset_(t), f, stab_dt, imax, d->part);
    sum_part_stress(t, d->part, s);
    return TSIM_OK;
}

double tsim_energy(tsim_tissue *t)
{
    if (tsim_nlist_ensure_(t, NULL)) return NAN;
    if (t->nl.mode == 2) return brute(t, t->pos, tsim_le_offset_(t), NULL, NULL);
    return list_pairs(t, NULL);
}

long tsim_contacts(tsim_tissue *t)
{
    if (tsim_nlist_ensure_(t, NULL)) return -1;
    if (t->nl.mode == 2) {
        /* count by brute force */
        long nc = 0;
        double delta = tsim_le_offset_(t), L = t->L;
        int K = (int)ceil(2 * t->Rmax / L) + 1;
        for (int i = 0; i < t->n; i++)
            for (int j = i; j < t->n; j++)
                for (int b = -K; b <= K; b++)
                    for (int a = -2 * K - 2; a <= 2 * K + 2; a++)
                        for (int c = -K; c <= K; c++) {
                            if (i == j && (a || b || c) == 0) continue;
                            if (i == j && !(a > 0 || (a == 0 && (b > 0 || (b == 0 && c > 0))))) continue;
                            double dx = t->pos[4 * i] - t->pos[4 * j] + a * L + b * delta;
                            double dy = t->pos[4 * i + 1] - t->pos[4 * j + 1] + b * L;
                            double dz = t->pos[4 * i + 2] - t->pos[4 * j + 2] + c * L;
                            double sum = t->pos[4 * i + 3] + t->pos[4 * j + 3];
                            if (dx * dx + dy * dy + dz * dz < sum * sum) nc++;
                        }
        return nc;
    }
    long nc;
    if (isnan(list_pairs(t, &nc))) return -1;
    return nc;
}
