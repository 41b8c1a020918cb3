/* l_analysis — Lua binding of the analyses (src/analysis.h) and fits (src/fit.h):
 * tsim.analysis.* and tsim.fit.*.  Thin: argument checking (lbind), tables <-> arrays,
 * core errors raised as Lua errors.  Reference: docs/analysis.md. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/analysis.h"
#include "analysis/fit.h"
#include "analysis/avalanches.h"
#include "analysis/bond_order.h"
#include "analysis/creep.h"
#include "analysis/oscillatory.h"
#include "analysis/relaxation.h"
#include "analysis/tracks_dynamics.h"
#include "lua/lbind.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ------------------------------------------------------------------ helpers ---- */

/* Like tsimL_check_numarray for the value at arr, but NaN entries are allowed: they
 * mark invalid cells in D²min fields (d.d2min).  ±inf and non-numbers are refused. */
static double *check_numarray_nan(lua_State *L, int arr, const char *fn, const char *what, size_t *n)
{
    arr = lua_absindex(L, arr);
    if (lua_type(L, arr) != LUA_TTABLE)
        tsimL_error(L, fn, "%s must be an array of numbers (NaN = invalid cell), got %s", what, luaL_typename(L, arr));
    size_t len = (size_t)lua_rawlen(L, arr);
    if (len == 0) tsimL_error(L, fn, "%s must not be empty", what);
    double *v = lua_newuserdatauv(L, len * sizeof(double), 0);
    for (size_t i = 0; i < len; i++) {
        if (lua_rawgeti(L, arr, (lua_Integer)i + 1) != LUA_TNUMBER) {
            const char *tn = luaL_typename(L, -1);
            tsimL_error(L, fn, "%s[%zu] must be a number, got %s", what, i + 1, tn);
        }
        v[i] = lua_tonumber(L, -1);
        lua_pop(L, 1);
        if (isinf(v[i])) tsimL_error(L, fn, "%s[%zu] must be finite or NaN, got %g", what, i + 1, v[i]);
    }
    *n = len;
    return v;
}

static void same_len(lua_State *L, const char *fn, const char *f1, size_t n1, const char *f2, size_t n2)
{
    if (n1 != n2)
        tsimL_error(L, fn, "field '%s' has %zu entries but field '%s' has %zu (they must match)", f1, n1, f2, n2);
}

/* box: a number (cube) or an array of dim edge lengths, µm.  Returns 1 if present. */
static int get_box(lua_State *L, int idx, const char *fn, int dim, double box[3])
{
    int t = lua_getfield(L, idx, "box");
    if (t == LUA_TNIL) { lua_pop(L, 1); return 0; }
    if (t == LUA_TNUMBER) {
        lua_pop(L, 1);
        double b = tsimL_get_num(L, idx, fn, "box", 0, 0, HUGE_VAL, TSIML_LO_OPEN);
        box[0] = box[1] = box[2] = b;
        return 1;
    }
    if (t != LUA_TTABLE) {
        const char *tn = luaL_typename(L, -1);
        lua_pop(L, 1);
        tsimL_field_error(L, fn, "box", "must be an edge length > 0 (µm) or an array of %d lengths, got %s", dim, tn);
    }
    size_t n;
    double *v = tsimL_check_numarray(L, -1, fn, "field 'box'", 1, &n);
    if (n != (size_t)dim) tsimL_field_error(L, fn, "box", "must have %d entries (one per dimension), got %zu", dim, n);
    for (int a = 0; a < dim; a++) {
        if (!(v[a] > 0)) tsimL_field_error(L, fn, "box", "entries must be > 0 (µm), got %g at [%d]", v[a], a + 1);
        box[a] = v[a];
    }
    box[2] = dim == 3 ? v[2] : 1.0;
    lua_pop(L, 2);
    return 1;
}

static void push_bools(lua_State *L, const int *v, size_t n)
{
    lua_createtable(L, (int)n, 0);
    for (size_t i = 0; i < n; i++) {
        lua_pushboolean(L, v[i]);
        lua_rawseti(L, -2, (lua_Integer)i + 1);
    }
}

/* ------------------------------------------------------------------- D²min ---- */

