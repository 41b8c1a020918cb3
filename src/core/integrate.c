/* integrate — overdamped dynamics: Euler–Maruyama and stochastic Heun, with
 * simple shear (Lees–Edwards), active white noise and the active-Brownian variant.
 *
 *   dr_i = (F_i/α_i + γ̇ y_i x̂ + v0 e_i) dt + µ_i dW_i,   α_i = 6π η_i R_i
 *
 * One step of length dt, in order:
 *   1. make the neighbour list valid for the current positions (rebuild criterion
 *      in neighbour.c; the max |Δu| it needs comes from the previous update loop);
 *   2. forces at (r, δ(t)) and, in the same pass, the stability number, which sets
 *      the number of sub-steps m of this step (policy in tsim_run_params).  It is
 *      evaluated at every step, from the state alone, so the sub-step schedule does
 *      not depend on the skin, on when the list was rebuilt or on how a run is cut
 *      into calls;
 *   3. m sub-steps of h = dt/m, each: forces at (r, δ(t)) (those of step 2 for the
 *      first); move with the noise increment µ√h ξ, ξ keyed by (seed, cell, step,
 *      sub-step) — Heun uses the same ξ in predictor and corrector; advance γ by
 *      the increment Δγ of the sub-step (γ̇h at a constant rate, γ(τ+h) − γ(τ) on a
 *      prescribed path, γ̇_ctl·h under stress control) and move every cell by the
 *      affine Δγ·y (Heun: Δγ·(y + y*)/2); wrap cells with the Lees–Edwards rule at
 *      the new offset δ(t+h);
 *   4. check every coordinate is finite (else stop: step, cell, cause).
 * Stress control samples −σxy before the step every `every` steps and sets the
 * rate of the next ones (tsim.h: tsim_stress_control).
 * Stability number (Gershgorin bound on dt·λmax of the linearised dynamics):
 *   s = h · max_i 2 (1/α_i) Σ_j k_ij,  k_ij = dF_ij/dh = (3/2) c_ij h_ij^{1/2}/√(1/R_i+1/R_j);
 * explicit Euler is linearly stable for s <= 2.
 *
 * Speed: the update runs over blocks of 64 cells; the noise of a block is drawn in
 * one vectorised pass (rng.h), the update loop has no call and no data-dependent
 * branch (cells that leave the box are wrapped in a second, scalar pass), and it
 * also returns max |Δu|² for the next rebuild test.  Blocks are split statically
 * between threads (parallel.h); every cell's update depends on that cell only and
 * the reductions (max, or) are exact, so the result does not depend on the thread
 * count.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "kern_loops.h"
#include "kernels.h"
#include "nlist_impl.h"
#include "tissue_impl.h"
#include "rng.h"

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
    double *f = NULL;
    if (t->nl.mode != TSIM_NL_MULTI_IMAGE) {
        tsim_nldata *d = t->nl.d;
        if (!d->fscratch && !(d->fscratch = malloc(3 * (size_t)t->n * sizeof(double)))) return NAN;
        f = d->fscratch;
    }
    int i = -1;
    double s = tsim_forces_stab_(t, t->pos, tsim_le_offset_(t), f, dt, &i);
    if (ci) *ci = i;
    if (cj) *cj = tsim_stiffest_partner_(t, i);
    return s;
}

static int check_params(const tsim_run_params *p, tsim_err *e)
{
    const char *fn = "tsim_advance";
    if (p->steps < 0) return tsim_err_set(e, TSIM_EINVAL, "%s: steps must be >= 0, got %ld", fn, p->steps);
    if (!(p->dt > 0 && isfinite(p->dt))) return tsim_err_set(e, TSIM_EINVAL, "%s: field 'dt' must be > 0 (s), got %g", fn, p->dt);
    if (!isfinite(p->rate)) return tsim_err_set(e, TSIM_EINVAL, "%s: field 'rate' must be finite (1/s), got %g", fn, p->rate);
    if (p->path && p->control)
        return tsim_err_set(e, TSIM_EINVAL, "%s: give a strain path or a stress control, not both", fn);
    if (p->path) {
        int st = tsim_path_check(p->path, fn, e);
        if (st) return st;
        if (!isfinite(p->path_time))
            return tsim_err_set(e, TSIM_EINVAL, "%s: field 'path_time' must be finite (s), got %g", fn, p->path_time);
    }
    if (p->control) {
        const tsim_stress_control *c = p->control;
        if (!isfinite(c->target))
            return tsim_err_set(e, TSIM_EINVAL, "%s: control field 'target' must be finite (Pa), got %g", fn, c->target);
        if (!(c->kp >= 0 && isfinite(c->kp)))
            return tsim_err_set(e, TSIM_EINVAL, "%s: control field 'kp' must be >= 0 (1/(Pa s)), got %g", fn, c->kp);
        if (!(c->ki >= 0 && isfinite(c->ki)))
            return tsim_err_set(e, TSIM_EINVAL, "%s: control field 'ki' must be >= 0 (1/(Pa s^2)), got %g", fn, c->ki);
        if (!(c->rate_max > 0 && isfinite(c->rate_max)))
            return tsim_err_set(e, TSIM_EINVAL, "%s: control field 'rate_max' must be > 0 (1/s), got %g", fn, c->rate_max);
        if (c->every < 1)
            return tsim_err_set(e, TSIM_EINVAL, "%s: control field 'every' must be >= 1 (steps), got %ld", fn, c->every);
        if (!isfinite(c->rate) || !isfinite(c->integral))
            return tsim_err_set(e, TSIM_EINVAL, "%s: control state is not finite (rate %g, integral %g)", fn, c->rate, c->integral);
    }
    if (p->integrator != TSIM_EULER && p->integrator != TSIM_HEUN)
        return tsim_err_set(e, TSIM_EINVAL, "%s: unknown integrator %d", fn, (int)p->integrator);
    if (p->stability != TSIM_STAB_SUBSTEP && p->stability != TSIM_STAB_ERROR && p->stability != TSIM_STAB_IGNORE)
        return tsim_err_set(e, TSIM_EINVAL, "%s: unknown stability policy %d", fn, (int)p->stability);
    if (!(p->noise_grid >= 0 && isfinite(p->noise_grid)))
        return tsim_err_set(e, TSIM_EINVAL, "%s: field 'noise_grid' must be >= 0 (s), got %g", fn, p->noise_grid);
    if (p->noise_grid > 0) {
        double k = p->dt / p->noise_grid;
        if (fabs(k - nearbyint(k)) > 1e-9 * k || nearbyint(k) < 1)
            return tsim_err_set(e, TSIM_EINVAL, "%s: dt = %g s must be a whole multiple of noise_grid = %g s", fn, p->dt, p->noise_grid);
    }
    if (!(p->tolerance >= 0 && isfinite(p->tolerance)))
        return tsim_err_set(e, TSIM_EINVAL, "%s: field 'tolerance' must be >= 0 (µm), got %g", fn, p->tolerance);
    if (!(p->stab_limit > 0 && isfinite(p->stab_limit)))
        return tsim_err_set(e, TSIM_EINVAL, "%s: field 'stability_limit' must be > 0, got %g", fn, p->stab_limit);
    return TSIM_OK;
}

/* Per-type noise amplitude µ√h and self-propulsion v0 (0 when noise is off). */
typedef struct {
    double amp[TSIM_MAX_TYPES], v0[TSIM_MAX_TYPES], rot[TSIM_MAX_TYPES];
    int any_noise, abp;
    double grid;  /* > 0: coupled noise, increments summed over a time grid of this step (s) */
    int nfine;    /* grid intervals per (sub-)step                                          */
} step_coeffs;

