/* interrupt (Lua side) — see interrupt.h. */
#include <lauxlib.h>
#include "lua/interrupt.h"

/* The hook: remove itself, then raise "interrupted" if the interruption has not
 * already been reported (by tsimL_interrupted, from a C loop that saw the flag). */
static void interrupt_hook(lua_State *L, lua_Debug *ar)
{
    (void)ar;
    lua_sethook(L, NULL, 0, 0);
    if (!tsim_interrupt_pending())
        return;
    tsim_interrupt_clear();
    luaL_where(L, 0); /* level 0: the function running when the hook fired */
    lua_pushliteral(L, "interrupted");
    lua_concat(L, 2);
    lua_error(L);
}

int tsimL_interrupted(lua_State *L)
{
    tsim_interrupt_clear();
    return luaL_error(L, "interrupted");
}

void tsimL_interrupt_arm(lua_State *L)
{
    if (L != NULL)
        lua_sethook(L, interrupt_hook, LUA_MASKCALL | LUA_MASKRET | LUA_MASKCOUNT, 1);
}

void tsimL_interrupt_reset(lua_State *L)
{
    if (L != NULL)
        lua_sethook(L, NULL, 0, 0);
    tsim_interrupt_clear();
}