static int l_d2min(lua_State *L)
{
    const char *fn = "tsim.analysis.d2min";
    static const char *const keys[] = {"ref", "cur", "cutoff", "box", "dim", "offset", "strain",
                                       "min_neighbours", "max_cond", NULL};
    tsimL_check_fields(L, 1, fn, keys);
    int dim = (int)tsimL_get_int(L, 1, fn, "dim", 0, 2, 3, 0);
    size_t n, n2;
    double *ref = tsimL_field_points(L, 1, fn, "ref", TSIML_REQUIRED, &dim, &n);
    double *cur = tsimL_field_points(L, 1, fn, "cur", TSIML_REQUIRED, &dim, &n2);
    same_len(L, fn, "cur", n2, "ref", n);
    tsim_d2min_opts o;
    tsim_d2min_opts_init(&o, dim);
    o.cutoff = tsimL_get_num(L, 1, fn, "cutoff", NAN, 0, HUGE_VAL, TSIML_LO_OPEN);
    o.geom.periodic = get_box(L, 1, fn, dim, o.geom.box);
    o.geom.offset = tsimL_get_num(L, 1, fn, "offset", 0, -HUGE_VAL, HUGE_VAL, 0);
    o.strain = tsimL_get_num(L, 1, fn, "strain", 0, -HUGE_VAL, HUGE_VAL, 0);
    if (!o.geom.periodic && (o.geom.offset != 0 || o.strain != 0))
        tsimL_error(L, fn, "fields 'offset' and 'strain' need a periodic 'box'");
    o.min_neighbours = (int)tsimL_get_int(L, 1, fn, "min_neighbours", dim + 1, dim, 1000000, 0);
    o.max_cond = tsimL_get_num(L, 1, fn, "max_cond", 1e8, 1, HUGE_VAL, 0);
    size_t dd = (size_t)dim;
    double *d2 = lua_newuserdatauv(L, n * sizeof(double), 0);
    double *J = lua_newuserdatauv(L, n * dd * dd * sizeof(double), 0);
    double *na = lua_newuserdatauv(L, n * dd * sizeof(double), 0);
    int *valid = lua_newuserdatauv(L, n * sizeof(int), 0);
    int *nb = lua_newuserdatauv(L, n * sizeof(int), 0);
    tsim_d2min_out out = {d2, J, na, valid, nb, 0, 0, 0};
    tsim_err e = {0};
    if (tsim_d2min(ref, cur, n, &o, &out, &e)) return tsimL_core_error(L, fn, e.code, e.msg);
    lua_createtable(L, 0, 16);
    tsimL_push_numarray(L, d2, n);
    lua_setfield(L, -2, "d2min");
    lua_createtable(L, (int)n, 0);
    for (size_t i = 0; i < n; i++) {
        lua_createtable(L, dim, 0);
        for (int a = 0; a < dim; a++) {
            tsimL_push_numarray(L, J + i * dd * dd + (size_t)a * dd, dd);
            lua_rawseti(L, -2, a + 1);
        }
        lua_rawseti(L, -2, (lua_Integer)i + 1);
    }
    lua_setfield(L, -2, "J");
    tsimL_push_points(L, na, n, dim);
    lua_setfield(L, -2, "nonaffine");
    push_bools(L, valid, n);
    lua_setfield(L, -2, "valid");
    tsimL_push_intarray(L, nb, n, 0);
    lua_setfield(L, -2, "neighbours");
    /* packed over the valid cells: D²min values and non-affine components */
    static const char *const comp[3] = {"na_x", "na_y", "na_z"};
    lua_createtable(L, (int)out.n_valid, 0);
    for (size_t i = 0, k = 0; i < n; i++)
        if (valid[i]) { lua_pushnumber(L, d2[i]); lua_rawseti(L, -2, (lua_Integer)++k); }
    lua_setfield(L, -2, "values");
    for (int a = 0; a < dim; a++) {
        lua_createtable(L, (int)out.n_valid, 0);
        for (size_t i = 0, k = 0; i < n; i++)
            if (valid[i]) { lua_pushnumber(L, na[i * dd + (size_t)a]); lua_rawseti(L, -2, (lua_Integer)++k); }
        lua_setfield(L, -2, comp[a]);
    }
    tsimL_set_num(L, "cutoff", out.cutoff);
    tsimL_set_bool(L, "cutoff_from_rdf", out.cutoff_from_rdf);
    tsimL_set_int(L, "n_valid", (long long)out.n_valid);
    tsimL_set_int(L, "n", (long long)n);
    tsimL_set_int(L, "dim", dim);
    tsimL_set_str(L, "kind", "d2min");
    return 1;
}

