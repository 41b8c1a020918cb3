/* l_tracks — microscopy tracks: tsim.analysis.read_tracks, track_pair (and the
 * tsim.Tracks method pair), and msd / isf over tracks (gaps, drift).  Registered by
 * l_analysis.c.  Reference: docs/analysis.md. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "l_analysis.h"

/* ---------------------------------------------------------------- tracks ---- */

/* __gc of the buffer that holds the C struct while read_tracks builds its tables */
int tracks_gc(lua_State *L)
{
    tsim_tracks *t = lua_touserdata(L, 1);
    tsim_tracks_free(t);
    return 0;
}
static void push_tracks_provenance(lua_State *L, const tsim_tracks *t);

int l_read_tracks(lua_State *L)
{
    const char *fn = "tsim.analysis.read_tracks";
    if (lua_type(L, 1) != LUA_TSTRING) tsimL_error(L, fn, "argument 1 (path) must be a string, got %s", luaL_typename(L, 1));
    const char *path = lua_tostring(L, 1);
    /* the C struct lives in a userdata whose __gc frees it, so a Lua error while the
     * tables are built leaks nothing */
    tsim_tracks *t = lua_newuserdatauv(L, sizeof *t, 0);
    memset(t, 0, sizeof *t);
    luaL_setmetatable(L, "tsim.TracksBuffer");
    tsim_err e = {0};
    if (tsim_tracks_read(path, t, &e)) return tsimL_core_error(L, fn, e.code, e.msg);
    lua_createtable(L, 0, 6);
    tsimL_set_int(L, "dim", t->dim);
    tsimL_set_int(L, "n_records", (long long)t->nrec);
    tsimL_set_str(L, "path", path);
    push_tracks_provenance(L, t);
    lua_createtable(L, (int)t->nframes, 0); /* frames: frame numbers */
    for (size_t k = 0; k < t->nframes; k++) {
        lua_pushinteger(L, t->frames[k]);
        lua_rawseti(L, -2, (lua_Integer)k + 1);
    }
    lua_setfield(L, -2, "frames");
    lua_createtable(L, (int)t->nframes, 0); /* frame[k] = {frame=, ids=, points=} */
    lua_createtable(L, 0, (int)t->nframes); /* index[frame number] = k */
    for (size_t k = 0; k < t->nframes; k++) {
        size_t a = t->frame_start[k], b = t->frame_start[k + 1];
        lua_createtable(L, 0, 3);
        lua_pushinteger(L, t->frames[k]);
        lua_setfield(L, -2, "frame");
        lua_createtable(L, (int)(b - a), 0);
        for (size_t i = a; i < b; i++) {
            lua_pushinteger(L, t->id[i]);
            lua_rawseti(L, -2, (lua_Integer)(i - a + 1));
        }
        lua_setfield(L, -2, "ids");
        tsimL_push_points(L, t->pos + a * (size_t)t->dim, b - a, t->dim);
        lua_setfield(L, -2, "points");
        lua_rawseti(L, -3, (lua_Integer)k + 1);
        lua_pushinteger(L, (lua_Integer)k + 1);
        lua_rawseti(L, -2, t->frames[k]);
    }
    lua_setfield(L, -3, "index");
    lua_setfield(L, -2, "frame");
    luaL_setmetatable(L, "tsim.Tracks"); /* t:pair(f0, f1) */
    return 1;
}

