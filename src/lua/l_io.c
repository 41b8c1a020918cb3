/* l_io — Lua binding of the H5MD writer/reader and the frame export (src/io/h5md.h, src/io/xyz.h).
 *
 *   local f = tsim.h5.create{ path = "run.h5", overwrite = false }
 *   f:param("phi", 0.77); f:param("types/A/E", 1e-3, "MPa"); f:param("integrator", "euler")
 *   f:particles{ species = {...}, radius = {...}, box = L }
 *   f:frame{ step = 10, time = 100, positions = P, image = I, box = L, offset = d, strain = g }
 *   f:series("shear_stress", "Pa", step, time, value_or_array)
 *   f:dataset("/tsim/analysis/d2min", "um^2", array_or_array_of_rows)
 *   f:flush(); f:close{ complete = true }       -- __gc / __close: complete = false
 *
 *   local r = tsim.h5.open("run.h5")            -- or tsim.h5.open{ path = "run.h5" }
 *   r:info(); r:frame(k) (1-based); r:particles(); r:series(name); r:param(key); r:close()
 *
 *   tsim.write_xyz{ path =, positions =, species =, radius =, box =, offset =, step =,
 *                   time =, append = false }    -- and tsim.write_dump{ same }
 *
 * Every error raises, naming the Lua function; failures of the world (file exists,
 * unwritable path, disk full) raise too, with the path and the cause.  No Lua error is
 * raised while C owns memory or an HDF5 handle: the core functions release theirs before
 * returning, scratch arrays are userdata on the stack, and file handles belong to their
 * userdata (closed by __gc / __close).
 */
#include "lua/lbind.h"
#include "io/h5md.h"
#include "io/xyz.h"

#include <math.h>
#include <string.h>

#define H5FILE_MT "tsim.H5File"
#define H5READ_MT "tsim.H5Reader"

typedef struct { tsim_h5 *h; } lh5;
typedef struct { tsim_h5r *r; } lh5r;

/* The shared helpers of lbind.h under the names this file uses: core errors as
 * "<fn>: <message>", array fields of at least one entry, points in 3D. */
#define raise_core(L, fn, msg) tsimL_core_error(L, fn, 0, msg)
#define field_numarray(L, idx, fn, field, required, n) \
    tsimL_field_numarray(L, idx, fn, field, (required) ? TSIML_REQUIRED : 0, 1, n)
#define field_points(L, idx, fn, field, required, n) \
    tsimL_field_points(L, idx, fn, field, (required) ? TSIML_REQUIRED : 0, &(int){3}, n)

/* n, or 1 for an empty array (userdata of size 0 are fine, but keep pointers distinct). */
static size_t atleast1(size_t n) { return n ? n : 1; }

static const char *arg_str(lua_State *L, int idx, const char *fn, const char *what, int optional)
{
    int t = lua_type(L, idx);
    if (optional && t <= LUA_TNIL) return NULL;
    if (t != LUA_TSTRING)
        tsimL_error(L, fn, "argument %d (%s) must be a string, got %s", idx - 1, what, luaL_typename(L, idx));
    return lua_tostring(L, idx);
}

static long long arg_int(lua_State *L, int idx, const char *fn, const char *what)
{
    int ok = 0;
    lua_Integer v = lua_tointegerx(L, idx, &ok);
    if (!ok || lua_type(L, idx) != LUA_TNUMBER)
        tsimL_error(L, fn, "argument %d (%s) must be an integer, got %s", idx - 1, what,
                    lua_type(L, idx) == LUA_TNUMBER ? "a non-integer number" : luaL_typename(L, idx));
    return (long long)v;
}

static double arg_num(lua_State *L, int idx, const char *fn, const char *what)
{
    if (lua_type(L, idx) != LUA_TNUMBER)
        tsimL_error(L, fn, "argument %d (%s) must be a number, got %s", idx - 1, what, luaL_typename(L, idx));
    double v = lua_tonumber(L, idx);
    if (!isfinite(v)) tsimL_error(L, fn, "argument %d (%s) must be finite, got %g", idx - 1, what, v);
    return v;
}

/* doubles -> ints (new userdata pushed): each must be an integer >= lo. */
static int *to_ints(lua_State *L, const double *v, size_t n, const char *fn, const char *what, int lo)
{
    int *out = (int *)lua_newuserdatauv(L, atleast1(n) * sizeof(int), 0);
    for (size_t i = 0; i < n; i++) {
        if (v[i] != floor(v[i]) || v[i] < lo || v[i] > 2147483647.0)
            tsimL_error(L, fn, "%s[%zu] must be an integer >= %d, got %g", what, i + 1, lo, v[i]);
        out[i] = (int)v[i];
    }
    return out;
}