/* --------------------------------------------------------------- histogram ---- */

static int l_histogram(lua_State *L)
{
    const char *fn = "tsim.analysis.histogram";
    static const char *const keys[] = {"data", "bins", "log", "min", "max", NULL};
    tsimL_check_fields(L, 1, fn, keys);
    size_t n;
    double *x = tsimL_field_numarray(L, 1, fn, "data", TSIML_REQUIRED, 1, &n);
    tsim_hist_opts o;
    o.nbins = (size_t)tsimL_get_int(L, 1, fn, "bins", 50, 1, 10000000, 0);
    o.log = tsimL_get_bool(L, 1, fn, "log", 0);
    o.lo = tsimL_get_num(L, 1, fn, "min", NAN, o.log ? 0 : -HUGE_VAL, HUGE_VAL, o.log ? TSIML_LO_OPEN : 0);
    o.hi = tsimL_get_num(L, 1, fn, "max", NAN, o.log ? 0 : -HUGE_VAL, HUGE_VAL, o.log ? TSIML_LO_OPEN : 0);
    size_t nb = o.nbins;
    double *buf = lua_newuserdatauv(L, (4 * nb + 1) * sizeof(double), 0);
    tsim_hist h = {buf, buf + nb + 1, buf + 2 * nb + 1, buf + 3 * nb + 1, 0, 0, 0};
    tsim_err e = {0};
    if (tsim_histogram(x, n, &o, &h, &e)) return tsimL_core_error(L, fn, e.code, e.msg);
    lua_createtable(L, 0, 10);
    tsimL_push_numarray(L, h.centres, nb);
    lua_pushvalue(L, -1);
    lua_setfield(L, -3, "centers");
    lua_setfield(L, -2, "centres");
    tsimL_push_numarray(L, h.edges, nb + 1);
    lua_setfield(L, -2, "edges");
    tsimL_push_numarray(L, h.density, nb);
    lua_setfield(L, -2, "density");
    lua_createtable(L, (int)nb, 0);
    for (size_t k = 0; k < nb; k++) {
        lua_pushinteger(L, (lua_Integer)h.counts[k]);
        lua_rawseti(L, -2, (lua_Integer)k + 1);
    }
    lua_setfield(L, -2, "counts");
    tsimL_set_num(L, "peak", h.peak);
    tsimL_set_num(L, "peak_at", h.peak_at);
    tsimL_set_int(L, "outside", (long long)h.outside);
    tsimL_set_int(L, "n", (long long)n);
    tsimL_set_bool(L, "log", o.log);
    return 1;
}

/* --------------------------------------------------------------- Q and χ4 ---- */

/* a D²min field: an array (NaN = invalid) or a d2min result (its .d2min) */
static double *get_field(lua_State *L, int v, const char *fn, const char *what, size_t *n)
{
    v = lua_absindex(L, v);
    if (lua_type(L, v) == LUA_TTABLE && lua_getfield(L, v, "d2min") == LUA_TTABLE) {
        double *r = check_numarray_nan(L, -1, fn, what, n);
        lua_remove(L, -2);
        return r;
    }
    if (lua_type(L, v) == LUA_TTABLE) lua_pop(L, 1);
    return check_numarray_nan(L, v, fn, what, n);
}

