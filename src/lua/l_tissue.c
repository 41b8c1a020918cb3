/* l_tissue — Lua binding of cell types, tissues and geometries (thin: argument
 * checking and conversion only; the physics is in src/).
 *
 * Userdata classes: "tsim.CellType" (an immutable tsim_celltype by value),
 * "tsim.Tissue" (owns a tsim_tissue*), "tsim.Geometry" (holds a reference to a
 * tsim_geometry).  Misuse raises "<function>: field '<f>' ..." errors; a failure
 * of the world (a checkpoint that cannot be written) raises too, with the path and
 * the cause.  No Lua error is raised while C owns memory: scratch buffers are
 * userdata on the stack.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "lua/interrupt.h"
#include "lua/lbind.h"
#include "core/tsim.h"

#define CT_MT "tsim.CellType"
#define TI_MT "tsim.Tissue"
#define GE_MT "tsim.Geometry"

typedef struct { tsim_tissue *t; } tissue_ud;
typedef struct { tsim_geometry *g; } geom_ud;

/* ---- helpers -------------------------------------------------------------- */
static tsim_tissue *check_tissue(lua_State *L, int idx)
{
    tissue_ud *u = luaL_checkudata(L, idx, TI_MT);
    if (!u->t) luaL_error(L, "tissue: this tissue has been closed");
    return u->t;
}

static void *scratch(lua_State *L, size_t bytes)
{
    return lua_newuserdatauv(L, bytes ? bytes : 1, 0);
}

static tissue_ud *push_tissue(lua_State *L)
{
    tissue_ud *u = lua_newuserdatauv(L, sizeof *u, 0);
    u->t = NULL;
    luaL_setmetatable(L, TI_MT);
    return u;
}

/* ---- cell types ----------------------------------------------------------- */
static const char *const ct_keys[] = {"name", "E", "nu", "mu", "eta", "eta_spread", "v0", "Dr", NULL};

static void read_celltype(lua_State *L, int idx, const char *fn, tsim_celltype *ct)
{
    tsimL_check_fields(L, idx, fn, ct_keys);
    const char *name = tsimL_get_str(L, idx, fn, "name", ct->name, 0);
    if (strlen(name) >= TSIM_NAME_LEN)
        tsimL_field_error(L, fn, "name", "must be shorter than %d characters", TSIM_NAME_LEN);
    char buf[TSIM_NAME_LEN];
    snprintf(buf, sizeof buf, "%s", name);
    memset(ct->name, 0, sizeof ct->name);
    memcpy(ct->name, buf, strlen(buf));
    ct->E = tsimL_get_num(L, idx, fn, "E", ct->E, 0, HUGE_VAL, TSIML_LO_OPEN);
    ct->nu = tsimL_get_num(L, idx, fn, "nu", ct->nu, -1, 0.5, TSIML_LO_OPEN);
    ct->mu = tsimL_get_num(L, idx, fn, "mu", ct->mu, 0, HUGE_VAL, 0);
    ct->eta = tsimL_get_num(L, idx, fn, "eta", ct->eta, 0, HUGE_VAL, TSIML_LO_OPEN);
    ct->eta_spread = tsimL_get_num(L, idx, fn, "eta_spread", ct->eta_spread, 0, 1, TSIML_HI_OPEN);
    ct->v0 = tsimL_get_num(L, idx, fn, "v0", ct->v0, 0, HUGE_VAL, 0);
    ct->Dr = tsimL_get_num(L, idx, fn, "Dr", ct->Dr, 0, HUGE_VAL, 0);
}

static tsim_celltype *push_celltype(lua_State *L, const tsim_celltype *src)
{
    tsim_celltype *ct = lua_newuserdatauv(L, sizeof *ct, 0);
    *ct = *src;
    luaL_setmetatable(L, CT_MT);
    return ct;
}

/* tsim.celltype{ name =, E =, nu =, mu =, eta =, eta_spread =, v0 =, Dr = } */
static int l_celltype(lua_State *L)
{
    tsim_celltype ct;
    tsim_celltype_default(&ct);
    strcpy(ct.name, "A");
    read_celltype(L, 1, "tsim.celltype", &ct);
    push_celltype(L, &ct);
    return 1;
}

/* A:with{ ... } — a copy with changes */
static int ct_with(lua_State *L)
{
    tsim_celltype ct = *(tsim_celltype *)luaL_checkudata(L, 1, CT_MT);
    read_celltype(L, 2, "celltype:with", &ct);
    push_celltype(L, &ct);
    return 1;
}

static int ct_index(lua_State *L)
{
    const tsim_celltype *ct = luaL_checkudata(L, 1, CT_MT);
    const char *k = luaL_checkstring(L, 2);
    if (strcmp(k, "name") == 0) { lua_pushstring(L, ct->name); return 1; }
    if (strcmp(k, "E") == 0) { lua_pushnumber(L, ct->E); return 1; }
    if (strcmp(k, "nu") == 0) { lua_pushnumber(L, ct->nu); return 1; }
    if (strcmp(k, "mu") == 0) { lua_pushnumber(L, ct->mu); return 1; }
    if (strcmp(k, "eta") == 0) { lua_pushnumber(L, ct->eta); return 1; }
    if (strcmp(k, "eta_spread") == 0) { lua_pushnumber(L, ct->eta_spread); return 1; }
    if (strcmp(k, "v0") == 0) { lua_pushnumber(L, ct->v0); return 1; }
    if (strcmp(k, "Dr") == 0) { lua_pushnumber(L, ct->Dr); return 1; }
    if (strcmp(k, "with") == 0) { lua_pushcfunction(L, ct_with); return 1; }
    return tsimL_error(L, "celltype", "no field '%s' (fields: name, E, nu, mu, eta, eta_spread, v0, Dr; method: with)", k);
}

static int ct_tostring(lua_State *L)
{
    const tsim_celltype *ct = luaL_checkudata(L, 1, CT_MT);
    lua_pushfstring(L, "celltype '%s' (E = %f MPa, nu = %f, mu = %f um/s^0.5, eta = %f, eta_spread = %f, v0 = %f um/s, Dr = %f 1/s)",
                    ct->name, ct->E, ct->nu, ct->mu, ct->eta, ct->eta_spread, ct->v0, ct->Dr);
    return 1;
}

static int ct_eq(lua_State *L)
{
    const tsim_celltype *a = luaL_checkudata(L, 1, CT_MT), *b = luaL_checkudata(L, 2, CT_MT);
    lua_pushboolean(L, tsim_celltype_equal(a, b));
    return 1;
}

/* ---- geometries ------------------------------------------------------------ */
static tsim_geometry *check_geom(lua_State *L, int idx, const char *fn)
{
    geom_ud *u = luaL_testudata(L, idx, GE_MT);
    if (!u) tsimL_error(L, fn, "argument %d must be a geometry (tsim.geometry.*), got %s", idx, luaL_typename(L, idx));
    if (!u->g) tsimL_error(L, fn, "argument %d is a closed geometry", idx);
    return u->g;
}

