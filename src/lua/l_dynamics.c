/* l_dynamics — tsim.analysis.msd, isf, tau_alpha and diffusion over simulated
 * trajectories (tracks = hands over to l_tracks.c).  Registered by l_analysis.c.
 * Reference: docs/analysis.md. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "l_analysis.h"

/* ---------------------------------------------------------- trajectories ---- */

/* Read frames, times/dt, rate, y, origins from the options table at 1 into tr.
 * Buffers are userdata left on the stack. */
static void get_traj(lua_State *L, const char *fn, tsim_traj *tr)
{
    memset(tr, 0, sizeof *tr);
    int dim = (int)tsimL_get_int(L, 1, fn, "dim", 0, 2, 3, 0);
    if (lua_getfield(L, 1, "frames") != LUA_TTABLE)
        tsimL_field_error(L, fn, "frames", "is required (an array of frames, each an array of points)");
    int ft = lua_gettop(L);
    size_t nf = (size_t)lua_rawlen(L, ft);
    if (nf < 1) tsimL_field_error(L, fn, "frames", "must hold at least 1 frame");
    lua_rawgeti(L, ft, 1);
    size_t n = lua_type(L, -1) == LUA_TTABLE ? (size_t)lua_rawlen(L, -1) : 0;
    lua_pop(L, 1);
    double *pos = lua_newuserdatauv(L, (nf * n * 3 + 1) * sizeof(double), 0); /* stays on the stack */
    for (size_t f = 0; f < nf; f++) {
        lua_rawgeti(L, ft, (lua_Integer)f + 1);
        char what[64];
        snprintf(what, sizeof what, "field 'frames'[%zu]", f + 1);
        size_t nn;
        double *p = tsimL_check_points(L, -1, fn, what, &dim, &nn);
        if (nn != n)
            tsimL_error(L, fn,
                        "field 'frames'[%zu] has %zu cells but frames[1] has %zu (they must match; for tracks with gaps "
                        "pass tracks = tsim.analysis.read_tracks(path))", f + 1, nn, n);
        memcpy(pos + f * n * (size_t)dim, p, n * (size_t)dim * sizeof(double));
        lua_pop(L, 2);
    }
    tr->pos = pos;
    tr->nframes = nf;
    tr->n = n;
    tr->dim = dim;
    size_t nt;
    double *t = tsimL_field_numarray(L, 1, fn, "times", 0, 1, &nt);
    double dt = tsimL_get_num(L, 1, fn, "dt", NAN, 0, HUGE_VAL, TSIML_LO_OPEN);
    if (t && !isnan(dt)) tsimL_error(L, fn, "give either field 'times' or field 'dt', not both");
    if (t) {
        same_len(L, fn, "times", nt, "frames", nf);
        tr->t = t;
    } else if (!isnan(dt)) {
        double *tt = lua_newuserdatauv(L, nf * sizeof(double), 0);
        for (size_t f = 0; f < nf; f++) tt[f] = dt * (double)f;
        tr->t = tt;
    }
    tr->shear_rate = tsimL_get_num(L, 1, fn, "rate", 0, -HUGE_VAL, HUGE_VAL, 0);
    if (lua_getfield(L, 1, "y") != LUA_TNIL) {
        int yt = lua_gettop(L);
        if (lua_type(L, yt) != LUA_TTABLE) tsimL_field_error(L, fn, "y", "must be an array (frames) of arrays (cells)");
        size_t ny = (size_t)lua_rawlen(L, yt);
        same_len(L, fn, "y", ny, "frames", nf);
        double *y = lua_newuserdatauv(L, nf * n * sizeof(double), 0);
        for (size_t f = 0; f < nf; f++) {
            lua_rawgeti(L, yt, (lua_Integer)f + 1);
            char what[64];
            snprintf(what, sizeof what, "field 'y'[%zu]", f + 1);
            size_t m;
            double *v = tsimL_check_numarray(L, -1, fn, what, 1, &m);
            if (m != n) tsimL_error(L, fn, "field 'y'[%zu] has %zu entries but the frames have %zu cells", f + 1, m, n);
            memcpy(y + f * n, v, n * sizeof(double));
            lua_pop(L, 2);
        }
        tr->y = y;
    } else {
        lua_pop(L, 1);
    }
    int ot = lua_getfield(L, 1, "origins");
    lua_pop(L, 1);
    if (ot == LUA_TSTRING) {
        static const char *const ch[] = {"first", "all", NULL};
        tr->origin_stride = tsimL_get_choice(L, 1, fn, "origins", "first", ch) == 1 ? 1 : 0;
    } else {
        tr->origin_stride = (size_t)tsimL_get_int(L, 1, fn, "origins", 0, 0, 1000000000, 0);
    }
}

