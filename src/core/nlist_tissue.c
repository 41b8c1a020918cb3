/* nlist_tissue — the neighbour list of a tissue: fills the list's narrow input
 * (neighbour.h) from the tissue and decides when to rebuild.  The only file that
 * knows both the tissue's layout and the list's entry points. */
#include <math.h>

#include "neighbour.h"
#include "tissue_impl.h"

static tsim_nl_input input_of(tsim_tissue *t)
{
    tsim_nl_input in = {t->n, t->L, t->invL, t->Rmax, t->strain, tsim_le_offset_(t), t->pos, t->species,
                        t->pair_c, t->inv_alpha, t->disp};
    return in;
}

int tsim_nlist_needs_rebuild_(const tsim_tissue *t, double extra)
{
    if (!t->nl.valid) return 1;
    if (t->nl.mode == TSIM_NL_MULTI_IMAGE) return 0;
    return tsim_nlist_stale_(&t->nl, t->strain, tsim_nlist_max_disp2_(t->disp, t->n), extra);
}

int tsim_nlist_ensure_(tsim_tissue *t, tsim_err *e)
{
    if (!tsim_nlist_needs_rebuild_(t, 0.0)) return TSIM_OK;
    const tsim_nl_input in = input_of(t);
    return tsim_nlist_build_(&t->nl, &in, 0.0, e);
}

int tsim_nlist_ensure_known_(tsim_tissue *t, double maxd2, tsim_err *e)
{
    if (!tsim_nlist_stale_(&t->nl, t->strain, maxd2, 0.0)) return TSIM_OK;
    const tsim_nl_input in = input_of(t);
    return tsim_nlist_build_(&t->nl, &in, 0.0, e);
}

int tsim_nlist_resume_(tsim_tissue *t, tsim_err *e)
{
    const double m2 = tsim_nlist_max_disp2_(t->disp, t->n);
    const double rc = 2 * t->Rmax + t->nl.skin;
    const double expand = 2 * sqrt(m2) + fabs(t->strain - t->nl.strain_at_build) * rc + 1e-9 * rc;
    const tsim_nl_input in = input_of(t);
    return tsim_nlist_build_(&t->nl, &in, expand, e);
}

void tsim_nlist_invalidate_(tsim_tissue *t) { t->nl.valid = 0; }

void tsim_nlist_info_get(const tsim_tissue *t, tsim_nlist_info *info)
{
    info->pairs = t->nl.d && t->nl.mode != TSIM_NL_MULTI_IMAGE ? t->nl.pairs : 0;
    info->rebuilds = t->nl.rebuilds;
    info->skin = t->nl.skin;
    info->cutoff = 2 * t->Rmax + t->nl.skin;
    info->mode = (int)t->nl.mode;
}
