/* cli — the tsim program's command line: the options (shaped like lua5.4's: -e,
 * -l, -i, -v, -E, -h, --), --merge, LUA_INIT, the global `arg`.  Options of the
 * Lua layer among the script's arguments (the sweep's --task/--tasks) are not
 * known here: tsim_lua_takeargs (src/lua/host.c) lets the Lua layer take them.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lauxlib.h>
#include <lua.h>
#include <lualib.h>

#include "app/cli.h"
#include "lua/tsim_lua.h"

#define HISTORY_FILE ".tsim_history"

void cli_version(void)
{
    printf("%s %s (%s)\n", PROGNAME, TSIM_VERSION, LUA_RELEASE);
    tsim_lua_describe_build(stdout);
    fflush(stdout);
}

void cli_usage(FILE *out)
{
    fprintf(out,
        "usage: %s [options] [script [args]]\n"
        "Run a tsim scenario script, or open the interactive prompt.\n"
        "\n"
        "  tsim                    interactive prompt (if stdin is not a terminal,\n"
        "                          stdin is run as a script)\n"
        "  tsim script.lua [args]  run a script; it gets its arguments in the global\n"
        "                          table `arg` (arg[0] = script) and as `...`\n"
        "  tsim - [args]           run the script read from stdin\n"
        "\n"
        "Options:\n"
        "  -e chunk       run the Lua string 'chunk'\n"
        "  -l name        require library 'name' into global 'name' (-l g=mod: into g)\n"
        "  -i             enter the interactive prompt after the script and -e chunks\n"
        "  -v, --version  print the version\n"
        "  -E             ignore environment variables (LUA_INIT, LUA_PATH, LUA_CPATH)\n"
        "  -h, --help     print this help\n"
        "  --             stop handling options\n"
        "  --merge out.h5 slice.h5...  combine the slices of a sweep (docs/sweeps.md)\n"
        "\n"
        "After the script: --task I --tasks N runs slice I of N of its sweeps (job\n"
        "arrays); they are removed from `arg` and set tsim.slice = {task = I, tasks = N}.\n"
        "\n"
        "The engine is the global table `tsim` (also `require \"tsim\"`); its Lua layer\n"
        "is built in, so tsim runs from any directory.  At the prompt an expression\n"
        "(or =expr) prints its value; help() lists the API, help \"shear\" shows one\n"
        "call; Ctrl-C clears the line or interrupts the running command; Ctrl-D leaves.\n"
        "\n"
        "Environment: LUA_INIT (Lua code, or @file, run first), LUA_PATH, LUA_CPATH;\n"
        "TSIM_HISTORY: the prompt's history file (default ~/" HISTORY_FILE ", empty: none).\n"
        "Exit status: 0 success, 1 error, 130 interrupted (SIGINT), 143 SIGTERM.\n"
        "\n"
        "Documentation: docs/ in the tsim source tree; docs/cli.md describes this\n"
        "program, the prompt and using tsim as a Lua module (build/tsim.so).\n",
        PROGNAME);
}

void cli_bad_option(char **argv, int first)
{
    const char *a = argv[first];
    if (a[1] == 'e' || a[1] == 'l')
        fprintf(stderr, "%s: '%s' needs an argument\n", PROGNAME, a);
    else
        fprintf(stderr, "%s: unrecognized option '%s'\n", PROGNAME, a);
    cli_usage(stderr);
}

static int dofile(lua_State *L, const char *name)
{
    return tsim_lua_report(L, tsim_lua_dofile(L, name, 0, NULL));
}

static int dostring(lua_State *L, const char *s, const char *name)
{
    return tsim_lua_report(L, tsim_lua_dostring(L, s, name));
}

/* -l: global[name] = require(mod), for "name" or "name=mod". */
static int dolibrary(lua_State *L, char *spec)
{
    char *eq = strchr(spec, '=');
    const char *mod = spec;
    if (eq != NULL) {
        *eq = '\0';
        mod = eq + 1;
    }
    lua_getglobal(L, "require");
    lua_pushstring(L, mod);
    int status = tsim_lua_pcall(L, 1, 1, 0);
    if (status == LUA_OK)
        lua_setglobal(L, spec);
    if (eq != NULL)
        *eq = '=';
    return tsim_lua_report(L, status);
}

