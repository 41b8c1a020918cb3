/* force — Hertz contact forces, the virial stress and the elastic energy.
 *
 * F_ij = c_ij h^{3/2} / sqrt(1/R_i + 1/R_j) along r̂_ij (from j to i), with
 * h = max(0, R_i + R_j − |r_ij|) and c_ij = 1/(¾((1−ν_i²)/E_i + (1−ν_j²)/E_j))
 * (paper, Methods).  Stress σ_ab = (1/L³) Σ_{i<j} r_ij^a F_ij^b, converted to Pa.
 *
 * The per-slice force kernel is the dispatched table's force_slice (kernels.h: the
 * scalar reference kernels_scalar.c, the vector targets kernels.c over simd.h): each
 * row's contacts added one by one in increasing partner id, the Hertz law of hertz.h,
 * and optionally, in the same pass, the rows' virials and the stability number's
 * Σ_j k_ij (integrate.c uses it every step).  Every table gives the same bits.  This
 * file drives it over the list (threads, the positions in slot order), and holds the
 * brute-force visitor of small boxes (all images) and the energy and contact count.
 */
#include <stdlib.h>
#include <string.h>

#include "hertz.h"
#include "kernels.h"
#include "nlist_impl.h"
#include "tissue_impl.h"

#define PA_PER_MPA 1e6 /* 1 µN/µm² = 1 MPa = 1e6 Pa */

typedef tsim_stab_acc stab_acc;
#define stab_take tsim_stab_take_

/* Visit every contact (i <= j, every image) of a small box by brute force, the one
 * brute-force visitor: forces into f, the virial into s (MPa units before scaling),
 * the contact count into *ncontact (each may be NULL); returns the energy.  A cell's
 * contact with its own image is met twice (images ±a), so it counts with weight ½. */