/* track_pair(tracks, f0, f1) -> ref, cur, ids: cells present in both frame numbers */
int l_track_pair(lua_State *L)
{
    const char *fn = "tsim.analysis.track_pair";
    if (lua_type(L, 1) != LUA_TTABLE) tsimL_error(L, fn, "argument 1 must be a tracks table from read_tracks, got %s", luaL_typename(L, 1));
    lua_Integer f[2];
    for (int a = 0; a < 2; a++) {
        int isint = 0;
        f[a] = lua_tointegerx(L, 2 + a, &isint);
        if (!isint) tsimL_error(L, fn, "argument %d (frame number) must be an integer, got %s", 2 + a, luaL_typename(L, 2 + a));
    }
    lua_getfield(L, 1, "dim");
    int dim = (int)lua_tointeger(L, -1);
    lua_getfield(L, 1, "index");
    lua_getfield(L, 1, "frame");
    if (lua_type(L, -1) != LUA_TTABLE || lua_type(L, -2) != LUA_TTABLE || (dim != 2 && dim != 3))
        tsimL_error(L, fn, "argument 1 must be a tracks table from read_tracks");
    int idx = lua_gettop(L) - 1, fr = lua_gettop(L);
    int ids[2], pts[2], len[2];
    for (int a = 0; a < 2; a++) {
        lua_rawgeti(L, idx, f[a]);
        if (!lua_isinteger(L, -1)) tsimL_error(L, fn, "frame %lld is not in the tracks", (long long)f[a]);
        lua_Integer k = lua_tointeger(L, -1);
        lua_pop(L, 1);
        lua_rawgeti(L, fr, k);
        lua_getfield(L, -1, "ids");
        ids[a] = lua_gettop(L);
        lua_getfield(L, -2, "points");
        pts[a] = lua_gettop(L);
        len[a] = (int)lua_rawlen(L, ids[a]);
    }
    lua_newtable(L);
    int rref = lua_gettop(L);
    lua_newtable(L);
    lua_newtable(L);
    int i = 1, j = 1, c = 0;
    while (i <= len[0] && j <= len[1]) {
        lua_rawgeti(L, ids[0], i);
        lua_rawgeti(L, ids[1], j);
        lua_Integer a = lua_tointeger(L, -2), b = lua_tointeger(L, -1);
        lua_pop(L, 2);
        if (a < b) i++;
        else if (a > b) j++;
        else {
            c++;
            lua_rawgeti(L, pts[0], i);
            lua_rawseti(L, rref, c);
            lua_rawgeti(L, pts[1], j);
            lua_rawseti(L, rref + 1, c);
            lua_pushinteger(L, a);
            lua_rawseti(L, rref + 2, c);
            i++;
            j++;
        }
    }
    return 3;
}

/* ---------------------------------------------- tracks: provenance, gaps, drift ---- */

/* 1 if a and b are equal ignoring ASCII case */
static int same_name(const char *a, const char *b)
{
    for (; *a && *b; a++, b++) {
        char x = *a >= 'A' && *a <= 'Z' ? (char)(*a + 32) : *a, y = *b >= 'A' && *b <= 'Z' ? (char)(*b + 32) : *b;
        if (x != y) return 0;
    }
    return *a == *b;
}

/* which column fed which field, rows skipped, dropped coordinate, frame times */
static void push_tracks_provenance(lua_State *L, const tsim_tracks *t)
{
    static const char *const fld[TSIM_TRK_NCOL] = {"id", "frame", "x", "y", "z", "time"};
    lua_createtable(L, 0, TSIM_TRK_NCOL);
    for (int q = 0; q < TSIM_TRK_NCOL; q++)
        if (t->column[q][0]) tsimL_set_str(L, fld[q], t->column[q]);
    lua_setfield(L, -2, "columns");
    const char *fmt = same_name(t->column[TSIM_TRK_ID], "TRACK_ID") ? "trackmate"
                      : same_name(t->column[TSIM_TRK_ID], "particle") ? "trackpy" : "csv";
    tsimL_set_str(L, "format", fmt);
    tsimL_set_int(L, "untracked", (long long)t->untracked);
    tsimL_set_int(L, "header_rows", (long long)t->header_rows);
    if (t->dropped) {
        char c[2] = {t->dropped, 0};
        tsimL_set_str(L, "dropped", c);
    }
    lua_createtable(L, t->dim, 0);
    for (int c = 0; c < t->dim; c++) {
        char nm[2] = {"xyz"[t->coord[c]], 0};
        lua_pushstring(L, nm);
        lua_rawseti(L, -2, c + 1);
    }
    lua_setfield(L, -2, "coordinates");
    if (t->time) {
        tsimL_push_numarray(L, t->time, t->nframes);
        lua_setfield(L, -2, "times");
    }
}

