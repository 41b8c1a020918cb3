/* interrupt (Lua side) — turning Ctrl-C into the Lua error "interrupted".
 *
 * Two paths, because a Lua hook only fires while Lua code runs:
 *   - Lua code: the executable's signal handler calls tsimL_interrupt_arm(L), which
 *     sets a hook (lua_sethook is the one Lua call that is safe in a signal
 *     handler); the hook removes itself and raises "interrupted" at the next
 *     instruction, if the interruption is still pending.
 *   - C loops: the handler also sets the core flag (../interrupt.h); the engine
 *     polls it and returns TSIM_EINTR; the binding frees what it owns, then
 *         if (rc == TSIM_EINTR) return tsimL_interrupted(L);
 *     which clears the flag (so the hook, when it fires, stays silent) and raises
 *     "<file>:<line>: interrupted".
 * Including this header from src/lua/ also gives the core API
 * (tsim_interrupt_pending, ...).
 */
#ifndef TSIM_LUA_INTERRUPT_H
#define TSIM_LUA_INTERRUPT_H
#include <lua.h>
#include "core/interrupt.h"

/* Clear the core flag and raise the Lua error "interrupted" (with the caller's
 * position).  Never returns. */
int tsimL_interrupted(lua_State *L);
/* Arm the interrupt hook on L.  Async-signal-safe (only calls lua_sethook). */
void tsimL_interrupt_arm(lua_State *L);
/* Remove the hook and clear the core flag: call before running a new command. */
void tsimL_interrupt_reset(lua_State *L);
#endif