static int l_overlap(lua_State *L)
{
    const char *fn = "tsim.analysis.overlap";
    static const char *const keys[] = {"d2min", "cutoff", NULL};
    tsimL_check_fields(L, 1, fn, keys);
    double dc2 = tsimL_get_num(L, 1, fn, "cutoff", 20.0, 0, HUGE_VAL, 0);
    if (lua_getfield(L, 1, "d2min") == LUA_TNIL)
        tsimL_field_error(L, fn, "d2min", "is required (an array of D²min values, µm², or a d2min result)");
    size_t n;
    double *d = get_field(L, -1, fn, "field 'd2min'", &n);
    double q;
    size_t used;
    tsim_err e = {0};
    if (tsim_overlap(d, n, dc2, &q, &used, &e)) return tsimL_core_error(L, fn, e.code, e.msg);
    lua_pushnumber(L, q);
    lua_pushinteger(L, (lua_Integer)used);
    return 2;
}

static int l_chi4(lua_State *L)
{
    const char *fn = "tsim.analysis.chi4";
    static const char *const keys[] = {"fields", "cutoff", NULL};
    tsimL_check_fields(L, 1, fn, keys);
    double dc2 = tsimL_get_num(L, 1, fn, "cutoff", 20.0, 0, HUGE_VAL, 0);
    if (lua_getfield(L, 1, "fields") != LUA_TTABLE)
        tsimL_field_error(L, fn, "fields", "is required (an array of D²min fields)");
    int ft = lua_gettop(L);
    size_t m = (size_t)lua_rawlen(L, ft);
    if (m < 1) tsimL_field_error(L, fn, "fields", "must hold at least 1 field");
    size_t *off = lua_newuserdatauv(L, 2 * m * sizeof(size_t), 0), *len = off + m, tot = 0;
    for (size_t f = 0; f < m; f++) { /* first pass: lengths */
        lua_rawgeti(L, ft, (lua_Integer)f + 1);
        char what[64];
        snprintf(what, sizeof what, "field 'fields'[%zu]", f + 1);
        size_t n;
        get_field(L, -1, fn, what, &n);
        lua_pop(L, 2);
        off[f] = tot;
        len[f] = n;
        tot += n;
    }
    double *data = lua_newuserdatauv(L, tot * sizeof(double), 0);
    for (size_t f = 0; f < m; f++) {
        lua_rawgeti(L, ft, (lua_Integer)f + 1);
        size_t n;
        double *v = get_field(L, -1, fn, "field 'fields'", &n);
        memcpy(data + off[f], v, n * sizeof(double));
        lua_pop(L, 2);
    }
    double *qe = lua_newuserdatauv(L, m * sizeof(double), 0);
    double qm, chi;
    tsim_err e = {0};
    if (tsim_chi4(data, off, len, m, dc2, &qm, &chi, qe, &e)) return tsimL_core_error(L, fn, e.code, e.msg);
    double nbar = 0;
    for (size_t f = 0; f < m; f++) {
        size_t u = 0;
        for (size_t i = 0; i < len[f]; i++) u += !isnan(data[off[f] + i]);
        nbar += (double)u / (double)m;
    }
    lua_createtable(L, 0, 6);
    tsimL_set_num(L, "Q", qm);
    tsimL_set_num(L, "chi4", chi);
    tsimL_push_numarray(L, qe, m);
    lua_setfield(L, -2, "q");
    tsimL_set_num(L, "n", nbar);
    tsimL_set_int(L, "m", (long long)m);
    tsimL_set_num(L, "cutoff", dc2);
    return 1;
}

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

static int l_tracks_dynamics(lua_State *L, const char *fn, int isf);

static int l_msd(lua_State *L)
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

static int l_isf(lua_State *L)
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
static int l_tau_alpha(lua_State *L)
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
static int l_diffusion(lua_State *L)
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

