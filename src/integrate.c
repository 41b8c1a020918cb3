/* integrate — overdamped dynamics: Euler–Maruyama and stochastic Heun, with
 * simple shear (Lees–Edwards), active white noise and the active-Brownian variant.
 *
 *   dr_i = (F_i/α_i + γ̇ y_i x̂ + v0 e_i) dt + µ_i dW_i,   α_i = 6π η_i R_i
 *
 * One step of length dt, in order:
 *   1. make the neighbour list valid for the current positions (rebuild criterion
 *      in neighbour.c); after a rebuild, recompute the stability number and the
 *      number of sub-steps m it asks for (policy in tsim_run_params);
 *   2. m sub-steps of h = dt/m, each: forces at (r, δ(t)); move with the noise
 *      increment µ√h ξ, ξ keyed by (seed, cell, step, sub-step) — Heun uses the
 *      same ξ in predictor and corrector; advance γ by γ̇h; wrap cells with the
 *      Lees–Edwards rule at the new offset δ(t+h);
 *   3. check every coordinate is finite (else stop: step, cell, cause).
 * Stability number (Gershgorin bound on dt·λmax of the linearised dynamics):
 *   s = h · max_i 2 (1/α_i) Σ_j k_ij,  k_ij = dF_ij/dh = (3/2) c_ij h_ij^{1/2}/√(1/R_i+1/R_j);
 * explicit Euler is linearly stable for s <= 2.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rng.h"
#include "tissue_impl.h"

#define NONFINITE (-1) /* internal: a coordinate became NaN/inf; message made by the caller */

void tsim_run_params_default(tsim_run_params *p)
{
    memset(p, 0, sizeof *p);
    p->steps = 0;
    p->dt = 10.0;
    p->rate = 0.0;
    p->integrator = TSIM_EULER;
    p->stability = TSIM_STAB_SUBSTEP;
    p->stab_limit = 1.8;
    p->noise = 1;
}

double tsim_stability_number(tsim_tissue *t, double dt, int *ci, int *cj)
{
    if (tsim_nlist_ensure_(t, NULL)) return NAN;
    const double L = t->L, invL = t->invL, delta = tsim_le_offset_(t);
    const double *pos = t->pos;
    double best = 0;
    int bi = -1, bj = -1;
    for (int i = 0; i < t->n; i++) {
        double ksum = 0, kmax = 0;
        int jmax = -1;
        int k0 = 0, k1 = t->n; /* mode 2: all j (minimum image is an approximation there) */
        if (t->nl.mode != 2) { k0 = t->nl.start[i]; k1 = t->nl.start[i + 1]; }
        for (int k = k0; k < k1; k++) {
            int j = t->nl.mode != 2 ? t->nl.nbr[k] : k;
            if (j == i) continue;
            double dx = pos[4 * i] - pos[4 * j], dy = pos[4 * i + 1] - pos[4 * j + 1], dz = pos[4 * i + 2] - pos[4 * j + 2];
            tsim_min_image_(&dx, &dy, &dz, L, invL, delta);
            double r2 = dx * dx + dy * dy + dz * dz, s = pos[4 * i + 3] + pos[4 * j + 3];
            if (r2 >= s * s) continue;
            double h = s - sqrt(r2);
            double pref = t->nl.mode != 2 ? t->nl.pref[k]
                                          : t->pair_c[t->species[i] * TSIM_MAX_TYPES + t->species[j]] /
                                                sqrt(1 / pos[4 * i + 3] + 1 / pos[4 * j + 3]);
            double kij = 1.5 * pref * sqrt(h);
            ksum += kij;
            if (kij > kmax) { kmax = kij; jmax = j; }
        }
        double si = dt * 2.0 * t->inv_alpha[i] * ksum;
        if (si > best) { best = si; bi = i; bj = jmax; }
    }
    if (ci) *ci = bi;
    if (cj) *cj = bj;
    return best;
}

static int check_params(const tsim_run_params *p, tsim_err *e)
{
    const char *fn = "tsim_advance";
    if (p->steps < 0) return tsim_err_set(e, TSIM_EINVAL, "%s: steps must be >= 0, got %ld", fn, p->steps);
    if (!(p->dt > 0 && isfinite(p->dt))) return tsim_err_set(e, TSIM_EINVAL, "%s: field 'dt' must be > 0 (s), got %g", fn, p->dt);
    if (!isfinite(p->rate)) return tsim_err_set(e, TSIM_EINVAL, "%s: field 'rate' must be finite (1/s), got %g", fn, p->rate);
    if (p->integrator != TSIM_EULER && p->integrator != TSIM_HEUN)
        return tsim_err_set(e, TSIM_EINVAL, "%s: unknown integrator %d", fn, (int)p->integrator);
    if (!(p->stab_limit > 0 && isfinite(p->stab_limit)))
        return tsim_err_set(e, TSIM_EINVAL, "%s: field 'stability_limit' must be > 0, got %g", fn, p->stab_limit);
    return TSIM_OK;
}