/* ---------------------------------------------------------------------------------- */
/* tsim.H5File                                                                          */

static const char *file_path(lua_State *L, int idx)
{
    lua_getiuservalue(L, idx, 1);
    const char *p = lua_tostring(L, -1);
    lua_pop(L, 1); /* still referenced by the userdata */
    return p ? p : "?";
}

/* Field `field` of the table at idx: an array of strings (the type names), or NULL and
 * *n = 0 when absent.  The strings stay on the Lua stack's table (not popped). */
static const char **field_names(lua_State *L, int idx, const char *fn, const char *field, int *n)
{
    *n = 0;
    if (lua_getfield(L, idx, field) == LUA_TNIL) {
        lua_pop(L, 1);
        return NULL;
    }
    if (!lua_istable(L, -1)) {
        tsimL_error(L, fn, "field '%s' must be an array of strings (the type names)", field);
        return NULL;
    }
    lua_Integer len = luaL_len(L, -1);
    if (len < 0 || len > 100000) {
        tsimL_error(L, fn, "field '%s' has %lld entries (at most 100000)", field, (long long)len);
        return NULL;
    }
    const char **v = (const char **)lua_newuserdatauv(L, (size_t)(len ? len : 1) * sizeof *v, 0);
    lua_pushvalue(L, -2);
    for (lua_Integer k = 1; k <= len; k++) {
        if (lua_rawgeti(L, -1, k) != LUA_TSTRING) {
            tsimL_error(L, fn, "field '%s'[%lld] must be a string, got %s", field, (long long)k, luaL_typename(L, -1));
            return NULL;
        }
        v[k - 1] = lua_tostring(L, -1); /* kept alive by the table */
        lua_pop(L, 1);
    }
    lua_pop(L, 1);
    lua_remove(L, -2); /* the table stays referenced by the argument table; the array on top */
    *n = (int)len;
    return v;
}

static tsim_h5 *check_file(lua_State *L, const char *fn)
{
    lh5 *u = (lh5 *)luaL_checkudata(L, 1, H5FILE_MT);
    if (!u->h) tsimL_error(L, fn, "file '%s' is closed", file_path(L, 1));
    return u->h;
}

static int fail_h5(lua_State *L, const char *fn, tsim_h5 *h)
{
    return raise_core(L, fn, tsim_h5_error(h)->msg);
}

static int l_create(lua_State *L)
{
    static const char *fn = "tsim.h5.create";
    static const char *const keys[] = {"path", "overwrite", "author", "email", "xdmf", NULL};
    static const char *const xdmf_modes[] = {"relative", "absolute", "none", NULL};
    const char *path, *author = NULL, *email = NULL, *xdmf = "relative";
    int overwrite = 0;
    if (lua_type(L, 1) == LUA_TSTRING) {
        path = lua_tostring(L, 1);
    } else {
        tsimL_check_fields(L, 1, fn, keys);
        path = tsimL_get_str(L, 1, fn, "path", NULL, TSIML_REQUIRED);
        overwrite = tsimL_get_bool(L, 1, fn, "overwrite", 0);
        author = tsimL_get_str(L, 1, fn, "author", NULL, 0);
        email = tsimL_get_str(L, 1, fn, "email", NULL, 0);
        xdmf = tsimL_get_str(L, 1, fn, "xdmf", "relative", 0);
        int ok = 0;
        for (int i = 0; xdmf_modes[i]; i++) ok |= strcmp(xdmf, xdmf_modes[i]) == 0;
        if (!ok) return tsimL_error(L, fn, "field 'xdmf' must be \"relative\", \"absolute\" or \"none\", got \"%s\"", xdmf);
        if (author && !*author) return tsimL_error(L, fn, "field 'author' must be a non-empty string");
    }
    lh5 *u = (lh5 *)lua_newuserdatauv(L, sizeof *u, 1);
    u->h = NULL;
    luaL_setmetatable(L, H5FILE_MT);
    lua_pushstring(L, path);
    lua_setiuservalue(L, -2, 1);
    tsim_err e;
    u->h = tsim_h5_create(path, overwrite, NULL, &e);
    if (!u->h) return raise_core(L, fn, e.msg);
    if (author && tsim_h5_author(u->h, author, email, NULL)) return fail_h5(L, fn, u->h);
    tsim_h5_xdmf(u->h, strcmp(xdmf, "none") == 0 ? TSIM_XDMF_NONE
                       : strcmp(xdmf, "absolute") == 0 ? TSIM_XDMF_ABSOLUTE : TSIM_XDMF_RELATIVE);
    return 1;
}

