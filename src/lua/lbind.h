/* lbind — what every tsim Lua binding file shares: classes, argument checking, core
 * errors, arrays.
 *
 * Classes: tsimL_class(L, "tsim.Name", methods, meta, release), as liolib's
 * createmeta: the metatable registry["tsim.Name"] holds the metamethods of `meta`,
 * __index = a table of `methods` (one line per method), and __gc = __close =
 * `release` for a class that owns a resource (release must be idempotent: a closed
 * object is released again by the collector).  For such a class (a userdata: a C
 * object) a name it lacks is an error at the user's line, "tsim.Tissue: no method
 * 'sheer' (did you mean 'shear'?)"; a class without `release` is a record (a table
 * with methods, such as tsim.Tracks) whose missing fields read as nil.
 *
 * Errors raised here all have the form
 *     <function>: field '<field>' <what is wrong> (allowed: <range>), got <value>
 * and carry the caller's file:line (luaL_where level 1).  Nothing here allocates
 * memory that a Lua error could leak: arrays are copied into userdata left on the
 * Lua stack, which the garbage collector reclaims.
 *
 * Typical use inside a binding function taking an options table at index 1:
 *     static const char *const keys[] = {"n", "phi", "seed", NULL};
 *     tsimL_check_fields(L, 1, "tsim.tissue", keys);
 *     int n = (int)tsimL_get_int(L, 1, "tsim.tissue", "n", -1, 1, 100000000, TSIML_REQUIRED);
 *     double phi = tsimL_get_num(L, 1, "tsim.tissue", "phi", 0.77, 0, 1, TSIML_LO_OPEN | TSIML_HI_OPEN);
 */
#ifndef TSIM_LBIND_H
#define TSIM_LBIND_H
#include <stddef.h>
#include <lua.h>
#include <lauxlib.h>

enum {
    TSIML_REQUIRED = 1, /* the field must be present (the default is ignored)      */
    TSIML_LO_OPEN = 2,  /* lower bound excluded: value > lo (default: value >= lo) */
    TSIML_HI_OPEN = 4   /* upper bound excluded: value < hi (default: value <= hi) */
};

/* Create the class `name` (see the top of this file).  methods, meta, release may be
 * NULL (meta may then give its own __index).  Leaves the stack as it was. */
void tsimL_class(lua_State *L, const char *name, const luaL_Reg *methods, const luaL_Reg *meta,
                 lua_CFunction release);
/* t[name] = a new table of funcs, for the table t on top of the stack. */
void tsimL_module(lua_State *L, const char *name, const luaL_Reg *funcs);

/* Raise for a failed core call (after the caller freed what it owned): st = TSIM_EINTR
 * raises "interrupted" (tsimL_interrupted); else with fn "<fn>: <msg>" (the core's own
 * "tsim_xxx: " prefix dropped), without fn <msg> as it is; an empty msg reads
 * tsim_strerror(st).  Never returns. */
int tsimL_core_error(lua_State *L, const char *fn, int st, const char *msg);

/* Raise "<fn>: field '<field>' <message>" (printf-style message). Never returns. */
int tsimL_field_error(lua_State *L, const char *fn, const char *field, const char *fmt, ...);
/* Raise "<fn>: <message>". Never returns. */
int tsimL_error(lua_State *L, const char *fn, const char *fmt, ...);

/* The value at idx must be a table; every string key in it must be in keys (a
 * NULL-terminated list).  An unknown key raises an error naming the nearest valid key
 * when it is near ("did you mean 'phi'?") and the valid keys in alphabetical order. */
void tsimL_check_fields(lua_State *L, int idx, const char *fn, const char *const keys[]);

/* Number field: absent -> def (unless TSIML_REQUIRED); wrong type, NaN, ±inf or
 * out of [lo, hi] (with the open flags) -> error naming fn, field and range. */
double tsimL_get_num(lua_State *L, int idx, const char *fn, const char *field,
                     double def, double lo, double hi, int flags);
