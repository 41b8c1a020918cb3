/* force — Hertz contact forces, the virial stress and the elastic energy.
 *
 * F_ij = c_ij h^{3/2} / sqrt(1/R_i + 1/R_j) along r̂_ij (from j to i), with
 * h = max(0, R_i + R_j − |r_ij|) and c_ij = 1/(¾((1−ν_i²)/E_i + (1−ν_j²)/E_j))
 * (paper, Methods).  Stress σ_ab = (1/L³) Σ_{i<j} r_ij^a F_ij^b, converted to Pa.
 */
#include <stdlib.h>
#include <string.h>

#include "tissue_impl.h"

#define PA_PER_MPA 1e6 /* 1 µN/µm² = 1 MPa = 1e6 Pa */

/* Forces through the Verlet list (modes 0, 1). pos has stride 4 (x, y, z, R). */
static void forces_list(const tsim_tissue *t, const double *pos, double delta, double *f)
{
    const tsim_nlist *nl = &t->nl;
    const double L = t->L, invL = t->invL;
    const int *start = nl->start, *nbr = nl->nbr;
    const double *pref = nl->pref;
    for (int i = 0; i < t->n; i++) {
        const double xi = pos[4 * i], yi = pos[4 * i + 1], zi = pos[4 * i + 2], Ri = pos[4 * i + 3];
        double fx = 0, fy = 0, fz = 0;
        for (int k = start[i]; k < start[i + 1]; k++) {
            const int j = nbr[k];
            double dx = xi - pos[4 * j], dy = yi - pos[4 * j + 1], dz = zi - pos[4 * j + 2];
            tsim_min_image_(&dx, &dy, &dz, L, invL, delta);
            const double r2 = dx * dx + dy * dy + dz * dz, s = Ri + pos[4 * j + 3];
            if (r2 < s * s) {
                const double r = sqrt(r2), h = s - r;
                const double fr = pref[k] * h * sqrt(h) / r;
                fx += fr * dx;
                fy += fr * dy;
                fz += fr * dz;
            }
        }
        f[3 * i] = fx;
        f[3 * i + 1] = fy;
        f[3 * i + 2] = fz;
    }
}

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

void tsim_compute_forces_(tsim_tissue *t, const double *pos, double delta, double *f)
{
    if (t->nl.mode == 2) brute(t, pos, delta, f, NULL);
    else forces_list(t, pos, delta, f);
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

/* Visit each contact once through the full list (pairs i < j); accumulate the
 * virial stress (sx) and the energy. */
static double list_pairs(tsim_tissue *t, double *sx, long *ncontact)
{
    const tsim_nlist *nl = &t->nl;
    const double L = t->L, invL = t->invL, delta = tsim_le_offset_(t);
    const double *pos = t->pos;
    double energy = 0;
    long nc = 0;
    double s[6] = {0, 0, 0, 0, 0, 0};
    for (int i = 0; i < t->n; i++) {
        const double xi = pos[4 * i], yi = pos[4 * i + 1], zi = pos[4 * i + 2], Ri = pos[4 * i + 3];
        double si[6] = {0, 0, 0, 0, 0, 0};
        for (int k = nl->start[i]; k < nl->start[i + 1]; k++) {
            const int j = nl->nbr[k];
            if (j < i) continue;
            double dx = xi - pos[4 * j], dy = yi - pos[4 * j + 1], dz = zi - pos[4 * j + 2];
            tsim_min_image_(&dx, &dy, &dz, L, invL, delta);
            const double r2 = dx * dx + dy * dy + dz * dz, sum = Ri + pos[4 * j + 3];
            if (r2 >= sum * sum) continue;
            const double r = sqrt(r2), h = sum - r, F = nl->pref[k] * h * sqrt(h);
            const double fx = F * dx / r, fy = F * dy / r, fz = F * dz / r;
            si[0] += dx * fx; si[1] += dy * fy; si[2] += dz * fz;
            si[3] += dx * fy; si[4] += dx * fz; si[5] += dy * fz;
            energy += 0.4 * nl->pref[k] * h * h * sqrt(h);
            nc++;
        }
        for (int c = 0; c < 6; c++) s[c] += si[c];
    }
    if (sx) memcpy(sx, s, sizeof s);
    if (ncontact) *ncontact = nc;
    return energy;
}

int tsim_stress(tsim_tissue *t, double s[6], tsim_err *e)
{
    int st = tsim_nlist_ensure_(t, e);
    if (st) return st;
    if (t->nl.mode == 2) brute(t, t->pos, tsim_le_offset_(t), NULL, s);
    else list_pairs(t, s, NULL);
    scale_stress(t, s);
    return TSIM_OK;
}

double tsim_energy(tsim_tissue *t)
{
    if (tsim_nlist_ensure_(t, NULL)) return NAN;
    if (t->nl.mode == 2) return brute(t, t->pos, tsim_le_offset_(t), NULL, NULL);
    return list_pairs(t, NULL, NULL);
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
    list_pairs(t, NULL, &nc);
    return nc;
}
