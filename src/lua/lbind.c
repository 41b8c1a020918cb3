/* lbind — classes, argument checking and core errors for the Lua binding.  See lbind.h. */
#include "lua/lbind.h"
#include "lua/interrupt.h"
#include "core/err.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- classes ------------------------------------------------------------------ */

static int missing_method(lua_State *L);

void tsimL_class(lua_State *L, const char *name, const luaL_Reg *methods, const luaL_Reg *meta,
                 lua_CFunction release)
{
    luaL_newmetatable(L, name);
    if (meta) luaL_setfuncs(L, meta, 0);
    if (release) {
        lua_pushcfunction(L, release);
        lua_setfield(L, -2, "__gc");
        lua_pushcfunction(L, release);
        lua_setfield(L, -2, "__close");
    }
    if (methods) {
        lua_newtable(L);
        luaL_setfuncs(L, methods, 0);
        if (release) { /* a C object: an unknown method is an error naming the nearest one */
            lua_createtable(L, 0, 1);
            lua_pushstring(L, name);
            lua_pushcclosure(L, missing_method, 1);
            lua_setfield(L, -2, "__index");
            lua_setmetatable(L, -2);
        }
        lua_setfield(L, -2, "__index");
    }
    lua_pop(L, 1);
}

void tsimL_module(lua_State *L, const char *name, const luaL_Reg *funcs)
{
    lua_newtable(L);
    luaL_setfuncs(L, funcs, 0);
    lua_setfield(L, -2, name);
}

/* ---- errors --------------------------------------------------------------------- */

/* Is the function at level lvl a chunk of the embedded Lua layer ("@lua/<name>.lua"
 * registered as package.preload["tsim.<name>"]: the rule of lua/init.lua's
 * internal())?  A C function is not skipped: its position stays empty, as Lua's own. */
static int internal_frame(lua_State *L, lua_Debug *ar)
{
    if (!lua_getinfo(L, "S", ar)) return 0;
    const char *src = ar->source;
    size_t n = strlen(src);
    if (strncmp(src, "@lua/", 5) != 0 || n < 10 || strcmp(src + n - 4, ".lua") != 0) return 0;
    char mod[96];
    int len = (int)(n - 9);
    if (len <= 0 || len > 80) return 0;
    snprintf(mod, sizeof mod, "tsim.%.*s", len, src + 5);
    int found = 0;
    if (lua_getglobal(L, "package") == LUA_TTABLE) {
        if (lua_getfield(L, -1, "preload") == LUA_TTABLE) {
            found = lua_getfield(L, -1, mod) != LUA_TNIL;
            lua_pop(L, 1);
        }
        lua_pop(L, 1);
    }
    lua_pop(L, 1);
    return found;
}

/* Push the position "file:line: " of the user's code: the first frame from level
 * lvl up that is not tsim's own (so an error of a C function called by the Lua layer
 * names the script's line); the position of level lvl if every frame is tsim's. */
static void user_where(lua_State *L, int lvl)
{
    lua_Debug ar;
    for (int k = lvl; lua_getstack(L, k, &ar); k++) {
        if (!internal_frame(L, &ar)) {
            luaL_where(L, k);
            return;
        }
    }
    luaL_where(L, lvl);
}

/* printf writes a NaN with its sign bit set as "-nan"; a NaN has no sign: "nan". */
static void unsign_nan(char *s)
{
    for (char *p = s; (p = strstr(p, "-nan")) != NULL;) memmove(p, p + 1, strlen(p + 1) + 1);
}

/* Raise "<position of the user's code from level lvl><fn>: <message>". */
static int verror_at(lua_State *L, int lvl, const char *fn, const char *fmt, va_list ap)
{
    char msg[768];
    vsnprintf(msg, sizeof msg, fmt, ap);
    unsign_nan(msg);
    user_where(L, lvl);
    lua_pushfstring(L, "%s: %s", fn, msg);
    lua_concat(L, 2);
    return lua_error(L);
}

static int error_at(lua_State *L, int lvl, const char *fn, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    return verror_at(L, lvl, fn, fmt, ap);
}

int tsimL_error(lua_State *L, const char *fn, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    return verror_at(L, 1, fn, fmt, ap);
}

