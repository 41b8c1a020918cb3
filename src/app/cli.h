/* cli — the tsim program's command line (see cli.c and docs/cli.md). */
#ifndef TSIM_APP_CLI_H
#define TSIM_APP_CLI_H
#include <stdio.h>
#include <lua.h>

#define PROGNAME "tsim"

/* What the options ask for (cli_collect's result, or'ed). */
enum {
    CLI_ERROR = 1, /* a bad option: cli_bad_option says which */
    CLI_I = 2,     /* -i: the prompt after the script and -e chunks */
    CLI_V = 4,     /* -v, --version (also set by -i) */
    CLI_E = 8,     /* at least one -e chunk */
    CLI_BIG_E = 16, /* -E: ignore LUA_INIT, LUA_PATH, LUA_CPATH */
    CLI_H = 32,    /* -h, --help */
    CLI_MERGE = 64 /* --merge out.h5 slice.h5...: argv[*first + 1..] are the files */
};

/* Scan the options of argv (NULL-terminated); *first is the index of the script
 * name (argc if none; of "--merge" with CLI_MERGE).  Checks only the syntax. */
int cli_collect(char **argv, int *first);
/* Print the error for CLI_ERROR (argv[first] is the bad option) and the usage. */
void cli_bad_option(char **argv, int first);
void cli_usage(FILE *out);
void cli_version(void);
/* The global arg = {[-n..-1] = program and options, [0] = script, [1..] = its
 * arguments}; with no script (script == argc) arg[0] is the program. */
void cli_argtable(lua_State *L, char **argv, int argc, int script);
/* LUA_INIT_5_4 or LUA_INIT (Lua code, or @file); reports an error, returns its status. */
int cli_luainit(lua_State *L);
/* Run the -e and -l options of argv[1..n-1] in order; 0 after the first error
 * (reported), 1 if all ran. */
int cli_runargs(lua_State *L, char **argv, int n);
/* --merge: tsim.merge(argv[0], argv[1], ...) (lua/sweep.lua); reports an error,
 * returns its status. */
int cli_merge(lua_State *L, char **argv);
#endif
