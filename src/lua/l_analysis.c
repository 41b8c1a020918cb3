/* l_analysis — Lua binding of the analyses (src/analysis/analysis.h) and fits (src/analysis/fit.h):
 * tsim.analysis.* and tsim.fit.*.  Thin: argument checking (lbind), tables <-> arrays,
 * core errors raised as Lua errors.  Reference: docs/analysis.md.
 * This file registers every binding (the tables below); the bindings are by concern
 * in l_structure.c, l_dynamics.c, l_rheology.c, l_tracks.c and l_fit.c, the argument
 * helpers they share in l_analysis_args.c (all declared in l_analysis.h). */
#include "l_analysis.h"

/* ------------------------------------------------------------------ opener ---- */

static const luaL_Reg analysis_funcs[] = {
    {"d2min", l_d2min},               /* { ref, cur, cutoff, box, ... } -> per-cell D2min */
    {"histogram", l_histogram},       /* { data, bins, log, min, max } */
    {"overlap", l_overlap},           /* { d2min, cutoff } -> Q, cells used */
    {"chi4", l_chi4},                 /* { fields, cutoff } -> {Q, chi4, q, ...} */
    {"msd", l_msd},                   /* { frames, times | dt, rate, y, ... } */
    {"isf", l_isf},                   /* { frames, ..., k | r_max, mode } */
    {"tau_alpha", l_tau_alpha},       /* { t, fs, level } or (isf result[, level]) */
    {"diffusion", l_diffusion},       /* { t, msd, dim, from, to } or (msd result) */
    {"rdf", l_rdf},                   /* { pos, box, range, bins, ... } -> {r, g, ...} */
    {"bond_order", l_bond_order},     /* (t) or { pos, box, offset, k = 12 } -> {q6, Q6, q4, Q4} */
    {"yield", l_yield},               /* { strain, stress, smooth } -> {sigma_p, ...} */
    {"steady_state", l_steady_state}, /* { strain, stress, from, to, blocks } */
    {"viscosity", l_viscosity},       /* { stress, rate } -> eta */
    {"read_tracks", l_read_tracks},   /* (path) -> tracks */
    {"track_pair", l_track_pair},     /* (tracks, f0, f1) -> ref, cur, ids */
    /* rheometer analyses (issue 13; docs/analysis.md, docs/rheometer.md) */
    {"oscillatory", l_oscillatory},   /* { time, strain, stress, period, skip } -> G', G'', ... */
    {"relaxation", l_relaxation},     /* { time, stress, strain } -> G(t) */
    {"creep", l_creep_analysis},      /* { time, strain, stress } -> J(t), rate */
    {"avalanches", l_avalanches},     /* { strain, stress, energy } -> drops */
    {NULL, NULL}};
static const luaL_Reg fit_funcs[] = {
    {"line", l_fit_line},
    {"power_law", l_fit_power_law},
    {"herschel_bulkley", l_fit_hb},
    {"gaussian", l_fit_gaussian},
    {"stretched_exp", l_fit_stretched},
    {"d2min_small", l_fit_d2min_small},
    {"d2min_large", l_fit_d2min_large},
    {"gmm", l_fit_gmm},
    {NULL, NULL}};
static const luaL_Reg tracks_methods[] = {{"pair", l_track_pair}, {NULL, NULL}};

int tsimL_open_analysis(lua_State *L)
{
    tsimL_class(L, "tsim.TracksBuffer", NULL, NULL, tracks_gc);
    tsimL_class(L, "tsim.Tracks", tracks_methods, NULL, NULL);
    tsimL_module(L, "analysis", analysis_funcs);
    tsimL_module(L, "fit", fit_funcs);
    return 0;
}