static int l_rdf(lua_State *L)
{
    const char *fn = "tsim.analysis.rdf";
    static const char *const keys[] = {"pos", "box", "dim", "range", "bins", "volume", "offset", "smooth", NULL};
    tsimL_check_fields(L, 1, fn, keys);
    int dim = (int)tsimL_get_int(L, 1, fn, "dim", 0, 2, 3, 0);
    size_t n;
    double *pos = tsimL_field_points(L, 1, fn, "pos", TSIML_REQUIRED, &dim, &n);
    tsim_rdf_opts o;
    tsim_rdf_opts_init(&o, dim);
    o.geom.periodic = get_box(L, 1, fn, dim, o.geom.box);
    o.geom.offset = tsimL_get_num(L, 1, fn, "offset", 0, -HUGE_VAL, HUGE_VAL, 0);
    o.rmax = tsimL_get_num(L, 1, fn, "range", 0, 0, HUGE_VAL, TSIML_LO_OPEN);
    o.nbins = (size_t)tsimL_get_int(L, 1, fn, "bins", 60, 5, 10000000, 0);
    o.volume = tsimL_get_num(L, 1, fn, "volume", 0, 0, HUGE_VAL, TSIML_LO_OPEN);
    int smooth = (int)tsimL_get_int(L, 1, fn, "smooth", 1, 0, 100, 0);
    double *buf = lua_newuserdatauv(L, 2 * o.nbins * sizeof(double), 0), used;
    tsim_err e = {0};
    if (tsim_rdf(pos, n, &o, buf, buf + o.nbins, &used, &e)) return tsimL_core_error(L, fn, e.code, e.msg);
    lua_createtable(L, 0, 8);
    tsimL_push_numarray(L, buf, o.nbins);
    lua_setfield(L, -2, "r");
    tsimL_push_numarray(L, buf + o.nbins, o.nbins);
    lua_setfield(L, -2, "g");
    tsimL_set_num(L, "range", used);
    double rp, gp, rm;
    if (tsim_rdf_landmarks(buf, buf + o.nbins, o.nbins, smooth, &rp, &gp, &rm, &e) == TSIM_OK) {
        tsimL_set_num(L, "r_max", rp);
        tsimL_set_num(L, "g_max", gp);
        tsimL_set_num(L, "first_min", rm);
    } else {
        const char *m = strstr(e.msg, ": ");
        tsimL_set_str(L, "landmarks_error", m ? m + 2 : e.msg);
    }
    return 1;
}

/* ------------------------------------------------------------ bond order ---- */

/* (t[, { k }]) -> the table { pos = t:positions(), box = t:box(), offset = t:offset(), k } at index 1 */
static void tissue_to_fields(lua_State *L)
{
    lua_createtable(L, 0, 4);
    static const char *const m[] = {"positions", "box", "offset"}, *const f[] = {"pos", "box", "offset"};
    for (int i = 0; i < 3; i++) {
        lua_getfield(L, 1, m[i]);
        lua_pushvalue(L, 1);
        lua_call(L, 1, 1);
        lua_setfield(L, -2, f[i]);
    }
    if (lua_istable(L, 2)) {
        lua_getfield(L, 2, "k");
        lua_setfield(L, -2, "k");
    }
    lua_replace(L, 1);
    lua_settop(L, 1);
}

static int l_bond_order(lua_State *L)
{
    const char *fn = "tsim.analysis.bond_order";
    static const char *const keys[] = {"pos", "box", "offset", "k", NULL};
    if (lua_type(L, 1) == LUA_TUSERDATA) tissue_to_fields(L);
    tsimL_check_fields(L, 1, fn, keys);
    int dim = 0;
    size_t n;
    double *pos = tsimL_field_points(L, 1, fn, "pos", TSIML_REQUIRED, &dim, &n);
    if (dim != 3) tsimL_field_error(L, fn, "pos", "must hold 3D points (Steinhardt order is 3D), got %dD", dim);
    double box[3];
    if (!get_box(L, 1, fn, 3, box)) tsimL_field_error(L, fn, "box", "is required (a periodic box, µm)");
    double off = tsimL_get_num(L, 1, fn, "offset", 0, -HUGE_VAL, HUGE_VAL, 0);
    int k = (int)tsimL_get_int(L, 1, fn, "k", 12, 1, TSIM_BOND_KMAX, 0);
    tsim_bond_order_result r;
    tsim_err e = {0};
    if (tsim_bond_order(pos, n, box, off, k, &r, &e)) return tsimL_core_error(L, fn, e.code, e.msg);
    lua_createtable(L, 0, 9);
    tsimL_set_num(L, "q4", r.q4);
    tsimL_set_num(L, "q6", r.q6);
    tsimL_set_num(L, "q4_se", r.q4_se);
    tsimL_set_num(L, "q6_se", r.q6_se);
    tsimL_set_num(L, "Q4", r.Q4);
    tsimL_set_num(L, "Q6", r.Q6);
    tsimL_set_num(L, "q6_sq", r.q6_sq);
    tsimL_set_int(L, "k", r.k);
    tsimL_set_int(L, "n", (long long)n);
    return 1;
}