/* Integer field (a float with an exact integer value is accepted). */
long long tsimL_get_int(lua_State *L, int idx, const char *fn, const char *field,
                        long long def, long long lo, long long hi, int flags);
/* Boolean field. */
int tsimL_get_bool(lua_State *L, int idx, const char *fn, const char *field, int def);
/* String field; returns def when absent (def may be NULL). The string stays valid
 * while the table at idx is alive. */
const char *tsimL_get_str(lua_State *L, int idx, const char *fn, const char *field,
                          const char *def, int flags);
/* String field that must be one of choices (NULL-terminated); returns its index. */
int tsimL_get_choice(lua_State *L, int idx, const char *fn, const char *field,
                     const char *def, const char *const choices[]);

/* A sequence of numbers (a Lua array), at stack index arr: checks each entry is a
 * finite number, copies them into a new userdata pushed on the stack, returns it
 * and sets *n.  `what` names it in errors (e.g. "field 'data'").  An empty array
 * is an error unless min_len == 0. */
double *tsimL_check_numarray(lua_State *L, int arr, const char *fn, const char *what,
                             size_t min_len, size_t *n);
/* A sequence of points, each {x=,y=[,z=]} or {x, y[, z]}: dim 2 or 3 (dim 0: take
 * the dimension from the first point, z present -> 3).  Copies into a new userdata
 * (row-major, dim doubles per point) pushed on the stack; sets *n and *dim. */
double *tsimL_check_points(lua_State *L, int arr, const char *fn, const char *what,
                           int *dim, size_t *n);

/* Array fields of the options table at idx, copied as above (the userdata is left on
 * the stack).  Absent: NULL and *n = 0, or an error with TSIML_REQUIRED.  Points: *dim
 * as for tsimL_check_points. */
double *tsimL_field_numarray(lua_State *L, int idx, const char *fn, const char *field, int flags,
                             size_t min_len, size_t *n);
double *tsimL_field_points(lua_State *L, int idx, const char *fn, const char *field, int flags,
                           int *dim, size_t *n);

/* The Lua function options.check(fn, opts, spec, level) of lua/options.lua, with the
 * rule and the messages of the getters above (one implementation for C and Lua).
 * spec[field] = { kind = "number"|"integer"|"string"|"boolean"|<a Lua type>|"any",
 * default =, required =, min =, max =, min_open =, max_open =, choices =, unit = };
 * level as for error() (1: the function calling this one).  Returns the values with
 * the defaults filled in. */
int tsimL_check_options(lua_State *L);

/* Push a Lua array of n numbers. */
void tsimL_push_numarray(lua_State *L, const double *v, size_t n);
/* Push a Lua array of n integers v[i] + base. */
void tsimL_push_intarray(lua_State *L, const int *v, size_t n, int base);
/* Push a Lua array of n points {x=,y=[,z=]} (dim 2 or 3, row-major input). */
void tsimL_push_points(lua_State *L, const double *v, size_t n, int dim);
/* Push a Lua array of n image triples {x=,y=,z=} (integers, row-major input). */
void tsimL_push_images(lua_State *L, const int *im, size_t n);
/* Set t[key] = v for the table on top of the stack. */
void tsimL_set_num(lua_State *L, const char *key, double v);
void tsimL_set_int(lua_State *L, const char *key, long long v);
void tsimL_set_str(lua_State *L, const char *key, const char *v);
void tsimL_set_bool(lua_State *L, const char *key, int v);

/* Each binding file exposes one opener that adds its functions to the table on
 * top of the stack (the `tsim` module table) and returns 0, e.g.
 *     int tsimL_open_analysis(lua_State *L);   -- adds tsim.analysis, tsim.fit
 * luaopen_tsim (src/lua/ltsim.c) calls them all. */
int tsimL_open_tissue(lua_State *L);
int tsimL_open_analysis(lua_State *L);
int tsimL_open_io(lua_State *L);
int tsimL_open_proc(lua_State *L);     /* tsim.proc (and tsim.mpi in MPI=1 builds) */
int tsimL_open_build(lua_State *L);    /* tsim.build_info, tsim.simd */
#endif