static void coeffs(const tsim_tissue *t, const tsim_run_params *p, double h, step_coeffs *c)
{
    c->any_noise = 0;
    c->abp = 0;
    c->grid = p->noise_grid;
    c->nfine = p->noise_grid > 0 ? (int)llround(h / p->noise_grid) : 0;
    /* with a noise grid the amplitude multiplies a sum of nfine unit normals per grid interval */
    double hs = p->noise_grid > 0 ? p->noise_grid : h;
    for (int k = 0; k < t->ntypes; k++) {
        c->amp[k] = p->noise ? t->types[k].mu * sqrt(hs) : 0.0;
        c->v0[k] = p->noise ? t->types[k].v0 : 0.0;
        c->rot[k] = p->noise ? sqrt(2.0 * t->types[k].Dr * h) : 0.0;
        if (c->amp[k] > 0) c->any_noise = 1;
        if (c->v0[k] > 0) c->abp = 1;
    }
}

#define BLK 64

typedef struct {
    tsim_tissue *t;
    const tsim_run_params *p;
    const step_coeffs *c;
    double h;
    double ga, gb; /* affine displacement of a cell at height y over the sub-step: ga·y·gb */
    uint32_t sub;
    long step;
    double m2[TSIM_MAX_CHUNKS], m2b[TSIM_MAX_CHUNKS];
    int bad[TSIM_MAX_CHUNKS];
} upd_ctx;