/* The userdata is created before the geometry it will own, so a memory error
 * cannot leak the geometry (its __gc frees whatever it holds). */
static geom_ud *geom_slot(lua_State *L)
{
    geom_ud *u = lua_newuserdatauv(L, sizeof *u, 0);
    u->g = NULL;
    luaL_setmetatable(L, GE_MT);
    return u;
}

static int geom_done(lua_State *L, geom_ud *u, const tsim_err *e)
{
    if (!u->g) return luaL_error(L, "%s", e->msg[0] ? e->msg : "geometry: out of memory");
    return 1;
}

/* expr may use &gerr (the constructor's tsim_err) */
#define PUSH_GEOM(L, expr)                   \
    do {                                     \
        tsim_err gerr = {0, ""};             \
        geom_ud *slot_ = geom_slot(L);       \
        slot_->g = (expr);                   \
        return geom_done(L, slot_, &gerr);   \
    } while (0)

/* __gc and __close */
static int geom_gc(lua_State *L)
{
    geom_ud *u = luaL_checkudata(L, 1, GE_MT);
    tsim_geometry_free(u->g);
    u->g = NULL;
    return 0;
}

static void read_centre(lua_State *L, const char *fn, double c[3], int *has)
{
    *has = 0;
    if (lua_getfield(L, 1, "centre") == LUA_TNIL) { lua_pop(L, 1); return; }
    int dim = 3;
    size_t n;
    lua_createtable(L, 1, 0);
    lua_pushvalue(L, -2);
    lua_rawseti(L, -2, 1);
    double *p = tsimL_check_points(L, -1, fn, "field 'centre'", &dim, &n);
    memcpy(c, p, 3 * sizeof(double));
    lua_pop(L, 3);
    *has = 1;
}

/* tsim.geometry.random{ count = | fraction =, seed = } */
static int g_random(lua_State *L)
{
    const char *fn = "tsim.geometry.random";
    static const char *const keys[] = {"count", "fraction", "seed", NULL};
    tsimL_check_fields(L, 1, fn, keys);
    lua_getfield(L, 1, "count");
    int has_count = !lua_isnil(L, -1);
    lua_getfield(L, 1, "fraction");
    int has_frac = !lua_isnil(L, -1);
    lua_pop(L, 2);
    if (has_count == has_frac) tsimL_error(L, fn, "give exactly one of 'count' (cells) or 'fraction' (of all cells)");
    long count = has_count ? (long)tsimL_get_int(L, 1, fn, "count", 0, 0, 100000000, 0) : -1;
    double frac = has_frac ? tsimL_get_num(L, 1, fn, "fraction", 0, 0, 1, 0) : 0;
    lua_getfield(L, 1, "seed");
    int has_seed = !lua_isnil(L, -1);
    lua_pop(L, 1);
    long long seed = tsimL_get_int(L, 1, fn, "seed", 0, 0, 9007199254740991LL, 0);
    PUSH_GEOM(L, tsim_geometry_random(count, frac, (uint64_t)seed, has_seed, &gerr));
}

/* tsim.geometry.sphere{ radius =, centre = {x,y,z} } */
static int g_sphere(lua_State *L)
{
    const char *fn = "tsim.geometry.sphere";
    static const char *const keys[] = {"radius", "centre", NULL};
    tsimL_check_fields(L, 1, fn, keys);
    double r = tsimL_get_num(L, 1, fn, "radius", 0, 0, HUGE_VAL, TSIML_REQUIRED);
    double c[3];
    int has;
    read_centre(L, fn, c, &has);
    PUSH_GEOM(L, tsim_geometry_sphere(r, has ? c : NULL, &gerr));
}

/* tsim.geometry.shell{ inner =, outer =, centre = } */
static int g_shell(lua_State *L)
{
    const char *fn = "tsim.geometry.shell";
    static const char *const keys[] = {"inner", "outer", "centre", NULL};
    tsimL_check_fields(L, 1, fn, keys);
    double ri = tsimL_get_num(L, 1, fn, "inner", 0, 0, HUGE_VAL, TSIML_REQUIRED);
    double ro = tsimL_get_num(L, 1, fn, "outer", 0, ri, HUGE_VAL, TSIML_REQUIRED | TSIML_LO_OPEN);
    double c[3];
    int has;
    read_centre(L, fn, c, &has);
    PUSH_GEOM(L, tsim_geometry_shell(ri, ro, has ? c : NULL, &gerr));
}

/* tsim.geometry.slab{ axis = "x"|"y"|"z", from =, to = } */
static int g_slab(lua_State *L)
{
    const char *fn = "tsim.geometry.slab";
    static const char *const keys[] = {"axis", "from", "to", NULL};
    static const char *const axes[] = {"x", "y", "z", NULL};
    tsimL_check_fields(L, 1, fn, keys);
    int axis = tsimL_get_choice(L, 1, fn, "axis", "x", axes);
    double lo = tsimL_get_num(L, 1, fn, "from", 0, -HUGE_VAL, HUGE_VAL, TSIML_REQUIRED);
    double hi = tsimL_get_num(L, 1, fn, "to", 0, lo, HUGE_VAL, TSIML_REQUIRED | TSIML_LO_OPEN);
    PUSH_GEOM(L, tsim_geometry_slab(axis, lo, hi, &gerr));
}

static int g_all(lua_State *L) { PUSH_GEOM(L, tsim_geometry_all(&gerr)); }

static int g_combine(lua_State *L, int kind, const char *fn)
{
    int n = lua_gettop(L);
    if (n < (kind == 2 ? 1 : 2)) tsimL_error(L, fn, "needs %s geometries", kind == 2 ? "one" : "two or more");
    if (kind == 2) PUSH_GEOM(L, tsim_geometry_not(check_geom(L, 1, fn), &gerr));
    for (int i = 1; i <= n; i++) check_geom(L, i, fn); /* raise before owning anything */
    geom_ud *u = geom_slot(L);
    u->g = tsim_geometry_ref(check_geom(L, 1, fn));
    for (int i = 2; i <= n; i++) {
        tsim_geometry *b = check_geom(L, i, fn);
        tsim_geometry *c = kind == 0 ? tsim_geometry_and(u->g, b, NULL) : tsim_geometry_or(u->g, b, NULL);
        tsim_geometry_free(u->g);
        u->g = c;
        if (!c) return luaL_error(L, "geometry: out of memory");
    }
    return 1;
}
static int g_and(lua_State *L) { return g_combine(L, 0, "tsim.geometry.intersection"); }
static int g_or(lua_State *L) { return g_combine(L, 1, "tsim.geometry.union"); }
static int g_not(lua_State *L) { lua_settop(L, 1); return g_combine(L, 2, "tsim.geometry.complement"); }