/* Scan the options; *first is the index of the script name (argc if none).
 * Checks only the syntax; -e and -l are run later, in order, by cli_runargs. */
int cli_collect(char **argv, int *first)
{
    int args = 0;
    int i;
    for (i = 1; argv[i] != NULL; i++) {
        *first = i;
        const char *a = argv[i];
        if (a[0] != '-' || strcmp(a, "-") == 0)
            return args; /* the script ("-": stdin) */
        if (strcmp(a, "--") == 0) {
            *first = i + 1;
            return args;
        }
        if (strcmp(a, "--merge") == 0) { /* the rest are file names */
            *first = i;
            return args | CLI_MERGE;
        }
        if (strcmp(a, "--version") == 0) {
            args |= CLI_V;
        } else if (strcmp(a, "--help") == 0) {
            args |= CLI_H;
        } else if (a[1] == 'e' || a[1] == 'l') { /* -e chunk, -echunk */
            if (a[1] == 'e')
                args |= CLI_E;
            if (a[2] == '\0') {
                if (argv[i + 1] == NULL)
                    return CLI_ERROR;
                i++;
            }
        } else if (a[2] != '\0') {
            return CLI_ERROR;
        } else if (a[1] == 'E') {
            args |= CLI_BIG_E;
        } else if (a[1] == 'i') {
            args |= CLI_I | CLI_V;
        } else if (a[1] == 'v') {
            args |= CLI_V;
        } else if (a[1] == 'h') {
            args |= CLI_H;
        } else {
            return CLI_ERROR;
        }
    }
    *first = i;
    return args;
}

/* Run the -e and -l options in order; returns 0 on the first error. */
int cli_runargs(lua_State *L, char **argv, int n)
{
    for (int i = 1; i < n; i++) {
        const char *a = argv[i];
        if (a[0] != '-' || (a[1] != 'e' && a[1] != 'l'))
            continue;
        char *extra = argv[i] + 2;
        if (*extra == '\0')
            extra = argv[++i];
        int status = a[1] == 'e' ? dostring(L, extra, "=(command line)")
                                 : dolibrary(L, extra);
        if (status != LUA_OK)
            return 0;
    }
    return 1;
}

void cli_argtable(lua_State *L, char **argv, int argc, int script)
{
    if (script == argc)
        script = 0; /* no script: arg[0] is the program name */
    lua_createtable(L, argc - (script + 1), script + 1);
    for (int i = 0; i < argc; i++) {
        lua_pushstring(L, argv[i]);
        lua_rawseti(L, -2, i - script);
    }
    lua_setglobal(L, "arg");
}

/* --merge out.h5 slice.h5...: tsim.merge(out, slices...) (lua/sweep.lua). */
/* --merge is a command, not a script: its errors (a missing slice, another sweep's
 * journal) print as the message alone, without a traceback into lua/. */
static int plain_message(lua_State *L)
{
    luaL_tolstring(L, 1, NULL);
    return 1;
}

int cli_merge(lua_State *L, char **argv)
{
    int n = 0;
    while (argv[n] != NULL)
        n++;
    if (n < 2) {
        fprintf(stderr, "%s: usage: %s --merge out.h5 slice1.h5 slice2.h5 ...\n", PROGNAME, PROGNAME);
        return LUA_ERRRUN;
    }
    lua_pushcfunction(L, plain_message);
    int handler = lua_gettop(L);
    lua_getglobal(L, "tsim");
    lua_getfield(L, -1, "merge");
    lua_remove(L, -2);
    luaL_checkstack(L, n, "too many files to merge");
    for (int i = 0; i < n; i++)
        lua_pushstring(L, argv[i]);
    int status = tsim_lua_pcall(L, n, 0, handler);
    lua_remove(L, handler);
    return tsim_lua_report(L, status);
}

int cli_luainit(lua_State *L)
{
    const char *name = "=LUA_INIT" LUA_VERSUFFIX;
    const char *init = getenv(name + 1);
    if (init == NULL) {
        name = "=LUA_INIT";
        init = getenv(name + 1);
    }
    if (init == NULL)
        return LUA_OK;
    if (init[0] == '@')
        return dofile(L, init + 1);
    return dostring(L, init, name);
}
