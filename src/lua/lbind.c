/* lbind — argument checking for the Lua binding.  See lbind.h. */
#include "lua/lbind.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

int tsimL_error(lua_State *L, const char *fn, const char *fmt, ...)
{
    char msg[768];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    luaL_where(L, 1);
    lua_pushfstring(L, "%s: %s", fn, msg);
    lua_concat(L, 2);
    return lua_error(L);
}

int tsimL_field_error(lua_State *L, const char *fn, const char *field, const char *fmt, ...)
{
    char msg[640];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return tsimL_error(L, fn, "field '%s' %s", field, msg);
}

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

void tsimL_check_fields(lua_State *L, int idx, const char *fn, const char *const keys[])
{
    idx = lua_absindex(L, idx);
    if (lua_type(L, idx) != LUA_TTABLE)
        tsimL_error(L, fn, "expected a table of options, got %s", luaL_typename(L, idx));
    lua_pushnil(L);
    while (lua_next(L, idx)) {
        lua_pop(L, 1); /* value */
        if (lua_type(L, -1) != LUA_TSTRING) {
            lua_pop(L, 1);
            tsimL_error(L, fn, "options table has a non-string key (only named fields are accepted)");
        }
        const char *k = lua_tostring(L, -1);
        int found = 0, best = 99;
        const char *near = NULL;
        for (int i = 0; keys[i]; i++) {
            if (strcmp(k, keys[i]) == 0) { found = 1; break; }
            int d = edit_distance(k, keys[i]);
            if (d < best) { best = d; near = keys[i]; }
        }
        if (!found) {
            char list[512] = "";
            for (int i = 0; keys[i]; i++) {
                if (strlen(list) + strlen(keys[i]) + 3 >= sizeof list) break;
                if (i) strcat(list, ", ");
                strcat(list, keys[i]);
            }
            char kcopy[128];
            snprintf(kcopy, sizeof kcopy, "%s", k);
            lua_pop(L, 1);
            if (near && best <= 2 + (int)strlen(kcopy) / 4)
                tsimL_error(L, fn, "unknown field '%s' (did you mean '%s'?); valid fields: %s",
                            kcopy, near, list);
            tsimL_error(L, fn, "unknown field '%s'; valid fields: %s", kcopy, list);
        }
    }
}

static void describe_range(char *buf, size_t len, double lo, double hi, int flags)
{
    const char *lb = (flags & TSIML_LO_OPEN) ? "(" : "[";
    const char *rb = (flags & TSIML_HI_OPEN) ? ")" : "]";
    if (isinf(lo) && isinf(hi))
        snprintf(buf, len, "a finite number");
    else if (isinf(hi))
        snprintf(buf, len, "%s %.6g", (flags & TSIML_LO_OPEN) ? ">" : ">=", lo);
    else if (isinf(lo))
        snprintf(buf, len, "%s %.6g", (flags & TSIML_HI_OPEN) ? "<" : "<=", hi);
    else
        snprintf(buf, len, "in %s%.6g, %.6g%s", lb, lo, hi, rb);
}

static int in_range(double v, double lo, double hi, int flags)
{
    if (flags & TSIML_LO_OPEN) { if (!(v > lo)) return 0; } else if (!(v >= lo)) return 0;
    if (flags & TSIML_HI_OPEN) { if (!(v < hi)) return 0; } else if (!(v <= hi)) return 0;
    return 1;
}

double tsimL_get_num(lua_State *L, int idx, const char *fn, const char *field,
                     double def, double lo, double hi, int flags)
{
    char range[128];
    lua_getfield(L, idx, field);
    int t = lua_type(L, -1);
    if (t == LUA_TNIL) {
        lua_pop(L, 1);
        if (flags & TSIML_REQUIRED) {
            describe_range(range, sizeof range, lo, hi, flags);
            tsimL_field_error(L, fn, field, "is required (a number %s)", range);
        }
        return def;
    }
    if (t != LUA_TNUMBER) {
        const char *tn = luaL_typename(L, -1);
        describe_range(range, sizeof range, lo, hi, flags);
        lua_pop(L, 1);
        tsimL_field_error(L, fn, field, "must be a number %s, got %s", range, tn);
    }
    double v = lua_tonumber(L, -1);
    lua_pop(L, 1);
    if (!isfinite(v) || !in_range(v, lo, hi, flags)) {
        describe_range(range, sizeof range, lo, hi, flags);
        tsimL_field_error(L, fn, field, "must be %s%s, got %.6g", range,
                          isfinite(v) ? "" : " and finite", v);
    }
    return v;
}

