/* main — the tsim executable: run a scenario script, or an interactive prompt.
 *
 * Shaped like Lua's own lua.c: main() runs pmain() under lua_pcall; every chunk
 * runs through docall(), which sets a message handler adding a traceback and
 * turns SIGINT/SIGTERM/SIGHUP into an interruption while the chunk runs (the
 * signal handler touches nothing but a flag and lua_sethook; see
 * src/lua/interrupt.h); doREPL() is the prompt.  The `tsim` module (with its
 * embedded Lua layer) is opened as a global before anything runs, so no file of
 * the source tree is read at run time.
 *
 * Exit status: 0 on success, 1 on an error, 128 + signal number when a signal
 * interrupted a script (130 SIGINT, 143 SIGTERM, 129 SIGHUP).
 */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/select.h>
#include <unistd.h>

#include <readline/history.h>
#include <readline/readline.h>

#include <lauxlib.h>
#include <lua.h>
#include <lualib.h>

#include "lua/interrupt.h"
#include "lua/ltsim.h"


#define PROGNAME "tsim"
#define PROMPT1 "> "
#define PROMPT2 ">> "
#define HISTORY_FILE ".tsim_history"
#define HISTORY_KEEP 1000

/* ---------------------------------------------------------------- signals -- */

/* The state running a chunk (NULL at the prompt): the handler arms its hook. */
static lua_State *volatile running_L = NULL;
/* The last terminating signal caught (SIGINT, SIGTERM or SIGHUP), 0 if none. */
static volatile sig_atomic_t caught_signal = 0;
/* SIGINT/SIGTERM/SIGHUP caught at the prompt, SIGWINCH caught at the prompt. */
static volatile sig_atomic_t prompt_sigint = 0, prompt_sigterm = 0, prompt_winch = 0;

static void on_run_signal(int sig)
{
    caught_signal = sig;
    tsim_interrupt_request();
    tsimL_interrupt_arm(running_L);
}

static void on_prompt_signal(int sig)
{
    if (sig == SIGWINCH) {
        prompt_winch = 1;
        return;
    }
    if (sig == SIGINT) {
        prompt_sigint = 1;
    } else {
        caught_signal = sig;
        prompt_sigterm = 1;
    }
}

/* SIGTERM and SIGHUP ignored when tsim started (nohup, a parent's choice) stay
 * ignored.  SIGINT is always handled, as lua.c does. */
static int term_ignored = 0, hup_ignored = 0;

static int signal_ignored(int sig)
{
    struct sigaction old;
    return sigaction(sig, NULL, &old) == 0 && old.sa_handler == SIG_IGN;
}

static void set_signal(int sig, void (*handler)(int), int flags, struct sigaction *old)
{
    if ((sig == SIGTERM && term_ignored) || (sig == SIGHUP && hup_ignored)) {
        if (old != NULL)
            sigaction(sig, NULL, old);
        return;
    }
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = handler;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = flags;
    sigaction(sig, &sa, old);
}

static const int stop_signals[3] = {SIGINT, SIGTERM, SIGHUP};
static struct sigaction saved_actions[3];

/* While a chunk runs: the first signal interrupts it, a second one (the
 * handler resets itself) kills the process, for a C loop that does not poll.
 * signals_restore() puts back what was there before (default or prompt). */
static void signals_running(lua_State *L)
{
    running_L = L;
    for (int i = 0; i < 3; i++)
        set_signal(stop_signals[i], on_run_signal, SA_RESETHAND, &saved_actions[i]);
}

static void signals_restore(void)
{
    for (int i = 0; i < 3; i++)
        sigaction(stop_signals[i], &saved_actions[i], NULL);
    running_L = NULL;
}

static void signals_default(void)
{
    for (int i = 0; i < 3; i++)
        set_signal(stop_signals[i], SIG_DFL, 0, NULL);
    set_signal(SIGWINCH, SIG_DFL, 0, NULL);
}

