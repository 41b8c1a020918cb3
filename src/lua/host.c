/* host — running scenario chunks for a host program (the tsim executable or an
 * embedding one): protected calls with a traceback, and SIGINT/SIGTERM/SIGHUP
 * turned into the interrupt hook while a chunk runs.  See tsim_lua.h.
 *
 * The signal handler touches nothing but two flags and lua_sethook (the one Lua
 * call that is safe in a handler; src/lua/interrupt.h).
 */
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include <lauxlib.h>
#include <lualib.h>

#include "core/tsim.h"
#include "lua/interrupt.h"
#include "lua/tsim_lua.h"

/* ---------------------------------------------------------------- signals -- */

/* The state running a chunk (NULL when none): the handler arms its hook. */
static lua_State *volatile running_L = NULL;
/* The last terminating signal caught while a chunk ran, 0 if none. */
static volatile sig_atomic_t caught_signal = 0;

static void on_run_signal(int sig)
{
    caught_signal = sig;
    tsim_interrupt_request();
    tsimL_interrupt_arm(running_L);
}

static const int stop_signals[3] = {SIGINT, SIGTERM, SIGHUP};

/* What a run saves and puts back: the previous state and handlers (so that
 * calls may nest, e.g. a C function of the host calling back into Lua). */
struct run_signals {
    lua_State *prev_L;
    struct sigaction saved[3];
};

/* The first signal interrupts the chunk; a second one (the handler resets
 * itself) gets the default action, for a C loop that does not poll.  SIGTERM or
 * SIGHUP ignored (SIG_IGN: nohup, a parent's choice) stays ignored; SIGINT is
 * always handled (a shell starts background jobs with SIGINT ignored). */
static void signals_running(lua_State *L, struct run_signals *rs)
{
    rs->prev_L = running_L;
    running_L = L;
    for (int i = 0; i < 3; i++) {
        sigaction(stop_signals[i], NULL, &rs->saved[i]);
        if (stop_signals[i] != SIGINT && rs->saved[i].sa_handler == SIG_IGN)
            continue; /* SIGINT is always handled, as lua.c does */
        struct sigaction sa;
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = on_run_signal;
        sigemptyset(&sa.sa_mask);
        sa.sa_flags = SA_RESETHAND;
        sigaction(stop_signals[i], &sa, NULL);
    }
}

static void signals_restore(const struct run_signals *rs)
{
    for (int i = 0; i < 3; i++)
        sigaction(stop_signals[i], &rs->saved[i], NULL);
    running_L = rs->prev_L;
}

int tsim_lua_signal(void) { return (int)caught_signal; }

void tsim_lua_signal_clear(void) { caught_signal = 0; }

/* ------------------------------------------------------------------ calls -- */

/* Message handler: add a traceback to the error message. */
static int msghandler(lua_State *L)
{
    const char *msg = lua_tostring(L, 1);
    if (msg == NULL) {
        if (luaL_callmeta(L, 1, "__tostring") && lua_type(L, -1) == LUA_TSTRING)
            return 1;
        msg = lua_pushfstring(L, "(error object is a %s value)", luaL_typename(L, 1));
    }
    luaL_traceback(L, L, msg, 1);
    return 1;
}

int tsim_lua_pcall(lua_State *L, int narg, int nres, int msgh)
{
    int base = lua_gettop(L) - narg; /* the function's index */
    int own = msgh == 0;
    if (own) { /* tsim's handler, below the function */
        lua_pushcfunction(L, msghandler);
        lua_insert(L, base);
        msgh = base;
    } else if (msgh < 0 && msgh > LUA_REGISTRYINDEX) {
        msgh = lua_absindex(L, msgh);
    }
    struct run_signals rs;
    tsimL_interrupt_reset(L);
    signals_running(L, &rs);
    int status = lua_pcall(L, narg, nres, msgh);
    signals_restore(&rs);
    tsimL_interrupt_reset(L);
    if (own)
        lua_remove(L, msgh);
    return status;
}

static int dochunk(lua_State *L, int status, int narg)
{
    if (status != LUA_OK) {
        lua_pop(L, narg);
        return status;
    }
    if (narg > 0)
        lua_insert(L, -(narg + 1));
    return tsim_lua_pcall(L, narg, 0, 0);
}

