/* repl — the interactive prompt (see repl.c and docs/cli.md). */
#ifndef TSIM_APP_REPL_H
#define TSIM_APP_REPL_H
#include <lua.h>

/* Whether standard input is a terminal. */
int repl_stdin_is_tty(void);
/* Read, run and print statements until the end of input (Ctrl-D) or SIGTERM /
 * SIGHUP.  On a terminal: readline with history and Tab completion; otherwise
 * plain lines, no prompt.  Returns the signal that ended the session (a SIGTERM
 * or SIGHUP at the prompt or during a command), 0 at the end of input. */
int repl_run(lua_State *L);
#endif
