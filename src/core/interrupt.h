/* interrupt — a process-wide "please stop" flag that long C loops poll.
 *
 * The executable's SIGINT/SIGTERM handler calls tsim_interrupt_request(); the
 * engine's long loops (stepping, minimising, sweeping) poll tsim_interrupt_pending()
 * between steps and, when it is set, stop at a consistent state and return
 * TSIM_EINTR (err.h).  Whoever handles the TSIM_EINTR (the Lua binding: see
 * src/lua/interrupt.h, tsimL_interrupted) clears the flag.
 *
 * The flag is a volatile sig_atomic_t: tsim_interrupt_request() is
 * async-signal-safe.  Nothing here knows about Lua.  A library user embedding the
 * core may call tsim_interrupt_request() from its own signal handler or thread.
 */
#ifndef TSIM_INTERRUPT_H
#define TSIM_INTERRUPT_H
#include "api.h"

/* Set the flag.  Async-signal-safe. */
TSIM_API void tsim_interrupt_request(void);
/* Non-zero while an interruption is pending.  Cheap: poll it every step. */
TSIM_API int tsim_interrupt_pending(void);
/* Clear the flag (done by whoever reports the interruption). */
TSIM_API void tsim_interrupt_clear(void);
#endif