/* Raise "<fn>: field '<field>' <message>" at level lvl. */
static int vfield_error_at(lua_State *L, int lvl, const char *fn, const char *field, const char *fmt,
                           va_list ap)
{
    char msg[640];
    vsnprintf(msg, sizeof msg, fmt, ap);
    return error_at(L, lvl, fn, "field '%s' %s", field, msg);
}

static int field_error_at(lua_State *L, int lvl, const char *fn, const char *field, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    return vfield_error_at(L, lvl, fn, field, fmt, ap);
}

int tsimL_field_error(lua_State *L, const char *fn, const char *field, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    return vfield_error_at(L, 1, fn, field, fmt, ap);
}

int tsimL_core_error(lua_State *L, const char *fn, int st, const char *msg)
{
    if (st == TSIM_EINTR) return tsimL_interrupted(L);
    if (!msg[0] && st) msg = tsim_strerror(st);
    if (!fn) {
        user_where(L, 1);
        lua_pushstring(L, msg);
        lua_concat(L, 2);
        return lua_error(L);
    }
    if (strncmp(msg, "tsim_", 5) == 0) { /* the core's own "tsim_xxx: " prefix */
        const char *c = strstr(msg, ": ");
        if (c) msg = c + 2;
    }
    return tsimL_error(L, fn, "%s", msg);
}

/* ---- the rule of a field ---------------------------------------------------------
 * One implementation for the C getters below and for options.check (lua/options.lua
 * calls tsimL_check_options): the same bad field gives the same message either way. */

enum { K_ANY, K_NUMBER, K_INTEGER, K_STRING, K_BOOLEAN, K_OTHER };

typedef struct {
    int kind;
    double lo, hi;             /* K_NUMBER, K_INTEGER: the allowed range (±HUGE_VAL: open-ended) */
    int flags;                 /* TSIML_*                                                         */
    const char *unit;          /* shown after the range, e.g. "s"; NULL: none                    */
    const char *tname;         /* K_OTHER: the Lua type wanted ("table", "function", ...)        */
    const char *const *choices; /* K_STRING: the allowed values (NULL-terminated) or NULL         */
} rule;

static void put_bound(char *buf, size_t len, double v, int integer)
{
    if (integer && fabs(v) < 1e19) snprintf(buf, len, "%.0f", v);
    else snprintf(buf, len, "%.6g", v);
}

/* "in (0, 1)", "> 0", "<= 5" or "" (no bound) */
static void range_text(char *buf, size_t len, const rule *r)
{
    char lo[40], hi[40];
    int integer = r->kind == K_INTEGER;
    put_bound(lo, sizeof lo, r->lo, integer);
    put_bound(hi, sizeof hi, r->hi, integer);
    int lo_open = r->flags & TSIML_LO_OPEN, hi_open = r->flags & TSIML_HI_OPEN;
    if (isinf(r->lo) && isinf(r->hi)) snprintf(buf, len, "%s", "");
    else if (isinf(r->hi)) snprintf(buf, len, "%s %s", lo_open ? ">" : ">=", lo);
    else if (isinf(r->lo)) snprintf(buf, len, "%s %s", hi_open ? "<" : "<=", hi);
    else snprintf(buf, len, "in %s%s, %s%s", lo_open ? "(" : "[", lo, hi, hi_open ? ")" : "]");
}

/* what, the range, then the unit, space-separated where present: "a number > 0 (s)",
 * "an integer in [1, 16]", "in (0, 1000] (1/s)" (what = ""), "a number". */
static void describe(char *buf, size_t len, const rule *r, const char *what)
{
    char range[128], unit[64] = "";
    range_text(range, sizeof range, r);
    if (r->unit && strcmp(r->unit, "1") != 0) snprintf(unit, sizeof unit, "(%s)", r->unit); /* "1": dimensionless */
    const char *part[3] = {what, range, unit};
    buf[0] = '\0';
    for (int i = 0; i < 3; i++) {
        if (!part[i][0]) continue;
        size_t n = strlen(buf);
        snprintf(buf + n, len - n, "%s%s", n ? " " : "", part[i]);
    }
}