/* Run a chunked update and reduce its per-chunk outputs (exact: max and or, so
 * the result does not depend on the thread count): *m2 = max m2, *m2b = max m2b
 * (if asked); returns the or of bad. */
static int par_update(tsim_tissue *t, tsim_par_fn fn, upd_ctx *x, double *m2, double *m2b)
{
    const int nth = tsim_nthreads_(t->n);
    for (int k = 0; k < nth; k++) { x->m2[k] = x->m2b[k] = 0; x->bad[k] = 0; }
    tsim_par_run_(nth, fn, x);
    double a = 0, b = 0;
    int bad = 0;
    for (int k = 0; k < nth; k++) {
        a = x->m2[k] > a ? x->m2[k] : a;
        b = x->m2b[k] > b ? x->m2b[k] : b;
        bad |= x->bad[k];
    }
    *m2 = a;
    if (m2b) *m2b = b;
    return bad;
}

static void upd_init(upd_ctx *x, tsim_tissue *t, const tsim_run_params *p, const step_coeffs *c, double h,
                     double ga, double gb, uint32_t sub)
{
    x->t = t;
    x->p = p;
    x->c = c;
    x->h = h;
    x->ga = ga;
    x->gb = gb;
    x->sub = sub;
    x->step = t->step;
}

/* γ(τ) of a path descriptor. */
static double points_strain(const tsim_strain_path *p, double tau)
{
    const long n = p->npoints;
    if (tau <= p->t[0]) return p->g[0];
    if (tau >= p->t[n - 1]) return p->g[n - 1];
    long lo = 0, hi = n - 1; /* t[lo] < tau < t[hi] */
    while (hi - lo > 1) {
        long mid = lo + (hi - lo) / 2;
        if (p->t[mid] <= tau) lo = mid; else hi = mid;
    }
    double w = (tau - p->t[lo]) / (p->t[hi] - p->t[lo]);
    return p->g[lo] + w * (p->g[hi] - p->g[lo]);
}

double tsim_path_strain(const tsim_strain_path *p, double tau)
{
    switch (p->kind) {
    case TSIM_PATH_RATE: return p->rate * tau;
    case TSIM_PATH_SINE: return p->amplitude * sin(6.283185307179586 * tau / p->period + p->phase);
    case TSIM_PATH_POINTS: return p->npoints >= 1 && p->t && p->g ? points_strain(p, tau) : NAN;
    case TSIM_PATH_FUNCTION: return p->fn ? p->fn(p->ctx, tau) : NAN;
    }
    return NAN;
}