/* At the prompt: Ctrl-C clears the line, SIGTERM/SIGHUP end the session. */
static void signals_prompt(int with_winch)
{
    for (int i = 0; i < 3; i++)
        set_signal(stop_signals[i], on_prompt_signal, 0, NULL);
    if (with_winch)
        set_signal(SIGWINCH, on_prompt_signal, 0, NULL);
}

/* --------------------------------------------------------------- messages -- */

static void l_message(const char *msg)
{
    fprintf(stderr, "%s: %s\n", PROGNAME, msg);
    fflush(stderr);
}

/* Print the error message on top of the stack (if status is not OK), pop it. */
static int report(lua_State *L, int status)
{
    if (status != LUA_OK) {
        const char *msg = lua_tostring(L, -1);
        l_message(msg != NULL ? msg : "(error object is not a string)");
        lua_pop(L, 1);
    }
    return status;
}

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

/* Run the function below its narg arguments on the stack, with the message
 * handler and the interrupt signals in place. */
static int docall(lua_State *L, int narg, int nres)
{
    int base = lua_gettop(L) - narg;
    lua_pushcfunction(L, msghandler);
    lua_insert(L, base);
    tsimL_interrupt_reset(L);
    signals_running(L);
    int status = lua_pcall(L, narg, nres, base);
    signals_restore();
    tsimL_interrupt_reset(L);
    lua_remove(L, base);
    return status;
}

static void print_version(void)
{
    printf("%s %s (%s)\n", PROGNAME, TSIM_VERSION, LUA_RELEASE);
    fflush(stdout);
}

static void print_usage(FILE *out)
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
        "(or =expr) prints its value; Ctrl-C clears the line or interrupts the running\n"
        "command; Ctrl-D leaves.\n"
        "\n"
        "Environment: LUA_INIT (Lua code, or @file, run first), LUA_PATH, LUA_CPATH;\n"
        "TSIM_HISTORY: the prompt's history file (default ~/" HISTORY_FILE ", empty: none).\n"
        "Exit status: 0 success, 1 error, 130 interrupted (SIGINT), 143 SIGTERM.\n"
        "\n"
        "Documentation: docs/ in the tsim source tree; docs/cli.md describes this\n"
        "program, the prompt and using tsim as a Lua module (build/tsim.so).\n",
        PROGNAME);
}

/* ----------------------------------------------------------------- chunks -- */

static int dochunk(lua_State *L, int status)
{
    if (status == LUA_OK)
        status = docall(L, 0, 0);
    return report(L, status);
}

static int dofile(lua_State *L, const char *name)
{
    return dochunk(L, luaL_loadfile(L, name));
}

static int dostring(lua_State *L, const char *s, const char *name)
{
    return dochunk(L, luaL_loadbuffer(L, s, strlen(s), name));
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
    int status = docall(L, 1, 1);
    if (status == LUA_OK)
        lua_setglobal(L, spec);
    if (eq != NULL)
        *eq = '=';
    return report(L, status);
}

/* Push the script's arguments (the entries after it in the global arg). */
static int pushargs(lua_State *L)
{
    if (lua_getglobal(L, "arg") != LUA_TTABLE)
        luaL_error(L, "'arg' is not a table");
    int n = (int)luaL_len(L, -1);
    luaL_checkstack(L, n + 3, "too many arguments to script");
    for (int i = 1; i <= n; i++)
        lua_rawgeti(L, -i, i);
    lua_remove(L, -(n + 1));
    return n;
}

static int handle_script(lua_State *L, char **argv)
{
    const char *fname = argv[0];
    if (strcmp(fname, "-") == 0 && strcmp(argv[-1], "--") != 0)
        fname = NULL; /* stdin */
    int status = luaL_loadfile(L, fname);
    if (status == LUA_OK) {
        int n = pushargs(L);
        status = docall(L, n, LUA_MULTRET);
    }
    return report(L, status);
}

/* ----------------------------------------------------------- command line -- */

enum { HAS_ERROR = 1, HAS_I = 2, HAS_V = 4, HAS_E = 8, HAS_BIG_E = 16, HAS_H = 32, HAS_MERGE = 64 };

