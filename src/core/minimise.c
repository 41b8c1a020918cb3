/* minimise — the helpers the minimisers share (minimise.h): force evaluation with
 * max |F_i| and the Gershgorin bound, a cell's move, the cold-start stiffness scale.
 * Kept apart from the driver (relax.c) so that no two files call each other. */
#include <math.h>

#include "minimise.h"
#include "neighbour.h"
#include "nlist_impl.h"

double tsim_min_kmax_(const tsim_tissue *t)
{
    double cmax = 0;
    for (int a = 0; a < t->ntypes; a++)
        for (int b = 0; b < t->ntypes; b++)
            if (t->pair_c[a * TSIM_MAX_TYPES + b] > cmax) cmax = t->pair_c[a * TSIM_MAX_TYPES + b];
    double R = t->Rmean;
    return 12 * 1.5 * cmax * sqrt(0.2 * R) / sqrt(2.0 / R);
}

/* lambda: from the stability number max_i dt·2·inv_alpha_i·Σ_j k_ij at
 * dt = 1/min_i inv_alpha (an upper bound on 2·max_i Σ_j k_ij: cell i weighed by its
 * mobility over the smallest one); 2·kmax when nothing touches. */
int tsim_min_forces_(tsim_tissue *t, tsim_min_ctx_ *c, double *lambda, tsim_err *e)
{
    int st = tsim_nlist_ensure_(t, e);
    if (st) return st;
    if (lambda) {
        double ia = HUGE_VAL;
        for (int i = 0; i < t->n; i++)
            if (t->inv_alpha[i] < ia) ia = t->inv_alpha[i];
        double s = tsim_forces_stab_(t, t->pos, tsim_le_offset_(t), t->force, 1.0 / ia, NULL);
        *lambda = s > 0 && isfinite(s) ? s : 2 * tsim_min_kmax_(t);
    } else
        tsim_compute_forces_(t, t->pos, tsim_le_offset_(t), t->force);
    c->evals++;
    const double *f = t->force;
    double f2max = 0;
    for (int i = 0; i < t->n; i++) {
        double s = f[3 * i] * f[3 * i] + f[3 * i + 1] * f[3 * i + 1] + f[3 * i + 2] * f[3 * i + 2];
        if (s > f2max) f2max = s;
    }
    c->fmax = sqrt(f2max);
    if (!isfinite(c->fmax)) return tsim_err_set(e, TSIM_EUNSTABLE, "relax: non-finite force at iteration %ld", c->iter);
    return TSIM_OK;
}

void tsim_min_move_(tsim_tissue *t, int i, const double dx[3])
{
    for (int c = 0; c < 3; c++) { t->pos[4 * i + c] += dx[c]; t->disp[3 * i + c] += dx[c]; }
    tsim_wrap_cell_(t, i);
}

