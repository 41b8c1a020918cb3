/* l_rheology — tsim.analysis.yield, steady_state, viscosity and the rheometer
 * analyses (issue 13): oscillatory, relaxation, creep, avalanches.  Thin: fields ->
 * arrays, the core in src/analysis, results -> tables.  Registered by l_analysis.c.
 * Reference: docs/analysis.md, docs/rheometer.md. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "l_analysis.h"

/* ------------------------------------------------------------- rheology ---- */

int l_yield(lua_State *L)
{
    const char *fn = "tsim.analysis.yield";
    static const char *const keys[] = {"strain", "stress", "smooth", NULL};
    tsimL_check_fields(L, 1, fn, keys);
    size_t n, n2;
    double *g = tsimL_field_numarray(L, 1, fn, "strain", TSIML_REQUIRED, 1, &n);
    double *s = tsimL_field_numarray(L, 1, fn, "stress", TSIML_REQUIRED, 1, &n2);
    same_len(L, fn, "stress", n2, "strain", n);
    long long w = tsimL_get_int(L, 1, fn, "smooth", 1, 1, 1000001, 0);
    if (w % 2 == 0) tsimL_field_error(L, fn, "smooth", "must be an odd number of samples (1 = none), got %lld", w);
    double *sm = lua_newuserdatauv(L, n * sizeof(double), 0), sp, gp;
    size_t idx;
    tsim_err e = {0};
    if (tsim_yield(g, s, n, (size_t)w, &sp, &gp, &idx, sm, &e)) return tsimL_core_error(L, fn, e.code, e.msg);
    lua_createtable(L, 0, 5);
    tsimL_set_num(L, "sigma_p", sp);
    tsimL_set_num(L, "strain_p", gp);
    tsimL_set_int(L, "index", (long long)idx + 1);
    tsimL_set_int(L, "smooth", w);
    tsimL_push_numarray(L, sm, n);
    lua_setfield(L, -2, "smoothed");
    return 1;
}

int l_steady_state(lua_State *L)
{
    const char *fn = "tsim.analysis.steady_state";
    static const char *const keys[] = {"strain", "stress", "from", "to", "blocks", NULL};
    tsimL_check_fields(L, 1, fn, keys);
    size_t n, n2;
    double *g = tsimL_field_numarray(L, 1, fn, "strain", TSIML_REQUIRED, 1, &n);
    double *s = tsimL_field_numarray(L, 1, fn, "stress", TSIML_REQUIRED, 1, &n2);
    same_len(L, fn, "stress", n2, "strain", n);
    double lo = tsimL_get_num(L, 1, fn, "from", NAN, -HUGE_VAL, HUGE_VAL, 0);
    double hi = tsimL_get_num(L, 1, fn, "to", NAN, -HUGE_VAL, HUGE_VAL, 0);
    size_t nb = (size_t)tsimL_get_int(L, 1, fn, "blocks", 5, 2, 1000000, 0);
    tsim_steady st;
    tsim_err e = {0};
    if (tsim_steady_state(g, s, n, lo, hi, nb, &st, &e)) return tsimL_core_error(L, fn, e.code, e.msg);
    lua_createtable(L, 0, 7);
    tsimL_set_num(L, "mean", st.mean);
    tsimL_set_num(L, "sd", st.sd);
    tsimL_set_num(L, "sem", st.sem);
    tsimL_set_num(L, "sem_block", st.sem_block);
    tsimL_set_int(L, "n", (long long)st.n);
    tsimL_set_num(L, "from", st.x_lo);
    tsimL_set_num(L, "to", st.x_hi);
    return 1;
}

