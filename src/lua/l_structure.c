/* l_structure — tsim.analysis.d2min, histogram, overlap, chi4 and rdf: the structure
 * of a configuration and its change (D²min fields, their overlap Q and χ4, g(r)).
 * Registered by l_analysis.c.  Reference: docs/analysis.md. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "l_analysis.h"

/* ------------------------------------------------------------------- D²min ---- */

int l_d2min(lua_State *L)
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

int l_histogram(lua_State *L)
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

int l_overlap(lua_State *L)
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

int l_chi4(lua_State *L)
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

int l_rdf(lua_State *L)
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

int l_bond_order(lua_State *L)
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

