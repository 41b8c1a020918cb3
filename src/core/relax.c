/* relax — minimisation of the Hertz energy (no noise, no shear): the driver of the
 * minimisers of minimise.h (FIRE 2.0, CG, classic FIRE), its defaults and shared
 * helpers.  Used to remove the overlaps of a random placement before the active
 * dynamics starts, and for every step of athermal quasistatic shear.
 */
#include <string.h>
#include <stdlib.h>

#include "hertz.h"
#include "minimage.h"
#include "minimise.h"
#include "neighbour.h"

void tsim_relax_params_default(const tsim_tissue *t, tsim_relax_params *p)
{
    memset(p, 0, sizeof *p);
    p->max_iter = 20000;
    double R = t->Rmean, h = 0.1 * R;
    double cmin = 1e300;
    for (int a = 0; a < t->ntypes; a++)
        for (int b = 0; b < t->ntypes; b++) {
            double c = t->pair_c[a * TSIM_MAX_TYPES + b];
            if (c < cmin) cmin = c;
        }
    double Fref = tsim_hertz(cmin, h, NULL, NULL) / sqrt(2.0 / R); /* the Hertz force of two R̄ cells at h */
    p->ftol = 1e-3 * Fref;
    p->max_step = 0.05 * R;
    p->method = tsim_minimiser_fire;
}

const tsim_minimiser_type *tsim_minimiser_by_name(const char *name)
{
    const tsim_minimiser_type *const all[] = {tsim_minimiser_fire, tsim_minimiser_cg, tsim_minimiser_fire1};
    for (size_t k = 0; name && k < sizeof all / sizeof all[0]; k++)
        if (!strcmp(name, all[k]->name)) return all[k];
    return NULL;
}

const char *tsim_minimiser_name(const tsim_minimiser_type *m) { return m ? m->name : NULL; }

static int check_params(const tsim_relax_params *p, long n, tsim_err *e)
{
    const char *fn = "relax";
    if (p->max_iter < 0) return tsim_err_set(e, TSIM_EINVAL, "%s: field 'max_iter' must be >= 0, got %ld", fn, p->max_iter);
    if (!(p->ftol >= 0 && isfinite(p->ftol))) return tsim_err_set(e, TSIM_EINVAL, "%s: field 'ftol' must be >= 0 (µN), got %g", fn, p->ftol);
    if (!(p->max_step > 0 && isfinite(p->max_step))) return tsim_err_set(e, TSIM_EINVAL, "%s: field 'max_step' must be > 0 (µm), got %g", fn, p->max_step);
    if (!(p->dt >= 0 && isfinite(p->dt))) return tsim_err_set(e, TSIM_EINVAL, "%s: field 'dt' must be >= 0 (0 = cold start), got %g", fn, p->dt);
    if (p->guess && !isfinite(p->guess_scale)) return tsim_err_set(e, TSIM_EINVAL, "%s: field 'guess_scale' must be finite, got %g", fn, p->guess_scale);
    for (long k = 0; p->guess && k < 3 * n; k++)
        if (!isfinite(p->guess[k])) return tsim_err_set(e, TSIM_EINVAL, "%s: field 'guess' must be finite, got %g at entry %ld", fn, p->guess[k], k + 1);
    return TSIM_OK;
}

/* The cells at the start of a call (for the guess's undo and for p->moved). */
typedef struct start_state { double *pos, *disp; int32_t *img; long rebuilds; } start_state;

static int start_save(const tsim_tissue *t, start_state *z, int full, tsim_err *e)
{
    size_t n = (size_t)t->n;
    z->pos = malloc((4 * n + 1) * sizeof(double));
    z->disp = full ? malloc((3 * n + 1) * sizeof(double)) : NULL;
    z->img = full ? malloc((3 * n + 1) * sizeof(int32_t)) : NULL;
    if (!z->pos || (full && (!z->disp || !z->img))) return tsim_err_set(e, TSIM_ENOMEM, "relax: out of memory");
    memcpy(z->pos, t->pos, 4 * n * sizeof(double));
    if (full) {
        memcpy(z->disp, t->disp, 3 * n * sizeof(double));
        memcpy(z->img, t->img, 3 * n * sizeof(int32_t));
    }
    z->rebuilds = t->nl.rebuilds;
    return TSIM_OK;
}