/* Per-type noise amplitude µ√h and self-propulsion v0 (0 when noise is off). */
typedef struct { double amp[TSIM_MAX_TYPES], v0[TSIM_MAX_TYPES], rot[TSIM_MAX_TYPES]; int any_noise, abp; } step_coeffs;

static void coeffs(const tsim_tissue *t, const tsim_run_params *p, double h, step_coeffs *c)
{
    c->any_noise = 0;
    c->abp = 0;
    for (int k = 0; k < t->ntypes; k++) {
        c->amp[k] = p->noise ? t->types[k].mu * sqrt(h) : 0.0;
        c->v0[k] = p->noise ? t->types[k].v0 : 0.0;
        c->rot[k] = p->noise ? sqrt(2.0 * t->types[k].Dr * h) : 0.0;
        if (c->amp[k] > 0) c->any_noise = 1;
        if (c->v0[k] > 0) c->abp = 1;
    }
}

/* Rotate ABP directions: e += √(2 D_r h) ξ × e, renormalised. */
static void rotate_orient(tsim_tissue *t, const step_coeffs *c, long step, uint32_t sub)
{
    for (int i = 0; i < t->n; i++) {
        double a = c->rot[t->species[i]];
        if (a == 0) continue;
        double g[3], *e = &t->orient[3 * i];
        tsim_gauss3_(t->seed, (uint32_t)i, (uint64_t)step, TSIM_STREAM_ORIENT, sub, g);
        double nx = e[0] + a * (g[1] * e[2] - g[2] * e[1]);
        double ny = e[1] + a * (g[2] * e[0] - g[0] * e[2]);
        double nz = e[2] + a * (g[0] * e[1] - g[1] * e[0]);
        double inv = 1.0 / sqrt(nx * nx + ny * ny + nz * nz);
        e[0] = nx * inv; e[1] = ny * inv; e[2] = nz * inv;
    }
}

static int report_nonfinite(tsim_tissue *t, tsim_err *e)
{
    for (int i = 0; i < t->n; i++) {
        const double *p = &t->pos[4 * i];
        if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2])) {
            const double *f = &t->force[3 * i];
            const char *cause = (!isfinite(f[0]) || !isfinite(f[1]) || !isfinite(f[2]))
                                    ? "the contact force is not finite (overlap beyond a cell radius?)"
                                    : "the displacement overflowed (dt far above the stability limit?)";
            return tsim_err_set(e, TSIM_EUNSTABLE,
                                "tsim_advance: cell %d left the finite numbers at step %ld (t = %g s): %s",
                                i + 1, t->step, t->time, cause);
        }
    }
    return tsim_err_set(e, TSIM_EUNSTABLE, "tsim_advance: non-finite value at step %ld", t->step);
}

static int euler_sub(tsim_tissue *t, const tsim_run_params *p, const step_coeffs *c, double h, uint32_t sub)
{
    tsim_compute_forces_(t, t->pos, tsim_le_offset_(t), t->force);
    const double rate = p->rate;
    t->strain += rate * h; /* positions below are at t + h: wrap with δ(t+h) */
    int bad = 0;
    for (int i = 0; i < t->n; i++) {
        double *x = &t->pos[4 * i], *d = &t->disp[3 * i];
        const double ia = t->inv_alpha[i];
        double ux = t->force[3 * i] * ia * h, uy = t->force[3 * i + 1] * ia * h, uz = t->force[3 * i + 2] * ia * h;
        const int sp = t->species[i];
        if (c->any_noise && c->amp[sp] > 0) {
            double g[3];
            tsim_gauss3_(t->seed, (uint32_t)i, (uint64_t)t->step, TSIM_STREAM_NOISE, sub, g);
            ux += c->amp[sp] * g[0]; uy += c->amp[sp] * g[1]; uz += c->amp[sp] * g[2];
        }
        if (c->abp && c->v0[sp] > 0) {
            const double *o = &t->orient[3 * i];
            ux += c->v0[sp] * o[0] * h; uy += c->v0[sp] * o[1] * h; uz += c->v0[sp] * o[2] * h;
        }
        x[0] += ux + rate * x[1] * h;
        x[1] += uy;
        x[2] += uz;
        d[0] += ux; d[1] += uy; d[2] += uz;
        if (!(fabs(x[0]) + fabs(x[1]) + fabs(x[2]) < 1e300)) bad = 1;
        else if (x[0] < 0 || x[0] >= t->L || x[1] < 0 || x[1] >= t->L || x[2] < 0 || x[2] >= t->L)
            tsim_wrap_cell_(t, i);
    }
    if (bad) return NONFINITE;
    if (c->abp) rotate_orient(t, c, t->step, sub);
    t->time += h;
    return TSIM_OK;
}

