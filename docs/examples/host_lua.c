/* host_lua.c -- a C program that embeds Lua 5.4 with tsim loaded and runs a scenario
 * string, with tsim's handling of Ctrl-C.  docs/embedding.md.
 *
 *   cc -o host_lua host_lua.c $(pkg-config --cflags --libs tsim)
 *   ./host_lua [n [steps]]     run the scenario below (default n = 300, steps = 100)
 *   ./host_lua -e 'lua chunk'  run that chunk instead
 *
 * The scenario leaves its result in the global `sigma_xy`, which the host reads back
 * through the Lua C API.  Exit status: 0, 1 on an error (message on stderr), 128 + the
 * signal when the run was interrupted (130 for Ctrl-C).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lauxlib.h>
#include <lua.h>

#include "lua/tsim_lua.h"

/* The scene of host_c.c, written in tsim's Lua API (docs/api.md). */
static const char scenario[] =
    "local t = tsim.tissue{ n = N, phi = 0.8, seed = 7 }\n"
    "t:relax()\n"
    "t:advance{ steps = STEPS, dt = 10, rate = 1e-4 }\n"
    "sigma_xy = t:stress().xy\n"
    "print(('strain %.6f contacts %d'):format(t:strain(), t:contacts()))\n";

int main(int argc, char **argv)
{
    lua_State *L = luaL_newstate();
    if (L == NULL) {
        fputs("host_lua: cannot create a Lua state\n", stderr);
        return 1;
    }
    /* Lua's standard libraries and the global `tsim` (its Lua layer is built in) */
    int st = tsim_lua_openlibs(L);
    /* a host hands its own data to the scenario as globals, here the size of the run */
    int chunk = argc > 2 && strcmp(argv[1], "-e") == 0;
    lua_pushinteger(L, !chunk && argc > 1 ? atol(argv[1]) : 300);
    lua_setglobal(L, "N");
    lua_pushinteger(L, !chunk && argc > 2 ? atol(argv[2]) : 100);
    lua_setglobal(L, "STEPS");
    if (st == LUA_OK)
        st = tsim_lua_dostring(L, chunk ? argv[2] : scenario, "=scenario");
    if (st == LUA_OK && lua_getglobal(L, "sigma_xy") == LUA_TNUMBER)
        printf("sigma_xy %.17g\n", lua_tonumber(L, -1));
    tsim_lua_report(L, st); /* "tsim: scenario:LINE: message" + traceback on stderr */
    int sig = tsim_lua_signal();
    lua_close(L); /* closes what the scenario left open (H5MD files are finished) */
    return sig ? 128 + sig : st == LUA_OK ? 0 : 1;
}