static const char *kind_article(const rule *r)
{
    switch (r->kind) {
    case K_NUMBER: return "a number";
    case K_INTEGER: return "an integer";
    case K_STRING: return "a string";
    case K_BOOLEAN: return "a boolean";
    case K_OTHER: return NULL;
    default: return "a value";
    }
}

static int in_range(double v, const rule *r)
{
    if (r->flags & TSIML_LO_OPEN) { if (!(v > r->lo)) return 0; } else if (!(v >= r->lo)) return 0;
    if (r->flags & TSIML_HI_OPEN) { if (!(v < r->hi)) return 0; } else if (!(v <= r->hi)) return 0;
    return 1;
}

static int missing(lua_State *L, int lvl, const char *fn, const char *field, const rule *r)
{
    char d[192];
    const char *a = kind_article(r);
    if (a) describe(d, sizeof d, r, a);
    else snprintf(d, sizeof d, "a %s", r->tname);
    return field_error_at(L, lvl, fn, field, "is required (%s)", d);
}

/* Check the value at stack index v (not nil) against r; raise at level lvl if it breaks
 * the rule.  Numbers: returns the value in *num (an integer in *inum for K_INTEGER). */
static void check_value(lua_State *L, int lvl, const char *fn, const char *field, int v, const rule *r,
                        double *num, long long *inum)
{
    char d[192];
    int t = lua_type(L, v);
    if (r->kind == K_NUMBER || r->kind == K_INTEGER) {
        describe(d, sizeof d, r, kind_article(r));
        if (t != LUA_TNUMBER) field_error_at(L, lvl, fn, field, "must be %s, got %s", d, luaL_typename(L, v));
        if (lua_isinteger(L, v)) {
            long long x = (long long)lua_tointeger(L, v);
            if (!in_range((double)x, r)) {
                if (r->kind == K_NUMBER) describe(d, sizeof d, r, "");
                field_error_at(L, lvl, fn, field, "must be %s, got %lld", d, x);
            }
            *inum = x;
            *num = (double)x;
            return;
        }
        double x = lua_tonumber(L, v);
        if (r->kind == K_INTEGER && !(x == floor(x) && fabs(x) < 9.2e18 && in_range(x, r)))
            field_error_at(L, lvl, fn, field, "must be %s, got %.6g", d, x);
        if (!isfinite(x)) {
            describe(d, sizeof d, r, "");
            if (d[0]) field_error_at(L, lvl, fn, field, "must be %s and finite, got %.6g", d, x);
            field_error_at(L, lvl, fn, field, "must be finite, got %.6g", x);
        }
        if (!in_range(x, r)) {
            describe(d, sizeof d, r, "");
            field_error_at(L, lvl, fn, field, "must be %s, got %.6g", d, x);
        }
        *num = x;
        *inum = (long long)x;
        return;
    }
    if (r->kind == K_STRING) {
        if (t != LUA_TSTRING) field_error_at(L, lvl, fn, field, "must be a string, got %s", luaL_typename(L, v));
        if (!r->choices) return;
        const char *s = lua_tostring(L, v);
        char list[256] = "";
        for (int i = 0; r->choices[i]; i++) {
            if (strcmp(s, r->choices[i]) == 0) { *inum = i; return; }
            if (strlen(list) + strlen(r->choices[i]) + 5 < sizeof list) {
                if (i) strcat(list, ", ");
                strcat(list, "\"");
                strcat(list, r->choices[i]);
                strcat(list, "\"");
            }
        }
        field_error_at(L, lvl, fn, field, "must be one of %s, got \"%s\"", list, s);
    }
    if (r->kind == K_BOOLEAN && t != LUA_TBOOLEAN)
        field_error_at(L, lvl, fn, field, "must be a boolean, got %s", luaL_typename(L, v));
    if (r->kind == K_OTHER && strcmp(luaL_typename(L, v), r->tname) != 0)
        field_error_at(L, lvl, fn, field, "must be a %s, got %s", r->tname, luaL_typename(L, v));
}

/* ---- unknown fields ---------------------------------------------------------------- */

