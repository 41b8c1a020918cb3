/* main — the tsim executable: run a scenario script, or an interactive prompt.
 *
 * Shaped like Lua's own lua.c: main() runs pmain() under lua_pcall.  The
 * command line is cli.c's, the prompt repl.c's; every chunk runs through the
 * host API of src/lua/tsim_lua.h (a message handler adding a traceback;
 * SIGINT/SIGTERM/SIGHUP turned into an interruption while the chunk runs), the
 * same calls an embedding program uses.  The `tsim` module (with its embedded
 * Lua layer) is opened as a global before anything runs, so no file of the
 * source tree is read at run time.
 *
 * Order: options checked; -h/-v; tsim opened; arg built; the Lua layer takes its
 * options from the script's arguments (tsim_lua_takeargs); LUA_INIT; -e and -l
 * in order; --merge, or the script; then the prompt (-i, or no script on a
 * terminal) or stdin as a script (no script, stdin not a terminal).
 *
 * Exit status: 0 on success, 1 on an error, 128 + signal number when a signal
 * interrupted a script (130 SIGINT, 143 SIGTERM, 129 SIGHUP).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lauxlib.h>
#include <lua.h>

#include "app/cli.h"
#include "app/repl.h"
#include "lua/tsim_lua.h"

/* The signal that ended the prompt's session, 0 if none. */
static int session_signal = 0;

/* The script argv[0] ("-": stdin, unless after "--") with the arguments already
 * in the global arg. */
static int handle_script(lua_State *L, char **argv)
{
    const char *fname = argv[0];
    if (strcmp(fname, "-") == 0 && strcmp(argv[-1], "--") != 0)
        fname = NULL; /* stdin */
    return tsim_lua_report(L, tsim_lua_dofile(L, fname, 0, NULL));
}

static int pmain(lua_State *L)
{
    int argc = (int)lua_tointeger(L, 1);
    char **argv = (char **)lua_touserdata(L, 2);
    int script = argc;
    int args = cli_collect(argv, &script);
    luaL_checkversion(L);
    if (args == CLI_ERROR) {
        cli_bad_option(argv, script);
        return 0;
    }
    if (args & CLI_H) {
        cli_usage(stdout);
        lua_pushboolean(L, 1);
        return 1;
    }
    if (args & CLI_V)
        cli_version();
    if (args & CLI_BIG_E) {
        lua_pushboolean(L, 1);
        lua_setfield(L, LUA_REGISTRYINDEX, "LUA_NOENV");
    }
    if (tsim_lua_report(L, tsim_lua_openlibs(L)) != LUA_OK)
        return 0;
    cli_argtable(L, argv, argc, script);
    if (!(args & CLI_MERGE) && tsim_lua_report(L, tsim_lua_takeargs(L)) != LUA_OK)
        return 0;
    lua_gc(L, LUA_GCRESTART);
    lua_gc(L, LUA_GCGEN, 0, 0);
    if (!(args & CLI_BIG_E) && cli_luainit(L) != LUA_OK)
        return 0;
    if (!cli_runargs(L, argv, script))
        return 0;
    if (args & CLI_MERGE) {
        if (cli_merge(L, argv + script + 1) != LUA_OK)
            return 0;
        lua_pushboolean(L, 1);
        return 1;
    }
    if (script < argc && handle_script(L, argv + script) != LUA_OK)
        return 0;
    if (args & CLI_I) {
        session_signal = repl_run(L);
    } else if (script == argc && !(args & (CLI_E | CLI_V))) {
        if (repl_stdin_is_tty()) {
            cli_version();
            printf("The engine is the global `tsim`. An expression prints its value; "
                   "Ctrl-C interrupts, Ctrl-D quits.\n");
            session_signal = repl_run(L);
        } else if (tsim_lua_report(L, tsim_lua_dofile(L, NULL, 0, NULL)) != LUA_OK) {
            return 0;
        }
    }
    lua_pushboolean(L, 1);
    return 1;
}

int main(int argc, char **argv)
{
    static char *no_args[] = {PROGNAME, NULL};
    if (argv == NULL || argv[0] == NULL) {
        argc = 1;
        argv = no_args;
    }
    const char *simd_error = tsim_lua_simd_error(); /* TSIM_SIMD names a kernel that cannot run */
    if (simd_error) {
        fprintf(stderr, "%s: %s\n", PROGNAME, simd_error);
        return 2;
    }
    lua_State *L = luaL_newstate();
    if (L == NULL) {
        fprintf(stderr, "%s: cannot create the Lua state: not enough memory\n", PROGNAME);
        return EXIT_FAILURE;
    }
    lua_gc(L, LUA_GCSTOP);
    lua_pushcfunction(L, pmain);
    lua_pushinteger(L, argc);
    lua_pushlightuserdata(L, argv);
    int status = lua_pcall(L, 2, 1, 0);
    int ok = lua_toboolean(L, -1);
    tsim_lua_report(L, status);
    lua_close(L); /* runs the __gc of what is still open (HDF5 files...) */
    fflush(stdout);
    int sig = session_signal != 0 ? session_signal : tsim_lua_signal();
    if (sig != 0)
        return 128 + sig;
    return (ok && status == LUA_OK) ? EXIT_SUCCESS : EXIT_FAILURE;
}