int tsim_path_check(const tsim_strain_path *p, const char *fn, tsim_err *e)
{
    switch (p->kind) {
    case TSIM_PATH_RATE:
        if (!isfinite(p->rate)) return tsim_err_set(e, TSIM_EINVAL, "%s: path field 'rate' must be finite (1/s), got %g", fn, p->rate);
        return TSIM_OK;
    case TSIM_PATH_SINE:
        if (!isfinite(p->amplitude))
            return tsim_err_set(e, TSIM_EINVAL, "%s: path field 'amplitude' must be finite, got %g", fn, p->amplitude);
        if (!(p->period > 0 && isfinite(p->period)))
            return tsim_err_set(e, TSIM_EINVAL, "%s: path field 'period' must be > 0 (s), got %g", fn, p->period);
        if (!isfinite(p->phase)) return tsim_err_set(e, TSIM_EINVAL, "%s: path field 'phase' must be finite (rad), got %g", fn, p->phase);
        return TSIM_OK;
    case TSIM_PATH_POINTS:
        if (p->npoints < 1 || !p->t || !p->g)
            return tsim_err_set(e, TSIM_EINVAL, "%s: path field 'points' must hold at least one point", fn);
        for (long k = 0; k < p->npoints; k++) {
            if (!isfinite(p->t[k]) || !isfinite(p->g[k]))
                return tsim_err_set(e, TSIM_EINVAL, "%s: path point %ld is not finite", fn, k + 1);
            if (k > 0 && !(p->t[k] > p->t[k - 1]))
                return tsim_err_set(e, TSIM_EINVAL, "%s: path point %ld: times must increase (%g after %g)", fn, k + 1,
                                    p->t[k], p->t[k - 1]);
        }
        return TSIM_OK;
    case TSIM_PATH_FUNCTION:
        if (!p->fn) return tsim_err_set(e, TSIM_EINVAL, "%s: path of kind function without a function", fn);
        return TSIM_OK;
    }
    return tsim_err_set(e, TSIM_EINVAL, "%s: unknown path kind %d", fn, (int)p->kind);
}

/* The affine coefficients of a sub-step of h starting at path time tau: the
 * displacement of a cell at height y is ga·y·gb and the strain increment ga·gb.
 * At a constant rate (ga, gb) = (γ̇, h), the expressions of the constant-rate
 * integrator term by term (bitwise the same results); on a path (Δγ, 1). */
static void affine_coeffs(const tsim_run_params *p, double tau, double h, double *ga, double *gb)
{
    if (p->path) {
        *ga = tsim_path_strain(p->path, tau + h) - tsim_path_strain(p->path, tau);
        *gb = 1.0;
    } else {
        *ga = p->control ? p->control->rate : p->rate;
        *gb = h;
    }
}

/* Rotate ABP directions: e += √(2 D_r h) ξ × e, renormalised. */
static void rotate_chunk(void *arg, int ch, int k)
{
    upd_ctx *x = arg;
    tsim_tissue *t = x->t;
    const int n = t->n, nb = (n + BLK - 1) / BLK;
    long b0, b1;
    tsim_par_range_(nb, ch, k, &b0, &b1);
    for (long b = b0; b < b1; b++) {
        int i0 = (int)b * BLK, cnt = n - i0 < BLK ? n - i0 : BLK;
        double gx[BLK], gy[BLK], gz[BLK];
        tsim_kern_()->gauss3(t->seed, (uint32_t)i0, cnt, (uint64_t)x->step, TSIM_STREAM_ORIENT, x->sub, gx, gy, gz);
        for (int l = 0; l < cnt; l++) {
            int i = i0 + l;
            double a = x->c->rot[t->species[i]];
            if (a == 0) continue;
            double *e = &t->orient[3 * i];
            double nx = e[0] + a * (gy[l] * e[2] - gz[l] * e[1]);
            double ny = e[1] + a * (gz[l] * e[0] - gx[l] * e[2]);
            double nz = e[2] + a * (gx[l] * e[1] - gy[l] * e[0]);
            double inv = 1.0 / sqrt(nx * nx + ny * ny + nz * nz);
            e[0] = nx * inv; e[1] = ny * inv; e[2] = nz * inv;
        }
    }
}