/* Levenshtein distance, bounded strings (field names are short). */
static int edit_distance(const char *a, const char *b)
{
    size_t la = strlen(a), lb = strlen(b);
    if (la > 63 || lb > 63) return 99;
    int prev[64], cur[64];
    for (size_t j = 0; j <= lb; j++) prev[j] = (int)j;
    for (size_t i = 1; i <= la; i++) {
        cur[0] = (int)i;
        for (size_t j = 1; j <= lb; j++) {
            int sub = prev[j - 1] + (a[i - 1] != b[j - 1]);
            int del = prev[j] + 1, ins = cur[j - 1] + 1;
            int m = sub < del ? sub : del;
            cur[j] = m < ins ? m : ins;
        }
        memcpy(prev, cur, sizeof(int) * (lb + 1));
    }
    return prev[lb];
}

static int cmp_names(const void *a, const void *b)
{
    return strcmp(*(const char *const *)a, *(const char *const *)b);
}

/* __index of a class's method table (upvalue: the class name), reached only for a
 * name the class lacks: raise "<class> has no method 'sheer' (did you mean 'shear'?)"
 * at the user's line (Lua's own "attempt to call a nil value" named no alternative).
 * Keys other than strings give nil. */
static int missing_method(lua_State *L)
{
    if (lua_type(L, 2) != LUA_TSTRING) return 0;
    char key[128];
    snprintf(key, sizeof key, "%s", lua_tostring(L, 2));
    const char *cls = lua_tostring(L, lua_upvalueindex(1));
    const char *names[256];
    int n = 0;
    lua_pushnil(L);
    while (lua_next(L, 1)) {
        lua_pop(L, 1);
        if (lua_type(L, -1) == LUA_TSTRING && n < 256) {
            lua_pushvalue(L, -1); /* the names stay alive in the table */
            names[n++] = lua_tostring(L, -1);
            lua_pop(L, 1);
        }
    }
    qsort(names, (size_t)n, sizeof *names, cmp_names);
    int best = 99;
    const char *near = NULL;
    char list[512] = "";
    for (int i = 0; i < n; i++) {
        int d = edit_distance(key, names[i]);
        if (d < best) { best = d; near = names[i]; }
        if (names[i][0] == '_' || strlen(list) + strlen(names[i]) + 3 >= sizeof list) continue;
        if (list[0]) strcat(list, ", ");
        strcat(list, names[i]);
    }
    if (near && best <= 2 + (int)strlen(key) / 4)
        return error_at(L, 1, cls, "no method '%s' (did you mean '%s'?)", key, near);
    return error_at(L, 1, cls, "no method '%s'; methods: %s", key, list);
}

#define MAX_KEYS 128

/* The table at idx must hold only the nkeys names in keys (sorted here): else raise
 * "unknown field 'k' (did you mean 'n'?); valid fields: a, b, ..." with the nearest
 * name (the first in sorted order among equals) when it is near enough. */
static void check_keys(lua_State *L, int lvl, const char *fn, int idx, const char **keys, int nkeys)
{
    idx = lua_absindex(L, idx);
    if (lua_type(L, idx) != LUA_TTABLE)
        error_at(L, lvl, fn, "expected a table of options, got %s", luaL_typename(L, idx));
    qsort(keys, (size_t)nkeys, sizeof *keys, cmp_names);
    lua_pushnil(L);
    while (lua_next(L, idx)) {
        lua_pop(L, 1); /* value */
        if (lua_type(L, -1) != LUA_TSTRING) {
            lua_pop(L, 1);
            error_at(L, lvl, fn, "options table has a non-string key (only named fields are accepted)");
        }
        const char *k = lua_tostring(L, -1);
        if (bsearch(&k, keys, (size_t)nkeys, sizeof *keys, cmp_names)) continue;
        int best = 99;
        const char *near = NULL;
        char list[512] = "";
        for (int i = 0; i < nkeys; i++) {
            int d = edit_distance(k, keys[i]);
            if (d < best) { best = d; near = keys[i]; }
            if (strlen(list) + strlen(keys[i]) + 3 >= sizeof list) continue;
            if (i) strcat(list, ", ");
            strcat(list, keys[i]);
        }
        char kcopy[128];
        snprintf(kcopy, sizeof kcopy, "%s", k);
        lua_pop(L, 1);
        if (near && best <= 2 + (int)strlen(kcopy) / 4)
            error_at(L, lvl, fn, "unknown field '%s' (did you mean '%s'?); valid fields: %s", kcopy, near, list);
        error_at(L, lvl, fn, "unknown field '%s'; valid fields: %s", kcopy, list);
    }
}