int l_viscosity(lua_State *L)
{
    const char *fn = "tsim.analysis.viscosity";
    static const char *const keys[] = {"stress", "rate", NULL};
    tsimL_check_fields(L, 1, fn, keys);
    double rate = tsimL_get_num(L, 1, fn, "rate", 0, 0, HUGE_VAL, TSIML_REQUIRED | TSIML_LO_OPEN);
    int t = lua_getfield(L, 1, "stress");
    lua_pop(L, 1);
    if (t == LUA_TNUMBER) {
        double s = tsimL_get_num(L, 1, fn, "stress", 0, -HUGE_VAL, HUGE_VAL, 0);
        lua_pushnumber(L, s / rate);
        return 1;
    }
    size_t n;
    double *s = tsimL_field_numarray(L, 1, fn, "stress", TSIML_REQUIRED, 1, &n);
    double *eta = lua_newuserdatauv(L, n * sizeof(double), 0);
    tsim_err e = {0};
    if (tsim_viscosity(s, n, rate, eta, &e)) return tsimL_core_error(L, fn, e.code, e.msg);
    tsimL_push_numarray(L, eta, n);
    return 1;
}

/* ============================================================================
 * Rheometer analyses (issue 13): oscillatory, relaxation, creep, avalanches.
 * Thin: fields -> arrays, the core in src/analysis/{oscillatory,relaxation,creep,
 * avalanches}.c, results -> tables.  Reference: docs/analysis.md.
 * ========================================================================== */

/* t[n] for n = 1, 3, 5, 7 (odd harmonics); NaN entries (harmonic not fitted) left out */
static void push_odd(lua_State *L, const double *v)
{
    lua_createtable(L, 0, TSIM_OSC_NODD);
    for (int q = 0; q < TSIM_OSC_NODD; q++)
        if (!isnan(v[q])) {
            lua_pushnumber(L, v[q]);
            lua_rawseti(L, -2, 2 * q + 1);
        }
}

/* t[n] for n = 2, 4 (even harmonics); NaN entries left out */
static void push_even(lua_State *L, const double *v)
{
    lua_createtable(L, 0, 2);
    for (int q = 0; q < 2; q++)
        if (!isnan(v[q])) {
            lua_pushnumber(L, v[q]);
            lua_rawseti(L, -2, 2 * q + 2);
        }
}

static void push_osc_cycle(lua_State *L, const tsim_osc_cycle *c, int per_cycle)
{
    lua_createtable(L, 0, 20);
    tsimL_set_num(L, "storage", c->storage);
    tsimL_set_num(L, "loss", c->loss);
    tsimL_set_num(L, "modulus", c->modulus);
    tsimL_set_num(L, "tan_delta", c->tan_delta);
    tsimL_set_num(L, "amplitude", c->amplitude);
    push_odd(L, c->harmonics);
    lua_pushnil(L);
    lua_rawseti(L, -2, 1); /* I_1/I_1 = 1 is not reported */
    lua_setfield(L, -2, "harmonics");
    push_odd(L, c->e);
    lua_setfield(L, -2, "e");
    push_odd(L, c->v);
    lua_setfield(L, -2, "v");
    push_odd(L, c->Gp);
    lua_setfield(L, -2, "storage_n");
    push_odd(L, c->Gpp);
    lua_setfield(L, -2, "loss_n");
    push_even(L, c->Gp_even);
    lua_setfield(L, -2, "storage_even");
    push_even(L, c->Gpp_even);
    lua_setfield(L, -2, "loss_even");
    tsimL_set_num(L, "GM", c->GM);
    tsimL_set_num(L, "GL", c->GL);
    tsimL_set_num(L, "etaM", c->etaM);
    tsimL_set_num(L, "etaL", c->etaL);
    if (per_cycle) {
        tsimL_set_num(L, "start", c->start);
        tsimL_set_num(L, "phase", c->phase);
        tsimL_set_int(L, "samples", (long long)c->samples);
    }
}