/* ---- tissues ------------------------------------------------------------------ */
/* cells[i] (the table at cidx) into xyz, R and ti; a new cell type joins types */
static void read_cell(lua_State *L, int cidx, lua_Integer i, double box, double *xyz, double *R, int *ti,
                      tsim_celltype *types, int *ntypes)
{
    static const char *const ckeys[] = {"x", "y", "z", "R", "type", NULL};
    char what[64];
    snprintf(what, sizeof what, "tsim.tissue: cells[%d]", (int)i);
    tsimL_check_fields(L, cidx, what, ckeys);
    xyz[3 * (i - 1)] = tsimL_get_num(L, cidx, what, "x", 0, -HUGE_VAL, HUGE_VAL, TSIML_REQUIRED);
    xyz[3 * (i - 1) + 1] = tsimL_get_num(L, cidx, what, "y", 0, -HUGE_VAL, HUGE_VAL, TSIML_REQUIRED);
    xyz[3 * (i - 1) + 2] = tsimL_get_num(L, cidx, what, "z", 0, -HUGE_VAL, HUGE_VAL, TSIML_REQUIRED);
    R[i - 1] = tsimL_get_num(L, cidx, what, "R", 0, 0, box / 2, TSIML_REQUIRED | TSIML_LO_OPEN | TSIML_HI_OPEN);
    ti[i - 1] = 0;
    if (lua_getfield(L, cidx, "type") != LUA_TNIL) {
        tsim_celltype *ct = luaL_testudata(L, -1, CT_MT);
        if (!ct) tsimL_field_error(L, what, "type", "must be a cell type, got %s", luaL_typename(L, -1));
        int k;
        for (k = 0; k < *ntypes; k++)
            if (tsim_celltype_equal(&types[k], ct)) break;
        if (k == *ntypes) {
            if (*ntypes == TSIM_MAX_TYPES) tsimL_error(L, "tsim.tissue", "at most %d distinct cell types", TSIM_MAX_TYPES);
            types[(*ntypes)++] = *ct;
        }
        ti[i - 1] = k;
    }
    lua_pop(L, 1);
}

/* tsim.tissue{ cells = {...}, box = } (the table at index 1): the explicit cells */
static tsim_tissue *tissue_of_cells(lua_State *L, const char *fn, const tsim_tissue_params *p, tsim_err *e)
{
    static const char *const bad[] = {"n", "phi", "polydispersity", "radius", NULL};
    for (int k = 0; bad[k]; k++) {
        lua_getfield(L, 1, bad[k]);
        int present = !lua_isnil(L, -1);
        lua_pop(L, 1);
        if (present) tsimL_field_error(L, fn, bad[k], "cannot be combined with 'cells' (explicit cells give n, radii and positions)");
    }
    double box = tsimL_get_num(L, 1, fn, "box", 0, 0, HUGE_VAL, TSIML_REQUIRED | TSIML_LO_OPEN);
    lua_getfield(L, 1, "cells");
    int ci = lua_gettop(L);
    if (!lua_istable(L, ci)) tsimL_field_error(L, fn, "cells", "must be an array of {x=, y=, z=, R=[, type=]}");
    lua_Integer n = (lua_Integer)lua_rawlen(L, ci);
    if (n < 1 || n > 100000000) tsimL_field_error(L, fn, "cells", "must hold between 1 and 1e8 cells, got %d", (int)n);
    double *xyz = scratch(L, 3 * (size_t)n * sizeof(double));
    double *R = scratch(L, (size_t)n * sizeof(double));
    int *ti = scratch(L, (size_t)n * sizeof(int));
    tsim_celltype *types = scratch(L, TSIM_MAX_TYPES * sizeof(tsim_celltype));
    int ntypes = 1;
    types[0] = p->type;
    for (lua_Integer i = 1; i <= n; i++) {
        lua_rawgeti(L, ci, i);
        read_cell(L, lua_gettop(L), i, box, xyz, R, ti, types, &ntypes);
        lua_pop(L, 1);
    }
    tsim_tissue *t = tsim_tissue_from_cells((int)n, box, xyz, R, ti, types, ntypes, p->seed, p->skin, e);
    lua_pop(L, 5); /* cells, xyz, R, ti, types */
    return t;
}

/* tsim.tissue{ n, phi, polydispersity, radius } (the table at index 1): a random tissue */
static tsim_tissue *tissue_random(lua_State *L, const char *fn, tsim_tissue_params *p, tsim_err *e)
{
    lua_getfield(L, 1, "box");
    int has_box = !lua_isnil(L, -1);
    lua_pop(L, 1);
    if (has_box) tsimL_field_error(L, fn, "box", "is only used with 'cells'; a random tissue's box follows from n and phi");
    p->n = (int)tsimL_get_int(L, 1, fn, "n", 0, 1, 100000000, TSIML_REQUIRED);
    p->phi = tsimL_get_num(L, 1, fn, "phi", 0.77, 0, 1, TSIML_LO_OPEN | TSIML_HI_OPEN);
    p->polydispersity = tsimL_get_num(L, 1, fn, "polydispersity", p->polydispersity, 0, 0.3, 0);
    p->radius = tsimL_get_num(L, 1, fn, "radius", p->radius, 0, HUGE_VAL, TSIML_LO_OPEN);
    return tsim_tissue_new(p, e);
}

static int l_tissue(lua_State *L)
{
    const char *fn = "tsim.tissue";
    static const char *const keys[] = {"n", "phi", "polydispersity", "radius", "type", "seed", "skin", "box", "cells", NULL};
    tsimL_check_fields(L, 1, fn, keys);
    tsim_tissue_params p;
    tsim_tissue_params_default(&p);
    strcpy(p.type.name, "A");
    if (lua_getfield(L, 1, "type") != LUA_TNIL) {
        tsim_celltype *ct = luaL_testudata(L, -1, CT_MT);
        if (!ct) tsimL_field_error(L, fn, "type", "must be a cell type (tsim.celltype{...}), got %s", luaL_typename(L, -1));
        p.type = *ct;
    }
    lua_pop(L, 1);
    p.seed = (uint64_t)tsimL_get_int(L, 1, fn, "seed", 1, 0, 9007199254740991LL, 0);
    p.skin = tsimL_get_num(L, 1, fn, "skin", p.skin, 0, 1000, TSIML_LO_OPEN);
    tsim_err e = {0};
    tissue_ud *u = push_tissue(L);
    int cells = lua_getfield(L, 1, "cells") != LUA_TNIL;
    lua_pop(L, 1);
    u->t = cells ? tissue_of_cells(L, fn, &p, &e) : tissue_random(L, fn, &p, &e);
    if (!u->t) return tsimL_core_error(L, NULL, e.code ? e.code : TSIM_ENOMEM, e.msg);
    return 1;
}

static int t_gc(lua_State *L)
{
    tissue_ud *u = luaL_checkudata(L, 1, TI_MT);
    tsim_tissue_free(u->t);
    u->t = NULL;
    return 0;
}

