/* tsim.h — the umbrella header of libtsim's public C API: `#include "tsim.h"` (or
 * <tsim.h> with `pkg-config --cflags tsim`) gives everything a C host needs without Lua:
 *
 *   core/tsim.h        the engine: tissues, cell types, geometries, forces, stress,
 *                      dynamics, relaxation, checkpoints (with err.h, interrupt.h)
 *   analysis/analysis.h  the analyses of arrays (pairs, D², g(r), dynamics, fits, ...)
 *   io/h5md.h          the H5MD writer and reader
 *
 * The per-layer headers stay installed and may be included one by one.  The Lua host
 * API (lua/tsim_lua.h: luaopen_tsim, tsim_lua_*) needs Lua's headers and is included
 * on its own.  The error rule of every function here is err.h's (errno-like: a
 * tsim_err is filled on failure, not cleared on success); docs/embedding.md.
 */
#ifndef TSIM_UMBRELLA_H
#define TSIM_UMBRELLA_H
#include "core/tsim.h"
#include "analysis/analysis.h"
#include "io/h5md.h"
#endif