long long tsimL_get_int(lua_State *L, int idx, const char *fn, const char *field,
                        long long def, long long lo, long long hi, int flags)
{
    lua_getfield(L, idx, field);
    int t = lua_type(L, -1);
    if (t == LUA_TNIL) {
        lua_pop(L, 1);
        if (flags & TSIML_REQUIRED)
            tsimL_field_error(L, fn, field, "is required (an integer in [%lld, %lld])", lo, hi);
        return def;
    }
    int isnum = 0;
    lua_Integer v = lua_tointegerx(L, -1, &isnum);
    if (!isnum) {
        if (t == LUA_TNUMBER) {
            double d = lua_tonumber(L, -1);
            lua_pop(L, 1);
            tsimL_field_error(L, fn, field, "must be an integer in [%lld, %lld], got %.6g", lo, hi, d);
        }
        const char *tn = luaL_typename(L, -1);
        lua_pop(L, 1);
        tsimL_field_error(L, fn, field, "must be an integer in [%lld, %lld], got %s", lo, hi, tn);
    }
    lua_pop(L, 1);
    if (t != LUA_TNUMBER)
        tsimL_field_error(L, fn, field, "must be an integer in [%lld, %lld], got a string", lo, hi);
    if (v < lo || v > hi)
        tsimL_field_error(L, fn, field, "must be an integer in [%lld, %lld], got %lld", lo, hi,
                          (long long)v);
    return (long long)v;
}

int tsimL_get_bool(lua_State *L, int idx, const char *fn, const char *field, int def)
{
    lua_getfield(L, idx, field);
    int t = lua_type(L, -1);
    if (t == LUA_TNIL) { lua_pop(L, 1); return def; }
    if (t != LUA_TBOOLEAN) {
        const char *tn = luaL_typename(L, -1);
        lua_pop(L, 1);
        tsimL_field_error(L, fn, field, "must be a boolean, got %s", tn);
    }
    int v = lua_toboolean(L, -1);
    lua_pop(L, 1);
    return v;
}

const char *tsimL_get_str(lua_State *L, int idx, const char *fn, const char *field,
                          const char *def, int flags)
{
    lua_getfield(L, idx, field);
    int t = lua_type(L, -1);
    if (t == LUA_TNIL) {
        lua_pop(L, 1);
        if (flags & TSIML_REQUIRED) tsimL_field_error(L, fn, field, "is required (a string)");
        return def;
    }
    if (t != LUA_TSTRING) {
        const char *tn = luaL_typename(L, -1);
        lua_pop(L, 1);
        tsimL_field_error(L, fn, field, "must be a string, got %s", tn);
    }
    const char *s = lua_tostring(L, -1);
    lua_pop(L, 1); /* still referenced by the table */
    return s;
}

int tsimL_get_choice(lua_State *L, int idx, const char *fn, const char *field,
                     const char *def, const char *const choices[])
{
    const char *s = tsimL_get_str(L, idx, fn, field, def, def ? 0 : TSIML_REQUIRED);
    char list[256] = "";
    for (int i = 0; choices[i]; i++) {
        if (strcmp(s, choices[i]) == 0) return i;
        if (strlen(list) + strlen(choices[i]) + 5 < sizeof list) {
            if (i) strcat(list, ", ");
            strcat(list, "\"");
            strcat(list, choices[i]);
            strcat(list, "\"");
        }
    }
    return tsimL_field_error(L, fn, field, "must be one of %s, got \"%s\"", list, s);
}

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

void tsimL_push_numarray(lua_State *L, const double *v, size_t n)
{
    lua_createtable(L, (int)n, 0);
    for (size_t i = 0; i < n; i++) {
        lua_pushnumber(L, v[i]);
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

void tsimL_set_num(lua_State *L, const char *key, double v) { lua_pushnumber(L, v); lua_setfield(L, -2, key); }
void tsimL_set_int(lua_State *L, const char *key, long long v) { lua_pushinteger(L, (lua_Integer)v); lua_setfield(L, -2, key); }
void tsimL_set_str(lua_State *L, const char *key, const char *v) { lua_pushstring(L, v); lua_setfield(L, -2, key); }