static int t_tostring(lua_State *L)
{
    tissue_ud *u = luaL_checkudata(L, 1, TI_MT);
    if (!u->t) { lua_pushstring(L, "tissue (closed)"); return 1; }
    tsim_tissue *t = u->t;
    lua_pushfstring(L, "tissue: %d cells, box %f um, phi %f, %d type(s), strain %f, t = %f s, step %d",
                    tsim_tissue_n(t), tsim_tissue_box(t), tsim_tissue_phi(t), tsim_tissue_ntypes(t),
                    tsim_tissue_strain(t), tsim_tissue_time(t), (int)tsim_tissue_step(t));
    return 1;
}

static unsigned char *select_mask(lua_State *L, tsim_tissue *t, int gidx, const char *fn, long *count)
{
    int n = tsim_tissue_n(t);
    /* check the argument before pushing anything (gidx may be the next free slot) */
    tsim_geometry *g = lua_isnoneornil(L, gidx) ? NULL : check_geom(L, gidx, fn);
    unsigned char *mask = scratch(L, (size_t)n);
    if (!g) {
        memset(mask, 1, (size_t)n);
        *count = n;
        return mask;
    }
    tsim_err e = {0};
    long c = tsim_geometry_select(g, t, mask, &e);
    if (c < 0) tsimL_core_error(L, NULL, -(int)c, e.msg);
    *count = c;
    return mask;
}

/* t:assign(type, geometry) -> number of cells given the type */
static int t_assign(lua_State *L)
{
    tsim_tissue *t = check_tissue(L, 1);
    tsim_celltype *ct = luaL_testudata(L, 2, CT_MT);
    if (!ct) tsimL_error(L, "tissue:assign", "argument 1 must be a cell type, got %s", luaL_typename(L, 2));
    long count;
    unsigned char *mask = select_mask(L, t, 3, "tissue:assign", &count);
    tsim_err e = {0};
    int r = tsim_tissue_assign(t, ct, mask, &e);
    if (r < 0) return tsimL_core_error(L, NULL, -r, e.msg);
    lua_pushinteger(L, r);
    return 1;
}

/* t:select(geometry) -> array of 1-based cell indices */
static int t_select(lua_State *L)
{
    tsim_tissue *t = check_tissue(L, 1);
    long count;
    unsigned char *mask = select_mask(L, t, 2, "tissue:select", &count);
    lua_createtable(L, (int)count, 0);
    lua_Integer k = 1;
    for (int i = 0; i < tsim_tissue_n(t); i++)
        if (mask[i]) { lua_pushinteger(L, i + 1); lua_rawseti(L, -2, k++); }
    return 1;
}

/* t:relax's predictor fields: guess (a string of 3n doubles, as r.moved gives
 * them), guess_scale, moved (true: return r.moved).  Scratch in userdata (freed
 * by the collector, also on an error). */
static void read_guess(lua_State *L, const char *fn, tsim_tissue *t, tsim_relax_params *p)
{
    size_t want = 3 * (size_t)tsim_tissue_n(t) * sizeof(double), len = 0;
    lua_getfield(L, 2, "guess");
    if (!lua_isnil(L, -1)) {
        const char *g = lua_type(L, -1) == LUA_TSTRING ? lua_tolstring(L, -1, &len) : NULL;
        if (!g || len != want)
            luaL_error(L, "%s: field 'guess' must be a string of 3n doubles (%d bytes: a result's 'moved'), got %s of %d bytes", fn,
                       (int)want, luaL_typename(L, -1), (int)len);
        double *buf = lua_newuserdatauv(L, want + 1, 0);
        memcpy(buf, g, want);
        lua_setfield(L, LUA_REGISTRYINDEX, "tsim.relax.guess");
        p->guess = buf;
        p->guess_scale = tsimL_get_num(L, 2, fn, "guess_scale", 1.0, -1e9, 1e9, 0);
    }
    lua_pop(L, 1);
    lua_getfield(L, 2, "moved");
    int want_moved = lua_toboolean(L, -1);
    lua_pop(L, 1);
    if (want_moved) {
        p->moved = lua_newuserdatauv(L, want + 1, 0);
        lua_setfield(L, LUA_REGISTRYINDEX, "tsim.relax.moved");
    }
}

static void push_relax_result(lua_State *L, const tsim_tissue *t, const tsim_relax_params *p, const tsim_relax_result *r)
{
    lua_createtable(L, 0, 13);
    tsimL_set_str(L, "method", tsim_minimiser_name(p->method));
    tsimL_set_int(L, "iterations", r->iterations);
    tsimL_set_int(L, "evaluations", r->evaluations);
    tsimL_set_int(L, "max_iter", p->max_iter);
    tsimL_set_num(L, "max_force", r->max_force);
    tsimL_set_num(L, "energy", r->energy);
    tsimL_set_num(L, "ftol", p->ftol);
    tsimL_set_num(L, "dt", r->dt);
    lua_pushboolean(L, r->converged);
    lua_setfield(L, -2, "converged");
    if (p->guess) {
        lua_pushboolean(L, r->guess_kept);
        lua_setfield(L, -2, "guess_kept");
        tsimL_set_num(L, "energy_affine", r->guess_energy[0]);
        tsimL_set_num(L, "energy_guess", r->guess_energy[1]);
    }
    if (p->moved) {
        lua_pushlstring(L, (const char *)p->moved, 3 * (size_t)tsim_tissue_n(t) * sizeof(double));
        lua_setfield(L, -2, "moved");
    }
}

/* t:relax{ method =, max_iter =, ftol =, max_step =, dt =, guess =, guess_scale =, moved = } */
static int t_relax(lua_State *L)
{
    const char *fn = "tissue:relax";
    tsim_tissue *t = check_tissue(L, 1);
    tsim_relax_params p;
    tsim_relax_params_default(t, &p);
    if (!lua_isnoneornil(L, 2)) {
        static const char *const keys[] = {"method", "max_iter", "ftol", "max_step", "dt", "guess", "guess_scale", "moved", NULL};
        static const char *const methods[] = {"fire", "cg", "fire1", NULL};
        tsimL_check_fields(L, 2, fn, keys);
        int mk = tsimL_get_choice(L, 2, fn, "method", tsim_minimiser_name(p.method), methods);
        p.method = tsim_minimiser_by_name(methods[mk]);
        p.max_iter = (long)tsimL_get_int(L, 2, fn, "max_iter", p.max_iter, 0, 1000000000, 0);
        p.ftol = tsimL_get_num(L, 2, fn, "ftol", p.ftol, 0, HUGE_VAL, 0);
        p.max_step = tsimL_get_num(L, 2, fn, "max_step", p.max_step, 0, HUGE_VAL, TSIML_LO_OPEN);
        p.dt = tsimL_get_num(L, 2, fn, "dt", 0.0, 0, HUGE_VAL, 0);
        read_guess(L, fn, t, &p);
    }
    tsim_relax_result r;
    tsim_err e = {0};
    int st = tsim_relax(t, &p, &r, &e);
    if (st) return tsimL_core_error(L, NULL, st, e.msg);
    push_relax_result(L, t, &p, &r);
    return 1;
}