/* the noise floor, resolved[n] and the per-cycle trend */
static void push_osc_quality(lua_State *L, const tsim_osc *r)
{
    lua_createtable(L, 0, 2);
    for (int q = 0; q < 2; q++)
        if (!isnan(r->even[q])) {
            lua_pushnumber(L, r->even[q]);
            lua_rawseti(L, -2, 2 * q + 2);
        }
    lua_setfield(L, -2, "even");
    tsimL_set_num(L, "floor", r->floor);
    lua_createtable(L, 0, 3);
    for (int q = 1; q < TSIM_OSC_NODD; q++)
        if (!isnan(r->mean.harmonics[q])) {
            lua_pushboolean(L, r->resolved[q]);
            lua_rawseti(L, -2, 2 * q + 1);
        }
    lua_setfield(L, -2, "resolved");
    lua_createtable(L, 0, 5);
    tsimL_set_num(L, "storage", r->trend[0]);
    tsimL_set_num(L, "storage_se", r->trend_se[0]);
    tsimL_set_num(L, "loss", r->trend[1]);
    tsimL_set_num(L, "loss_se", r->trend_se[1]);
    tsimL_set_bool(L, "drifting", r->drifting);
    lua_setfield(L, -2, "trend");
}

int l_oscillatory(lua_State *L)
{
    const char *fn = "tsim.analysis.oscillatory";
    static const char *const keys[] = {"time", "strain", "stress", "period", "skip", "start", "detrend", NULL};
    tsimL_check_fields(L, 1, fn, keys);
    size_t n, n2, n3;
    double *t = tsimL_field_numarray(L, 1, fn, "time", TSIML_REQUIRED, 1, &n);
    double *g = tsimL_field_numarray(L, 1, fn, "strain", TSIML_REQUIRED, 1, &n2);
    double *s = tsimL_field_numarray(L, 1, fn, "stress", TSIML_REQUIRED, 1, &n3);
    same_len(L, fn, "strain", n2, "time", n);
    same_len(L, fn, "stress", n3, "time", n);
    tsim_osc_opts o;
    tsim_osc_opts_init(&o);
    o.period = tsimL_get_num(L, 1, fn, "period", 0, 0, HUGE_VAL, TSIML_REQUIRED | TSIML_LO_OPEN);
    o.skip = tsimL_get_num(L, 1, fn, "skip", 1, 0, HUGE_VAL, 0);
    o.start = tsimL_get_num(L, 1, fn, "start", NAN, -HUGE_VAL, HUGE_VAL, 0);
    o.detrend = tsimL_get_bool(L, 1, fn, "detrend", 0);
    size_t K = tsim_oscillatory_count(t, n, &o);
    tsim_osc_cycle *cyc = lua_newuserdatauv(L, (K ? K : 1) * sizeof *cyc, 0);
    tsim_osc r;
    tsim_err e;
    if (tsim_oscillatory(t, g, s, n, &o, &r, cyc, &e)) return tsimL_core_error(L, fn, TSIM_EINVAL, e.msg);
    push_osc_cycle(L, &r.mean, 0);
    push_osc_cycle(L, &r.se, 0);
    lua_setfield(L, -2, "se");
    lua_createtable(L, (int)r.ncycles, 0);
    for (size_t k = 0; k < r.ncycles; k++) {
        push_osc_cycle(L, &cyc[k], 1);
        lua_rawseti(L, -2, (lua_Integer)k + 1);
    }
    lua_setfield(L, -2, "per_cycle");
    push_osc_quality(L, &r);
    tsimL_set_int(L, "cycles", (long long)r.ncycles);
    tsimL_set_int(L, "nharm", r.nharm);
    tsimL_set_num(L, "omega", r.omega);
    tsimL_set_num(L, "period", o.period);
    tsimL_set_num(L, "skip", o.skip);
    tsimL_set_str(L, "kind", "oscillatory");
    return 1;
}