/* Scan the options; *first is the index of the script name (argc if none).
 * Checks only the syntax; -e and -l are run later, in order, by runargs. */
static int collectargs(char **argv, int *first)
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
            return args | HAS_MERGE;
        }
        if (strcmp(a, "--version") == 0) {
            args |= HAS_V;
        } else if (strcmp(a, "--help") == 0) {
            args |= HAS_H;
        } else if (a[1] == 'e' || a[1] == 'l') { /* -e chunk, -echunk */
            if (a[1] == 'e')
                args |= HAS_E;
            if (a[2] == '\0') {
                if (argv[i + 1] == NULL)
                    return HAS_ERROR;
                i++;
            }
        } else if (a[2] != '\0') {
            return HAS_ERROR;
        } else if (a[1] == 'E') {
            args |= HAS_BIG_E;
        } else if (a[1] == 'i') {
            args |= HAS_I | HAS_V;
        } else if (a[1] == 'v') {
            args |= HAS_V;
        } else if (a[1] == 'h') {
            args |= HAS_H;
        } else {
            return HAS_ERROR;
        }
    }
    *first = i;
    return args;
}

/* Run the -e and -l options in order; returns 0 on the first error. */
static int runargs(lua_State *L, char **argv, int n)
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

/* arg = {[-n..-1] = interpreter and options, [0] = script, [1..] = arguments} */
static void createargtable(lua_State *L, char **argv, int argc, int script)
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

/* Sweep slices: "--task I" and "--tasks N" (or --task=I, --tasks=N) among the
 * script's arguments are removed from arg and set tsim.slice = {task = I, tasks = N}
 * (lua/sweep.lua).  Returns 0 after printing an error. */
static int slice_args(lua_State *L)
{
    if (lua_getglobal(L, "arg") != LUA_TTABLE) {
        lua_pop(L, 1);
        return 1;
    }
    int n = (int)luaL_len(L, -1), out = 1;
    lua_Integer val[2] = {0, 0};
    int seen[2] = {0, 0};
    for (int i = 1; i <= n; i++) {
        lua_rawgeti(L, -1, i);
        const char *a = lua_tostring(L, -1);
        int which = -1;
        const char *v = NULL;
        if (a != NULL && (strcmp(a, "--task") == 0 || strcmp(a, "--tasks") == 0)) {
            which = a[6] == 's';
            if (i < n) {
                lua_rawgeti(L, -2, ++i);
                lua_replace(L, -2);
                v = lua_tostring(L, -1);
            }
        } else if (a != NULL && (strncmp(a, "--task=", 7) == 0 || strncmp(a, "--tasks=", 8) == 0)) {
            which = a[6] == 's';
            v = a + (which ? 8 : 7);
        }
        if (which < 0) {
            lua_rawseti(L, -2, out++);
            continue;
        }
        char *end = NULL;
        long long x = v != NULL ? strtoll(v, &end, 10) : 0;
        if (v == NULL || *v == '\0' || *end != '\0' || x < 1 || x > 1000000000) {
            fprintf(stderr, "%s: %s needs a whole number >= 1, got '%s'\n", PROGNAME,
                    which ? "--tasks" : "--task", v != NULL ? v : "");
            return 0;
        }
        val[which] = (lua_Integer)x;
        seen[which] = 1;
        lua_pop(L, 1);
    }
    for (int i = out; i <= n; i++) {
        lua_pushnil(L);
        lua_rawseti(L, -2, i);
    }
    lua_pop(L, 1);
    if (!seen[0] && !seen[1])
        return 1;
    if (!seen[0] || !seen[1] || val[0] > val[1]) {
        fprintf(stderr, "%s: give --task I and --tasks N together, with 1 <= I <= N\n", PROGNAME);
        return 0;
    }
    lua_getglobal(L, "tsim");
    lua_createtable(L, 0, 2);
    lua_pushinteger(L, val[0]);
    lua_setfield(L, -2, "task");
    lua_pushinteger(L, val[1]);
    lua_setfield(L, -2, "tasks");
    lua_setfield(L, -2, "slice");
    lua_pop(L, 1);
    return 1;
}