void tsimL_check_fields(lua_State *L, int idx, const char *fn, const char *const keys[])
{
    const char *k[MAX_KEYS];
    int n = 0;
    while (keys[n] && n < MAX_KEYS) { k[n] = keys[n]; n++; }
    check_keys(L, 1, fn, idx, k, n);
}

/* ---- the C getters ----------------------------------------------------------------- */

static rule num_rule(int kind, double lo, double hi, int flags)
{
    rule r = {kind, lo, hi, flags, NULL, NULL, NULL};
    return r;
}

/* Push t[field]; 0 (and nothing pushed) when it is nil. */
static int get_field(lua_State *L, int idx, const char *field)
{
    if (lua_getfield(L, idx, field) != LUA_TNIL) return 1;
    lua_pop(L, 1);
    return 0;
}

/* Check t[field] against r: 0 when absent (an error if r is required), else 1 with the
 * value in *v (and *iv for an integer). */
static int get_checked(lua_State *L, int idx, const char *fn, const char *field, const rule *r, double *v,
                       long long *iv)
{
    if (!get_field(L, idx, field)) {
        if (r->flags & TSIML_REQUIRED) missing(L, 1, fn, field, r);
        return 0;
    }
    check_value(L, 1, fn, field, -1, r, v, iv);
    lua_pop(L, 1);
    return 1;
}

double tsimL_get_num(lua_State *L, int idx, const char *fn, const char *field,
                     double def, double lo, double hi, int flags)
{
    rule r = num_rule(K_NUMBER, lo, hi, flags);
    double v;
    long long iv;
    return get_checked(L, idx, fn, field, &r, &v, &iv) ? v : def;
}

long long tsimL_get_int(lua_State *L, int idx, const char *fn, const char *field,
                        long long def, long long lo, long long hi, int flags)
{
    rule r = num_rule(K_INTEGER, (double)lo, (double)hi, flags & ~(TSIML_LO_OPEN | TSIML_HI_OPEN));
    double v;
    long long iv;
    if (!get_checked(L, idx, fn, field, &r, &v, &iv)) return def;
    if (iv < lo || iv > hi) /* beyond what the double comparison resolves */
        tsimL_field_error(L, fn, field, "must be an integer in [%lld, %lld], got %lld", lo, hi, iv);
    return iv;
}

int tsimL_get_bool(lua_State *L, int idx, const char *fn, const char *field, int def)
{
    rule r = {K_BOOLEAN, 0, 0, 0, NULL, NULL, NULL};
    if (!get_field(L, idx, field)) return def;
    double v;
    long long iv;
    check_value(L, 1, fn, field, -1, &r, &v, &iv);
    int b = lua_toboolean(L, -1);
    lua_pop(L, 1);
    return b;
}

static const char *get_string(lua_State *L, int idx, const char *fn, const char *field, const char *def,
                              int flags, const char *const *choices, long long *which)
{
    rule r = {K_STRING, 0, 0, flags, NULL, NULL, choices};
    if (!get_field(L, idx, field)) {
        if (flags & TSIML_REQUIRED) missing(L, 1, fn, field, &r);
        return def;
    }
    double v;
    check_value(L, 1, fn, field, -1, &r, &v, which);
    const char *s = lua_tostring(L, -1);
    lua_pop(L, 1); /* still referenced by the table */
    return s;
}

const char *tsimL_get_str(lua_State *L, int idx, const char *fn, const char *field,
                          const char *def, int flags)
{
    long long which;
    return get_string(L, idx, fn, field, def, flags, NULL, &which);
}

