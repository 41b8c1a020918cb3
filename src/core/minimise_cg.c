/* minimise_cg — Polak–Ribière conjugate gradients on the Hertz energy (LAMMPS's
 * min_style cg is the reference).
 *
 * Direction h = F + β h_old with β = max(0, F·(F − F_old)/(F_old·F_old)) (PR+);
 * restart h = F when β <= 0, when h is no descent direction (F·h <= 0), every 3n
 * iterations, and after a line search that could not move.  The line search on
 * E(α) = E(x + α h) keeps a best point (α_c, E_c, E'_c) and accepts a trial only
 * if it does not raise the energy: E_t <= E_c, or — when the difference is within
 * the round-off of the sum (1e-13·|E_c|) — if the trapezoid estimate from the
 * directional derivatives, (α_t − α_c)(E'_c + E'_t)/2, is not positive.  Trials:
 * the last accepted step length first, then secant steps on E'(α) (extrapolated
 * at most 4× while E' < 0, safeguarded inside a bracket once E' > 0 is met), and a
 * quadratic fit of the energy after a rejected trial.  It ends when |E'_c| <=
 * 0.1·|E'(0)| (a Wolfe curvature condition), at the largest step (no cell moves
 * more than max_step), or after 10 trials.  Each trial costs one force and one
 * energy evaluation.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "minimise.h"

typedef struct cg_state {
    double *h, *fold, *fbest; /* direction, the forces at the line search's start, at its best point */
    double alpha;             /* the last accepted step length (µm/µN)                               */
    double E;                 /* energy of the current point (valid when haveE)                       */
    int haveE, restart;
    long since_restart;
} cg_state;

void (*tsim_min_trace_)(tsim_tissue *t, long iter, int trial, double alpha, double E, int accepted) = NULL;

static int cg_setup(void *sv, tsim_tissue *t, const tsim_relax_params *p, const tsim_min_ctx_ *c, tsim_err *e)
{
    cg_state *s = sv;
    size_t n3 = 3 * (size_t)t->n + 1;
    s->h = malloc(n3 * sizeof(double));
    s->fold = malloc(n3 * sizeof(double));
    s->fbest = malloc(n3 * sizeof(double));
    if (!s->h || !s->fold || !s->fbest) return tsim_err_set(e, TSIM_ENOMEM, "relax: out of memory");
    s->alpha = p->dt > 0 ? p->dt : 1.0 / c->lambda;
    s->restart = 1;
    return TSIM_OK;
}

static double cg_step(const void *s) { return ((const cg_state *)s)->alpha; }
static void cg_release(void *sv)
{
    cg_state *s = sv;
    free(s->h);
    free(s->fold);
    free(s->fbest);
}

static double dot(const double *a, const double *b, int n)
{
    double d = 0;
    for (int i = 0; i < n; i++) d += a[i] * b[i];
    return d;
}

/* Move every cell by da·h. */
static void move_along(tsim_tissue *t, const double *h, double da)
{
    for (int i = 0; i < t->n; i++) {
        double dx[3] = {da * h[3 * i], da * h[3 * i + 1], da * h[3 * i + 2]};
        tsim_min_move_(t, i, dx);
    }
}

/* The largest α with no cell moving more than max_step. */
static double alpha_limit(const double *h, int n, double max_step)
{
    double m2 = 0;
    for (int i = 0; i < n; i++) {
        double s = h[3 * i] * h[3 * i] + h[3 * i + 1] * h[3 * i + 1] + h[3 * i + 2] * h[3 * i + 2];
        if (s > m2) m2 = s;
    }
    return m2 > 0 ? max_step / sqrt(m2) : 0;
}

typedef struct ls_pt { double a, E, d; } ls_pt; /* step length, energy, E'(α) */

/* The next trial: a quadratic fit after a rejection, a safeguarded secant inside a
 * bracket [lo, hi], or an extrapolation (at most 4×) while E' < 0. */
static double next_trial(ls_pt cur, ls_pt lo, ls_pt hi, int have_hi, ls_pt rej, int rejected, double amax)
{
    if (rejected) {
        double D = rej.a - cur.a, den = 2 * (rej.E - cur.E - cur.d * D);
        double a = den > 0 ? cur.a - cur.d * D * D / den : cur.a + 0.5 * D;
        double f = (a - cur.a) / D;
        if (!(f >= 0.1)) f = 0.1;
        if (f > 0.5) f = 0.5;
        return cur.a + f * D;
    }
    if (have_hi) {
        double w = hi.a - lo.a, a = lo.a + 0.5 * w;
        if (isfinite(hi.d) && hi.d > lo.d) a = lo.a - lo.d * w / (hi.d - lo.d);
        if (!(a >= lo.a + 0.1 * w)) a = lo.a + 0.1 * w;
        if (a > hi.a - 0.1 * w) a = hi.a - 0.1 * w;
        return a;
    }
    return fmin(amax, 4 * lo.a);
}