/* --merge out.h5 slice.h5...: tsim.merge(out, slices...) (lua/sweep.lua). */
static int handle_merge(lua_State *L, char **argv)
{
    int n = 0;
    while (argv[n] != NULL)
        n++;
    if (n < 2) {
        fprintf(stderr, "%s: usage: %s --merge out.h5 slice1.h5 slice2.h5 ...\n", PROGNAME, PROGNAME);
        return LUA_ERRRUN;
    }
    lua_getglobal(L, "tsim");
    lua_getfield(L, -1, "merge");
    lua_remove(L, -2);
    luaL_checkstack(L, n, "too many files to merge");
    for (int i = 0; i < n; i++)
        lua_pushstring(L, argv[i]);
    return report(L, docall(L, n, 0));
}

static int handle_luainit(lua_State *L)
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

/* ------------------------------------------------------------------- REPL -- */

static int stdin_is_tty(void) { return isatty(STDIN_FILENO); }

/* History: TSIM_HISTORY or ~/.tsim_history; failures are ignored. */
static char *history_path = NULL;

static void history_open(void)
{
    const char *env = getenv("TSIM_HISTORY");
    if (env != NULL) {
        if (env[0] == '\0')
            return;
        history_path = strdup(env);
    } else {
        const char *home = getenv("HOME");
        if (home == NULL || home[0] == '\0')
            return;
        size_t n = strlen(home) + sizeof HISTORY_FILE + 2;
        history_path = malloc(n);
        if (history_path != NULL)
            snprintf(history_path, n, "%s/%s", home, HISTORY_FILE);
    }
    if (history_path == NULL)
        return;
    using_history();
    if (read_history(history_path) != 0) {
        if (write_history(history_path) != 0) { /* cannot create it: no file */
            free(history_path);
            history_path = NULL;
        }
    }
}

static void history_add(const char *line)
{
    if (line[0] == '\0')
        return;
    HIST_ENTRY *last = history_length > 0 ? history_get(history_base + history_length - 1) : NULL;
    if (last != NULL && strcmp(last->line, line) == 0)
        return;
    add_history(line);
    if (history_path != NULL)
        append_history(1, history_path);
}

static void history_close(void)
{
    if (history_path != NULL)
        history_truncate_file(history_path, HISTORY_KEEP);
    free(history_path);
    history_path = NULL;
}

/* Tab completion of Lua names: globals, fields of tables (a.b.c) and methods
 * (a:b, via the metatable's __index table).  Inside a string: file names. */
static lua_State *completion_L = NULL;

static int is_ident(const char *s, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        unsigned char c = (unsigned char)s[i];
        int alpha = c == '_' || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z');
        if (!alpha && (i == 0 || c < '0' || c > '9'))
            return 0;
    }
    return n > 0;
}

/* Replace the value on top of the stack by the next object to search for names:
 * the table of its metatable's __index, or nil.  Raw access only: completing
 * never runs user code. */
static void next_index(lua_State *L)
{
    if (!lua_getmetatable(L, -1)) {
        lua_pop(L, 1);
        lua_pushnil(L);
        return;
    }
    lua_pushliteral(L, "__index");
    lua_rawget(L, -2);
    lua_remove(L, -2); /* the metatable */
    lua_remove(L, -2); /* the value */
}

/* Replace the value on top by its field key (searching the __index chain). */
static void raw_field(lua_State *L, const char *key, size_t len)
{
    for (int depth = 0; depth < 8; depth++) {
        if (lua_istable(L, -1)) {
            lua_pushlstring(L, key, len);
            lua_rawget(L, -2);
            if (!lua_isnil(L, -1)) {
                lua_remove(L, -2);
                return;
            }
            lua_pop(L, 1);
        }
        next_index(L);
    }
    lua_pop(L, 1);
    lua_pushnil(L);
}

/* Add to the table res every identifier key (starting with prefix) of the value
 * on top and of its __index chain, as head..key plus "(" for a function or "."
 * for a table.  Pops the value. */