/* a field that is a number or an array of n numbers: returns the array (or NULL and *num) */
static double *num_or_array(lua_State *L, const char *fn, const char *field, size_t n, double *num)
{
    int ty = lua_getfield(L, 1, field);
    lua_pop(L, 1);
    if (ty == LUA_TNUMBER) {
        *num = tsimL_get_num(L, 1, fn, field, 0, -HUGE_VAL, HUGE_VAL, 0);
        return NULL;
    }
    size_t m;
    double *v = tsimL_field_numarray(L, 1, fn, field, TSIML_REQUIRED, 1, &m);
    same_len(L, fn, field, m, "time", n);
    return v;
}

/* the pre-step stress: field `pre` (a series before the step) or `stress_pre` (a number) */
static void relaxation_pre(lua_State *L, const char *fn, double *m, double *se, double *sd)
{
    *m = 0, *se = *sd = NAN;
    size_t np;
    double *pre = tsimL_field_numarray(L, 1, fn, "pre", 0, 1, &np);
    tsim_err e;
    if (pre) {
        if (tsim_relaxation_baseline(pre, np, m, se, sd, &e)) tsimL_core_error(L, fn, TSIM_EINVAL, e.msg);
    } else {
        *m = tsimL_get_num(L, 1, fn, "stress_pre", 0, -HUGE_VAL, HUGE_VAL, 0);
    }
}

int l_relaxation(lua_State *L)
{
    const char *fn = "tsim.analysis.relaxation";
    static const char *const keys[] = {"time", "stress", "strain", "pre", "stress_pre", NULL};
    tsimL_check_fields(L, 1, fn, keys);
    size_t n, n2;
    double *t = tsimL_field_numarray(L, 1, fn, "time", TSIML_REQUIRED, 1, &n);
    double *s = tsimL_field_numarray(L, 1, fn, "stress", TSIML_REQUIRED, 1, &n2);
    same_len(L, fn, "stress", n2, "time", n);
    double g0 = NAN, pm, pse, psd;
    double *g = num_or_array(L, fn, "strain", n, &g0);
    relaxation_pre(L, fn, &pm, &pse, &psd);
    double *G = lua_newuserdatauv(L, 2 * n * sizeof(double), 0), *Gse = G + n, tau;
    tsim_err e;
    if (tsim_relaxation(t, s, g, g0, n, pm, G, &tau, &e)) return tsimL_core_error(L, fn, TSIM_EINVAL, e.msg);
    tsim_relaxation_se(g, g0, n, psd, pse, Gse);
    lua_createtable(L, 0, 9);
    tsimL_push_numarray(L, t, n);
    lua_setfield(L, -2, "t");
    tsimL_push_numarray(L, G, n);
    lua_setfield(L, -2, "G");
    tsimL_push_numarray(L, Gse, n);
    lua_setfield(L, -2, "G_se");
    tsimL_set_num(L, "G0", G[0]);
    tsimL_set_num(L, "G0_se", Gse[0]);
    tsimL_set_num(L, "stress_pre", pm);
    tsimL_set_num(L, "stress_pre_se", pse);
    if (!isnan(tau)) tsimL_set_num(L, "tau_e", tau);
    tsimL_set_str(L, "kind", "relaxation");
    return 1;
}