/* One line search along s->h from the current point (its energy s->E, forces in
 * t->force); ends at the best point with its forces.  Returns 1 if it moved. */
static int line_search(cg_state *s, tsim_tissue *t, const tsim_relax_params *p, tsim_min_ctx_ *c, tsim_err *e, int *st)
{
    const int n3 = 3 * t->n;
    const double d0 = -dot(t->force, s->h, n3), amax = alpha_limit(s->h, t->n, p->max_step);
    ls_pt cur = {0, s->E, d0}, lo = cur, hi = cur, rej = cur;
    int have_hi = 0, rejected = 0, moved = 0;
    double fbest_max = c->fmax;
    memcpy(s->fbest, t->force, (size_t)n3 * sizeof(double));
    double at = fmin(s->alpha, amax), prev_lo_a = 0, prev_lo_d = d0;
    for (int k = 0; k < 10 && at > 0; k++) {
        move_along(t, s->h, at - cur.a);
        if ((*st = tsim_min_forces_(t, c, NULL, e))) return moved;
        double E;
        if ((*st = tsim_energy_ex(t, &E, NULL, e))) return moved;
        ls_pt tr = {at, E, -dot(t->force, s->h, n3)};
        int ok = tr.E <= cur.E || (tr.E - cur.E <= 1e-13 * fabs(cur.E) && (tr.a - cur.a) * (cur.d + tr.d) <= 0);
        if (tsim_min_trace_) tsim_min_trace_(t, c->iter, k, tr.a, tr.E, ok);
        rejected = !ok;
        if (ok) {
            cur = tr;
            moved = 1;
            fbest_max = c->fmax;
            memcpy(s->fbest, t->force, (size_t)n3 * sizeof(double));
            if (fabs(tr.d) <= 0.1 * fabs(d0)) break;
        } else {
            rej = tr;
            move_along(t, s->h, cur.a - tr.a);
            memcpy(t->force, s->fbest, (size_t)n3 * sizeof(double));
            c->fmax = fbest_max;
        }
        if (!ok || tr.d >= 0) { if (!have_hi || tr.a < hi.a) hi = tr; have_hi = 1; if (!ok) hi.d = NAN; }
        else if (tr.a > lo.a) { prev_lo_a = lo.a; prev_lo_d = lo.d; lo = tr; }
        if (ok && tr.d < 0 && tr.a >= amax) break;
        if (!have_hi && !rejected && lo.d > prev_lo_d) /* secant extrapolation, 1.1×..4× */
            at = fmin(amax, fmin(4 * lo.a, fmax(1.1 * lo.a, lo.a - lo.d * (lo.a - prev_lo_a) / (lo.d - prev_lo_d))));
        else
            at = next_trial(cur, lo, hi, have_hi, rej, rejected, amax);
        if (have_hi && hi.a - lo.a <= 1e-12 * hi.a) break;
    }
    s->E = cur.E;
    if (moved) s->alpha = cur.a;
    return moved;
}

/* The next direction: PR+ with the restarts listed at the top of the file. */
static void new_direction(cg_state *s, const double *f, int n3)
{
    double ff_old = dot(s->fold, s->fold, n3);
    double beta = ff_old > 0 ? (dot(f, f, n3) - dot(f, s->fold, n3)) / ff_old : 0;
    s->since_restart++;
    if (!(beta > 0) || s->since_restart >= n3) s->restart = 1;
    else {
        for (int i = 0; i < n3; i++) s->h[i] = f[i] + beta * s->h[i];
        if (!(dot(f, s->h, n3) > 0)) s->restart = 1;
    }
}

static int cg_iterate(void *sv, tsim_tissue *t, const tsim_relax_params *p, tsim_min_ctx_ *c, tsim_err *e)
{
    cg_state *s = sv;
    const int n3 = 3 * t->n;
    if (!s->haveE) {
        int st = tsim_energy_ex(t, &s->E, NULL, e);
        if (st) return st;
        s->haveE = 1;
        if (!isfinite(s->E)) return tsim_err_set(e, TSIM_EUNSTABLE, "relax: non-finite energy at iteration %ld", c->iter);
    }
    int sd = s->restart;
    if (sd) {
        memcpy(s->h, t->force, (size_t)n3 * sizeof(double));
        s->restart = 0;
        s->since_restart = 0;
    }
    memcpy(s->fold, t->force, (size_t)n3 * sizeof(double));
    int st = TSIM_OK;
    if (!line_search(s, t, p, c, e, &st)) {
        if (st) return st;
        if (sd) c->stop = 1; /* not even the steepest descent lowers the energy: round-off */
        s->restart = 1;
        s->alpha *= 1e-3;
        return TSIM_OK;
    }
    if (st) return st;
    new_direction(s, t->force, n3);
    return TSIM_OK;
}

static const tsim_minimiser_type cg_type = {"cg", sizeof(cg_state), cg_setup, cg_iterate, cg_step, cg_release};
const tsim_minimiser_type *const tsim_minimiser_cg = &cg_type;