static int ensure_heun_scratch(tsim_tissue *t, tsim_err *e)
{
    if (t->pos2) return TSIM_OK;
    t->pos2 = aligned_alloc(64, ((4 * (size_t)t->n * sizeof(double) + 63) / 64) * 64);
    t->force2 = malloc(6 * (size_t)t->n * sizeof(double)); /* noise terms + corrector forces */
    if (!t->pos2 || !t->force2) return tsim_err_set(e, TSIM_ENOMEM, "tsim_advance: out of memory (Heun scratch)");
    return TSIM_OK;
}

static int heun_sub(tsim_tissue *t, const tsim_run_params *p, const step_coeffs *c, double h, uint32_t sub,
                    tsim_err *e)
{
    const double rate = p->rate;
    const int n = t->n;
    double *q = t->pos2, *noise = t->force2; /* force2: ξ terms (3n), then corrector forces (3n) */
    double *f0 = t->force;
    int rebuilt = 0;
predict:
    tsim_compute_forces_(t, t->pos, tsim_le_offset_(t), f0);
    double maxd2 = 0;
    for (int i = 0; i < n; i++) {
        const double *x = &t->pos[4 * i];
        const double ia = t->inv_alpha[i];
        const int sp = t->species[i];
        double nx = 0, ny = 0, nz = 0;
        if (c->any_noise && c->amp[sp] > 0) {
            double g[3];
            tsim_gauss3_(t->seed, (uint32_t)i, (uint64_t)t->step, TSIM_STREAM_NOISE, sub, g);
            nx = c->amp[sp] * g[0]; ny = c->amp[sp] * g[1]; nz = c->amp[sp] * g[2];
        }
        if (c->abp && c->v0[sp] > 0) {
            const double *o = &t->orient[3 * i];
            nx += c->v0[sp] * o[0] * h; ny += c->v0[sp] * o[1] * h; nz += c->v0[sp] * o[2] * h;
        }
        noise[3 * i] = nx; noise[3 * i + 1] = ny; noise[3 * i + 2] = nz;
        double ux = f0[3 * i] * ia * h + nx, uy = f0[3 * i + 1] * ia * h + ny, uz = f0[3 * i + 2] * ia * h + nz;
        q[4 * i] = x[0] + ux + rate * x[1] * h;
        q[4 * i + 1] = x[1] + uy;
        q[4 * i + 2] = x[2] + uz;
        q[4 * i + 3] = x[3];
        const double *d = &t->disp[3 * i];
        double ex = d[0] + ux, ey = d[1] + uy, ez = d[2] + uz;
        double s = ex * ex + ey * ey + ez * ez;
        if (s > maxd2) maxd2 = s;
    }
    double dg = fabs(t->strain + rate * h - t->nl.strain_at_build);
    if (t->nl.mode != 2 && 2.0 * sqrt(maxd2) + dg * t->nl.rc >= t->nl.skin) {
        if (rebuilt)
            return tsim_err_set(e, TSIM_EUNSTABLE,
                                "tsim_advance (heun): one step moves a cell by more than half the "
                                "neighbour skin (%g µm); reduce dt or raise skin", t->nl.skin);
        t->nl.valid = 0;
        int st = tsim_nlist_ensure_(t, e);
        if (st) return st;
        rebuilt = 1;
        goto predict;
    }
    /* corrector: forces at the predicted positions and δ(t+h) */
    t->strain += rate * h;
    double *f1buf = t->force2 + 3 * (size_t)n;
    tsim_compute_forces_(t, q, tsim_le_offset_(t), f1buf);
    int bad = 0;
    for (int i = 0; i < n; i++) {
        double *x = &t->pos[4 * i], *d = &t->disp[3 * i];
        const double ia = t->inv_alpha[i];
        double ux = 0.5 * (f0[3 * i] + f1buf[3 * i]) * ia * h + noise[3 * i];
        double uy = 0.5 * (f0[3 * i + 1] + f1buf[3 * i + 1]) * ia * h + noise[3 * i + 1];
        double uz = 0.5 * (f0[3 * i + 2] + f1buf[3 * i + 2]) * ia * h + noise[3 * i + 2];
        x[0] += ux + 0.5 * rate * (x[1] + q[4 * i + 1]) * h;
        x[1] += uy;
        x[2] += uz;
        d[0] += ux; d[1] += uy; d[2] += uz;
        if (!(fabs(x[0]) + fabs(x[1]) + fabs(x[2]) < 1e300)) bad = 1;
        else if (x[0] < 0 || x[0] >= t->L || x[1] < 0 || x[1] >= t->L || x[2] < 0 || x[2] >= t->L)
            tsim_wrap_cell_(t, i);
    }
    if (bad) return NONFINITE;
    if (c->abp) rotate_orient(t, c, t->step, sub);
    t->time += h;
    return TSIM_OK;
}

