/* tissue_state — a tissue's saved state for checkpoints (tissue_state.h): the
 * scalars out and back in, the arrays by pointer, and everything derived from
 * them rebuilt after a restore. */
#include <stdlib.h>

#include "neighbour.h"
#include "tissue_impl.h"

void tsim_state_get_(const tsim_tissue *t, tsim_state_ *s)
{
    tsim_tissue *m = (tsim_tissue *)t; /* the pointers are only read when writing */
    s->n = t->n;
    s->ntypes = t->ntypes;
    s->L = t->L;
    s->strain = t->strain;
    s->time = t->time;
    s->step = t->step;
    s->seed = t->seed;
    s->skin = t->nl.skin;
    s->strain_at_build = t->nl.strain_at_build;
    s->nl_valid = t->nl.valid;
    s->sub_m = t->sub_m;
    s->sub_policy = t->sub_policy;
    s->sub_valid = t->sub_valid;
    s->has_orient = t->orient != NULL;
    s->sub_dt = t->sub_dt;
    s->sub_limit = t->sub_limit;
    s->rebuilds = t->nl.rebuilds;
    s->types = m->types;
    s->pos = m->pos;
    s->img = m->img;
    s->species = m->species;
    s->disp = m->disp;
    s->orient = m->orient;
}

int tsim_state_orient_(tsim_tissue *t, tsim_state_ *s, tsim_err *e)
{
    if (!t->orient) t->orient = calloc(3 * (size_t)t->n, sizeof(double));
    s->orient = t->orient;
    return t->orient ? TSIM_OK : tsim_err_set(e, TSIM_ENOMEM, "tsim_state_orient_: out of memory");
}

static int check_state(const tsim_tissue *t, const tsim_state_ *s, const char *fn, tsim_err *e)
{
    if (s->n != t->n || s->ntypes < 1 || s->ntypes > TSIM_MAX_TYPES)
        return tsim_err_set(e, TSIM_EIO, "%s: bad cell count %d or type count %d", fn, s->n, s->ntypes);
    if (!(isfinite(s->L) && s->L > 0) || !isfinite(s->strain) || !(isfinite(s->skin) && s->skin >= 0))
        return tsim_err_set(e, TSIM_EIO, "%s: bad box %g µm, strain %g or skin %g µm", fn, s->L, s->strain,
                            s->skin);
    if (s->sub_m < 0) return tsim_err_set(e, TSIM_EIO, "%s: bad sub-step count %d", fn, s->sub_m);
    for (int k = 0; k < s->ntypes; k++)
        if (tsim_celltype_check(&t->types[k], fn, e)) return TSIM_EIO;
    for (int i = 0; i < t->n; i++)
        if (t->species[i] >= s->ntypes) return tsim_err_set(e, TSIM_EIO, "%s: bad species", fn);
    return TSIM_OK;
}

int tsim_state_put_(tsim_tissue *t, const tsim_state_ *s, const char *fn, tsim_err *e)
{
    if (check_state(t, s, fn, e)) return TSIM_EIO;
    t->ntypes = s->ntypes;
    t->L = s->L;
    t->invL = 1.0 / t->L;
    t->strain = s->strain;
    t->time = s->time;
    t->step = (long)s->step;
    t->seed = s->seed;
    t->nl.skin = s->skin;
    t->nl.strain_at_build = s->strain_at_build;
    t->sub_m = s->sub_m;
    t->sub_dt = s->sub_dt;
    t->sub_limit = s->sub_limit;
    t->sub_policy = s->sub_policy;
    t->sub_valid = s->sub_valid;
    t->nl.rebuilds = (long)s->rebuilds;
    tsim_refresh_pair_table_(t);
    tsim_refresh_radius_stats_(t);
    tsim_refresh_friction_(t);
    return s->nl_valid ? tsim_nlist_resume_(t, e) : TSIM_OK;
}