static void start_free(start_state *z) { free(z->pos); free(z->disp); free(z->img); }

/* The guess: move every cell by guess_scale·guess; keep it when the energy falls,
 * else put the cells back exactly (a neighbour list built meanwhile is dropped). */
static int try_guess(tsim_tissue *t, const tsim_relax_params *p, const start_state *z, tsim_min_ctx_ *c,
                     tsim_relax_result *g, tsim_err *e)
{
    double E0, E1;
    int st = tsim_energy_ex(t, &E0, NULL, e);
    if (st) return st;
    for (int i = 0; i < t->n; i++) {
        const double *u = &p->guess[3 * i];
        double dx[3] = {p->guess_scale * u[0], p->guess_scale * u[1], p->guess_scale * u[2]};
        tsim_min_move_(t, i, dx);
    }
    if ((st = tsim_energy_ex(t, &E1, NULL, e))) return st;
    c->evals += 2;
    g->guess_energy[0] = E0;
    g->guess_energy[1] = E1;
    g->guess_kept = E1 < E0;
    if (g->guess_kept) return TSIM_OK;
    size_t n = (size_t)t->n;
    memcpy(t->pos, z->pos, 4 * n * sizeof(double));
    memcpy(t->img, z->img, 3 * n * sizeof(int32_t));
    memcpy(t->disp, z->disp, 3 * n * sizeof(double));
    if (t->nl.rebuilds != z->rebuilds) tsim_nlist_invalidate_(t);
    return TSIM_OK;
}

/* p->moved: the minimum image of end − start for every cell. */
static void moved_of(const tsim_tissue *t, const double *start, double *moved)
{
    const double delta = tsim_le_offset_(t);
    for (int i = 0; i < t->n; i++) {
        double d[3];
        for (int k = 0; k < 3; k++) d[k] = t->pos[4 * i + k] - start[4 * i + k];
        tsim_min_image_(&d[0], &d[1], &d[2], t->L, t->invL, delta);
        for (int k = 0; k < 3; k++) moved[3 * i + k] = d[k];
    }
}

int tsim_relax(tsim_tissue *t, const tsim_relax_params *p, tsim_relax_result *r, tsim_err *e)
{
    int st = check_params(p, t->n, e);
    if (st) return st;
    const tsim_minimiser_type *m = p->method ? p->method : tsim_minimiser_fire;
    start_state z = {0};
    tsim_relax_result g = {0};
    if ((p->guess || p->moved) && (st = start_save(t, &z, p->guess != NULL, e))) { start_free(&z); return st; }
    void *s = calloc(1, m->size);
    if (!s) { start_free(&z); return tsim_err_set(e, TSIM_ENOMEM, "relax: out of memory"); }
    tsim_min_ctx_ c = {0};
    if (tsim_interrupt_pending()) st = tsim_err_set(e, TSIM_EINTR, "relax: interrupted at iteration 0");
    else if (p->guess) st = try_guess(t, p, &z, &c, &g, e);
    if (!st && !(st = tsim_min_forces_(t, &c, &c.lambda, e))) st = m->setup(s, t, p, &c, e);
    while (!st && c.fmax > p->ftol && c.iter < p->max_iter && !c.stop) {
        if (tsim_interrupt_pending()) { st = tsim_err_set(e, TSIM_EINTR, "relax: interrupted at iteration %ld", c.iter); break; }
        st = m->iterate(s, t, p, &c, e);
        c.iter++;
    }
    double dt = m->step(s);
    m->release(s);
    free(s);
    if (!st && p->moved) moved_of(t, z.pos, p->moved);
    start_free(&z);
    if (r) {
        r->guess_kept = g.guess_kept;
        r->guess_energy[0] = p->guess ? g.guess_energy[0] : NAN;
        r->guess_energy[1] = p->guess ? g.guess_energy[1] : NAN;
        r->iterations = c.iter;
        r->evaluations = c.evals;
        r->max_force = c.fmax;
        r->dt = dt;
        double u = NAN;
        if (!st) st = tsim_energy_ex(t, &u, NULL, e); /* an error (out of memory), not a NaN energy */
        r->energy = st ? NAN : u;
        r->converged = (st == TSIM_OK && c.fmax <= p->ftol);
    }
    return st;
}