static void collect_keys(lua_State *L, int res, const char *head, const char *prefix)
{
    size_t plen = strlen(prefix);
    for (int depth = 0; depth < 8 && !lua_isnil(L, -1); depth++) {
        if (lua_istable(L, -1)) {
            lua_pushnil(L);
            while (lua_next(L, -2) != 0) {
                size_t klen;
                if (lua_type(L, -2) == LUA_TSTRING) {
                    const char *k = lua_tolstring(L, -2, &klen);
                    if (klen >= plen && memcmp(k, prefix, plen) == 0 && is_ident(k, klen)) {
                        int t = lua_type(L, -1);
                        lua_pushfstring(L, "%s%s%s", head, k,
                                        t == LUA_TFUNCTION ? "(" : t == LUA_TTABLE ? "." : "");
                        lua_pushboolean(L, 1);
                        lua_rawset(L, res);
                    }
                }
                lua_pop(L, 1);
            }
        }
        next_index(L);
    }
    lua_pop(L, 1);
}

static const char *const lua_keywords[] = {
    "and", "break", "do", "else", "elseif", "end", "false", "for", "function",
    "goto", "if", "in", "local", "nil", "not", "or", "repeat", "return", "then",
    "true", "until", "while", NULL};

/* Protected: arg 1 the text being completed ("a.b.c", "a:m"); returns a table
 * whose keys are the completions. */
static int complete_names(lua_State *L)
{
    const char *text = luaL_checkstring(L, 1);
    lua_newtable(L);
    int res = lua_gettop(L);
    lua_pushglobaltable(L);
    const char *start = text, *sep;
    while ((sep = strpbrk(start, ".:")) != NULL) {
        if (!is_ident(start, (size_t)(sep - start)) ||
            (*sep == ':' && strpbrk(sep + 1, ".:") != NULL)) {
            lua_settop(L, res);
            return 1;
        }
        raw_field(L, start, (size_t)(sep - start));
        start = sep + 1;
    }
    const char *head = lua_pushlstring(L, text, (size_t)(start - text));
    lua_insert(L, -2);
    collect_keys(L, res, head, start);
    if (start == text) {
        size_t n = strlen(text);
        for (int i = 0; lua_keywords[i] != NULL; i++)
            if (strncmp(lua_keywords[i], text, n) == 0) {
                lua_pushboolean(L, 1);
                lua_setfield(L, res, lua_keywords[i]);
            }
    }
    lua_settop(L, res);
    return 1;
}

static char **completion_list = NULL;
static size_t completion_next = 0;

static char *completion_generator(const char *text, int state)
{
    (void)text;
    if (state == 0)
        completion_next = 0;
    if (completion_list == NULL || completion_list[completion_next] == NULL)
        return NULL;
    return strdup(completion_list[completion_next++]);
}

static void completion_free(void)
{
    if (completion_list != NULL)
        for (size_t i = 0; completion_list[i] != NULL; i++)
            free(completion_list[i]);
    free(completion_list);
    completion_list = NULL;
}

/* The quote character if the cursor is inside a string literal, else 0. */
static int open_quote(void)
{
    int q = 0;
    for (int i = 0; i < rl_point && rl_line_buffer[i] != '\0'; i++) {
        char c = rl_line_buffer[i];
        if (q != 0) {
            if (c == '\\' && rl_line_buffer[i + 1] != '\0')
                i++;
            else if (c == q)
                q = 0;
        } else if (c == '"' || c == '\'') {
            q = c;
        } else if (c == '-' && rl_line_buffer[i + 1] == '-') {
            break; /* a comment */
        }
    }
    return q;
}

/* Words end at Lua punctuation, but inside a string only at its quote (file
 * names contain '/', '-', '.'). */
static char *word_break_hook(void)
{
    static char lua_breaks[] = " \t\n\"\\'><=;+-*/%^~#&|,()[]{}";
    static char string_breaks[] = "\"'";
    return open_quote() ? string_breaks : lua_breaks;
}