/* f:param(key, value [, unit]) */
typedef struct {
    int (*num)(tsim_h5 *, const char *, double, const char *, tsim_err *);
    int (*i)(tsim_h5 *, const char *, long long, const char *, tsim_err *);
    int (*str)(tsim_h5 *, const char *, const char *, tsim_err *);
} put_fns;

/* f:param / f:meta: one scalar dataset (number, integer, string or boolean) */
static int put_scalar(lua_State *L, const char *fn, const put_fns *p)
{
    tsim_h5 *h = check_file(L, fn);
    const char *key = arg_str(L, 2, fn, "key", 0);
    const char *unit = arg_str(L, 4, fn, "unit", 1);
    int rc;
    switch (lua_type(L, 3)) {
    case LUA_TNUMBER:
        if (lua_isinteger(L, 3)) rc = p->i(h, key, (long long)lua_tointeger(L, 3), unit, NULL);
        else {
            double v = lua_tonumber(L, 3);
            if (!isfinite(v)) return tsimL_error(L, fn, "value of \"%s\" must be finite, got %g", key, v);
            rc = p->num(h, key, v, unit, NULL);
        }
        break;
    case LUA_TSTRING:
        if (unit) return tsimL_error(L, fn, "a string parameter (\"%s\") takes no unit", key);
        rc = p->str(h, key, lua_tostring(L, 3), NULL);
        break;
    case LUA_TBOOLEAN:
        if (unit) return tsimL_error(L, fn, "a boolean parameter (\"%s\") takes no unit", key);
        rc = p->str(h, key, lua_toboolean(L, 3) ? "true" : "false", NULL);
        break;
    default:
        return tsimL_error(L, fn, "value of \"%s\" must be a number, string or boolean, got %s", key,
                           luaL_typename(L, 3));
    }
    if (rc) return fail_h5(L, fn, h);
    lua_settop(L, 1);
    return 1;
}

static int f_param(lua_State *L)
{
    static const put_fns p = {tsim_h5_param_num, tsim_h5_param_int, tsim_h5_param_str};
    return put_scalar(L, "tsim.H5File:param", &p);
}

/* f:meta(key, value [, unit]): /tsim/<key> (provenance) */
static int f_meta(lua_State *L)
{
    static const put_fns p = {tsim_h5_meta_num, tsim_h5_meta_int, tsim_h5_meta_str};
    return put_scalar(L, "tsim.H5File:meta", &p);
}

/* f:particles{ species =, radius =, box = } */
static int f_particles(lua_State *L)
{
    static const char *fn = "tsim.H5File:particles";
    static const char *const keys[] = {"species", "radius", "box", "names", NULL};
    tsim_h5 *h = check_file(L, fn);
    tsimL_check_fields(L, 2, fn, keys);
    double box = tsimL_get_num(L, 2, fn, "box", 0, 0, HUGE_VAL, TSIML_REQUIRED | TSIML_LO_OPEN);
    size_t ns = 0, nr = 0;
    double *sd = field_numarray(L, 2, fn, "species", 1, &ns);
    int *sp = to_ints(L, sd, ns, fn, "field 'species'", 0);
    double *rad = field_numarray(L, 2, fn, "radius", 0, &nr);
    if (rad && nr != ns)
        return tsimL_error(L, fn, "field 'radius' has %zu entries but 'species' has %zu", nr, ns);
    if (ns > 2147483647u) return tsimL_error(L, fn, "too many cells (%zu)", ns);
    int nn = 0;
    const char **names = field_names(L, 2, fn, "names", &nn);
    if (tsim_h5_particles(h, (int)ns, sp, rad, box, nn, names, NULL)) return fail_h5(L, fn, h);
    lua_settop(L, 1);
    return 1;
}

/* f:frame{ step =, time =, positions =, image =, box =, offset =, strain = } */
static int f_frame(lua_State *L)
{
    static const char *fn = "tsim.H5File:frame";
    static const char *const keys[] = {"step", "time", "positions", "image", "box", "offset", "strain", NULL};
    tsim_h5 *h = check_file(L, fn);
    tsimL_check_fields(L, 2, fn, keys);
    long long step = tsimL_get_int(L, 2, fn, "step", 0, 0, (long long)9e18, TSIML_REQUIRED);
    double time = tsimL_get_num(L, 2, fn, "time", 0, -HUGE_VAL, HUGE_VAL, TSIML_REQUIRED);
    double box = tsimL_get_num(L, 2, fn, "box", 0, 0, HUGE_VAL, TSIML_REQUIRED | TSIML_LO_OPEN);
    double off = tsimL_get_num(L, 2, fn, "offset", 0, -HUGE_VAL, HUGE_VAL, 0);
    double strain = tsimL_get_num(L, 2, fn, "strain", 0, -HUGE_VAL, HUGE_VAL, 0);
    size_t n = 0, ni = 0;
    double *pos = field_points(L, 2, fn, "positions", 1, &n);
    double *imd = field_points(L, 2, fn, "image", 0, &ni);
    int *img = NULL;
    if (imd) {
        if (ni != n) return tsimL_error(L, fn, "field 'image' has %zu points but 'positions' has %zu", ni, n);
        img = (int *)lua_newuserdatauv(L, 3 * n * sizeof(int), 0);
        for (size_t i = 0; i < 3 * n; i++) {
            if (imd[i] != floor(imd[i]) || fabs(imd[i]) > 2147483647.0)
                return tsimL_error(L, fn, "field 'image'[%zu] must have integer components, got %g", i / 3 + 1,
                                   imd[i]);
            img[i] = (int)imd[i];
        }
    }
    if (n > 2147483647u) return tsimL_error(L, fn, "too many cells (%zu)", n);
    if (tsim_h5_frame(h, (long)step, time, (int)n, pos, img, box, off, strain, NULL)) return fail_h5(L, fn, h);
    lua_settop(L, 1);
    return 1;
}