int tsimL_get_choice(lua_State *L, int idx, const char *fn, const char *field,
                     const char *def, const char *const choices[])
{
    long long which;
    const char *s = get_string(L, idx, fn, field, def, def ? 0 : TSIML_REQUIRED, choices, &which);
    for (int i = 0; choices[i]; i++) /* a given value was checked; the default is one of them */
        if (strcmp(s, choices[i]) == 0) return i;
    return tsimL_field_error(L, fn, field, "has a default \"%s\" that is not a choice", s);
}

/* ---- options.check (lua/options.lua) ----------------------------------------------- */

static double opt_num(lua_State *L, int spec, const char *key, double def)
{
    double v = lua_getfield(L, spec, key) == LUA_TNUMBER ? lua_tonumber(L, -1) : def;
    lua_pop(L, 1);
    return v;
}

static int opt_bool(lua_State *L, int spec, const char *key)
{
    lua_getfield(L, spec, key);
    int b = lua_toboolean(L, -1);
    lua_pop(L, 1);
    return b;
}

/* The rule of the spec entry at index s (a table { kind =, min =, ... }).  Strings
 * (unit, kind, choices) stay referenced by the spec, which the caller keeps. */
static rule spec_rule(lua_State *L, int s, const char **choices, int maxchoices)
{
    rule r = {K_ANY, -HUGE_VAL, HUGE_VAL, 0, NULL, NULL, NULL};
    lua_getfield(L, s, "kind");
    const char *k = lua_tostring(L, -1);
    lua_pop(L, 1);
    if (!k || strcmp(k, "any") == 0) r.kind = K_ANY;
    else if (strcmp(k, "number") == 0) r.kind = K_NUMBER;
    else if (strcmp(k, "integer") == 0) r.kind = K_INTEGER;
    else if (strcmp(k, "string") == 0) r.kind = K_STRING;
    else if (strcmp(k, "boolean") == 0) r.kind = K_BOOLEAN;
    else { r.kind = K_OTHER; r.tname = k; }
    r.lo = opt_num(L, s, "min", -HUGE_VAL);
    r.hi = opt_num(L, s, "max", HUGE_VAL);
    r.flags = (opt_bool(L, s, "min_open") ? TSIML_LO_OPEN : 0) | (opt_bool(L, s, "max_open") ? TSIML_HI_OPEN : 0) |
              (opt_bool(L, s, "required") ? TSIML_REQUIRED : 0);
    if (lua_getfield(L, s, "unit") == LUA_TSTRING) r.unit = lua_tostring(L, -1);
    lua_pop(L, 1);
    if (lua_getfield(L, s, "choices") == LUA_TTABLE) {
        int n = 0;
        while (n < maxchoices - 1 && lua_rawgeti(L, -1, n + 1) == LUA_TSTRING) {
            choices[n++] = lua_tostring(L, -1);
            lua_pop(L, 1);
        }
        lua_pop(L, 1);
        choices[n] = NULL;
        r.choices = choices;
    }
    lua_pop(L, 1);
    return r;
}

int tsimL_check_options(lua_State *L)
{
    const char *fn = luaL_checkstring(L, 1);
    luaL_checktype(L, 3, LUA_TTABLE);
    int lvl = (int)luaL_optinteger(L, 4, 1);
    if (lua_isnoneornil(L, 2)) { lua_settop(L, 3); lua_newtable(L); lua_replace(L, 2); }
    /* the spec's names (strings held by the spec table) */
    const char *keys[MAX_KEYS];
    int nkeys = 0;
    lua_pushnil(L);
    while (lua_next(L, 3)) {
        lua_pop(L, 1);
        if (lua_type(L, -1) == LUA_TSTRING && nkeys < MAX_KEYS) keys[nkeys++] = lua_tostring(L, -1);
    }
    check_keys(L, lvl, fn, 2, keys, nkeys);
    lua_newtable(L);
    int out = lua_gettop(L);
    lua_pushnil(L);
    while (lua_next(L, 3)) {
        if (lua_type(L, -2) != LUA_TSTRING || lua_type(L, -1) != LUA_TTABLE) { lua_pop(L, 1); continue; }
        const char *name = lua_tostring(L, -2);
        const char *choices[64];
        rule r = spec_rule(L, lua_gettop(L), choices, 64);
        if (lua_getfield(L, 2, name) == LUA_TNIL) {
            lua_pop(L, 1);
            if (r.flags & TSIML_REQUIRED) missing(L, lvl, fn, name, &r);
            lua_getfield(L, -1, "default");
        } else {
            double v;
            long long iv;
            check_value(L, lvl, fn, name, -1, &r, &v, &iv);
            if (r.kind == K_INTEGER) { lua_pop(L, 1); lua_pushinteger(L, (lua_Integer)iv); }
        }
        lua_setfield(L, out, name);
        lua_pop(L, 1); /* the spec entry */
    }
    return 1;
}