int tsim_advance(tsim_tissue *t, const tsim_run_params *p, tsim_run_stats *stats, tsim_err *e)
{
    int st = check_params(p, e);
    if (st) return st;
    if (p->integrator == TSIM_HEUN && (st = ensure_heun_scratch(t, e))) return st;
    long rebuilds0 = t->nl.rebuilds;
    long substeps = 0, taken = 0;
    double smax = 0;
    int wi = -1, wj = -1;
    step_coeffs c;
    int m = 0;
    for (long s = 0; s < p->steps; s++) {
        if (tsim_interrupt_pending()) {
            st = tsim_err_set(e, TSIM_EINTR, "interrupted at step %ld (t = %g s)", t->step, t->time);
            break;
        }
        long before = t->nl.rebuilds;
        if ((st = tsim_nlist_ensure_(t, e))) break;
        int recheck = t->nl.rebuilds != before || !t->sub_valid || t->sub_dt != p->dt ||
                      t->sub_limit != p->stab_limit || t->sub_policy != (int)p->stability;
        if (recheck) {
            /* the stability number is re-evaluated at every neighbour-list rebuild
             * (and when dt or the policy change); the sub-step count it sets is
             * tissue state, so a run cut into several calls takes the same steps */
            int ci, cj;
            double sn = tsim_stability_number(t, p->dt, &ci, &cj);
            if (sn > smax) { smax = sn; wi = ci; wj = cj; }
            if (sn > p->stab_limit && p->stability == TSIM_STAB_ERROR) {
                double safe = p->dt * p->stab_limit / sn;
                st = tsim_err_set(e, TSIM_EUNSTABLE,
                                  "tsim_advance: dt = %g s is above the explicit stability limit: stability "
                                  "number %.3g > %.3g at cell %d (stiffest contact with cell %d); use dt <= %.3g s "
                                  "or stability = \"substep\"", p->dt, sn, p->stab_limit, ci + 1, cj + 1, safe);
                break;
            }
            int newm = (p->stability == TSIM_STAB_SUBSTEP && sn > p->stab_limit) ? (int)ceil(sn / p->stab_limit) : 1;
            if (newm > 100000) {
                st = tsim_err_set(e, TSIM_EUNSTABLE, "tsim_advance: stability number %.3g at cell %d needs more than 1e5 sub-steps", sn, ci + 1);
                break;
            }
            t->sub_m = newm;
            t->sub_dt = p->dt;
            t->sub_limit = p->stab_limit;
            t->sub_policy = (int)p->stability;
            t->sub_valid = 1;
        }
        if (t->sub_m != m) { m = t->sub_m; coeffs(t, p, p->dt / m, &c); }
        double h = p->dt / m;
        for (int k = 0; k < m; k++) {
            if (k > 0 && (st = tsim_nlist_ensure_(t, e))) break;
            st = (p->integrator == TSIM_HEUN) ? heun_sub(t, p, &c, h, (uint32_t)k, e)
                                              : euler_sub(t, p, &c, h, (uint32_t)k);
            if (st == NONFINITE) st = report_nonfinite(t, e);
            if (st) break;
        }
        if (st) break;
        substeps += m - 1;
        t->step++;
        taken++;
    }
    if (stats) {
        stats->steps += taken;
        stats->substeps += substeps;
        stats->rebuilds += t->nl.rebuilds - rebuilds0;
        if (smax > stats->max_stability) { stats->max_stability = smax; stats->worst_i = wi; stats->worst_j = wj; }
    }
    return st;
}