/* f:series(name, unit, step, time, value_or_array) */
static int f_series(lua_State *L)
{
    static const char *fn = "tsim.H5File:series";
    tsim_h5 *h = check_file(L, fn);
    const char *name = arg_str(L, 2, fn, "name", 0);
    const char *unit = arg_str(L, 3, fn, "unit", 1);
    long long step = arg_int(L, 4, fn, "step");
    double time = arg_num(L, 5, fn, "time");
    double one, *v;
    size_t n = 1;
    if (lua_type(L, 6) == LUA_TNUMBER) {
        one = arg_num(L, 6, fn, "value");
        v = &one;
    } else if (lua_type(L, 6) == LUA_TTABLE) {
        v = tsimL_check_numarray(L, 6, fn, "argument 5 (value)", 1, &n);
    } else {
        return tsimL_error(L, fn, "argument 5 (value) must be a number or an array of numbers, got %s",
                           luaL_typename(L, 6));
    }
    if (n > 1000000) return tsimL_error(L, fn, "value has %zu components (at most 1e6)", n);
    if (tsim_h5_series(h, name, unit, (long)step, time, v, (int)n, NULL)) return fail_h5(L, fn, h);
    lua_settop(L, 1);
    return 1;
}

/* f:dataset(path, unit, array | array of equal-length rows) */
static int f_dataset(lua_State *L)
{
    static const char *fn = "tsim.H5File:dataset";
    tsim_h5 *h = check_file(L, fn);
    const char *path = arg_str(L, 2, fn, "path", 0);
    const char *unit = arg_str(L, 3, fn, "unit", 1);
    if (lua_type(L, 4) != LUA_TTABLE)
        return tsimL_error(L, fn, "argument 3 (data) must be an array of numbers or of rows, got %s",
                           luaL_typename(L, 4));
    long dims[2];
    int rank;
    double *data;
    size_t rows = (size_t)lua_rawlen(L, 4);
    int first = rows ? lua_rawgeti(L, 4, 1) : LUA_TNIL;
    if (rows) lua_pop(L, 1);
    if (first == LUA_TTABLE) {
        rank = 2;
        lua_rawgeti(L, 4, 1);
        size_t cols = (size_t)lua_rawlen(L, -1);
        lua_pop(L, 1);
        data = (double *)lua_newuserdatauv(L, atleast1(rows * cols) * sizeof(double), 0);
        for (size_t i = 0; i < rows; i++) {
            lua_rawgeti(L, 4, (lua_Integer)i + 1);
            char what[48];
            snprintf(what, sizeof what, "argument 3 (data) row %zu", i + 1);
            size_t m = 0;
            double *row = tsimL_check_numarray(L, -1, fn, what, 0, &m);
            if (m != cols)
                return tsimL_error(L, fn, "argument 3 (data) row %zu has %zu entries, row 1 has %zu", i + 1, m, cols);
            memcpy(data + i * cols, row, cols * sizeof(double));
            lua_pop(L, 2);
        }
        dims[0] = (long)rows;
        dims[1] = (long)cols;
    } else {
        rank = 1;
        size_t m = 0;
        data = tsimL_check_numarray(L, 4, fn, "argument 3 (data)", 0, &m);
        dims[0] = (long)m;
    }
    if (tsim_h5_dataset(h, path, unit, data, rank, dims, NULL)) return fail_h5(L, fn, h);
    lua_settop(L, 1);
    return 1;
}

static int f_flush(lua_State *L)
{
    static const char *fn = "tsim.H5File:flush";
    tsim_h5 *h = check_file(L, fn);
    if (tsim_h5_flush(h, NULL)) return fail_h5(L, fn, h);
    lua_settop(L, 1);
    return 1;
}