/* ---- arrays ------------------------------------------------------------------------ */

double *tsimL_check_numarray(lua_State *L, int arr, const char *fn, const char *what,
                             size_t min_len, size_t *n)
{
    arr = lua_absindex(L, arr);
    if (lua_type(L, arr) != LUA_TTABLE)
        tsimL_error(L, fn, "%s must be an array of numbers, got %s", what, luaL_typename(L, arr));
    size_t len = (size_t)lua_rawlen(L, arr);
    if (len < min_len)
        tsimL_error(L, fn, "%s must have at least %zu entries, got %zu", what, min_len, len);
    double *v = (double *)lua_newuserdatauv(L, (len ? len : 1) * sizeof(double), 0);
    for (size_t i = 0; i < len; i++) {
        int t = lua_rawgeti(L, arr, (lua_Integer)i + 1);
        if (t != LUA_TNUMBER) {
            const char *tn = luaL_typename(L, -1);
            tsimL_error(L, fn, "%s[%zu] must be a number, got %s", what, i + 1, tn);
        }
        v[i] = lua_tonumber(L, -1);
        lua_pop(L, 1);
        if (!isfinite(v[i]))
            tsimL_error(L, fn, "%s[%zu] must be finite, got %g", what, i + 1, v[i]);
    }
    *n = len;
    return v;
}

/* Read component c (0,1,2 = x,y,z) of the point table on top of the stack. */
static int point_component(lua_State *L, int c, double *out)
{
    static const char *names[3] = {"x", "y", "z"};
    int t = lua_getfield(L, -1, names[c]);
    if (t == LUA_TNIL) {
        lua_pop(L, 1);
        t = lua_rawgeti(L, -1, c + 1);
    }
    if (t == LUA_TNIL) { lua_pop(L, 1); return 0; }
    if (t != LUA_TNUMBER) { lua_pop(L, 1); return -1; }
    *out = lua_tonumber(L, -1);
    lua_pop(L, 1);
    return isfinite(*out) ? 1 : -2;
}

double *tsimL_check_points(lua_State *L, int arr, const char *fn, const char *what,
                           int *dim, size_t *n)
{
    static const char *names[3] = {"x", "y", "z"};
    arr = lua_absindex(L, arr);
    if (lua_type(L, arr) != LUA_TTABLE)
        tsimL_error(L, fn, "%s must be an array of points {x=, y=[, z=]}, got %s", what,
                    luaL_typename(L, arr));
    size_t len = (size_t)lua_rawlen(L, arr);
    if (len == 0) tsimL_error(L, fn, "%s must not be empty", what);
    int d = *dim;
    if (d == 0) {
        lua_rawgeti(L, arr, 1);
        double tmp;
        d = (lua_type(L, -1) == LUA_TTABLE && point_component(L, 2, &tmp) != 0) ? 3 : 2;
        lua_pop(L, 1);
    }
    double *v = (double *)lua_newuserdatauv(L, len * (size_t)d * sizeof(double), 0);
    for (size_t i = 0; i < len; i++) {
        lua_rawgeti(L, arr, (lua_Integer)i + 1);
        if (lua_type(L, -1) != LUA_TTABLE) {
            const char *tn = luaL_typename(L, -1);
            tsimL_error(L, fn, "%s[%zu] must be a point table, got %s", what, i + 1, tn);
        }
        for (int c = 0; c < d; c++) {
            int r = point_component(L, c, &v[i * (size_t)d + (size_t)c]);
            if (r == 0) tsimL_error(L, fn, "%s[%zu] has no %s (dimension %d)", what, i + 1, names[c], d);
            if (r == -1) tsimL_error(L, fn, "%s[%zu].%s must be a number", what, i + 1, names[c]);
            if (r == -2) tsimL_error(L, fn, "%s[%zu].%s must be finite", what, i + 1, names[c]);
        }
        lua_pop(L, 1);
    }
    *dim = d;
    *n = len;
    return v;
}