int tsim_lua_dostring(lua_State *L, const char *chunk, const char *name)
{
    int status = luaL_loadbuffer(L, chunk, strlen(chunk), name != NULL ? name : chunk);
    return dochunk(L, status, 0);
}

/* Push arg[1..#arg] of the global arg (an error if arg is not a table). */
static int pushargs(lua_State *L, int *n)
{
    if (lua_getglobal(L, "arg") != LUA_TTABLE) {
        lua_pop(L, 1);
        lua_pushliteral(L, "'arg' is not a table");
        return LUA_ERRRUN;
    }
    lua_Integer len = luaL_len(L, -1);
    if (len > 1000000 || !lua_checkstack(L, (int)len + 3)) {
        lua_pop(L, 1);
        lua_pushliteral(L, "too many arguments to script");
        return LUA_ERRRUN;
    }
    *n = (int)len;
    for (int i = 1; i <= *n; i++)
        lua_rawgeti(L, -i, i);
    lua_remove(L, -(*n + 1));
    return LUA_OK;
}

int tsim_lua_dofile(lua_State *L, const char *path, int argc, char **argv)
{
    if (argv != NULL) {
        lua_createtable(L, argc, 1);
        lua_pushstring(L, path != NULL ? path : "-");
        lua_rawseti(L, -2, 0);
        for (int i = 0; i < argc; i++) {
            lua_pushstring(L, argv[i]);
            lua_rawseti(L, -2, i + 1);
        }
        lua_setglobal(L, "arg");
        int status = tsim_lua_takeargs(L);
        if (status != LUA_OK)
            return status;
    }
    int n = 0;
    int status = pushargs(L, &n);
    if (status != LUA_OK)
        return status;
    status = luaL_loadfile(L, path);
    if (status != LUA_OK) { /* the message above the arguments */
        lua_insert(L, -(n + 1));
        lua_pop(L, n);
        return status;
    }
    lua_insert(L, -(n + 1));
    return tsim_lua_pcall(L, n, 0, 0);
}

/* Protected part of tsim_lua_takeargs: tsim._take_args(arg), if the Lua layer
 * defines it (lua/sweep.lua). */
static int takeargs(lua_State *L)
{
    luaL_getsubtable(L, LUA_REGISTRYINDEX, LUA_LOADED_TABLE);
    if (lua_getfield(L, -1, "tsim") != LUA_TTABLE)
        return 0;
    if (lua_getfield(L, -1, "_take_args") != LUA_TFUNCTION)
        return 0;
    if (lua_getglobal(L, "arg") != LUA_TTABLE)
        return 0;
    lua_call(L, 1, 0);
    return 0;
}

int tsim_lua_takeargs(lua_State *L)
{
    lua_pushcfunction(L, takeargs);
    return lua_pcall(L, 0, 0, 0);
}

static int openlibs(lua_State *L)
{
    luaL_openlibs(L);
    luaL_requiref(L, "tsim", luaopen_tsim, 1);
    return 0;
}

int tsim_lua_openlibs(lua_State *L)
{
    lua_pushcfunction(L, openlibs);
    return tsim_lua_pcall(L, 0, 0, 0);
}

int tsim_lua_report(lua_State *L, int status)
{
    if (status != LUA_OK) {
        const char *msg = lua_tostring(L, -1);
        if (msg == NULL) {
            if (luaL_callmeta(L, -1, "__tostring") && lua_type(L, -1) == LUA_TSTRING) {
                lua_remove(L, -2);
                msg = lua_tostring(L, -1);
            } else {
                msg = "(error object is not a string)";
            }
        }
        fprintf(stderr, "tsim: %s\n", msg);
        fflush(stderr);
        lua_pop(L, 1);
    }
    return status;
}

int tsim_lua_describe_build(FILE *out)
{
    fprintf(out, "kernel: %s (this CPU can run: %s)\n", tsim_simd_path(), tsim_simd_available());
    fprintf(out, "cpu features: %s\n", tsim_cpu_features());
    const char *err = tsim_simd_error();
    if (err) fprintf(out, "error: %s\n", err);
    return err != NULL;
}

const char *tsim_lua_simd_error(void) { return tsim_simd_error(); }
