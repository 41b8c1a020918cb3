/* l_analysis_args — the argument helpers the analysis bindings share (l_analysis.h):
 * arrays with NaN, equal lengths, a box, arrays of booleans. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "l_analysis.h"

/* ------------------------------------------------------------------ helpers ---- */

/* Like tsimL_check_numarray for the value at arr, but NaN entries are allowed: they
 * mark invalid cells in D²min fields (d.d2min).  ±inf and non-numbers are refused. */
double *check_numarray_nan(lua_State *L, int arr, const char *fn, const char *what, size_t *n)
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

void same_len(lua_State *L, const char *fn, const char *f1, size_t n1, const char *f2, size_t n2)
{
    if (n1 != n2)
        tsimL_error(L, fn, "field '%s' has %zu entries but field '%s' has %zu (they must match)", f1, n1, f2, n2);
}

/* box: a number (cube) or an array of dim edge lengths, µm.  Returns 1 if present. */
int get_box(lua_State *L, int idx, const char *fn, int dim, double box[3])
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

void push_bools(lua_State *L, const int *v, size_t n)
{
    lua_createtable(L, (int)n, 0);
    for (size_t i = 0; i < n; i++) {
        lua_pushboolean(L, v[i]);
        lua_rawseti(L, -2, (lua_Integer)i + 1);
    }
}