static char **tsim_completion(const char *text, int start, int end)
{
    (void)end;
    lua_State *L = completion_L;
    (void)start;
    /* inside a string literal: let readline complete file names (and close the
     * quote after a file) */
    int quote = open_quote();
    if (quote != 0 || L == NULL) {
        rl_completion_append_character = quote != 0 ? quote : ' ';
        return NULL;
    }
    rl_attempted_completion_over = 1;
    rl_completion_append_character = '\0';
    completion_free();
    int top = lua_gettop(L);
    lua_pushcfunction(L, complete_names);
    lua_pushstring(L, text);
    if (lua_pcall(L, 1, 1, 0) != LUA_OK || !lua_istable(L, -1)) {
        lua_settop(L, top);
        return NULL;
    }
    size_t n = 0, cap = 16;
    completion_list = calloc(cap, sizeof *completion_list);
    lua_pushnil(L);
    while (completion_list != NULL && lua_next(L, -2) != 0) {
        lua_pop(L, 1);
        if (n + 1 >= cap) {
            char **p = realloc(completion_list, 2 * cap * sizeof *p);
            if (p == NULL)
                break;
            completion_list = p;
            cap *= 2;
        }
        completion_list[n] = strdup(lua_tostring(L, -1));
        if (completion_list[n] != NULL)
            n++;
        completion_list[n] = NULL;
    }
    lua_settop(L, top);
    if (n == 0)
        return NULL;
    return rl_completion_matches(text, completion_generator);
}

/* Reading a line.  On a terminal: readline's callback interface under our own
 * select() loop, so that Ctrl-C (a flag set by the handler) cancels the line.
 * Otherwise: plain lines from stdin, no prompt. */
enum { LINE_OK, LINE_EOF, LINE_CANCEL, LINE_TERM };

static char *rl_result = NULL;
static int rl_got_line = 0;

static void on_rl_line(char *line)
{
    rl_result = line;
    rl_got_line = 1;
    rl_callback_handler_remove();
}

static int read_line_tty(const char *prompt, char **out)
{
    rl_result = NULL;
    rl_got_line = 0;
    rl_callback_handler_install(prompt, on_rl_line);
    int fd = fileno(rl_instream != NULL ? rl_instream : stdin);
    while (!rl_got_line) {
        if (prompt_sigterm) {
            rl_callback_sigcleanup();
            rl_callback_handler_remove();
            fputc('\n', stdout);
            return LINE_TERM;
        }
        if (prompt_sigint) {
            prompt_sigint = 0;
            rl_free_line_state();
            rl_callback_sigcleanup();
            rl_callback_handler_remove();
            fputs("^C\n", stdout);
            fflush(stdout);
            return LINE_CANCEL;
        }
        if (prompt_winch) {
            prompt_winch = 0;
            rl_resize_terminal();
        }
        fd_set fds;
        FD_ZERO(&fds);
        FD_SET(fd, &fds);
        int r = select(fd + 1, &fds, NULL, NULL, NULL);
        if (r < 0) {
            if (errno == EINTR)
                continue;
            rl_callback_handler_remove();
            return LINE_EOF;
        }
        if (r > 0)
            rl_callback_read_char();
    }
    if (rl_result == NULL) {
        fputc('\n', stdout);
        return LINE_EOF;
    }
    *out = rl_result;
    return LINE_OK;
}

static int read_line_plain(char **out)
{
    char *line = NULL;
    size_t cap = 0;
    for (;;) {
        errno = 0;
        ssize_t n = getline(&line, &cap, stdin);
        if (prompt_sigterm) {
            free(line);
            return LINE_TERM;
        }
        if (prompt_sigint) {
            prompt_sigint = 0;
            free(line);
            clearerr(stdin);
            return LINE_CANCEL;
        }
        if (n < 0) {
            if (errno == EINTR && !feof(stdin)) {
                clearerr(stdin);
                continue;
            }
            free(line);
            return LINE_EOF;
        }
        if (n > 0 && line[n - 1] == '\n')
            line[--n] = '\0';
        *out = line;
        return LINE_OK;
    }
}