/* The run parameters common to t:advance and t:advance_path (table at index 2). */
static void read_run_params(lua_State *L, const char *fn, tsim_run_params *p)
{
    static const char *const integ[] = {"euler", "heun", "adaptive", NULL};
    static const char *const stab[] = {"substep", "error", "ignore", NULL};
    tsim_run_params_default(p);
    p->steps = (long)tsimL_get_int(L, 2, fn, "steps", 0, 0, 1000000000000LL, TSIML_REQUIRED);
    p->dt = tsimL_get_num(L, 2, fn, "dt", p->dt, 0, 1e9, TSIML_LO_OPEN);
    int ik = tsimL_get_choice(L, 2, fn, "integrator", "euler", integ);
    /* "adaptive": Heun with sub-steps chosen by a displacement tolerance (default 0.02 µm) */
    p->integrator = ik == 2 ? TSIM_HEUN : (tsim_integrator)ik;
    p->tolerance = tsimL_get_num(L, 2, fn, "tolerance", ik == 2 ? 0.02 : 0.0, 0, 1e6, 0);
    p->noise_grid = tsimL_get_num(L, 2, fn, "noise_grid", 0.0, 0, 1e9, 0);
    p->stability = (tsim_stab_policy)tsimL_get_choice(L, 2, fn, "stability", "substep", stab);
    p->stab_limit = tsimL_get_num(L, 2, fn, "stability_limit", p->stab_limit, 0, 1e6, TSIML_LO_OPEN);
    p->noise = tsimL_get_bool(L, 2, fn, "noise", 1);
}

static void push_run_stats(lua_State *L, const tsim_run_stats *s)
{
    lua_createtable(L, 0, 7);
    tsimL_set_int(L, "steps", s->steps);
    tsimL_set_int(L, "substeps", s->substeps);
    tsimL_set_int(L, "rebuilds", s->rebuilds);
    tsimL_set_num(L, "max_stability", s->max_stability);
    tsimL_set_int(L, "worst_cell", s->worst_i + 1);
    tsimL_set_int(L, "worst_partner", s->worst_j + 1);
}

/* t:advance{ steps =, dt =, rate =, integrator =, stability =, stability_limit =, noise = }
 * The primitive under t:age and t:shear (lua/init.lua). Returns a stats table. */
static int t_advance(lua_State *L)
{
    const char *fn = "tissue:advance";
    tsim_tissue *t = check_tissue(L, 1);
    static const char *const keys[] = {"steps", "dt", "rate", "integrator", "stability", "stability_limit", "noise", "tolerance", "noise_grid", NULL};
    tsimL_check_fields(L, 2, fn, keys);
    tsim_run_params p;
    read_run_params(L, fn, &p);
    p.rate = tsimL_get_num(L, 2, fn, "rate", 0, -1e3, 1e3, 0);
    tsim_run_stats s = {0};
    tsim_err e = {0};
    int st = tsim_advance(t, &p, &s, &e);
    if (st) return tsimL_core_error(L, NULL, st, e.msg);
    push_run_stats(L, &s);
    return 1;
}

/* ==== protocol layer (issue 13): strain paths, stress control, affine jumps ====
 * Methods the protocol driver (lua/protocol.lua) is built on; kept in one block. */

/* Read the path table at index idx into *path; the point arrays are userdata
 * pushed on the stack (they live until the call returns). */
static void read_path(lua_State *L, int idx, const char *fn, tsim_strain_path *path)
{
    static const char *const kinds[] = {"rate", "sine", "points", NULL};
    static const char *const keys[] = {"kind", "rate", "amplitude", "period", "phase", "t", "strain", NULL};
    char what[64];
    snprintf(what, sizeof what, "%s: path", fn);
    tsimL_check_fields(L, idx, what, keys);
    memset(path, 0, sizeof *path);
    path->kind = (tsim_path_kind)tsimL_get_choice(L, idx, what, "kind", "rate", kinds);
    if (path->kind == TSIM_PATH_RATE) {
        path->rate = tsimL_get_num(L, idx, what, "rate", 0, -1e3, 1e3, TSIML_REQUIRED);
    } else if (path->kind == TSIM_PATH_SINE) {
        path->amplitude = tsimL_get_num(L, idx, what, "amplitude", 0, -1e6, 1e6, TSIML_REQUIRED);
        path->period = tsimL_get_num(L, idx, what, "period", 0, 0, HUGE_VAL, TSIML_REQUIRED | TSIML_LO_OPEN);
        path->phase = tsimL_get_num(L, idx, what, "phase", 0, -HUGE_VAL, HUGE_VAL, 0);
    } else {
        size_t nt, ng;
        lua_getfield(L, idx, "t");
        if (!lua_istable(L, -1)) tsimL_field_error(L, what, "t", "must be an array of times (s)");
        path->t = tsimL_check_numarray(L, lua_gettop(L), what, "field 't'", 1, &nt);
        lua_remove(L, -2);
        lua_getfield(L, idx, "strain");
        if (!lua_istable(L, -1)) tsimL_field_error(L, what, "strain", "must be an array of strains");
        path->g = tsimL_check_numarray(L, lua_gettop(L), what, "field 'strain'", 1, &ng);
        lua_remove(L, -2);
        if (nt != ng) tsimL_error(L, what, "fields 't' and 'strain' must have the same length (%d and %d)", (int)nt, (int)ng);
        path->npoints = (long)nt;
    }
}

static const char *const control_keys[] = {"target", "kp", "ki", "rate_max", "every", "rate", "integral",
                                            "count", "last", "samples", "sum_e", "sum_e2", NULL};

static void read_control(lua_State *L, int idx, const char *fn, tsim_stress_control *c)
{
    char what[64];
    snprintf(what, sizeof what, "%s: control", fn);
    tsimL_check_fields(L, idx, what, control_keys);
    memset(c, 0, sizeof *c);
    c->target = tsimL_get_num(L, idx, what, "target", 0, -HUGE_VAL, HUGE_VAL, TSIML_REQUIRED);
    c->kp = tsimL_get_num(L, idx, what, "kp", 0, 0, HUGE_VAL, TSIML_REQUIRED);
    c->ki = tsimL_get_num(L, idx, what, "ki", 0, 0, HUGE_VAL, TSIML_REQUIRED);
    c->rate_max = tsimL_get_num(L, idx, what, "rate_max", 0, 0, 1e3, TSIML_REQUIRED | TSIML_LO_OPEN);
    c->every = (long)tsimL_get_int(L, idx, what, "every", 1, 1, 1000000000, 0);
    c->rate = tsimL_get_num(L, idx, what, "rate", 0, -1e3, 1e3, 0);
    c->integral = tsimL_get_num(L, idx, what, "integral", 0, -HUGE_VAL, HUGE_VAL, 0);
    c->count = (long)tsimL_get_int(L, idx, what, "count", 0, 0, 1000000000, 0);
    c->last = tsimL_get_num(L, idx, what, "last", 0, -HUGE_VAL, HUGE_VAL, 0);
    c->samples = (long)tsimL_get_int(L, idx, what, "samples", 0, 0, 1000000000000LL, 0);
    c->sum_e = tsimL_get_num(L, idx, what, "sum_e", 0, -HUGE_VAL, HUGE_VAL, 0);
    c->sum_e2 = tsimL_get_num(L, idx, what, "sum_e2", 0, 0, HUGE_VAL, 0);
}