/* a read_tracks result (or a table of the same shape) -> tsim_tracks; buffers in userdata */
static void tracks_from_lua(lua_State *L, int idx, const char *fn, tsim_tracks *t)
{
    idx = lua_absindex(L, idx);
    memset(t, 0, sizeof *t);
    if (lua_type(L, idx) != LUA_TTABLE) tsimL_field_error(L, fn, "tracks", "must be a result of tsim.analysis.read_tracks");
    lua_getfield(L, idx, "dim");
    int dim = (int)lua_tointeger(L, -1);
    lua_pop(L, 1);
    if (lua_getfield(L, idx, "frame") != LUA_TTABLE || (dim != 2 && dim != 3))
        tsimL_field_error(L, fn, "tracks", "must be a result of tsim.analysis.read_tracks (with dim and frame)");
    int fr = lua_gettop(L);
    size_t nf = (size_t)lua_rawlen(L, fr), nrec = 0;
    if (nf < 1) tsimL_field_error(L, fn, "tracks", "holds no frame");
    for (size_t k = 0; k < nf; k++) {
        lua_rawgeti(L, fr, (lua_Integer)k + 1);
        lua_getfield(L, -1, "ids");
        nrec += lua_type(L, -1) == LUA_TTABLE ? (size_t)lua_rawlen(L, -1) : 0;
        lua_pop(L, 2);
    }
    t->dim = dim;
    t->nframes = nf;
    t->nrec = nrec;
    t->frames = lua_newuserdatauv(L, nf * sizeof(long long), 0);
    t->frame_start = lua_newuserdatauv(L, (nf + 1) * sizeof(size_t), 0);
    t->id = lua_newuserdatauv(L, (nrec ? nrec : 1) * sizeof(long long), 0);
    t->pos = lua_newuserdatauv(L, (nrec ? nrec : 1) * (size_t)dim * sizeof(double), 0);
    size_t r = 0;
    for (size_t k = 0; k < nf; k++) {
        lua_rawgeti(L, fr, (lua_Integer)k + 1);
        int fk = lua_gettop(L);
        lua_getfield(L, fk, "frame");
        int isint;
        t->frames[k] = (long long)lua_tointegerx(L, -1, &isint);
        if (!isint || (k && t->frames[k] <= t->frames[k - 1]))
            tsimL_error(L, fn, "tracks.frame[%zu].frame must be an integer frame number, increasing", k + 1);
        lua_pop(L, 1);
        t->frame_start[k] = r;
        lua_getfield(L, fk, "ids");
        lua_getfield(L, fk, "points");
        size_t m = (size_t)lua_rawlen(L, -2);
        char what[64];
        snprintf(what, sizeof what, "tracks.frame[%zu].points", k + 1);
        int dd = dim;
        size_t mp = 0;
        double *p = m ? tsimL_check_points(L, -1, fn, what, &dd, &mp) : NULL;
        if (mp != m || dd != dim) tsimL_error(L, fn, "tracks.frame[%zu]: ids and points must match (%d-D)", k + 1, dim);
        for (size_t i = 0; i < m; i++) {
            lua_rawgeti(L, fk + 1, (lua_Integer)i + 1);
            t->id[r + i] = (long long)lua_tointeger(L, -1);
            lua_pop(L, 1);
            if (i && t->id[r + i] <= t->id[r + i - 1]) tsimL_error(L, fn, "tracks.frame[%zu].ids must increase", k + 1);
        }
        if (m) memcpy(t->pos + r * (size_t)dim, p, m * (size_t)dim * sizeof(double));
        r += m;
        lua_settop(L, fk - 1);
    }
    t->frame_start[nf] = r;
    if (lua_getfield(L, idx, "times") == LUA_TTABLE) {
        size_t nt;
        double *tt = tsimL_check_numarray(L, -1, fn, "tracks.times", 1, &nt);
        if (nt != nf) tsimL_error(L, fn, "tracks.times has %zu entries but tracks has %zu frames", nt, nf);
        t->time = tt;
    } else {
        lua_pop(L, 1);
    }
    lua_remove(L, fr); /* the buffers stay on the stack */
}