/* ------------------------------------------------------------- rheology ---- */

static int l_yield(lua_State *L)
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

static int l_steady_state(lua_State *L)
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

static int l_viscosity(lua_State *L)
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

/* ---------------------------------------------------------------- tracks ---- */

/* __gc of the buffer that holds the C struct while read_tracks builds its tables */
static int tracks_gc(lua_State *L)
{
    tsim_tracks *t = lua_touserdata(L, 1);
    tsim_tracks_free(t);
    return 0;
}

static int l_track_pair(lua_State *L);
static void push_tracks_provenance(lua_State *L, const tsim_tracks *t);

static int l_read_tracks(lua_State *L)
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
static int l_track_pair(lua_State *L)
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

/* ------------------------------------------------------------------- fits ---- */

/* f(x) or obj:f(x) for x a number or an array of numbers: the value(s) of eval(p, x) */
static int map_numbers(lua_State *L, const char *name, double (*eval)(const void *, double), const void *p)
{
    int a = (lua_type(L, 1) == LUA_TTABLE && lua_gettop(L) >= 2) ? 2 : 1;
    if (lua_type(L, a) == LUA_TNUMBER) {
        lua_pushnumber(L, eval(p, lua_tonumber(L, a)));
        return 1;
    }
    size_t n;
    double *x = tsimL_check_numarray(L, a, name, "argument x", 0, &n);
    for (size_t i = 0; i < n; i++) x[i] = eval(p, x[i]);
    tsimL_push_numarray(L, x, n);
    return 1;
}

static double fit_value(const void *r, double x) { return tsim_fit_eval((const tsim_fit *)r, x); }
static double gmm_value(const void *g, double x) { return tsim_gmm_density((const tsim_gmm *)g, x); }

/* r.eval(x): upvalue 1 is the fit */
static int fit_eval(lua_State *L) { return map_numbers(L, "eval", fit_value, lua_touserdata(L, lua_upvalueindex(1))); }

static void push_fit(lua_State *L, const tsim_fit *r)
{
    lua_createtable(L, 0, 20);
    lua_createtable(L, 0, r->np + 1);
    lua_createtable(L, 0, r->np);
    for (int k = 0; k < r->np; k++) {
        lua_pushnumber(L, r->p[k]);
        lua_setfield(L, -4, r->name[k]);
        lua_pushnumber(L, r->se[k]);
        lua_setfield(L, -3, r->name[k]);
        lua_pushboolean(L, r->fixed[k]);
        lua_setfield(L, -2, r->name[k]);
    }
    lua_setfield(L, -3, "fixed");
    if (r->model == TSIM_FIT_HERSCHEL_BULKLEY) {
        lua_pushnumber(L, r->tau_c_se);
        lua_setfield(L, -2, "tau_c");
    }
    lua_setfield(L, -2, "se");
    if (r->model == TSIM_FIT_HERSCHEL_BULKLEY) {
        tsimL_set_num(L, "tau_c", r->tau_c);
        tsimL_set_num(L, "tau_c_se", r->tau_c_se);
        if (r->tau_c_note) tsimL_set_str(L, "tau_c_note", r->tau_c_note);
        tsimL_set_bool(L, "at_bound", r->at_bound);
        if (r->at_bound) tsimL_set_num(L, "sigma0_upper", r->upper);
    }
    if (r->warning) tsimL_set_str(L, "warning", r->warning);
    tsimL_set_str(L, "model", tsim_fit_model_name(r->model));
    tsimL_set_num(L, "chi2", r->chi2);
    tsimL_set_num(L, "dof", r->dof);
    tsimL_set_num(L, "chi2_dof", r->chi2_dof);
    tsimL_set_num(L, "r2", r->r2);
    tsimL_set_int(L, "npoints", (long long)r->n); /* not "n": that is the HB exponent */
    tsimL_set_int(L, "iterations", r->iterations);
    tsimL_set_bool(L, "log", r->logspace);
    tsimL_set_bool(L, "weighted", r->weighted);
    tsimL_set_bool(L, "linear", r->linear);
    tsim_fit *u = lua_newuserdatauv(L, sizeof *u, 0);
    *u = *r;
    lua_pushcclosure(L, fit_eval, 1);
    lua_setfield(L, -2, "eval");
}