static void push_control(lua_State *L, const tsim_stress_control *c)
{
    lua_createtable(L, 0, 12);
    tsimL_set_num(L, "target", c->target);
    tsimL_set_num(L, "kp", c->kp);
    tsimL_set_num(L, "ki", c->ki);
    tsimL_set_num(L, "rate_max", c->rate_max);
    tsimL_set_int(L, "every", c->every);
    tsimL_set_num(L, "rate", c->rate);
    tsimL_set_num(L, "integral", c->integral);
    tsimL_set_int(L, "count", c->count);
    tsimL_set_num(L, "last", c->last);
    tsimL_set_int(L, "samples", c->samples);
    tsimL_set_num(L, "sum_e", c->sum_e);
    tsimL_set_num(L, "sum_e2", c->sum_e2);
}

/* t:advance_path{ steps, dt, path = {kind = "rate"|"sine"|"points", ...}, path_time = τ0,
 *                 control = {target, kp, ki, rate_max, every, <state>}, integrator, ... }
 * -> stats (with stats.control: the controller's state after the call).  Exactly
 * one of path and control. */
static int t_advance_path(lua_State *L)
{
    const char *fn = "tissue:advance_path";
    tsim_tissue *t = check_tissue(L, 1);
    static const char *const keys[] = {"steps", "dt", "path", "path_time", "control", "integrator", "stability",
                                       "stability_limit", "noise", "tolerance", "noise_grid", NULL};
    tsimL_check_fields(L, 2, fn, keys);
    tsim_run_params p;
    read_run_params(L, fn, &p);
    tsim_strain_path path;
    tsim_stress_control ctl;
    int has_path = lua_getfield(L, 2, "path") != LUA_TNIL;
    int has_ctl = lua_getfield(L, 2, "control") != LUA_TNIL;
    if (has_path == has_ctl) tsimL_error(L, fn, "give exactly one of 'path' (a strain path) or 'control' (stress control)");
    if (has_path) {
        if (!lua_istable(L, -2)) tsimL_field_error(L, fn, "path", "must be a table, got %s", luaL_typename(L, -2));
        read_path(L, lua_gettop(L) - 1, fn, &path);
        p.path = &path;
        p.path_time = tsimL_get_num(L, 2, fn, "path_time", 0, -HUGE_VAL, HUGE_VAL, 0);
    } else {
        if (!lua_istable(L, -1)) tsimL_field_error(L, fn, "control", "must be a table, got %s", luaL_typename(L, -1));
        read_control(L, lua_gettop(L), fn, &ctl);
        p.control = &ctl;
    }
    tsim_run_stats s = {0};
    tsim_err e = {0};
    int st = tsim_advance(t, &p, &s, &e);
    if (st) return tsimL_core_error(L, NULL, st, e.msg);
    push_run_stats(L, &s);
    if (has_ctl) {
        push_control(L, &ctl);
        lua_setfield(L, -2, "control");
    }
    return 1;
}

/* t:affine(dγ): affine simple shear by dγ (x += dγ·y, strain += dγ; time unchanged). */
static int t_affine(lua_State *L)
{
    tsim_tissue *t = check_tissue(L, 1);
    double g = luaL_checknumber(L, 2);
    if (!isfinite(g)) tsimL_error(L, "tissue:affine", "the strain increment must be finite, got %f", g);
    tsim_err e = {0};
    int st = tsim_affine_shear(t, g, &e);
    if (st) return tsimL_core_error(L, NULL, st, e.msg);
    return 0;
}

/* t:path_strain(path, τ) -> γ(τ) of a path table (the core's own evaluation). */
static int t_path_strain(lua_State *L)
{
    const char *fn = "tissue:path_strain";
    check_tissue(L, 1);
    luaL_checktype(L, 2, LUA_TTABLE);
    double tau = luaL_checknumber(L, 3);
    tsim_strain_path path;
    read_path(L, 2, fn, &path);
    tsim_err e = {0};
    int st = tsim_path_check(&path, fn, &e);
    if (st) return tsimL_core_error(L, NULL, st, e.msg);
    lua_pushnumber(L, tsim_path_strain(&path, tau));
    return 1;
}

static const luaL_Reg protocol_methods[] = {
    {"advance_path", t_advance_path}, {"affine", t_affine}, {"path_strain", t_path_strain}, {NULL, NULL}};
/* ==== end of the protocol layer block ==== */

typedef int (*tissue_setter)(tsim_tissue *, double, tsim_err *);

/* t:set_<what>(x): hand x to the core setter (what != NULL: x must be finite first) */
static int set_scalar(lua_State *L, tissue_setter set, const char *fn, const char *what)
{
    tsim_tissue *t = check_tissue(L, 1);
    double x = luaL_checknumber(L, 2);
    if (what && !isfinite(x)) tsimL_error(L, fn, "%s must be finite, got %f", what, x);
    tsim_err e = {0};
    int st = set(t, x, &e);
    if (st) return tsimL_core_error(L, NULL, st, e.msg);
    return 0;
}

static int t_set_strain(lua_State *L) { return set_scalar(L, tsim_tissue_set_strain, "tissue:set_strain", "strain"); }

static int t_stress(lua_State *L)
{
    tsim_tissue *t = check_tissue(L, 1);
    double s[6];
    tsim_err e = {0};
    int st = tsim_stress(t, s, &e);
    if (st) return tsimL_core_error(L, NULL, st, e.msg);
    static const char *const names[6] = {"xx", "yy", "zz", "xy", "xz", "yz"};
    lua_createtable(L, 0, 6);
    for (int c = 0; c < 6; c++) tsimL_set_num(L, names[c], s[c]);
    return 1;
}

/* ---- per-cell arrays: one getter, driven by this table (one line per array) ---- */
typedef struct {
    const char *name;
    int width;                                          /* values per cell: 1 or 3             */
    void (*get)(const tsim_tissue *, double *);         /* numbers ...                         */
    int (*compute)(tsim_tissue *, double *, tsim_err *); /* ... or numbers a core pass computes */
    void (*get_int)(const tsim_tissue *, int *);        /* ... or integers                     */
} cell_array;

static const cell_array cell_arrays[] = {
    {"positions", 3, tsim_tissue_positions, NULL, NULL},  /* wrapped into the box, µm      */
    {"unwrapped", 3, tsim_tissue_unwrapped, NULL, NULL},  /* with the image shifts, µm     */
    {"radii", 1, tsim_tissue_radii, NULL, NULL},          /* µm                            */
    {"friction", 1, tsim_tissue_friction, NULL, NULL},    /* α = 6πηR, µN s/µm             */
    {"forces", 3, NULL, tsim_forces, NULL},               /* µN                            */
    {"images", 3, NULL, NULL, tsim_tissue_images},        /* image counts {x=, y=, z=}     */
    {"species", 1, NULL, NULL, tsim_tissue_species},      /* 1-based index into t:types()  */
    {NULL, 0, NULL, NULL, NULL}};