static void rotate_orient(tsim_tissue *t, const step_coeffs *c, uint32_t sub)
{
    upd_ctx x;
    upd_init(&x, t, NULL, c, 0.0, 0.0, 0.0, sub);
    tsim_par_run_(tsim_nthreads_(t->n), rotate_chunk, &x);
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

/* Noise and self-propulsion displacement of cells i0 .. i0+cnt-1 over h into
 * (nx, ny, nz): µ√h ξ for types with µ > 0 (else 0), plus v0 e h for ABP types. */
static void block_noise(const tsim_tissue *t, const step_coeffs *c, double h, uint32_t sub, int i0, int cnt,
                        double *nx, double *ny, double *nz)
{
    if (c->any_noise) {
        if (c->grid > 0) {
            /* coupled noise: the Brownian increment over [t, t+h] is the sum of the unit
             * increments of the grid intervals it covers, keyed by the interval index,
             * so runs with different dt see the same Brownian path */
            double gx[BLK], gy[BLK], gz[BLK];
            long j0 = llround(t->time / c->grid);
            for (int l = 0; l < cnt; l++) nx[l] = ny[l] = nz[l] = 0.0;
            for (int f = 0; f < c->nfine; f++) {
                tsim_kern_()->gauss3(t->seed, (uint32_t)i0, cnt, (uint64_t)(j0 + f), TSIM_STREAM_GRID, 0, gx, gy, gz);
                for (int l = 0; l < cnt; l++) { nx[l] += gx[l]; ny[l] += gy[l]; nz[l] += gz[l]; }
            }
        } else {
            tsim_kern_()->gauss3(t->seed, (uint32_t)i0, cnt, (uint64_t)t->step, TSIM_STREAM_NOISE, sub, nx, ny, nz);
        }
        for (int l = 0; l < cnt; l++) {
            double a = c->amp[t->species[i0 + l]];
            nx[l] = a > 0 ? a * nx[l] : 0.0;
            ny[l] = a > 0 ? a * ny[l] : 0.0;
            nz[l] = a > 0 ? a * nz[l] : 0.0;
        }
    } else {
        for (int l = 0; l < cnt; l++) nx[l] = ny[l] = nz[l] = 0.0;
    }
    if (c->abp) {
        for (int l = 0; l < cnt; l++) {
            int i = i0 + l;
            double v0 = c->v0[t->species[i]];
            if (v0 > 0) {
                const double *o = &t->orient[3 * i];
                nx[l] += v0 * o[0] * h; ny[l] += v0 * o[1] * h; nz[l] += v0 * o[2] * h;
            }
        }
    }
}

/* Wrap the flagged cells of a block; returns 1 if one is not finite. */
static int block_wrap(tsim_tissue *t, int i0, int cnt, const unsigned char *flag)
{
    int bad = 0;
    for (int l = 0; l < cnt; l++) {
        if (flag[l] == 2) bad = 1;
        else if (flag[l] == 1) tsim_wrap_cell_(t, i0 + l);
    }
    return bad;
}

/* Euler–Maruyama update with the forces in t->force. */
static void euler_chunk(void *arg, int ch, int k)
{
    upd_ctx *x = arg;
    tsim_tissue *t = x->t;
    const double ga = x->ga, gb = x->gb, L = t->L, h = x->h;
    const int n = t->n, nb = (n + BLK - 1) / BLK;
    long b0, b1;
    tsim_par_range_(nb, ch, k, &b0, &b1);
    double m2 = 0;
    int bad = 0;
    double (*euler)(double *, double *, const double *, const double *, const double *, const double *,
                    const double *, int, double, double, double, double, unsigned char *) = tsim_kern_()->euler_block;
    for (long b = b0; b < b1; b++) {
        int i0 = (int)b * BLK, cnt = n - i0 < BLK ? n - i0 : BLK;
        double nx[BLK], ny[BLK], nz[BLK];
        unsigned char flag[BLK];
        block_noise(t, x->c, h, x->sub, i0, cnt, nx, ny, nz);
        const double bm = euler(t->pos + 4 * (size_t)i0, t->disp + 3 * (size_t)i0, t->force + 3 * (size_t)i0,
                                t->inv_alpha + i0, nx, ny, nz, cnt, h, ga, gb, L, flag);
        m2 = bm > m2 ? bm : m2;
        bad |= block_wrap(t, i0, cnt, flag);
    }
    x->m2[ch] = m2;
    x->bad[ch] = bad;
}

static int euler_update(tsim_tissue *t, const tsim_run_params *p, const step_coeffs *c, double h, double tau,
                        uint32_t sub, double *maxd2)
{
    upd_ctx x;
    double ga, gb;
    affine_coeffs(p, tau, h, &ga, &gb);
    t->strain += ga * gb; /* positions below are at t + h: wrap with δ(t+h) */
    upd_init(&x, t, p, c, h, ga, gb, sub);
    if (par_update(t, euler_chunk, &x, maxd2, NULL)) return NONFINITE;
    if (c->abp) rotate_orient(t, c, sub);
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

/* Stochastic Heun: predictor (noise terms into force2, predicted positions into
 * pos2) and corrector, each over chunks of blocks. */
static void heun_pred_chunk(void *arg, int ch, int k)
{
    upd_ctx *x = arg;
    tsim_tissue *t = x->t;
    const double ga = x->ga, gb = x->gb, h = x->h;
    const int n = t->n, nb = (n + BLK - 1) / BLK;
    double *q = t->pos2, *noise = t->force2;
    const double *f0 = t->force;
    long b0, b1;
    tsim_par_range_(nb, ch, k, &b0, &b1);
    double mdu = 0, mu = 0;
    for (long b = b0; b < b1; b++) {
        int i0 = (int)b * BLK, cnt = n - i0 < BLK ? n - i0 : BLK;
        double nx[BLK], ny[BLK], nz[BLK];
        block_noise(t, x->c, h, x->sub, i0, cnt, nx, ny, nz);
        for (int l = 0; l < cnt; l++) {
            int i = i0 + l;
            const double *xp = &t->pos[4 * i];
            const double ia = t->inv_alpha[i];
            noise[3 * i] = nx[l]; noise[3 * i + 1] = ny[l]; noise[3 * i + 2] = nz[l];
            double ux = f0[3 * i] * ia * h + nx[l], uy = f0[3 * i + 1] * ia * h + ny[l], uz = f0[3 * i + 2] * ia * h + nz[l];
            q[4 * i] = xp[0] + ux + ga * xp[1] * gb;
            q[4 * i + 1] = xp[1] + uy;
            q[4 * i + 2] = xp[2] + uz;
            q[4 * i + 3] = xp[3];
            const double *d = &t->disp[3 * i];
            double ex = d[0] + ux, ey = d[1] + uy, ez = d[2] + uz;
            double s = ex * ex + ey * ey + ez * ez, s0 = ux * ux + uy * uy + uz * uz;
            mdu = s > mdu ? s : mdu;
            mu = s0 > mu ? s0 : mu;
        }
    }
    x->m2[ch] = mdu;
    x->m2b[ch] = mu;
}

static void heun_corr_chunk(void *arg, int ch, int k)
{
    upd_ctx *x = arg;
    tsim_tissue *t = x->t;
    const double ga = x->ga, gb = x->gb, L = t->L, h = x->h;
    const int n = t->n, nb = (n + BLK - 1) / BLK;
    const double *q = t->pos2, *noise = t->force2, *f0 = t->force, *f1buf = t->force2 + 3 * (size_t)n;
    long b0, b1;
    tsim_par_range_(nb, ch, k, &b0, &b1);
    double m2 = 0;
    int bad = 0;
    for (long b = b0; b < b1; b++) {
        int i0 = (int)b * BLK, cnt = n - i0 < BLK ? n - i0 : BLK;
        unsigned char flag[BLK];
        for (int l = 0; l < cnt; l++) {
            int i = i0 + l;
            double *xp = &t->pos[4 * i], *d = &t->disp[3 * i];
            const double ia = t->inv_alpha[i];
            double ux = 0.5 * (f0[3 * i] + f1buf[3 * i]) * ia * h + noise[3 * i];
            double uy = 0.5 * (f0[3 * i + 1] + f1buf[3 * i + 1]) * ia * h + noise[3 * i + 1];
            double uz = 0.5 * (f0[3 * i + 2] + f1buf[3 * i + 2]) * ia * h + noise[3 * i + 2];
            xp[0] += ux + 0.5 * ga * (xp[1] + q[4 * i + 1]) * gb;
            xp[1] += uy;
            xp[2] += uz;
            d[0] += ux; d[1] += uy; d[2] += uz;
            double s = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            m2 = s > m2 ? s : m2;
            flag[l] = tsim_cell_flag_(xp, L);
        }
        bad |= block_wrap(t, i0, cnt, flag);
    }
    x->m2[ch] = m2;
    x->bad[ch] = bad;
}

/* Stochastic Heun with the predictor forces in t->force. */
static int heun_update(tsim_tissue *t, const tsim_run_params *p, const step_coeffs *c, double h, double tau,
                       uint32_t sub, double *maxd2, tsim_err *e)
{
    const int n = t->n;
    upd_ctx x;
    double ga, gb, mdu, mu;
    affine_coeffs(p, tau, h, &ga, &gb);
    upd_init(&x, t, p, c, h, ga, gb, sub);
    par_update(t, heun_pred_chunk, &x, &mdu, &mu);
    double dg = fabs(t->strain + ga * gb - t->nl.strain_at_build);
    if (t->nl.mode != TSIM_NL_MULTI_IMAGE && 2.0 * sqrt(mdu) + dg * t->nl.rc >= t->nl.skin) {
        /* the predictor would leave the list's range: rebuild at r(t) (the forces
         * f0 do not change: the list is exact either way) and test again */
        t->nl.valid = 0;
        int st = tsim_nlist_ensure_(t, e);
        if (st) return st;
        dg = fabs(t->strain + ga * gb - t->nl.strain_at_build);
        if (t->nl.mode != TSIM_NL_MULTI_IMAGE && 2.0 * sqrt(mu) + dg * t->nl.rc >= t->nl.skin)
            return tsim_err_set(e, TSIM_EUNSTABLE,
                                "tsim_advance (heun): one step moves a cell by more than half the "
                                "neighbour skin (%g µm); reduce dt or raise skin", t->nl.skin);
    }
    /* corrector: forces at the predicted positions and δ(t+h) */
    t->strain += ga * gb;
    tsim_compute_forces_(t, t->pos2, tsim_le_offset_(t), t->force2 + 3 * (size_t)n);
    if (par_update(t, heun_corr_chunk, &x, maxd2, NULL)) return NONFINITE;
    if (c->abp) rotate_orient(t, c, sub);
    t->time += h;
    return TSIM_OK;
}

/* Stress control: with the stress s sampled at the start of the step (Pa), set
 * the rate of this step and the next every − 1 (tsim.h). */
static int control_update(tsim_tissue *t, const tsim_run_params *p, const double s[6], tsim_err *e)
{
    tsim_stress_control *c = p->control;
    const double tau = -s[3], err = c->target - tau, dT = (double)c->every * p->dt;
    const double integral = c->integral + err * dT;
    double rate = c->kp * err + c->ki * integral;
    if (fabs(rate) > c->rate_max) rate = copysign(c->rate_max, rate); /* saturated: hold the integral */
    else c->integral = integral;
    if (!isfinite(rate)) return tsim_err_set(e, TSIM_EUNSTABLE, "tsim_advance: stress control rate is not finite at step %ld", t->step);
    c->rate = rate;
    c->last = tau;
    c->samples++;
    c->sum_e += err;
    c->sum_e2 += err * err;
    c->count = 0;
    return TSIM_OK;
}

int tsim_affine_shear(tsim_tissue *t, double dgamma, tsim_err *e)
{
    if (!isfinite(dgamma))
        return tsim_err_set(e, TSIM_EINVAL, "tsim_affine_shear: strain increment must be finite, got %g", dgamma);
    t->strain += dgamma; /* wrap with the new offset */
    for (int i = 0; i < t->n; i++) {
        double *x = &t->pos[4 * i];
        x[0] += dgamma * x[1];
        if (x[0] < 0 || x[0] >= t->L) tsim_wrap_cell_(t, i);
    }
    return TSIM_OK;
}

/* The sub-steps of this step (>= 1): those the stability number sn asks for under
 * the policy, more when an adaptive tolerance asks, rounded up to whole noise-grid
 * intervals; an error when more than 1e5 would be needed. */
static int substeps_for(const tsim_tissue *t, const tsim_run_params *p, double sn, int ci, int *out, tsim_err *e)
{
    int newm = (p->stability == TSIM_STAB_SUBSTEP && sn > p->stab_limit) ? (int)ceil(sn / p->stab_limit) : 1;
    if (p->tolerance > 0) {
        /* adaptive: also split the step so that no cell's deterministic move
         * (F_i/α_i)·h exceeds the tolerance (µm) */
        double d2 = 0;
        for (int i = 0; i < t->n; i++) {
            const double *f = &t->force[3 * i];
            double v2 = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]) * t->inv_alpha[i] * t->inv_alpha[i];
            if (v2 > d2) d2 = v2;
        }
        double dmax = sqrt(d2) * p->dt;
        if (dmax > p->tolerance) {
            double mt = ceil(dmax / p->tolerance);
            if (mt > newm) newm = mt > 1e6 ? 1000000 : (int)mt;
        }
    }
    if (p->noise_grid > 0 && newm > 1) {
        /* sub-steps must cover whole grid intervals: the next divisor of dt/grid */
        long K = llround(p->dt / p->noise_grid);
        long mm = newm;
        while (mm < K && K % mm != 0) mm++;
        newm = (int)(mm < K ? mm : K);
    }
    if (!(newm <= 100000))
        return tsim_err_set(e, TSIM_EUNSTABLE, "tsim_advance: stability number %.3g at cell %d needs more than 1e5 sub-steps", sn, ci + 1);
    *out = newm;
    return TSIM_OK;
}