/* f:close{ complete = true } (or f:close(true)); closing twice is a no-op. */
static int f_close(lua_State *L)
{
    static const char *fn = "tsim.H5File:close";
    lh5 *u = (lh5 *)luaL_checkudata(L, 1, H5FILE_MT);
    int complete = 0;
    if (lua_type(L, 2) == LUA_TTABLE) {
        static const char *const keys[] = {"complete", NULL};
        tsimL_check_fields(L, 2, fn, keys);
        complete = tsimL_get_bool(L, 2, fn, "complete", 0);
    } else if (lua_type(L, 2) == LUA_TBOOLEAN) {
        complete = lua_toboolean(L, 2);
    } else if (!lua_isnoneornil(L, 2)) {
        return tsimL_error(L, fn, "expected { complete = true|false }, got %s", luaL_typename(L, 2));
    }
    if (!u->h) {
        lua_pushboolean(L, 1);
        return 1;
    }
    tsim_h5 *h = u->h;
    u->h = NULL;
    tsim_err e;
    if (tsim_h5_close_e(h, complete, &e)) return raise_core(L, fn, e.msg);
    lua_pushboolean(L, 1);
    return 1;
}

/* __gc and __close: close as incomplete, never raise. */
static int f_gc(lua_State *L)
{
    lh5 *u = (lh5 *)luaL_checkudata(L, 1, H5FILE_MT);
    if (u->h) {
        tsim_h5 *h = u->h;
        u->h = NULL;
        tsim_h5_close(h, 0);
    }
    return 0;
}

static int f_path(lua_State *L)
{
    luaL_checkudata(L, 1, H5FILE_MT);
    lua_pushstring(L, file_path(L, 1));
    return 1;
}

static int f_nframes(lua_State *L)
{
    tsim_h5 *h = check_file(L, "tsim.H5File:nframes");
    lua_pushinteger(L, (lua_Integer)tsim_h5_nframes(h));
    return 1;
}

static int f_isopen(lua_State *L)
{
    lh5 *u = (lh5 *)luaL_checkudata(L, 1, H5FILE_MT);
    lua_pushboolean(L, u->h != NULL);
    return 1;
}

static int f_tostring(lua_State *L)
{
    lh5 *u = (lh5 *)luaL_checkudata(L, 1, H5FILE_MT);
    if (u->h)
        lua_pushfstring(L, "tsim.H5File: %s (open, %I frames)", file_path(L, 1), (lua_Integer)tsim_h5_nframes(u->h));
    else
        lua_pushfstring(L, "tsim.H5File: %s (closed)", file_path(L, 1));
    return 1;
}

/* ---------------------------------------------------------------------------------- */
/* tsim.H5Reader                                                                        */

static tsim_h5r *check_reader(lua_State *L, const char *fn, tsim_h5r_info *info)
{
    lh5r *u = (lh5r *)luaL_checkudata(L, 1, H5READ_MT);
    if (!u->r) tsimL_error(L, fn, "file '%s' is closed", file_path(L, 1));
    if (info) tsim_h5r_info_get(u->r, info);
    return u->r;
}

static int l_open(lua_State *L)
{
    static const char *fn = "tsim.h5.open";
    static const char *const keys[] = {"path", NULL};
    const char *path;
    if (lua_type(L, 1) == LUA_TSTRING) {
        path = lua_tostring(L, 1);
    } else {
        tsimL_check_fields(L, 1, fn, keys);
        path = tsimL_get_str(L, 1, fn, "path", NULL, TSIML_REQUIRED);
    }
    lh5r *u = (lh5r *)lua_newuserdatauv(L, sizeof *u, 1);
    u->r = NULL;
    luaL_setmetatable(L, H5READ_MT);
    lua_pushstring(L, path);
    lua_setiuservalue(L, -2, 1);
    tsim_err e;
    u->r = tsim_h5_open_read(path, &e);
    if (!u->r) return raise_core(L, fn, e.msg);
    return 1;
}

static void push_info(lua_State *L, const tsim_h5r_info *in)
{
    lua_createtable(L, 0, 8);
    tsimL_set_int(L, "nframes", in->nframes);
    tsimL_set_int(L, "n", in->n);
    lua_pushboolean(L, in->complete);
    lua_setfield(L, -2, "complete");
    lua_pushboolean(L, in->has_image);
    lua_setfield(L, -2, "has_image");
    lua_pushboolean(L, in->has_particles);
    lua_setfield(L, -2, "has_particles");
    if (isfinite(in->box_edge)) tsimL_set_num(L, "box", in->box_edge);
    tsimL_set_str(L, "version", in->version);
    tsimL_set_int(L, "layout", in->layout);
}