/* t:<name>() for the cell_arrays entry in upvalue 1 */
static int t_cell_array(lua_State *L)
{
    const cell_array *a = lua_touserdata(L, lua_upvalueindex(1));
    tsim_tissue *t = check_tissue(L, 1);
    size_t n = (size_t)tsim_tissue_n(t), w = (size_t)a->width;
    if (a->get_int) {
        int *v = scratch(L, w * n * sizeof(int));
        a->get_int(t, v);
        if (w == 3) tsimL_push_images(L, v, n);
        else tsimL_push_intarray(L, v, n, 1);
        return 1;
    }
    double *v = scratch(L, w * n * sizeof(double));
    if (a->get) {
        a->get(t, v);
    } else {
        tsim_err e = {0};
        int st = a->compute(t, v, &e);
        if (st) return tsimL_core_error(L, NULL, st, e.msg);
    }
    if (w == 3) tsimL_push_points(L, v, n, 3);
    else tsimL_push_numarray(L, v, n);
    return 1;
}

static int t_types(lua_State *L)
{
    tsim_tissue *t = check_tissue(L, 1);
    int k = tsim_tissue_ntypes(t);
    lua_createtable(L, k, 0);
    for (int i = 0; i < k; i++) { push_celltype(L, tsim_tissue_type(t, i)); lua_rawseti(L, -2, i + 1); }
    return 1;
}

#define GETTER(name, expr, push)                                   \
    static int name(lua_State *L)                                  \
    {                                                              \
        tsim_tissue *t = check_tissue(L, 1);                       \
        push(L, expr);                                             \
        return 1;                                                  \
    }
GETTER(t_n, tsim_tissue_n(t), lua_pushinteger)
GETTER(t_box, tsim_tissue_box(t), lua_pushnumber)
GETTER(t_strain, tsim_tissue_strain(t), lua_pushnumber)
GETTER(t_offset, tsim_tissue_le_offset(t), lua_pushnumber)
GETTER(t_time, tsim_tissue_time(t), lua_pushnumber)
GETTER(t_step, tsim_tissue_step(t), lua_pushinteger)
GETTER(t_seed, (lua_Integer)tsim_tissue_seed(t), lua_pushinteger)
GETTER(t_phi, tsim_tissue_phi(t), lua_pushnumber)
/* t:energy() and t:contacts(): a failure (out of memory) is raised, never a NaN or -1 */
static int t_energy_or_contacts(lua_State *L, int contacts)
{
    tsim_tissue *t = check_tissue(L, 1);
    double u = 0;
    long nc = 0;
    tsim_err e = {0};
    int st = tsim_energy_ex(t, contacts ? NULL : &u, contacts ? &nc : NULL, &e);
    if (st) return tsimL_core_error(L, contacts ? "tissue:contacts" : "tissue:energy", st, e.msg);
    if (contacts) lua_pushinteger(L, nc);
    else lua_pushnumber(L, u);
    return 1;
}
static int t_energy(lua_State *L) { return t_energy_or_contacts(L, 0); }
static int t_contacts(lua_State *L) { return t_energy_or_contacts(L, 1); }

/* t:stability(dt) -> number, cell, partner */
static int t_stability(lua_State *L)
{
    tsim_tissue *t = check_tissue(L, 1);
    double dt = luaL_optnumber(L, 2, 10.0);
    if (!(dt > 0 && isfinite(dt))) tsimL_error(L, "tissue:stability", "dt must be > 0 (s), got %f", dt);
    int i, j;
    double s = tsim_stability_number(t, dt, &i, &j);
    lua_pushnumber(L, s);
    lua_pushinteger(L, i + 1);
    lua_pushinteger(L, j + 1);
    return 3;
}

static int t_neighbour_info(lua_State *L)
{
    tsim_tissue *t = check_tissue(L, 1);
    tsim_nlist_info in;
    tsim_err e = {0};
    double s[6];
    int st = tsim_stress(t, s, &e); /* make the list current */
    if (st) return tsimL_core_error(L, NULL, st, e.msg);
    tsim_nlist_info_get(t, &in);
    static const char *const modes[3] = {"cells", "all-pairs", "multi-image"};
    lua_createtable(L, 0, 5);
    tsimL_set_int(L, "pairs", in.pairs);
    tsimL_set_int(L, "rebuilds", in.rebuilds);
    tsimL_set_num(L, "skin", in.skin);
    tsimL_set_num(L, "cutoff", in.cutoff);
    tsimL_set_str(L, "mode", modes[in.mode]);
    return 1;
}

static int t_set_skin(lua_State *L) { return set_scalar(L, tsim_tissue_set_skin, "tissue:set_skin", NULL); }

static int t_set_position(lua_State *L)
{
    tsim_tissue *t = check_tissue(L, 1);
    lua_Integer i = luaL_checkinteger(L, 2);
    if (i < 1 || i > tsim_tissue_n(t)) tsimL_error(L, "tissue:set_position", "cell index must be in [1, %d], got %d", tsim_tissue_n(t), (int)i);
    int dim = 3;
    size_t n;
    lua_createtable(L, 1, 0);
    lua_pushvalue(L, 3);
    lua_rawseti(L, -2, 1);
    double *p = tsimL_check_points(L, -1, "tissue:set_position", "argument 2", &dim, &n);
    tsim_err e = {0};
    int st = tsim_tissue_set_position(t, (int)i - 1, p, &e);
    if (st) return tsimL_core_error(L, NULL, st, e.msg);
    return 0;
}

static int t_clone(lua_State *L)
{
    tsim_tissue *t = check_tissue(L, 1);
    tissue_ud *u = push_tissue(L);
    tsim_err e = {0};
    u->t = tsim_tissue_clone(t, &e);
    if (!u->t) return tsimL_core_error(L, NULL, TSIM_ENOMEM, e.msg);
    return 1;
}

/* t:checkpoint(path[, blob]) — blob: an opaque string stored with the state */
static int t_checkpoint(lua_State *L)
{
    tsim_tissue *t = check_tissue(L, 1);
    const char *path = luaL_checkstring(L, 2);
    size_t blen = 0;
    const char *blob = luaL_optlstring(L, 3, NULL, &blen);
    tsim_err e = {0};
    int st = tsim_checkpoint_write_ex(t, path, blob, blen, &e);
    if (st) return tsimL_core_error(L, NULL, st, e.msg);
    lua_pushstring(L, path);
    return 1;
}

static int blob_gc(lua_State *L)
{
    char **box = lua_touserdata(L, 1);
    free(*box);
    *box = NULL;
    return 0;
}

