/* ltsim — luaopen_tsim: the `tsim` module table.  See ltsim.h.
 *
 * Steps:
 *   1. a new table M; the C bindings add their fields to it;
 *   2. M.version = TSIM_VERSION; M._check_options (the option checker lua/options.lua
 *      uses, src/lua/lbind.c);
 *   3. package.preload["tsim.<basename>"] = loader, for every embedded lua/ file
 *      (compiled only when required, so a broken file fails at its require);
 *   4. package.loaded.tsim = M, so the Lua layer may `require "tsim"` while the
 *      module is still being opened;
 *   5. if "tsim.init" is embedded: M2 = init(M); package.loaded["tsim.init"] = M2;
 *      return M2 (or M when init returns nothing).
 */
#include <string.h>
#include <lua.h>
#include <lauxlib.h>
#include "lua/lbind.h"
#include "lua/ltsim.h"

/* Load an embedded file as a Lua function; on failure push the message and
 * return the load status. */
static int load_embedded(lua_State *L, const struct tsim_embedded *e)
{
    return luaL_loadbufferx(L, e->source, e->length, e->chunkname, "t");
}

/* package.preload loader: upvalue 1 is the struct tsim_embedded (light
 * userdata).  Called by require with (name, ":preload:"); passes them on. */
static int embedded_loader(lua_State *L)
{
    const struct tsim_embedded *e = lua_touserdata(L, lua_upvalueindex(1));
    int nargs = lua_gettop(L);
    if (load_embedded(L, e) != LUA_OK)
        return lua_error(L);
    lua_insert(L, 1);
    lua_call(L, nargs, 1);
    return 1;
}

/* package.preload[name] = loader for each embedded file; returns the "tsim.init"
 * entry or NULL. */
static const struct tsim_embedded *register_embedded(lua_State *L)
{
    const struct tsim_embedded *init = NULL;
    luaL_getsubtable(L, LUA_REGISTRYINDEX, LUA_PRELOAD_TABLE);
    for (const struct tsim_embedded *e = tsim_embedded_files(); e->name != NULL; e++) {
        lua_pushlightuserdata(L, (void *)e);
        lua_pushcclosure(L, embedded_loader, 1);
        lua_setfield(L, -2, e->name);
        if (init == NULL && strcmp(e->name, "tsim.init") == 0)
            init = e;
    }
    lua_pop(L, 1);
    return init;
}

int luaopen_tsim(lua_State *L)
{
    luaL_checkversion(L);
    lua_newtable(L);
    int m = lua_gettop(L);
    tsimL_open_tissue(L);
    lua_settop(L, m);
    tsimL_open_analysis(L);
    lua_settop(L, m);
    tsimL_open_io(L);
    lua_settop(L, m);
    tsimL_open_proc(L);
    lua_settop(L, m);
    tsimL_open_build(L);
    lua_settop(L, m);
    lua_pushliteral(L, TSIM_VERSION);
    lua_setfield(L, m, "version");
    lua_pushcfunction(L, tsimL_check_options); /* for lua/options.lua */
    lua_setfield(L, m, "_check_options");

    const struct tsim_embedded *init = register_embedded(L);
    if (init == NULL)
        return 1;

    luaL_getsubtable(L, LUA_REGISTRYINDEX, LUA_LOADED_TABLE);
    int loaded = lua_gettop(L);
    lua_pushvalue(L, m);
    lua_setfield(L, loaded, "tsim");
    if (load_embedded(L, init) != LUA_OK)
        return lua_error(L);
    lua_pushvalue(L, m);
    lua_call(L, 1, 1);
    if (lua_isnil(L, -1)) {
        lua_pop(L, 1);
        lua_pushvalue(L, m);
    }
    lua_pushvalue(L, -1);
    lua_setfield(L, loaded, init->name);
    return 1;
}