int l_msd(lua_State *L)
{
    const char *fn = "tsim.analysis.msd";
    if (lua_type(L, 1) == LUA_TTABLE && lua_getfield(L, 1, "tracks") != LUA_TNIL) return l_tracks_dynamics(L, fn, 0);
    lua_settop(L, 1);
    static const char *const keys[] = {"frames", "times", "dt", "rate", "y", "origins", "dim", NULL};
    tsimL_check_fields(L, 1, fn, keys);
    tsim_traj tr;
    get_traj(L, fn, &tr);
    size_t nf = tr.nframes, d = (size_t)tr.dim;
    double *buf = lua_newuserdatauv(L, nf * (3 + d) * sizeof(double), 0);
    double *lag = buf, *msd = buf + nf, *cnt = buf + 2 * nf, *comp = buf + 3 * nf;
    tsim_err e = {0};
    if (tsim_msd(&tr, lag, msd, comp, cnt, &e)) return tsimL_core_error(L, fn, e.code, e.msg);
    lua_createtable(L, 0, 8);
    tsimL_push_numarray(L, lag, nf);
    lua_setfield(L, -2, "t");
    tsimL_push_numarray(L, msd, nf);
    lua_setfield(L, -2, "msd");
    static const char *const cn[3] = {"x", "y", "z"};
    for (size_t c = 0; c < d; c++) {
        lua_createtable(L, (int)nf, 0);
        for (size_t f = 0; f < nf; f++) {
            lua_pushnumber(L, comp[f * d + c]);
            lua_rawseti(L, -2, (lua_Integer)f + 1);
        }
        lua_setfield(L, -2, cn[c]);
    }
    tsimL_push_numarray(L, cnt, nf);
    lua_setfield(L, -2, "count");
    tsimL_set_int(L, "dim", tr.dim);
    tsimL_set_str(L, "kind", "msd");
    return 1;
}

int l_isf(lua_State *L)
{
    const char *fn = "tsim.analysis.isf";
    if (lua_type(L, 1) == LUA_TTABLE && lua_getfield(L, 1, "tracks") != LUA_TNIL) return l_tracks_dynamics(L, fn, 1);
    lua_settop(L, 1);
    static const char *const keys[] = {"frames", "times", "dt", "rate", "y", "origins", "dim", "k", "r_max", "mode", NULL};
    tsimL_check_fields(L, 1, fn, keys);
    double k = tsimL_get_num(L, 1, fn, "k", NAN, 0, HUGE_VAL, TSIML_LO_OPEN);
    double rmax = tsimL_get_num(L, 1, fn, "r_max", NAN, 0, HUGE_VAL, TSIML_LO_OPEN);
    if (isnan(k) && isnan(rmax))
        tsimL_error(L, fn, "give field 'k' (1/µm) or field 'r_max' (µm, the first peak of g(r); k = 2π/r_max)");
    if (!isnan(k) && !isnan(rmax)) tsimL_error(L, fn, "give either field 'k' or field 'r_max', not both");
    if (isnan(k)) k = 2 * M_PI / rmax;
    static const char *const modes[] = {"sphere", "axes", NULL};
    int mode = tsimL_get_choice(L, 1, fn, "mode", "sphere", modes);
    tsim_traj tr;
    get_traj(L, fn, &tr);
    size_t nf = tr.nframes;
    double *buf = lua_newuserdatauv(L, 2 * nf * sizeof(double), 0);
    tsim_err e = {0};
    if (tsim_isf(&tr, k, mode, buf, buf + nf, &e)) return tsimL_core_error(L, fn, e.code, e.msg);
    lua_createtable(L, 0, 5);
    tsimL_push_numarray(L, buf, nf);
    lua_setfield(L, -2, "t");
    tsimL_push_numarray(L, buf + nf, nf);
    lua_setfield(L, -2, "fs");
    tsimL_set_num(L, "k", k);
    tsimL_set_str(L, "mode", modes[mode]);
    tsimL_set_str(L, "kind", "isf");
    return 1;
}

