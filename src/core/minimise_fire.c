/* minimise_fire — FIRE minimisers of the Hertz energy, unit masses:
 *
 * "fire": FIRE 2.0 (Guénolé, Nöhring, Vaid, Houllé, Xie, Prakash, Bitzek, Comput.
 *   Mater. Sci. 175, 109584 (2020), Algorithm 2 with the semi-implicit Euler step).
 *   Parameters: the values of the paper's Table 1, which are LAMMPS's min_modify
 *   defaults for min_style fire: dtgrow f_inc = 1.1, dtshrink f_dec = 0.5,
 *   alpha0 α_start = 0.25, alphashrink f_α = 0.99, delaystep N_delay = 20,
 *   tmax = Δt_max/Δt_start = 10 (tsim: 2, below), tmin = Δt_min/Δt_start = 0.02, halfstepback yes,
 *   initialdelay yes (no dt shrink in the first N_delay steps).  Not done: LAMMPS's
 *   vdfmax stop after 2000 consecutive P <= 0 (max_iter bounds the loop instead).
 *   One departure: LAMMPS takes Δt_start from the user's timestep (an MD step far
 *   below the stability limit) and lets dt grow to 10× that; tsim sets Δt_start from
 *   the contacts at the start, Δt_start = 1/sqrt(λ) with λ the Gershgorin bound on
 *   the largest eigenvalue of the Hessian (unit masses; tsim_min_forces_), and caps
 *   dt at Δt_max = 2 Δt_start = 2/sqrt(λ), the linear stability limit of the
 *   semi-implicit Euler step for that bound (so tmax = 2).  Measured (issue 23's
 *   report; N = 300, φ = 0.8, cyclic AQS of amplitude 0.08 in steps of 2e-3): with
 *   Δt_max = 4/sqrt(λ) or 20/sqrt(λ) dt keeps overshooting the stiff modes, FIRE
 *   restarts every ~30 steps with α back at 0.25, and a step costs ~400 iterations;
 *   with 2/sqrt(λ) 126 (classic FIRE 170).  At N = 1000, φ = 0.77: 20.5 iterations
 *   per AQS step of 1e-4 (four seeds), 1966 force evaluations from random starts
 *   (six seeds; Δt_max = 20/sqrt(λ): 5573).
 *   A warm start (p->dt > 0) begins at p->dt clamped to [Δt_min, Δt_max]; the
 *   bounds are always those of the cold start at the current contacts, so they
 *   cannot drift from call to call.
 *   LAMMPS caps the global step so that no atom moves more than dmax; tsim caps the
 *   move of each cell at max_step (its velocity scaled alike), which a random
 *   placement at high φ needs.
 *
 * "fire1": classic FIRE (Bitzek et al., PRL 97, 170201 (2006)), tsim's minimiser
 *   before issue 23, unchanged: velocities mixed before an explicit Euler update,
 *   dt from 0.1/sqrt(k_max) capped at 1/sqrt(k_max), 5 steps of delay, α_start 0.1.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "minimise.h"

typedef struct fire_state {
    double *v;            /* velocities, 3n                                        */
    double dt, dtmin, dtmax, alpha;
    double dt_last;       /* the step of the last move (for the half step back)   */
    long npos;            /* consecutive steps with P > 0                          */
} fire_state;

enum { FIRE2_DELAY = 20 };
#define FIRE2_GROW 1.1
#define FIRE2_SHRINK 0.5
#define FIRE2_ALPHA0 0.25
#define FIRE2_ALPHASHRINK 0.99
#define FIRE2_TMAX 2.0 /* LAMMPS: 10, relative to a user timestep far below the limit */
#define FIRE2_TMIN 0.02
#define FIRE2_START 1.0 /* Δt_start·sqrt(λ_bound): half the linear stability limit */

static int fire_alloc(fire_state *s, const tsim_tissue *t, tsim_err *e)
{
    s->v = calloc(3 * (size_t)t->n + 1, sizeof(double));
    if (!s->v) return tsim_err_set(e, TSIM_ENOMEM, "relax: out of memory");
    return TSIM_OK;
}

static double fire_step(const void *s) { return ((const fire_state *)s)->dt; }
static void fire_release(void *s) { free(((fire_state *)s)->v); }

/* Move every cell by v·dt, each move capped at max_step (v scaled alike). */
static void fire_move(tsim_tissue *t, double *v, double dt, double max_step)
{
    for (int i = 0; i < t->n; i++) {
        double dx[3];
        for (int c = 0; c < 3; c++) dx[c] = v[3 * i + c] * dt;
        double d = sqrt(dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2]);
        if (d > max_step) {
            double sc = max_step / d;
            for (int c = 0; c < 3; c++) { dx[c] *= sc; v[3 * i + c] *= sc; }
        }
        tsim_min_move_(t, i, dx);
    }
}

