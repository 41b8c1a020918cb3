/* relax — FIRE minimisation of the Hertz energy, to remove the overlaps of a
 * random placement before the active dynamics starts.
 *
 * Unit masses, global FIRE mixing (Bitzek et al., PRL 97, 170201 (2006)), and a cap
 * on the move of any cell per iteration so that the huge forces of a random start
 * at high φ cannot throw cells across the box.  No noise, no shear.
 */
#include <string.h>
#include <stdlib.h>

#include "hertz.h"
#include "neighbour.h"
#include "tissue_impl.h"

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
}

int tsim_relax(tsim_tissue *t, const tsim_relax_params *p, tsim_relax_result *r, tsim_err *e)
{
    const char *fn = "relax";
    if (p->max_iter < 0) return tsim_err_set(e, TSIM_EINVAL, "%s: field 'max_iter' must be >= 0, got %ld", fn, p->max_iter);
    if (!(p->ftol >= 0 && isfinite(p->ftol))) return tsim_err_set(e, TSIM_EINVAL, "%s: field 'ftol' must be >= 0 (µN), got %g", fn, p->ftol);
    if (!(p->max_step > 0 && isfinite(p->max_step))) return tsim_err_set(e, TSIM_EINVAL, "%s: field 'max_step' must be > 0 (µm), got %g", fn, p->max_step);
    const int n = t->n;
    double *v = calloc(3 * (size_t)n, sizeof(double));
    if (!v) return tsim_err_set(e, TSIM_ENOMEM, "%s: out of memory", fn);
    /* time-step scale from the stiffest contact at h = 0.2 R̄ with ~12 contacts */
    double cmax = 0;
    for (int a = 0; a < t->ntypes; a++)
        for (int b = 0; b < t->ntypes; b++)
            if (t->pair_c[a * TSIM_MAX_TYPES + b] > cmax) cmax = t->pair_c[a * TSIM_MAX_TYPES + b];
    double R = t->Rmean, kmax = 12 * 1.5 * cmax * sqrt(0.2 * R) / sqrt(2.0 / R);
    const double dt0 = 0.1 / sqrt(kmax), dtmax = 1.0 / sqrt(kmax);
    double dtf = dt0, alpha = 0.1;
    int npos = 0, st = TSIM_OK;
    long it;
    double fmax = 0;
    for (it = 0; it <= p->max_iter; it++) {
        if (tsim_interrupt_pending()) { st = tsim_err_set(e, TSIM_EINTR, "%s: interrupted at iteration %ld", fn, it); break; }
        if ((st = tsim_nlist_ensure_(t, e))) break;
        tsim_compute_forces_(t, t->pos, tsim_le_offset_(t), t->force);
        const double *f = t->force;
        double P = 0, vv = 0, ff = 0, f2max = 0;
        for (int i = 0; i < 3 * n; i++) { P += f[i] * v[i]; vv += v[i] * v[i]; ff += f[i] * f[i]; }
        for (int i = 0; i < n; i++) {
            double s = f[3 * i] * f[3 * i] + f[3 * i + 1] * f[3 * i + 1] + f[3 * i + 2] * f[3 * i + 2];
            if (s > f2max) f2max = s;
        }
        fmax = sqrt(f2max);
        if (!isfinite(fmax)) { st = tsim_err_set(e, TSIM_EUNSTABLE, "%s: non-finite force at iteration %ld", fn, it); break; }
        if (fmax <= p->ftol || it == p->max_iter) break;
        if (P > 0) {
            double mix = ff > 0 ? alpha * sqrt(vv / ff) : 0;
            for (int i = 0; i < 3 * n; i++) v[i] = (1 - alpha) * v[i] + mix * f[i];
            if (++npos > 5) { dtf = fmin(dtf * 1.1, dtmax); alpha *= 0.99; }
        } else {
            memset(v, 0, 3 * (size_t)n * sizeof(double));
            dtf *= 0.5;
            alpha = 0.1;
            npos = 0;
        }
        for (int i = 0; i < n; i++) {
            double dx[3];
            for (int c = 0; c < 3; c++) { v[3 * i + c] += f[3 * i + c] * dtf; dx[c] = v[3 * i + c] * dtf; }
            double d = sqrt(dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2]);
            if (d > p->max_step) {
                double sc = p->max_step / d;
                for (int c = 0; c < 3; c++) { dx[c] *= sc; v[3 * i + c] *= sc; }
            }
            for (int c = 0; c < 3; c++) { t->pos[4 * i + c] += dx[c]; t->disp[3 * i + c] += dx[c]; }
            tsim_wrap_cell_(t, i);
        }
    }
    free(v);
    if (r) {
        r->iterations = it;
        r->max_force = fmax;
        r->energy = st ? NAN : tsim_energy(t);
        r->converged = (st == TSIM_OK && fmax <= p->ftol);
    }
    return st;
}