typedef int (*fit_fn)(const double *, const double *, size_t, const tsim_fit_opts *, tsim_fit *, tsim_err *);

/* shared driver: xname/yname the data fields (yalt an accepted alias for yname),
 * fixname the fixable parameter's field (or NULL), required: it must be given */
static int run_fit(lua_State *L, const char *fn, fit_fn f, const char *xname, const char *yname,
                   const char *yalt, const char *fixname, int fix_required, double fix_lo, int fix_open,
                   int bounded)
{
    const char *keys[16];
    int nk = 0;
    keys[nk++] = xname;
    keys[nk++] = yname;
    if (yalt) keys[nk++] = yalt;
    if (fixname) keys[nk++] = fixname;
    if (bounded) keys[nk++] = "nonnegative";
    static const char *const common[] = {"sigma", "log", "xmin", "xmax", "drop_zeros", "max_iter", NULL};
    for (int i = 0; common[i]; i++) keys[nk++] = common[i];
    keys[nk] = NULL;
    tsimL_check_fields(L, 1, fn, keys);
    size_t n, ny, ns;
    double *x = tsimL_field_numarray(L, 1, fn, xname, TSIML_REQUIRED, 1, &n);
    const char *yn = yname;
    if (yalt) {
        lua_getfield(L, 1, yname);
        int has = !lua_isnil(L, -1);
        lua_pop(L, 1);
        if (!has) {
            lua_getfield(L, 1, yalt);
            if (!lua_isnil(L, -1)) yn = yalt;
            lua_pop(L, 1);
        }
    }
    double *y = tsimL_field_numarray(L, 1, fn, yn, TSIML_REQUIRED, 1, &ny);
    same_len(L, fn, yn, ny, xname, n);
    tsim_fit_opts o;
    tsim_fit_opts_init(&o);
    o.sigma = tsimL_field_numarray(L, 1, fn, "sigma", 0, 1, &ns);
    if (o.sigma) same_len(L, fn, "sigma", ns, xname, n);
    o.logspace = tsimL_get_bool(L, 1, fn, "log", 0);
    o.xmin = tsimL_get_num(L, 1, fn, "xmin", NAN, -HUGE_VAL, HUGE_VAL, 0);
    o.xmax = tsimL_get_num(L, 1, fn, "xmax", NAN, -HUGE_VAL, HUGE_VAL, 0);
    o.drop_nonpositive = tsimL_get_bool(L, 1, fn, "drop_zeros", 0);
    o.max_iter = (int)tsimL_get_int(L, 1, fn, "max_iter", 500, 1, 1000000, 0);
    if (bounded) o.nonnegative = tsimL_get_bool(L, 1, fn, "nonnegative", 0);
    if (fixname)
        o.fixed = tsimL_get_num(L, 1, fn, fixname, NAN, fix_lo, HUGE_VAL,
                                (fix_required ? TSIML_REQUIRED : 0) | (fix_open ? TSIML_LO_OPEN : 0));
    tsim_fit r;
    tsim_err e = {0};
    if (f(x, y, n, &o, &r, &e)) return tsimL_core_error(L, fn, e.code, e.msg);
    push_fit(L, &r);
    return 1;
}

