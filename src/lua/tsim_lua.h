/* tsim_lua.h — the public API for a C host that embeds Lua with tsim loaded.
 *
 * The tsim program (src/app) is built on these calls; a host program (a
 * microscope's control software, a larger model) uses the same ones:
 *
 *     lua_State *L = luaL_newstate();
 *     if (tsim_lua_openlibs(L) != LUA_OK)          // standard libs + global `tsim`
 *         return tsim_lua_report(L, 1), 1;
 *     int st = tsim_lua_dostring(L, "local t = tsim.tissue{n = 50} ...", "=scenario");
 *     if (st != LUA_OK) tsim_lua_report(L, st);    // prints "tsim: <message + traceback>"
 *     lua_close(L);
 *
 * Conventions shared by every call below:
 *   - The return value is a Lua status: LUA_OK (0) on success, else LUA_ERRRUN,
 *     LUA_ERRSYNTAX, LUA_ERRMEM, LUA_ERRFILE or LUA_ERRERR.
 *   - On an error the message is left on top of the stack (one value, a string
 *     unless the error object was something else and has no __tostring), and
 *     nothing is printed: print and pop it with tsim_lua_report, or use it.
 *     On success the stack is as before the call (tsim_lua_pcall: see there).
 *   - Chunks run under lua_pcall with a message handler that appends a Lua
 *     traceback to the message (as lua5.4's own interpreter does).
 *   - While a chunk runs, SIGINT, SIGTERM and SIGHUP are turned into the Lua error
 *     "<file>:<line>: interrupted": the handler only sets a flag and arms a Lua
 *     hook (src/lua/interrupt.h), and the engine's C loops poll the flag, so a
 *     long relax or shear stops within a step and __close/__gc handlers run (open
 *     H5MD files are closed and marked incomplete).  A second signal during the
 *     same run gets the default action (ends the process), for a C loop that does
 *     not poll.  The host's own handlers are put back when the call returns;
 *     SIGTERM or SIGHUP ignored by the host (SIG_IGN, e.g. under nohup) stays
 *     ignored, SIGINT is always handled (as lua5.4 does).
 *     tsim_lua_signal() tells which signal interrupted a run.
 *   - Not thread-safe: one thread runs chunks at a time (the signal handler knows
 *     one running state).
 *
 * Link: the objects of src/lua (or build/tsim.so) with libtsim, Lua 5.4, GSL and
 * HDF5; docs/embedding.md shows the pkg-config line and two complete hosts.
 */
#ifndef TSIM_LUA_H
#define TSIM_LUA_H
#include <stdio.h>

#include "core/api.h"

#include <lua.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The Lua module: pushes the `tsim` table (C bindings plus the embedded Lua layer
 * of lua/ (*.lua), which needs no file at run time).  For luaL_requiref or a stock
 * lua5.4's require "tsim" (build/tsim.so). */
TSIM_API int luaopen_tsim(lua_State *L);

/* Open Lua's standard libraries and tsim: package.loaded.tsim and the global
 * `tsim`.  Runs protected (the Lua layer runs when tsim opens); returns LUA_OK, or
 * a status with the message on the stack. */
TSIM_API int tsim_lua_openlibs(lua_State *L);

/* lua_pcall(L, narg, nres, ...) for the function below its narg arguments, with
 * the interrupt signals in place (see above).  msgh: 0 for tsim's message handler
 * (message + traceback), or the stack index of a handler of the caller's (as for
 * lua_pcall; it must lie below the function).  On success the function and its
 * arguments are replaced by its nres results (LUA_MULTRET: all); on an error by
 * the message. */
TSIM_API int tsim_lua_pcall(lua_State *L, int narg, int nres, int msgh);

/* Run the scenario file `path` (NULL: standard input) as a script.  The script
 * gets its arguments as `...` and in the global table `arg`:
 *   - argv != NULL: arg = {[0] = path or "-", [1..argc] = argv[0..argc-1]}, then
 *     tsim_lua_takeargs (so a scenario may be sliced with --task I --tasks N);
 *   - argv == NULL: the arguments are arg[1..#arg] of the current global `arg`,
 *     as set by the caller (the tsim program sets it from its command line).
 * Results of the chunk are discarded.  Returns a status (message on the stack). */
TSIM_API int tsim_lua_dofile(lua_State *L, const char *path, int argc, char **argv);

/* Run the string `chunk` (Lua source, not binary).  name: the chunk name used in
 * messages, as for luaL_loadbuffer ("=scenario" gives "scenario:3: ...", "@a.lua"
 * gives "a.lua:3: ..."); NULL: the chunk itself.  Results are discarded. */
TSIM_API int tsim_lua_dostring(lua_State *L, const char *chunk, const char *name);

/* Let tsim's Lua layer take the options it handles out of the script's arguments
 * arg[1..#arg] of the global table `arg`, which it compacts: today the sweep's
 * slice flags "--task I --tasks N" (or --task=I, --tasks=N), which set
 * tsim.slice = {task = I, tasks = N} (docs/sweeps.md).  Returns LUA_OK, or
 * LUA_ERRRUN with a message such as "--task needs a whole number >= 1, got 'x'"
 * (no position, no traceback) on the stack. */
TSIM_API int tsim_lua_takeargs(lua_State *L);

/* If status is not LUA_OK: print the message on top of the stack to stderr as
 * "tsim: <message>" (a non-string error object: its __tostring, or its type) and
 * pop it.  Returns status. */
TSIM_API int tsim_lua_report(lua_State *L, int status);

/* The last signal (SIGINT, SIGTERM or SIGHUP) that arrived while a chunk ran
 * under these calls, 0 if none since the start or tsim_lua_signal_clear().
 * The tsim program exits with 128 + that number (130 for SIGINT). */
TSIM_API int tsim_lua_signal(void);
TSIM_API void tsim_lua_signal_clear(void);

/* Two lines on out: the vector kernel in use with those this CPU can run, and the
 * CPU features seen (tsim --version).  Returns 0, or 1 when TSIM_SIMD names a
 * kernel this build or CPU cannot run (the third line says why). */
TSIM_API int tsim_lua_describe_build(FILE *out);
/* NULL, or why the environment variable TSIM_SIMD cannot be honoured (a kernel this
 * build or CPU cannot run; luaopen_tsim then raises this error). */
TSIM_API const char *tsim_lua_simd_error(void);

#ifdef __cplusplus
}
#endif
#endif