/* msd{ tracks =, origins, drift, dt } and isf{ tracks =, k | r_max, mode, ... } */
int l_tracks_dynamics(lua_State *L, const char *fn, int isf)
{
    lua_settop(L, 1);
    static const char *const kmsd[] = {"tracks", "origins", "drift", "dt", NULL};
    static const char *const kisf[] = {"tracks", "origins", "drift", "dt", "k", "r_max", "mode", NULL};
    tsimL_check_fields(L, 1, fn, isf ? kisf : kmsd);
    tsim_tracks_dyn_opts o;
    tsim_tracks_dyn_opts_init(&o);
    static const char *const ch[] = {"first", "all", NULL};
    o.all_origins = tsimL_get_choice(L, 1, fn, "origins", "first", ch);
    o.drift = tsimL_get_bool(L, 1, fn, "drift", 0);
    o.dt = tsimL_get_num(L, 1, fn, "dt", NAN, 0, HUGE_VAL, TSIML_LO_OPEN);
    static const char *const modes[] = {"sphere", "axes", NULL};
    if (isf) {
        double k = tsimL_get_num(L, 1, fn, "k", NAN, 0, HUGE_VAL, TSIML_LO_OPEN);
        double rmax = tsimL_get_num(L, 1, fn, "r_max", NAN, 0, HUGE_VAL, TSIML_LO_OPEN);
        if (isnan(k) && isnan(rmax))
            tsimL_error(L, fn, "give field 'k' (1/µm) or field 'r_max' (µm, the first peak of g(r); k = 2π/r_max)");
        if (!isnan(k) && !isnan(rmax)) tsimL_error(L, fn, "give either field 'k' or field 'r_max', not both");
        o.k = isnan(k) ? 2 * M_PI / rmax : k;
        o.mode = tsimL_get_choice(L, 1, fn, "mode", "sphere", modes);
    }
    lua_getfield(L, 1, "tracks");
    tsim_tracks t;
    tracks_from_lua(L, -1, fn, &t);
    size_t nl = tsim_tracks_nlags(&t), d = (size_t)t.dim;
    double *buf = lua_newuserdatauv(L, (nl * (4 + d) + t.nframes * d + 1) * sizeof(double), 0);
    double *lag = buf, *msd = lag + nl, *fs = msd + nl, *cnt = fs + nl, *comp = cnt + nl, *dr = comp + nl * d, dt;
    tsim_err e;
    if (tsim_tracks_dynamics(&t, &o, lag, msd, comp, isf ? fs : NULL, cnt, dr, &dt, &e)) return tsimL_core_error(L, fn, TSIM_EINVAL, e.msg);
    size_t m = 0; /* lags with at least one pair */
    for (size_t L2 = 0; L2 < nl; L2++) m += cnt[L2] > 0;
    lua_createtable(L, 0, 10);
    static const char *const cn[3] = {"x", "y", "z"};
    int ncol = isf ? 3 : 3 + (int)d;
    for (int c = 0; c < ncol; c++) {
        lua_createtable(L, (int)m, 0);
        lua_Integer j = 0;
        for (size_t L2 = 0; L2 < nl; L2++) {
            if (!(cnt[L2] > 0)) continue;
            double v = c == 0 ? lag[L2] : c == 1 ? (double)L2 : c == 2 ? cnt[L2] : comp[L2 * d + (size_t)(c - 3)];
            if (c == 1) lua_pushinteger(L, (lua_Integer)L2);
            else lua_pushnumber(L, v);
            lua_rawseti(L, -2, ++j);
        }
        lua_setfield(L, -2, c == 0 ? "t" : c == 1 ? "lag" : c == 2 ? "count" : cn[c - 3]);
    }
    lua_createtable(L, (int)m, 0);
    lua_Integer j = 0;
    for (size_t L2 = 0; L2 < nl; L2++)
        if (cnt[L2] > 0) {
            lua_pushnumber(L, isf ? fs[L2] : msd[L2]);
            lua_rawseti(L, -2, ++j);
        }
    lua_setfield(L, -2, isf ? "fs" : "msd");
    if (o.drift) {
        lua_createtable(L, (int)t.nframes, 0);
        for (size_t k = 0; k < t.nframes; k++) {
            tsimL_push_numarray(L, dr + k * d, d);
            lua_rawseti(L, -2, (lua_Integer)k + 1);
        }
        lua_setfield(L, -2, "drift");
    }
    tsimL_set_num(L, "dt", dt);
    tsimL_set_int(L, "dim", t.dim);
    if (isf) {
        tsimL_set_num(L, "k", o.k);
        tsimL_set_str(L, "mode", modes[o.mode]);
    }
    tsimL_set_str(L, "kind", isf ? "isf" : "msd");
    return 1;
}
