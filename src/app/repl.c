/* repl — the interactive prompt: like lua5.4's (a line is first tried as
 * "return <line>", =expr works, an unfinished statement continues on ">> "), with
 * readline's history (TSIM_HISTORY) and Tab completion of Lua names, Ctrl-C
 * that clears the line or interrupts the running command, SIGTERM/SIGHUP that
 * end the session.  Commands run through tsim_lua_pcall (src/lua/host.c).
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

#include "app/cli.h"
#include "app/repl.h"
#include "lua/tsim_lua.h"

#define PROMPT1 "> "
#define PROMPT2 ">> "
#define HISTORY_FILE ".tsim_history"
#define HISTORY_KEEP 1000

/* ---------------------------------------------------------------- signals -- */

/* The run signals (a chunk running) are src/lua/host.c's (tsim_lua_pcall); here
 * only the prompt's: SIGINT/SIGTERM/SIGHUP and SIGWINCH caught at the prompt. */
static volatile sig_atomic_t prompt_sigint = 0, prompt_sigterm = 0, prompt_winch = 0;
/* The signal (SIGTERM or SIGHUP) that ended the prompt's session, 0 if none. */
static volatile sig_atomic_t prompt_term_signal = 0;

static void on_prompt_signal(int sig)
{
    if (sig == SIGWINCH) {
        prompt_winch = 1;
        return;
    }
    if (sig == SIGINT) {
        prompt_sigint = 1;
    } else {
        prompt_term_signal = sig;
        prompt_sigterm = 1;
    }
}

/* A signal ignored (SIG_IGN) when the prompt starts stays ignored (nohup, a
 * parent's choice). */
static void set_signal(int sig, void (*handler)(int), int flags)
{
    struct sigaction old;
    if (sig != SIGINT && sigaction(sig, NULL, &old) == 0 && old.sa_handler == SIG_IGN)
        return;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = handler;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = flags;
    sigaction(sig, &sa, NULL);
}

static const int stop_signals[3] = {SIGINT, SIGTERM, SIGHUP};

static void signals_default(void)
{
    for (int i = 0; i < 3; i++)
        set_signal(stop_signals[i], SIG_DFL, 0);
    set_signal(SIGWINCH, SIG_DFL, 0);
}

/* At the prompt: Ctrl-C clears the line, SIGTERM/SIGHUP end the session. */
static void signals_prompt(int with_winch)
{
    for (int i = 0; i < 3; i++)
        set_signal(stop_signals[i], on_prompt_signal, 0);
    if (with_winch)
        set_signal(SIGWINCH, on_prompt_signal, 0);
}

static void l_message(const char *msg)
{
    fprintf(stderr, "%s: %s\n", PROGNAME, msg);
    fflush(stderr);
}

int repl_stdin_is_tty(void) { return isatty(STDIN_FILENO); }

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

/* Print the values on the stack with tostring, tab-separated (the fallback of
 * tsim.repl.show; protected: __tostring may fail). */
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

/* The Lua side of the prompt (lua/repl.lua, lua/help.lua): registry references to
 * tsim.repl's show and message functions (LUA_NOREF when it could not be loaded:
 * then the values print with tostring and errors with tsim's traceback), and the
 * global `help` (unless the user has one). */
static int show_ref = LUA_NOREF, message_ref = LUA_NOREF;

static int load_helpers(lua_State *L)
{
    lua_getglobal(L, "require");
    lua_pushliteral(L, "tsim.repl");
    lua_call(L, 1, 1);
    lua_getfield(L, -1, "show");
    lua_getfield(L, -2, "message");
    if (lua_getglobal(L, "help") == LUA_TNIL) {
        lua_getglobal(L, "require");
        lua_pushliteral(L, "tsim.help");
        lua_call(L, 1, 1);
        lua_setglobal(L, "help");
    }
    lua_pop(L, 1);
    return 2; /* show, message */
}

static void helpers_open(lua_State *L)
{
    lua_pushcfunction(L, load_helpers);
    if (lua_pcall(L, 0, 2, 0) != LUA_OK) {
        l_message(lua_pushfstring(L, "the prompt's Lua helpers did not load (%s)", lua_tostring(L, -1)));
        lua_pop(L, 2);
        return;
    }
    if (lua_isfunction(L, -1) && lua_isfunction(L, -2)) {
        message_ref = luaL_ref(L, LUA_REGISTRYINDEX);
        show_ref = luaL_ref(L, LUA_REGISTRYINDEX);
    } else {
        lua_pop(L, 2);
    }
}

static void helpers_close(lua_State *L)
{
    luaL_unref(L, LUA_REGISTRYINDEX, show_ref);
    luaL_unref(L, LUA_REGISTRYINDEX, message_ref);
    show_ref = message_ref = LUA_NOREF;
}

/* Run the compiled line on top of the stack (alone on it) with the prompt's
 * message handler; leaves its results, or the message. */
static int run_line(lua_State *L)
{
    if (message_ref == LUA_NOREF)
        return tsim_lua_pcall(L, 0, LUA_MULTRET, 0);
    lua_rawgeti(L, LUA_REGISTRYINDEX, message_ref);
    lua_insert(L, 1);
    int status = tsim_lua_pcall(L, 0, LUA_MULTRET, 1);
    lua_remove(L, 1);
    return status;
}

/* Print the values on the stack (protected: printing may run __tostring). */
static void show_values(lua_State *L)
{
    if (show_ref != LUA_NOREF)
        lua_rawgeti(L, LUA_REGISTRYINDEX, show_ref);
    else
        lua_pushcfunction(L, print_values);
    lua_insert(L, 1);
    if (lua_pcall(L, lua_gettop(L) - 1, 0, 0) != LUA_OK)
        l_message(lua_pushfstring(L, "error printing the result (%s)", lua_tostring(L, -1)));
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

int repl_run(lua_State *L)
{
    int tty = repl_stdin_is_tty();
    if (tty) {
        completion_L = L;
        rl_readline_name = "tsim";
        rl_catch_signals = 0;
        rl_catch_sigwinch = 0;
        rl_attempted_completion_function = tsim_completion;
        rl_completion_word_break_hook = word_break_hook;
        history_open();
    }
    helpers_open(L);
    prompt_sigint = prompt_sigterm = 0;
    if (tsim_lua_signal() == SIGINT)
        tsim_lua_signal_clear(); /* a script run before (-i) was interrupted and went on */
    signals_prompt(tty);
    int status;
    for (;;) {
        lua_settop(L, 0);
        status = loadline(L, tty);
        if (status < 0)
            break;
        if (status == LUA_OK)
            status = run_line(L);
        if (status == LUA_OK && lua_gettop(L) > 0) {
            show_values(L);
        } else {
            tsim_lua_report(L, status);
        }
        lua_settop(L, 0);
        if (prompt_term_signal != 0)
            break; /* SIGTERM/SIGHUP at the prompt: end the session */
        if (tsim_lua_signal() == SIGTERM || tsim_lua_signal() == SIGHUP)
            break; /* the command was interrupted by SIGTERM: end the session */
        tsim_lua_signal_clear();
    }
    signals_default();
    helpers_close(L);
    if (tty) {
        history_close();
        completion_free();
        completion_L = NULL;
    }
    lua_settop(L, 0);
    if (prompt_term_signal != 0)
        return (int)prompt_term_signal;
    int sig = tsim_lua_signal();
    return sig == SIGTERM || sig == SIGHUP ? sig : 0;
}