static double brute(const tsim_tissue *t, const double *pos, double delta, double *f, double *s, long *ncontact)
{
    const int n = t->n;
    const double L = t->L;
    int K = (int)ceil(2 * t->Rmax / L) + 1;
    double energy = 0, count = 0;
    if (f) memset(f, 0, 3 * (size_t)n * sizeof(double));
    if (s) memset(s, 0, 6 * sizeof(double));
    for (int i = 0; i < n; i++) {
        for (int j = i; j < n; j++) {
            double Ri = pos[4 * i + 3], Rj = pos[4 * j + 3], sum = Ri + Rj;
            double c = tsim_hertz_pref(t->pair_c[t->species[i] * TSIM_MAX_TYPES + t->species[j]], Ri, Rj);
            double bx = pos[4 * i] - pos[4 * j], by = pos[4 * i + 1] - pos[4 * j + 1], bz = pos[4 * i + 2] - pos[4 * j + 2];
            for (int b = -K; b <= K; b++) {
                double sx = b * delta;
                for (int a = -2 * K - 2; a <= 2 * K + 2; a++) {
                    for (int cz = -K; cz <= K; cz++) {
                        if (i == j && a == 0 && b == 0 && cz == 0) continue;
                        double dx = bx + a * L + sx, dy = by + b * L, dz = bz + cz * L;
                        double r2 = dx * dx + dy * dy + dz * dz;
                        if (r2 >= sum * sum) continue;
                        double r = sqrt(r2), h = sum - r, u;
                        double F = tsim_hertz(c, h, NULL, &u);
                        double w = (i == j) ? 0.5 : 1.0; /* self-image pairs are met twice */
                        energy += w * u; /* w = 1/2 or 1: exact */
                        count += w;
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
    if (ncontact) *ncontact = (long)llround(count);
    return energy;
}

/* The contact stiffness k_ij = dF/dh of cells i and j (stride-4 positions pos,
 * minimum image), 0 when they do not touch. */
static double pair_stiffness(const tsim_tissue *t, const double *pos, double delta, int i, int j)
{
    double dx = pos[4 * i] - pos[4 * j], dy = pos[4 * i + 1] - pos[4 * j + 1], dz = pos[4 * i + 2] - pos[4 * j + 2];
    tsim_min_image_(&dx, &dy, &dz, t->L, t->invL, delta);
    double r2 = dx * dx + dy * dy + dz * dz, s = pos[4 * i + 3] + pos[4 * j + 3];
    if (r2 >= s * s) return 0.0;
    double pref = tsim_hertz_pref(t->pair_c[t->species[i] * TSIM_MAX_TYPES + t->species[j]], pos[4 * i + 3],
                                  pos[4 * j + 3]);
    double k;
    tsim_hertz(pref, s - sqrt(r2), &k, NULL);
    return k;
}

/* Stability number in the multi-image mode (all j, minimum image: an
 * approximation there, as documented in integrate.c). */
static double stab_mode2(const tsim_tissue *t, const double *pos, double delta, double dt, int *imax)
{
    stab_acc sa = {0, -1};
    for (int i = 0; i < t->n; i++) {
        double ksum = 0;
        for (int j = 0; j < t->n; j++)
            if (j != i) ksum += pair_stiffness(t, pos, delta, i, j);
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
    stab_acc acc[TSIM_MAX_CHUNKS];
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
    const tsim_force_in in = {x->d, x->d->spos, x->t->L, x->t->invL, x->delta};
    void (*slice)(const tsim_force_in *, int, double *, double, tsim_stab_acc *, double *) = tsim_kern_()->force_slice;
    for (long g = g0; g < g1; g++) slice(&in, (int)g, x->f, x->stab_c, &sa, x->part);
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
    if (t->nl.mode == TSIM_NL_MULTI_IMAGE) {
        if (f) brute(t, pos, delta, f, NULL, NULL);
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
    const double delta = tsim_le_offset_(t);
    double kmax = 0;
    int jmax = -1;
    const tsim_nldata *d = t->nl.d;
    int listed = t->nl.mode != TSIM_NL_MULTI_IMAGE && d;
    int r = listed ? d->rowof[i] : 0, g = r / TSIM_SLICE, l = r % TSIM_SLICE;
    int kn = listed ? d->rlen[r] : t->n;
    for (int k = 0; k < kn; k++) {
        int j = listed ? d->sid[d->gent[g][TSIM_SLICE * k + l]] : k;
        if (j == i) continue;
        double k1 = pair_stiffness(t, t->pos, delta, i, j);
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
    brute(t, t->pos, tsim_le_offset_(t), f, s, NULL);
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
                double u;
                tsim_hertz(P[TSIM_SLICE * k + l], sum - sqrt(r2), NULL, &u);
                en += u;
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
static int list_pairs(tsim_tissue *t, double *energy_out, long *ncontact, const char *fn, tsim_err *e)
{
    tsim_nldata *d = t->nl.d;
    const double L = t->L, invL = t->invL, delta = tsim_le_offset_(t);
    const double *pos = t->pos;
    const int n = t->n;
    if (!d->part && !(d->part = malloc(8 * (size_t)n * sizeof(double))))
        return tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory (%d cells)", fn, n);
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
    if (energy_out) *energy_out = energy;
    return TSIM_OK;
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
    if (t->nl.mode == TSIM_NL_MULTI_IMAGE) {
        brute(t, t->pos, tsim_le_offset_(t), NULL, s, NULL);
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

int tsim_forces_stab_stress_(tsim_tissue *t, double *f, double stab_dt, int *imax, double *sn, double s[6],
                             tsim_err *e)
{
    if (t->nl.mode == TSIM_NL_MULTI_IMAGE) {
        *sn = tsim_forces_stab_(t, t->pos, tsim_le_offset_(t), f, stab_dt, imax);
        return tsim_stress(t, s, e);
    }
    tsim_nldata *d = t->nl.d;
    const int n = t->n;
    if (!d->part && !(d->part = malloc(8 * (size_t)n * sizeof(double))))
        return tsim_err_set(e, TSIM_ENOMEM, "tsim_advance: out of memory for the stress control (%d cells)", n);
    *sn = forces_stab_part(t, t->pos, tsim_le_offset_(t), f, stab_dt, imax, d->part);
    sum_part_stress(t, d->part, s);
    return TSIM_OK;
}

int tsim_energy_ex(tsim_tissue *t, double *energy, long *contacts, tsim_err *e)
{
    int st = tsim_nlist_ensure_(t, e);
    if (st) return st;
    if (t->nl.mode == TSIM_NL_MULTI_IMAGE) {
        long nc;
        double u = brute(t, t->pos, tsim_le_offset_(t), NULL, NULL, &nc);
        if (energy) *energy = u;
        if (contacts) *contacts = nc;
        return TSIM_OK;
    }
    return list_pairs(t, energy, contacts, "tsim_energy_ex", e);
}

double tsim_energy(tsim_tissue *t)
{
    double u;
    return tsim_energy_ex(t, &u, NULL, NULL) == TSIM_OK ? u : NAN;
}

long tsim_contacts(tsim_tissue *t)
{
    long nc;
    return tsim_energy_ex(t, NULL, &nc, NULL) == TSIM_OK ? nc : -1;
}