/* ---------------------------------------------------------------- FIRE 2.0 */
static void fire2_bounds(fire_state *s, double dt0)
{
    s->dtmax = FIRE2_TMAX * dt0;
    s->dtmin = FIRE2_TMIN * dt0;
}

static int fire2_setup(void *sv, tsim_tissue *t, const tsim_relax_params *p, const tsim_min_ctx_ *c, tsim_err *e)
{
    fire_state *s = sv;
    double dt0 = FIRE2_START / sqrt(c->lambda);
    fire2_bounds(s, dt0);
    s->dt = p->dt > 0 ? fmin(fmax(p->dt, s->dtmin), s->dtmax) : dt0;
    s->alpha = FIRE2_ALPHA0;
    return fire_alloc(s, t, e);
}

static int fire2_iterate(void *sv, tsim_tissue *t, const tsim_relax_params *p, tsim_min_ctx_ *c, tsim_err *e)
{
    fire_state *s = sv;
    const int n3 = 3 * t->n;
    double *v = s->v;
    const double *f = t->force;
    double P = 0;
    for (int i = 0; i < n3; i++) P += f[i] * v[i];
    if (P > 0) {
        if (++s->npos > FIRE2_DELAY) { s->dt = fmin(s->dt * FIRE2_GROW, s->dtmax); s->alpha *= FIRE2_ALPHASHRINK; }
    } else {
        s->npos = 0;
        if (c->iter >= FIRE2_DELAY) { /* initialdelay: no shrink in the first N_delay steps */
            s->alpha = FIRE2_ALPHA0;
            if (s->dt * FIRE2_SHRINK >= s->dtmin) s->dt *= FIRE2_SHRINK;
        }
        /* half step back: undo half of the last move (v·dt_last; v was capped alike) */
        if (c->iter > 0)
            for (int i = 0; i < t->n; i++) {
                double dx[3];
                for (int k = 0; k < 3; k++) dx[k] = -0.5 * s->dt_last * v[3 * i + k];
                tsim_min_move_(t, i, dx);
            }
        memset(v, 0, (size_t)n3 * sizeof(double));
    }
    /* semi-implicit Euler: v += F dt, then mix (only when P > 0), then x += v dt */
    double vv = 0, ff = 0;
    for (int i = 0; i < n3; i++) { v[i] += f[i] * s->dt; vv += v[i] * v[i]; ff += f[i] * f[i]; }
    if (P > 0 && ff > 0) {
        double a = 1 - s->alpha, b = s->alpha * sqrt(vv / ff);
        for (int i = 0; i < n3; i++) v[i] = a * v[i] + b * f[i];
    }
    fire_move(t, v, s->dt, p->max_step);
    s->dt_last = s->dt;
    return tsim_min_forces_(t, c, NULL, e);
}

/* ---------------------------------------------------------------- classic FIRE */
static int fire1_setup(void *sv, tsim_tissue *t, const tsim_relax_params *p, const tsim_min_ctx_ *c, tsim_err *e)
{
    fire_state *s = sv;
    double kmax = tsim_min_kmax_(t);
    s->dtmax = 1.0 / sqrt(kmax);
    s->dt = p->dt > 0 ? fmin(p->dt, s->dtmax) : 0.1 / sqrt(kmax);
    s->alpha = 0.1;
    return fire_alloc(s, t, e);
}

static int fire1_iterate(void *sv, tsim_tissue *t, const tsim_relax_params *p, tsim_min_ctx_ *c, tsim_err *e)
{
    fire_state *s = sv;
    const int n3 = 3 * t->n;
    double *v = s->v;
    const double *f = t->force;
    double P = 0, vv = 0, ff = 0;
    for (int i = 0; i < n3; i++) { P += f[i] * v[i]; vv += v[i] * v[i]; ff += f[i] * f[i]; }
    if (P > 0) {
        double mix = ff > 0 ? s->alpha * sqrt(vv / ff) : 0;
        for (int i = 0; i < n3; i++) v[i] = (1 - s->alpha) * v[i] + mix * f[i];
        if (++s->npos > 5) { s->dt = fmin(s->dt * 1.1, s->dtmax); s->alpha *= 0.99; }
    } else {
        memset(v, 0, (size_t)n3 * sizeof(double));
        s->dt *= 0.5;
        s->alpha = 0.1;
        s->npos = 0;
    }
    for (int i = 0; i < n3; i++) v[i] += f[i] * s->dt;
    fire_move(t, v, s->dt, p->max_step);
    return tsim_min_forces_(t, c, NULL, e);
}

static const tsim_minimiser_type fire2_type = {"fire", sizeof(fire_state), fire2_setup, fire2_iterate, fire_step, fire_release};
static const tsim_minimiser_type fire1_type = {"fire1", sizeof(fire_state), fire1_setup, fire1_iterate, fire_step, fire_release};
const tsim_minimiser_type *const tsim_minimiser_fire = &fire2_type;
const tsim_minimiser_type *const tsim_minimiser_fire1 = &fire1_type;