/* Push t[field] for an array field: 1 pushed, 0 absent (raises when required). */
static int array_field(lua_State *L, int idx, const char *fn, const char *field, int flags, const char *what)
{
    if (get_field(L, idx, field)) return 1;
    if (flags & TSIML_REQUIRED) tsimL_field_error(L, fn, field, "is required (%s)", what);
    return 0;
}

double *tsimL_field_numarray(lua_State *L, int idx, const char *fn, const char *field, int flags,
                             size_t min_len, size_t *n)
{
    *n = 0;
    if (!array_field(L, idx, fn, field, flags, "an array of numbers")) return NULL;
    char what[80];
    snprintf(what, sizeof what, "field '%s'", field);
    double *v = tsimL_check_numarray(L, -1, fn, what, min_len, n);
    lua_remove(L, -2); /* keep the userdata, drop the table */
    return v;
}

double *tsimL_field_points(lua_State *L, int idx, const char *fn, const char *field, int flags,
                           int *dim, size_t *n)
{
    static const char *const forms[4] = {"{x=, y=[, z=]}", "{x=, y=[, z=]}", "{x=, y=}", "{x=, y=, z=}"};
    char need[64];
    snprintf(need, sizeof need, "an array of points %s", forms[*dim >= 0 && *dim <= 3 ? *dim : 0]);
    *n = 0;
    if (!array_field(L, idx, fn, field, flags, need)) return NULL;
    char what[80];
    snprintf(what, sizeof what, "field '%s'", field);
    double *v = tsimL_check_points(L, -1, fn, what, dim, n);
    lua_remove(L, -2);
    return v;
}

void tsimL_push_numarray(lua_State *L, const double *v, size_t n)
{
    lua_createtable(L, (int)n, 0);
    for (size_t i = 0; i < n; i++) {
        lua_pushnumber(L, v[i]);
        lua_rawseti(L, -2, (lua_Integer)i + 1);
    }
}

void tsimL_push_intarray(lua_State *L, const int *v, size_t n, int base)
{
    lua_createtable(L, (int)n, 0);
    for (size_t i = 0; i < n; i++) {
        lua_pushinteger(L, (lua_Integer)v[i] + base);
        lua_rawseti(L, -2, (lua_Integer)i + 1);
    }
}

void tsimL_push_points(lua_State *L, const double *v, size_t n, int dim)
{
    static const char *names[3] = {"x", "y", "z"};
    lua_createtable(L, (int)n, 0);
    for (size_t i = 0; i < n; i++) {
        lua_createtable(L, 0, dim);
        for (int c = 0; c < dim; c++) {
            lua_pushnumber(L, v[i * (size_t)dim + (size_t)c]);
            lua_setfield(L, -2, names[c]);
        }
        lua_rawseti(L, -2, (lua_Integer)i + 1);
    }
}

void tsimL_push_images(lua_State *L, const int *im, size_t n)
{
    lua_createtable(L, (int)n, 0);
    for (size_t i = 0; i < n; i++) {
        lua_createtable(L, 0, 3);
        tsimL_set_int(L, "x", im[3 * i]);
        tsimL_set_int(L, "y", im[3 * i + 1]);
        tsimL_set_int(L, "z", im[3 * i + 2]);
        lua_rawseti(L, -2, (lua_Integer)i + 1);
    }
}

void tsimL_set_num(lua_State *L, const char *key, double v) { lua_pushnumber(L, v); lua_setfield(L, -2, key); }
void tsimL_set_int(lua_State *L, const char *key, long long v) { lua_pushinteger(L, (lua_Integer)v); lua_setfield(L, -2, key); }
void tsimL_set_str(lua_State *L, const char *key, const char *v) { lua_pushstring(L, v); lua_setfield(L, -2, key); }
void tsimL_set_bool(lua_State *L, const char *key, int v) { lua_pushboolean(L, v); lua_setfield(L, -2, key); }