/* m sub-steps of h = dt/m from path time tau0: forces (those of the step for the
 * first), then the update of the integrator. */
static int substep_loop(tsim_tissue *t, const tsim_run_params *p, const step_coeffs *c, int m, double tau0,
                        double *maxd2, tsim_err *e)
{
    const double h = p->dt / m;
    for (int k = 0; k < m; k++) {
        int st;
        if (k > 0) {
            if ((st = tsim_nlist_ensure_known_(t, *maxd2, e))) return st;
            tsim_compute_forces_(t, t->pos, tsim_le_offset_(t), t->force);
        }
        const double tau = tau0 + (double)k * h;
        st = (p->integrator == TSIM_HEUN) ? heun_update(t, p, c, h, tau, (uint32_t)k, maxd2, e)
                                          : euler_update(t, p, c, h, tau, (uint32_t)k, maxd2);
        if (st == NONFINITE) st = report_nonfinite(t, e);
        if (st) return st;
    }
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
    int m = 0, known = 0;
    double maxd2 = 0;
    for (long s = 0; s < p->steps; s++) {
        if (tsim_interrupt_pending()) {
            st = tsim_err_set(e, TSIM_EINTR, "interrupted at step %ld (t = %g s)", t->step, t->time);
            break;
        }
        if ((st = known ? tsim_nlist_ensure_known_(t, maxd2, e) : tsim_nlist_ensure_(t, e))) break;
        /* forces at r(t) and the stability number of this step, in one pass (and the
         * stress when the stress control samples it) */
        int ci = -1;
        double sn;
        if (p->control && p->control->count % p->control->every == 0) {
            double sig[6];
            if ((st = tsim_forces_stab_stress_(t, t->force, p->dt, &ci, &sn, sig, e))) break;
            if ((st = control_update(t, p, sig, e))) break;
        } else {
            sn = tsim_forces_stab_(t, t->pos, tsim_le_offset_(t), t->force, p->dt, &ci);
        }
        if (sn > smax) { smax = sn; wi = ci; wj = tsim_stiffest_partner_(t, ci); }
        if (sn > p->stab_limit && p->stability == TSIM_STAB_ERROR) {
            double safe = p->dt * p->stab_limit / sn;
            st = tsim_err_set(e, TSIM_EUNSTABLE,
                              "tsim_advance: dt = %g s is above the explicit stability limit: stability "
                              "number %.3g > %.3g at cell %d (stiffest contact with cell %d); use dt <= %.3g s "
                              "or stability = \"substep\"", p->dt, sn, p->stab_limit, ci + 1,
                              tsim_stiffest_partner_(t, ci) + 1, safe);
            break;
        }
        int newm = 1;
        if ((st = substeps_for(t, p, sn, ci, &newm, e))) break;
        t->sub_m = newm;
        t->sub_dt = p->dt;
        t->sub_limit = p->stab_limit;
        t->sub_policy = (int)p->stability;
        t->sub_valid = 1;
        if (t->sub_m != m) { m = t->sub_m; coeffs(t, p, p->dt / m, &c); }
        if ((st = substep_loop(t, p, &c, m, p->path_time + (double)s * p->dt, &maxd2, e))) break;
        known = 1;
        substeps += m - 1;
        t->step++;
        taken++;
        if (p->control) p->control->count++;
    }
    if (stats) {
        stats->steps += taken;
        stats->substeps += substeps;
        stats->rebuilds += t->nl.rebuilds - rebuilds0;
        if (smax > stats->max_stability) { stats->max_stability = smax; stats->worst_i = wi; stats->worst_j = wj; }
    }
    return st;
}