/* tsim.restore(path) -> tissue, blob (the string given to t:checkpoint, or nil) */
static int l_restore(lua_State *L)
{
    const char *path = luaL_checkstring(L, 1);
    tissue_ud *u = push_tissue(L);
    /* the blob is malloc'd by the core: hold it in a box whose __gc frees it, so a
     * memory error while copying it into a Lua string cannot leak it */
    char **box = lua_newuserdatauv(L, sizeof(char *), 0);
    *box = NULL;
    luaL_setmetatable(L, "tsim.Blob");
    tsim_err e = {0};
    size_t blen = 0;
    u->t = tsim_checkpoint_read_ex(path, box, &blen, &e);
    if (!u->t) return tsimL_core_error(L, NULL, e.code ? e.code : TSIM_EIO, e.msg);
    if (*box) {
        lua_pushlstring(L, *box, blen);
        free(*box);
        *box = NULL;
    } else {
        lua_pushnil(L);
    }
    lua_remove(L, -2); /* the box */
    return 2;
}

/* tsim.interrupted() -> true while an interruption is pending (lets Lua loops stop) */
static int l_interrupt_pending(lua_State *L)
{
    lua_pushboolean(L, tsim_interrupt_pending());
    return 1;
}

/* tsim.clock() -> wall-clock seconds (monotonic) */
static int l_clock(lua_State *L)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    lua_pushnumber(L, (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec);
    return 1;
}

/* tsim.threads([k]) -> the number of threads the core uses; with k, set it first
 * (k = 0: back to the default, TSIM_THREADS or the online processors) */
static int l_threads(lua_State *L)
{
    if (!lua_isnoneornil(L, 1)) {
        if (!lua_isinteger(L, 1))
            return tsimL_error(L, "tsim.threads", "the thread count must be an integer in [0, 256] (0: the default), got %s",
                               luaL_tolstring(L, 1, NULL));
        lua_Integer k = lua_tointeger(L, 1);
        if (k < 0 || k > 256)
            return tsimL_error(L, "tsim.threads", "the thread count must be in [0, 256] (0: the default), got %lld",
                               (long long)k);
        tsim_set_threads((int)k);
    }
    lua_pushinteger(L, tsim_get_threads());
    return 1;
}

/* tsim.isatty(fd) -> whether file descriptor fd (default 2, stderr) is a terminal */
static int l_isatty(lua_State *L)
{
    lua_pushboolean(L, isatty((int)luaL_optinteger(L, 1, 2)));
    return 1;
}

/* the methods of a tissue (with the per-cell arrays of cell_arrays) */
static const luaL_Reg tissue_methods[] = {
    {"assign", t_assign},             /* t:assign(type, geometry) -> cells given the type */
    {"select", t_select},             /* t:select(geometry) -> cell indices */
    {"relax", t_relax},               /* t:relax{ method, max_iter, ftol, max_step, dt } -> stats */
    {"advance", t_advance},           /* t:advance{ steps, dt, rate, ... } -> stats */
    {"set_strain", t_set_strain},     /* t:set_strain(gamma) */
    {"stress", t_stress},             /* t:stress() -> {xx, yy, zz, xy, xz, yz}, Pa */
    {"types", t_types},               /* t:types() -> cell types */
    {"n", t_n},                       /* t:n() -> cells */
    {"box", t_box},                   /* t:box() -> edge, um */
    {"strain", t_strain},             /* t:strain() -> total strain */
    {"offset", t_offset},             /* t:offset() -> Lees-Edwards offset, um */
    {"time", t_time},                 /* t:time() -> s */
    {"step", t_step},                 /* t:step() -> steps taken */
    {"seed", t_seed},                 /* t:seed() */
    {"phi", t_phi},                   /* t:phi() -> packing fraction */
    {"energy", t_energy},             /* t:energy() -> elastic energy */
    {"contacts", t_contacts},         /* t:contacts() -> overlapping pairs */
    {"stability", t_stability},       /* t:stability(dt) -> number, cell, partner */
    {"neighbour_info", t_neighbour_info},/* t:neighbour_info() -> {pairs, rebuilds, skin, cutoff, mode} */
    {"set_skin", t_set_skin},         /* t:set_skin(um) */
    {"set_position", t_set_position}, /* t:set_position(i, {x, y, z}) */
    {"clone", t_clone},               /* t:clone() -> an independent copy */
    {"checkpoint", t_checkpoint},     /* t:checkpoint(path[, blob]) -> path */
    {"close", t_gc},                  /* t:close() (also <close> and the collector) */
    {NULL, NULL}};

static const luaL_Reg celltype_meta[] = {
    {"__index", ct_index}, {"__tostring", ct_tostring}, {"__eq", ct_eq}, {NULL, NULL}};
static const luaL_Reg geometry_meta[] = {
    {"__mul", g_and}, {"__add", g_or}, {"__unm", g_not}, {NULL, NULL}};
static const luaL_Reg tissue_meta[] = {{"__tostring", t_tostring}, {NULL, NULL}};

static const luaL_Reg module_funcs[] = {
    {"celltype", l_celltype},
    {"tissue", l_tissue},
    {"restore", l_restore},
    {"interrupt_pending", l_interrupt_pending},
    {"clock", l_clock},
    {"isatty", l_isatty},
    {"threads", l_threads},
    {NULL, NULL}};
static const luaL_Reg geometry_funcs[] = {
    {"random", g_random},
    {"sphere", g_sphere},
    {"shell", g_shell},
    {"slab", g_slab},
    {"all", g_all},
    {"intersection", g_and},
    {"union", g_or},
    {"complement", g_not},
    {"and", g_and},
    {"or", g_or},
    {"not", g_not},
    {NULL, NULL}};

int tsimL_open_tissue(lua_State *L)
{
    tsimL_class(L, CT_MT, NULL, celltype_meta, NULL);
    tsimL_class(L, GE_MT, NULL, geometry_meta, geom_gc);
    luaL_getmetatable(L, GE_MT); /* tostring(g) and argument errors say "geometry" */
    lua_pushliteral(L, "geometry");
    lua_setfield(L, -2, "__name");
    lua_pop(L, 1);
    tsimL_class(L, "tsim.Blob", NULL, NULL, blob_gc);
    tsimL_class(L, TI_MT, tissue_methods, tissue_meta, t_gc);
    luaL_getmetatable(L, TI_MT);
    lua_getfield(L, -1, "__index");
    for (const cell_array *a = cell_arrays; a->name; a++) {
        lua_pushlightuserdata(L, (void *)a);
        lua_pushcclosure(L, t_cell_array, 1);
        lua_setfield(L, -2, a->name);
    }
    luaL_setfuncs(L, protocol_methods, 0); /* the protocol layer's methods */
    lua_setfield(L, -3, "_Tissue"); /* module._Tissue: the Lua layer adds methods */
    lua_pop(L, 1);
    luaL_setfuncs(L, module_funcs, 0);
    tsimL_module(L, "geometry", geometry_funcs);
    return 0;
}
