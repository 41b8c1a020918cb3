/* relax — minimisation of the Hertz energy (no noise, no shear): the driver of the
 * minimisers of minimise.h (FIRE 2.0, CG, classic FIRE), its defaults and shared
 * helpers.  Used to remove the overlaps of a random placement before the active
 * dynamics starts, and for every step of athermal quasistatic shear.
 */
#include <string.h>
#include <stdlib.h>

#include "hertz.h"
#include "minimise.h"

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

static int check_params(const tsim_relax_params *p, tsim_err *e)
{
    const char *fn = "relax";
    if (p->max_iter < 0) return tsim_err_set(e, TSIM_EINVAL, "%s: field 'max_iter' must be >= 0, got %ld", fn, p->max_iter);
    if (!(p->ftol >= 0 && isfinite(p->ftol))) return tsim_err_set(e, TSIM_EINVAL, "%s: field 'ftol' must be >= 0 (µN), got %g", fn, p->ftol);
    if (!(p->max_step > 0 && isfinite(p->max_step))) return tsim_err_set(e, TSIM_EINVAL, "%s: field 'max_step' must be > 0 (µm), got %g", fn, p->max_step);
    if (!(p->dt >= 0 && isfinite(p->dt))) return tsim_err_set(e, TSIM_EINVAL, "%s: field 'dt' must be >= 0 (0 = cold start), got %g", fn, p->dt);
    return TSIM_OK;
}

int tsim_relax(tsim_tissue *t, const tsim_relax_params *p, tsim_relax_result *r, tsim_err *e)
{
    int st = check_params(p, e);
    if (st) return st;
    const tsim_minimiser_type *m = p->method ? p->method : tsim_minimiser_fire;
    void *s = calloc(1, m->size);
    if (!s) return tsim_err_set(e, TSIM_ENOMEM, "relax: out of memory");
    tsim_min_ctx_ c = {0};
    if (tsim_interrupt_pending()) st = tsim_err_set(e, TSIM_EINTR, "relax: interrupted at iteration 0");
    else if (!(st = tsim_min_forces_(t, &c, &c.lambda, e))) st = m->setup(s, t, p, &c, e);
    while (!st && c.fmax > p->ftol && c.iter < p->max_iter && !c.stop) {
        if (tsim_interrupt_pending()) { st = tsim_err_set(e, TSIM_EINTR, "relax: interrupted at iteration %ld", c.iter); break; }
        st = m->iterate(s, t, p, &c, e);
        c.iter++;
    }
    double dt = m->step(s);
    m->release(s);
    free(s);
    if (r) {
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