static int r_info(lua_State *L)
{
    tsim_h5r_info in;
    check_reader(L, "tsim.H5Reader:info", &in);
    push_info(L, &in);
    return 1;
}

/* r:frame(k), k = 1..nframes -> { step, time, box, offset, strain, positions [, image] } */
static int r_frame(lua_State *L)
{
    static const char *fn = "tsim.H5Reader:frame";
    tsim_h5r_info in;
    tsim_h5r *r = check_reader(L, fn, &in);
    long long k = arg_int(L, 2, fn, "k");
    if (k < 1 || k > in.nframes)
        return tsimL_error(L, fn, "frame %lld out of range [1, %ld] in '%s'%s", k, in.nframes, file_path(L, 1),
                           in.complete ? "" : " (file is incomplete)");
    size_t n = (size_t)in.n;
    double *pos = (double *)lua_newuserdatauv(L, atleast1(3 * n) * sizeof(double), 0);
    int *img = in.has_image ? (int *)lua_newuserdatauv(L, atleast1(3 * n) * sizeof(int), 0) : NULL;
    long step;
    double time, box, off, strain;
    tsim_err e;
    if (tsim_h5r_frame(r, (long)(k - 1), pos, img, &step, &time, &box, &off, &strain, &e))
        return raise_core(L, fn, e.msg);
    lua_createtable(L, 0, 7);
    tsimL_set_int(L, "step", step);
    tsimL_set_num(L, "time", time);
    tsimL_set_num(L, "box", box);
    tsimL_set_num(L, "offset", off);
    tsimL_set_num(L, "strain", strain);
    tsimL_push_points(L, pos, n, 3);
    lua_setfield(L, -2, "positions");
    if (img) {
        lua_createtable(L, (int)n, 0);
        for (size_t i = 0; i < n; i++) {
            lua_createtable(L, 0, 3);
            tsimL_set_int(L, "x", img[3 * i]);
            tsimL_set_int(L, "y", img[3 * i + 1]);
            tsimL_set_int(L, "z", img[3 * i + 2]);
            lua_rawseti(L, -2, (lua_Integer)i + 1);
        }
        lua_setfield(L, -2, "image");
    }
    return 1;
}

static int r_particles(lua_State *L)
{
    static const char *fn = "tsim.H5Reader:particles";
    tsim_h5r_info in;
    tsim_h5r *r = check_reader(L, fn, &in);
    if (!in.has_particles) return tsimL_error(L, fn, "'%s' has no particle data", file_path(L, 1));
    size_t n = (size_t)in.n;
    int *sp = (int *)lua_newuserdatauv(L, atleast1(n) * sizeof(int), 0);
    double *rad = in.has_radius ? (double *)lua_newuserdatauv(L, atleast1(n) * sizeof(double), 0) : NULL;
    tsim_err e;
    if (tsim_h5r_particles(r, sp, rad, &e)) return raise_core(L, fn, e.msg);
    lua_createtable(L, 0, 3);
    lua_createtable(L, (int)n, 0);
    for (size_t i = 0; i < n; i++) {
        lua_pushinteger(L, sp[i]);
        lua_rawseti(L, -2, (lua_Integer)i + 1);
    }
    lua_setfield(L, -2, "species");
    if (rad) {
        tsimL_push_numarray(L, rad, n);
        lua_setfield(L, -2, "radius");
    }
    if (isfinite(in.box_edge)) tsimL_set_num(L, "box", in.box_edge);
    int smax = -1;
    for (size_t i = 0; i < n; i++)
        if (sp[i] > smax) smax = sp[i];
    if (in.ntypes - 1 > smax) smax = in.ntypes - 1;
    lua_createtable(L, smax + 1, 0); /* names[k + 1]: the name of species k, if the file has it */
    for (int k = 0; k <= smax; k++) {
        char nm[256];
        if (tsim_h5r_type_name(r, k, nm, sizeof nm, &e) == TSIM_OK) {
            lua_pushstring(L, nm);
            lua_rawseti(L, -2, k + 1);
        }
    }
    lua_setfield(L, -2, "names");
    return 1;
}