static int read_line(int tty, const char *prompt, char **out)
{
    return tty ? read_line_tty(prompt, out) : read_line_plain(out);
}

/* Incomplete chunk: a syntax error at <eof>; pops the message if so. */
static int incomplete(lua_State *L, int status)
{
    static const char mark[] = "<eof>";
    if (status == LUA_ERRSYNTAX) {
        size_t len;
        const char *msg = lua_tolstring(L, -1, &len);
        if (len >= sizeof mark - 1 && strcmp(msg + len - (sizeof mark - 1), mark) == 0) {
            lua_pop(L, 1);
            return 1;
        }
    }
    return 0;
}

/* Print the values above index base with tostring, tab-separated (protected:
 * __tostring may fail). */
static int print_values(lua_State *L)
{
    int n = lua_gettop(L);
    for (int i = 1; i <= n; i++) {
        size_t len;
        const char *s = luaL_tolstring(L, i, &len);
        if (i > 1)
            fputc('\t', stdout);
        fwrite(s, 1, len, stdout);
        lua_pop(L, 1);
    }
    fputc('\n', stdout);
    fflush(stdout);
    return 0;
}

/* Read one statement (maybe several lines) and compile it: leaves the function
 * or an error message on the stack and returns the load status; returns -1 at
 * the end of input, -2 when the session must end (SIGTERM).  Ctrl-C starts over.
 * Like lua.c: a line is first tried as "return <line>" (=expr also works); a
 * statement whose compilation fails at <eof> continues on the next line. */
static int loadline(lua_State *L, int tty)
{
    for (;;) {
        char *line = NULL;
        int r = read_line(tty, PROMPT1, &line);
        if (r == LINE_EOF)
            return -1;
        if (r == LINE_TERM)
            return -2;
        if (r == LINE_CANCEL)
            continue;
        const char *src = line[0] == '=' ? line + 1 : line;
        size_t len;
        const char *retline = lua_pushfstring(L, "return %s;", src);
        len = strlen(retline);
        if (luaL_loadbuffer(L, retline, len, "=stdin") == LUA_OK) {
            lua_remove(L, -2);
            if (tty)
                history_add(line);
            free(line);
            return LUA_OK;
        }
        lua_pop(L, 2);
        lua_pushstring(L, src); /* the statement so far */
        free(line);
        int status, cancelled = 0;
        for (;;) {
            size_t slen;
            const char *chunk = lua_tolstring(L, -1, &slen);
            status = luaL_loadbuffer(L, chunk, slen, "=stdin");
            if (!incomplete(L, status))
                break;
            char *more = NULL;
            r = read_line(tty, PROMPT2, &more);
            if (r == LINE_TERM) {
                lua_pop(L, 1);
                return -2;
            }
            if (r == LINE_CANCEL) {
                cancelled = 1;
                break;
            }
            if (r == LINE_EOF) { /* report the incomplete statement */
                status = luaL_loadbuffer(L, chunk, slen, "=stdin");
                break;
            }
            lua_pushliteral(L, "\n");
            lua_pushstring(L, more);
            lua_concat(L, 3);
            free(more);
        }
        if (cancelled) {
            lua_pop(L, 1);
            continue;
        }
        if (tty)
            history_add(lua_tostring(L, -2));
        lua_remove(L, -2);
        return status;
    }
}