static int l_fit_line(lua_State *L)
{
    return run_fit(L, "tsim.fit.line", tsim_fit_line, "x", "y", NULL, NULL, 0, 0, 0, 0);
}
static int l_fit_power_law(lua_State *L)
{
    return run_fit(L, "tsim.fit.power_law", tsim_fit_power_law, "x", "y", NULL, "beta", 0, -HUGE_VAL, 0, 0);
}
static int l_fit_hb(lua_State *L)
{
    return run_fit(L, "tsim.fit.herschel_bulkley", tsim_fit_herschel_bulkley, "rate", "stress", NULL, "n", 0, 0, 1, 1);
}
static int l_fit_gaussian(lua_State *L)
{
    return run_fit(L, "tsim.fit.gaussian", tsim_fit_gaussian, "x", "y", NULL, NULL, 0, 0, 0, 0);
}
static int l_fit_stretched(lua_State *L)
{
    return run_fit(L, "tsim.fit.stretched_exp", tsim_fit_stretched_exp, "x", "p", "y", "alpha", 0, 0, 1, 0);
}
static int l_fit_d2min_small(lua_State *L)
{
    return run_fit(L, "tsim.fit.d2min_small", tsim_fit_d2min_small, "x", "p", "y", "Ng", 0, 0, 1, 0);
}
static int l_fit_d2min_large(lua_State *L)
{
    return run_fit(L, "tsim.fit.d2min_large", tsim_fit_d2min_large, "x", "p", "y", "alpha", 1, 0, 1, 0);
}

/* g.density(x): upvalue 1 is the mixture */
static int gmm_density(lua_State *L)
{
    return map_numbers(L, "density", gmm_value, lua_touserdata(L, lua_upvalueindex(1)));
}

static int l_fit_gmm(lua_State *L)
{
    const char *fn = "tsim.fit.gmm";
    static const char *const keys[] = {"data", "k", "log", "seed", "starts", "max_iter", "tol", NULL};
    tsimL_check_fields(L, 1, fn, keys);
    size_t n;
    double *x = tsimL_field_numarray(L, 1, fn, "data", TSIML_REQUIRED, 1, &n);
    tsim_gmm_opts o;
    tsim_gmm_opts_init(&o);
    o.k = (int)tsimL_get_int(L, 1, fn, "k", 2, 1, TSIM_GMM_MAXK, 0);
    o.log = tsimL_get_bool(L, 1, fn, "log", 0);
    o.seed = (unsigned long)tsimL_get_int(L, 1, fn, "seed", 1, 0, 4294967295LL, 0);
    o.n_starts = (int)tsimL_get_int(L, 1, fn, "starts", 10, 1, 100000, 0);
    o.max_iter = (int)tsimL_get_int(L, 1, fn, "max_iter", 2000, 1, 100000000, 0);
    o.tol = tsimL_get_num(L, 1, fn, "tol", 1e-8, 0, HUGE_VAL, TSIML_LO_OPEN);
    tsim_gmm *g = lua_newuserdatauv(L, sizeof *g, 0);
    tsim_err e = {0};
    if (tsim_gmm_fit(x, n, &o, g, &e)) return tsimL_core_error(L, fn, e.code, e.msg);
    int gi = lua_gettop(L);
    lua_createtable(L, 0, 14);
    tsimL_push_numarray(L, g->weights, (size_t)g->k);
    lua_setfield(L, -2, "weights");
    tsimL_push_numarray(L, g->means, (size_t)g->k);
    lua_setfield(L, -2, "means");
    tsimL_push_numarray(L, g->sds, (size_t)g->k);
    lua_setfield(L, -2, "sds");
    tsimL_set_num(L, "loglik", g->loglik);
    tsimL_set_num(L, "loglik_data", g->loglik_data);
    tsimL_set_num(L, "bic", g->bic);
    tsimL_set_num(L, "aic", g->aic);
    tsimL_set_int(L, "k", g->k);
    tsimL_set_int(L, "n", (long long)g->n);
    tsimL_set_bool(L, "log", g->log);
    tsimL_set_bool(L, "converged", g->converged);
    tsimL_set_int(L, "iterations", g->iterations);
    lua_pushvalue(L, gi);
    lua_pushcclosure(L, gmm_density, 1);
    lua_setfield(L, -2, "density");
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

static int l_oscillatory(lua_State *L)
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

static int l_relaxation(lua_State *L)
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

static int l_creep_analysis(lua_State *L)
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

static int l_avalanches(lua_State *L)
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
static int l_tracks_dynamics(lua_State *L, const char *fn, int isf)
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

/* ======================================== end of the rheometer analyses ===== */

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
    {"rdf", l_rdf},
    {"bond_order", l_bond_order},     /* (t) or { pos, box, offset, k = 12 } -> {q6, Q6, q4, Q4} */                   /* { pos, box, range, bins, ... } -> {r, g, ...} */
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