/* r:series(name) -> { step = {...}, time = {...}, value = {...} or {{...}, ...}, unit, ncomp } */
static int r_series(lua_State *L)
{
    static const char *fn = "tsim.H5Reader:series";
    tsim_h5r *r = check_reader(L, fn, NULL);
    const char *name = arg_str(L, 2, fn, "name", 0);
    long ns = 0;
    int nc = 1;
    char unit[64];
    tsim_err e;
    if (tsim_h5r_series_info(r, name, &ns, &nc, unit, sizeof unit, &e)) return raise_core(L, fn, e.msg);
    size_t n = (size_t)ns, m = (size_t)nc;
    long *st = (long *)lua_newuserdatauv(L, atleast1(n) * sizeof(long), 0);
    double *tm = (double *)lua_newuserdatauv(L, atleast1(n) * sizeof(double), 0);
    double *v = (double *)lua_newuserdatauv(L, atleast1(n * m) * sizeof(double), 0);
    if (tsim_h5r_series(r, name, st, tm, v, &e)) return raise_core(L, fn, e.msg);
    lua_createtable(L, 0, 5);
    lua_createtable(L, (int)n, 0);
    for (size_t i = 0; i < n; i++) {
        lua_pushinteger(L, (lua_Integer)st[i]);
        lua_rawseti(L, -2, (lua_Integer)i + 1);
    }
    lua_setfield(L, -2, "step");
    tsimL_push_numarray(L, tm, n);
    lua_setfield(L, -2, "time");
    if (m == 1) {
        tsimL_push_numarray(L, v, n);
    } else {
        lua_createtable(L, (int)n, 0);
        for (size_t i = 0; i < n; i++) {
            tsimL_push_numarray(L, v + i * m, m);
            lua_rawseti(L, -2, (lua_Integer)i + 1);
        }
    }
    lua_setfield(L, -2, "value");
    tsimL_set_str(L, "unit", unit);
    tsimL_set_int(L, "ncomp", nc);
    return 1;
}

/* r:param(key) -> value [, unit] */
static int r_param(lua_State *L)
{
    static const char *fn = "tsim.H5Reader:param";
    tsim_h5r *r = check_reader(L, fn, NULL);
    const char *key = arg_str(L, 2, fn, "key", 0);
    double v;
    char unit[64];
    tsim_err e;
    if (tsim_h5r_param_num(r, key, &v, unit, sizeof unit, &e) == TSIM_OK) {
        if (v == floor(v) && fabs(v) < 9.007199254740992e15) lua_pushinteger(L, (lua_Integer)v);
        else lua_pushnumber(L, v);
        lua_pushstring(L, unit);
        return 2;
    }
    char first[sizeof e.msg];
    memcpy(first, e.msg, sizeof first);
    luaL_Buffer b;
    char *s = luaL_buffinitsize(L, &b, 4096);
    if (tsim_h5r_param_str(r, key, s, 4096, &e) == TSIM_OK) {
        luaL_pushresultsize(&b, strlen(s));
        return 1;
    }
    return raise_core(L, fn, first);
}

static int r_close(lua_State *L)
{
    lh5r *u = (lh5r *)luaL_checkudata(L, 1, H5READ_MT);
    if (u->r) {
        tsim_h5r *r = u->r;
        u->r = NULL;
        tsim_h5r_close(r);
    }
    lua_pushboolean(L, 1);
    return 1;
}

static int r_gc(lua_State *L)
{
    r_close(L);
    return 0;
}

static int r_tostring(lua_State *L)
{
    lh5r *u = (lh5r *)luaL_checkudata(L, 1, H5READ_MT);
    if (u->r) {
        tsim_h5r_info in;
        tsim_h5r_info_get(u->r, &in);
        lua_pushfstring(L, "tsim.H5Reader: %s (%I frames of %d cells, %s)", file_path(L, 1),
                        (lua_Integer)in.nframes, in.n, in.complete ? "complete" : "incomplete");
    } else {
        lua_pushfstring(L, "tsim.H5Reader: %s (closed)", file_path(L, 1));
    }
    return 1;
}

/* ---------------------------------------------------------------------------------- */
/* tsim.write_xyz / tsim.write_dump                                                     */

typedef int (*frame_writer)(const char *, int, long, double, int, const double *, const int *,
                            const double *, const char *const *, int, double, double, const char *,
                            int, tsim_err *);

/* wrap = "cell" (default) | "box"; dump_time = true (default) | false (dump only) */
static int frame_flags(lua_State *L, const char *fn, int dump)
{
    const char *wrap = tsimL_get_str(L, 1, fn, "wrap", "cell", 0);
    if (strcmp(wrap, "cell") != 0 && strcmp(wrap, "box") != 0)
        return tsimL_error(L, fn, "field 'wrap' must be \"cell\" or \"box\", got \"%s\"", wrap);
    int flags = strcmp(wrap, "box") == 0 ? TSIM_TEXT_WRAP_BOX : 0;
    if (dump && !tsimL_get_bool(L, 1, fn, "dump_time", 1)) flags |= TSIM_DUMP_PLAIN;
    return flags;
}