/* tau_alpha{t=, fs=, level=} or tau_alpha(isf_result[, level]) */
int l_tau_alpha(lua_State *L)
{
    const char *fn = "tsim.analysis.tau_alpha";
    double level = NAN;
    int isres = 0;
    if (lua_type(L, 1) == LUA_TTABLE) {
        lua_getfield(L, 1, "kind");
        isres = lua_type(L, -1) == LUA_TSTRING && strcmp(lua_tostring(L, -1), "isf") == 0;
        lua_pop(L, 1);
    }
    if (isres) {
        if (!lua_isnoneornil(L, 2)) {
            level = luaL_checknumber(L, 2);
            if (!isfinite(level)) tsimL_error(L, fn, "argument 2 (level) must be finite");
        }
    } else {
        static const char *const keys[] = {"t", "fs", "level", NULL};
        tsimL_check_fields(L, 1, fn, keys);
        level = tsimL_get_num(L, 1, fn, "level", NAN, -HUGE_VAL, HUGE_VAL, 0);
    }
    size_t nt, nfs;
    double *t = tsimL_field_numarray(L, 1, fn, "t", TSIML_REQUIRED, 1, &nt);
    double *fs = tsimL_field_numarray(L, 1, fn, "fs", TSIML_REQUIRED, 1, &nfs);
    same_len(L, fn, "fs", nfs, "t", nt);
    double tau;
    tsim_err e = {0};
    int s = tsim_tau_alpha(t, fs, nt, level, &tau, &e);
    if (s == TSIM_ENOCONV) {
        lua_pushnil(L);
        const char *m = strstr(e.msg, ": ");
        lua_pushstring(L, m ? m + 2 : e.msg);
        return 2;
    }
    if (s) return tsimL_core_error(L, fn, e.code, e.msg);
    lua_pushnumber(L, tau);
    return 1;
}

/* diffusion{t=, msd=, dim=, from=, to=} or diffusion(msd_result[, {from=, to=}]) */
int l_diffusion(lua_State *L)
{
    const char *fn = "tsim.analysis.diffusion";
    int isres = 0, dim = 3, oi = 1;
    if (lua_type(L, 1) == LUA_TTABLE) {
        lua_getfield(L, 1, "kind");
        isres = lua_type(L, -1) == LUA_TSTRING && strcmp(lua_tostring(L, -1), "msd") == 0;
        lua_pop(L, 1);
    }
    if (isres) {
        lua_getfield(L, 1, "dim");
        dim = (int)luaL_optinteger(L, -1, 3);
        lua_pop(L, 1);
        lua_settop(L, 2);
        if (lua_isnil(L, 2)) { lua_newtable(L); lua_replace(L, 2); }
        oi = 2;
        static const char *const k2[] = {"from", "to", NULL};
        tsimL_check_fields(L, 2, fn, k2);
    } else {
        static const char *const keys[] = {"t", "msd", "dim", "from", "to", NULL};
        tsimL_check_fields(L, 1, fn, keys);
        dim = (int)tsimL_get_int(L, 1, fn, "dim", 3, 1, 3, 0);
    }
    double lo = tsimL_get_num(L, oi, fn, "from", NAN, -HUGE_VAL, HUGE_VAL, 0);
    double hi = tsimL_get_num(L, oi, fn, "to", NAN, -HUGE_VAL, HUGE_VAL, 0);
    size_t nt, nm;
    double *t = tsimL_field_numarray(L, 1, fn, "t", TSIML_REQUIRED, 2, &nt);
    double *m = tsimL_field_numarray(L, 1, fn, "msd", TSIML_REQUIRED, 2, &nm);
    same_len(L, fn, "msd", nm, "t", nt);
    double D, se, a;
    tsim_err e = {0};
    if (tsim_diffusion(t, m, nt, dim, lo, hi, &D, &se, &a, &e)) return tsimL_core_error(L, fn, e.code, e.msg);
    lua_createtable(L, 0, 3);
    tsimL_set_num(L, "D", D);
    tsimL_set_num(L, "se", se);
    tsimL_set_num(L, "intercept", a);
    return 1;
}