int l_creep_analysis(lua_State *L)
{
    const char *fn = "tsim.analysis.creep";
    static const char *const keys[] = {"time", "strain", "stress", "from", "to", NULL};
    tsimL_check_fields(L, 1, fn, keys);
    size_t n, n2;
    double *t = tsimL_field_numarray(L, 1, fn, "time", TSIML_REQUIRED, 2, &n);
    double *g = tsimL_field_numarray(L, 1, fn, "strain", TSIML_REQUIRED, 2, &n2);
    same_len(L, fn, "strain", n2, "time", n);
    double s0 = NAN;
    double *s = num_or_array(L, fn, "stress", n, &s0);
    double lo = tsimL_get_num(L, 1, fn, "from", NAN, -HUGE_VAL, HUGE_VAL, 0);
    double hi = tsimL_get_num(L, 1, fn, "to", NAN, -HUGE_VAL, HUGE_VAL, 0);
    double *J = lua_newuserdatauv(L, n * sizeof(double), 0);
    tsim_creep c;
    tsim_err e;
    if (tsim_creep_analysis(t, g, s, s0, n, lo, hi, J, &c, &e)) return tsimL_core_error(L, fn, TSIM_EINVAL, e.msg);
    lua_createtable(L, 0, 9);
    tsimL_push_numarray(L, t, n);
    lua_setfield(L, -2, "t");
    tsimL_push_numarray(L, J, n);
    lua_setfield(L, -2, "J");
    tsimL_set_num(L, "stress", c.stress);
    tsimL_set_num(L, "rate", c.rate);
    tsimL_set_num(L, "rate_se", c.rate_se);
    tsimL_set_num(L, "viscosity", c.viscosity);
    tsimL_set_num(L, "from", c.from);
    tsimL_set_num(L, "to", c.to);
    tsimL_set_int(L, "npoints", (long long)c.nfit);
    tsimL_set_int(L, "blocks", (long long)c.blocks);
    tsimL_set_str(L, "kind", "creep");
    return 1;
}

int l_avalanches(lua_State *L)
{
    const char *fn = "tsim.analysis.avalanches";
    static const char *const keys[] = {"strain", "stress", "energy", "min_size", NULL};
    tsimL_check_fields(L, 1, fn, keys);
    size_t n, n2, n3;
    double *g = tsimL_field_numarray(L, 1, fn, "strain", TSIML_REQUIRED, 2, &n);
    double *s = tsimL_field_numarray(L, 1, fn, "stress", TSIML_REQUIRED, 2, &n2);
    same_len(L, fn, "stress", n2, "strain", n);
    double *E = tsimL_field_numarray(L, 1, fn, "energy", 0, 2, &n3);
    if (E) same_len(L, fn, "energy", n3, "strain", n);
    double ms = tsimL_get_num(L, 1, fn, "min_size", 0, 0, HUGE_VAL, 0);
    tsim_drop *d = lua_newuserdatauv(L, n * sizeof *d, 0);
    size_t nd;
    tsim_err e;
    if (tsim_avalanches(g, s, E, n, ms, d, &nd, &e)) return tsimL_core_error(L, fn, TSIM_EINVAL, e.msg);
    lua_createtable(L, 0, 8);
    lua_createtable(L, (int)nd, 0);
    for (size_t k = 0; k < nd; k++) {
        lua_createtable(L, 0, 7);
        tsimL_set_num(L, "strain", d[k].strain);
        tsimL_set_num(L, "strain_end", d[k].strain_end);
        tsimL_set_num(L, "size", d[k].size);
        if (E) tsimL_set_num(L, "energy", d[k].energy);
        tsimL_set_int(L, "index", (long long)d[k].index + 1);
        tsimL_set_int(L, "last", (long long)d[k].end + 1);
        tsimL_set_int(L, "direction", d[k].direction);
        lua_rawseti(L, -2, (lua_Integer)k + 1);
    }
    lua_setfield(L, -2, "drops");
    static const char *const cols[] = {"strain", "size", "energy"};
    for (int c = 0; c < 3; c++) {
        if (c == 2 && !E) continue;
        lua_createtable(L, (int)nd, 0);
        for (size_t k = 0; k < nd; k++) {
            lua_pushnumber(L, c == 0 ? d[k].strain : c == 1 ? d[k].size : d[k].energy);
            lua_rawseti(L, -2, (lua_Integer)k + 1);
        }
        lua_setfield(L, -2, cols[c]);
    }
    tsimL_set_int(L, "n", (long long)nd);
    tsimL_set_num(L, "min_size", ms);
    tsimL_set_str(L, "kind", "avalanches");
    return 1;
}