static void doREPL(lua_State *L)
{
    int tty = stdin_is_tty();
    if (tty) {
        completion_L = L;
        rl_readline_name = "tsim";
        rl_catch_signals = 0;
        rl_catch_sigwinch = 0;
        rl_attempted_completion_function = tsim_completion;
        rl_completion_word_break_hook = word_break_hook;
        history_open();
    }
    prompt_sigint = prompt_sigterm = 0;
    if (caught_signal == SIGINT)
        caught_signal = 0; /* a script run before (-i) was interrupted and went on */
    signals_prompt(tty);
    int status;
    for (;;) {
        lua_settop(L, 0);
        status = loadline(L, tty);
        if (status < 0)
            break;
        if (status == LUA_OK)
            status = docall(L, 0, LUA_MULTRET);
        if (status == LUA_OK && lua_gettop(L) > 0) {
            lua_pushcfunction(L, print_values);
            lua_insert(L, 1);
            if (lua_pcall(L, lua_gettop(L) - 1, 0, 0) != LUA_OK)
                l_message(lua_pushfstring(L, "error printing the result (%s)",
                                          lua_tostring(L, -1)));
        } else {
            report(L, status);
        }
        lua_settop(L, 0);
        if (caught_signal == SIGTERM || caught_signal == SIGHUP)
            break; /* the command was interrupted by SIGTERM: end the session */
        caught_signal = 0;
    }
    signals_default();
    if (tty) {
        history_close();
        completion_free();
        completion_L = NULL;
    }
    lua_settop(L, 0);
}

/* ------------------------------------------------------------------- main -- */

static int pmain(lua_State *L)
{
    int argc = (int)lua_tointeger(L, 1);
    char **argv = (char **)lua_touserdata(L, 2);
    int script = argc;
    int args = collectargs(argv, &script);
    luaL_checkversion(L);
    if (args == HAS_ERROR) {
        const char *a = argv[script];
        if (a[1] == 'e' || a[1] == 'l')
            fprintf(stderr, "%s: '%s' needs an argument\n", PROGNAME, a);
        else
            fprintf(stderr, "%s: unrecognized option '%s'\n", PROGNAME, a);
        print_usage(stderr);
        return 0;
    }
    if (args & HAS_H) {
        print_usage(stdout);
        lua_pushboolean(L, 1);
        return 1;
    }
    if (args & HAS_V)
        print_version();
    if (args & HAS_BIG_E) {
        lua_pushboolean(L, 1);
        lua_setfield(L, LUA_REGISTRYINDEX, "LUA_NOENV");
    }
    luaL_openlibs(L);
    luaL_requiref(L, "tsim", luaopen_tsim, 1);
    lua_pop(L, 1);
    createargtable(L, argv, argc, script);
    if (!(args & HAS_MERGE) && !slice_args(L))
        return 0;
    lua_gc(L, LUA_GCRESTART);
    lua_gc(L, LUA_GCGEN, 0, 0);
    if (!(args & HAS_BIG_E) && handle_luainit(L) != LUA_OK)
        return 0;
    if (!runargs(L, argv, script))
        return 0;
    if (args & HAS_MERGE) {
        if (handle_merge(L, argv + script + 1) != LUA_OK)
            return 0;
        lua_pushboolean(L, 1);
        return 1;
    }
    if (script < argc && handle_script(L, argv + script) != LUA_OK)
        return 0;
    if (args & HAS_I) {
        doREPL(L);
    } else if (script == argc && !(args & (HAS_E | HAS_V))) {
        if (stdin_is_tty()) {
            print_version();
            printf("The engine is the global `tsim`. An expression prints its value; "
                   "Ctrl-C interrupts, Ctrl-D quits.\n");
            doREPL(L);
        } else if (dofile(L, NULL) != LUA_OK) {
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
    term_ignored = signal_ignored(SIGTERM);
    hup_ignored = signal_ignored(SIGHUP);
    lua_State *L = luaL_newstate();
    if (L == NULL) {
        l_message("cannot create the Lua state: not enough memory");
        return EXIT_FAILURE;
    }
    lua_gc(L, LUA_GCSTOP);
    lua_pushcfunction(L, pmain);
    lua_pushinteger(L, argc);
    lua_pushlightuserdata(L, argv);
    int status = lua_pcall(L, 2, 1, 0);
    int ok = lua_toboolean(L, -1);
    report(L, status);
    lua_close(L); /* runs the __gc of what is still open (HDF5 files...) */
    fflush(stdout);
    if (caught_signal != 0)
        return 128 + caught_signal;
    return (ok && status == LUA_OK) ? EXIT_SUCCESS : EXIT_FAILURE;
}