static int write_frame(lua_State *L, const char *fn, frame_writer w)
{
    static const char *const keys[] = {"path", "positions", "species", "radius", "box", "offset", "step", "time",
                                       "append", "names", "info", "wrap", "dump_time", NULL};
    tsimL_check_fields(L, 1, fn, keys);
    int dump = w == tsim_write_dump_ex;
    if (!dump && lua_getfield(L, 1, "dump_time") != LUA_TNIL)
        return tsimL_error(L, fn, "field 'dump_time' is for tsim.write_dump only");
    if (!dump) lua_pop(L, 1);
    int flags = frame_flags(L, fn, dump);
    const char *path = tsimL_get_str(L, 1, fn, "path", NULL, TSIML_REQUIRED);
    double box = tsimL_get_num(L, 1, fn, "box", 0, 0, HUGE_VAL, TSIML_REQUIRED | TSIML_LO_OPEN);
    double off = tsimL_get_num(L, 1, fn, "offset", 0, -HUGE_VAL, HUGE_VAL, 0);
    long long step = tsimL_get_int(L, 1, fn, "step", 0, 0, (long long)9e18, 0);
    double time = tsimL_get_num(L, 1, fn, "time", 0, -HUGE_VAL, HUGE_VAL, 0);
    int append = tsimL_get_bool(L, 1, fn, "append", 0);
    size_t n = 0, ns = 0, nr = 0;
    double *pos = field_points(L, 1, fn, "positions", 1, &n);
    double *sd = field_numarray(L, 1, fn, "species", 0, &ns);
    int *sp = NULL;
    if (sd) {
        if (ns != n) return tsimL_error(L, fn, "field 'species' has %zu entries but 'positions' has %zu", ns, n);
        sp = to_ints(L, sd, ns, fn, "field 'species'", 0);
    }
    double *rad = field_numarray(L, 1, fn, "radius", 0, &nr);
    if (rad && nr != n) return tsimL_error(L, fn, "field 'radius' has %zu entries but 'positions' has %zu", nr, n);
    if (n > 2147483647u) return tsimL_error(L, fn, "too many cells (%zu)", n);
    tsim_err e;
    int nn = 0;
    const char **names = field_names(L, 1, fn, "names", &nn);
    const char *info = tsimL_get_str(L, 1, fn, "info", NULL, 0);
    if (w(path, append, (long)step, time, (int)n, pos, sp, rad, names, nn, box, off, info, flags, &e))
        return raise_core(L, fn, e.msg);
    lua_pushboolean(L, 1);
    return 1;
}

/* tsim.h5.hostname() -> the host name */
static int l_hostname(lua_State *L)
{
    char b[256];
    tsim_h5_hostname(b, sizeof b);
    lua_pushstring(L, b);
    return 1;
}

static int l_write_xyz(lua_State *L) { return write_frame(L, "tsim.write_xyz", tsim_write_xyz_ex); }
static int l_write_dump(lua_State *L) { return write_frame(L, "tsim.write_dump", tsim_write_dump_ex); }

/* ---------------------------------------------------------------------------------- */

static const luaL_Reg file_methods[] = {
    {"param", f_param}, {"meta", f_meta}, {"particles", f_particles}, {"frame", f_frame}, {"series", f_series},
    {"dataset", f_dataset}, {"flush", f_flush}, {"close", f_close}, {"path", f_path},
    {"nframes", f_nframes}, {"isopen", f_isopen}, {NULL, NULL}};
static const luaL_Reg file_meta[] = {{"__tostring", f_tostring}, {NULL, NULL}};
static const luaL_Reg reader_methods[] = {
    {"info", r_info}, {"frame", r_frame}, {"particles", r_particles}, {"series", r_series},
    {"param", r_param}, {"close", r_close}, {"path", f_path}, {NULL, NULL}};
static const luaL_Reg reader_meta[] = {{"__tostring", r_tostring}, {NULL, NULL}};

int tsimL_open_io(lua_State *L)
{
    tsimL_class(L, H5FILE_MT, file_methods, file_meta, f_gc);
    tsimL_class(L, H5READ_MT, reader_methods, reader_meta, r_gc);
    lua_createtable(L, 0, 2);
    lua_pushcfunction(L, l_create);
    lua_setfield(L, -2, "create");
    lua_pushcfunction(L, l_open);
    lua_setfield(L, -2, "open");
    lua_pushcfunction(L, l_hostname);
    lua_setfield(L, -2, "hostname");
    lua_pushstring(L, tsim_h5_git_commit());
    lua_setfield(L, -2, "git_commit");
    lua_setfield(L, -2, "h5");
    lua_pushcfunction(L, l_write_xyz);
    lua_setfield(L, -2, "write_xyz");
    lua_pushcfunction(L, l_write_dump);
    lua_setfield(L, -2, "write_dump");
    return 0;
}
