/* ltsim — the Lua module entry point and the embedded Lua layer.
 *
 * luaopen_tsim builds the `tsim` module table: the C bindings (tsimL_open_tissue,
 * tsimL_open_analysis, tsimL_open_io), `version`, every embedded file of lua/ in
 * package.preload as "tsim.<basename>", and finally runs the embedded "tsim.init"
 * (if any) with the table as its argument.  Exported, so a stock lua5.4 can
 * `require "tsim"` from build/tsim.so.
 *
 * The embedded files are generated into build/lua/embedded.c by
 * scripts/embed_lua.sh.  No Lua header is needed to use this one.
 */
#ifndef TSIM_LTSIM_H
#define TSIM_LTSIM_H
#include <stddef.h>

#include "core/api.h"

struct lua_State;

TSIM_API int luaopen_tsim(struct lua_State *L);

/* One embedded Lua source file. */
struct tsim_embedded {
    const char *name;      /* module name, "tsim.<basename>"            */
    const char *chunkname; /* for error messages, "@lua/<basename>.lua" */
    const char *source;    /* the file's bytes (NUL-terminated too)     */
    size_t length;         /* number of bytes, not counting the NUL     */
};

/* The embedded files, ended by an entry whose name is NULL. */
const struct tsim_embedded *tsim_embedded_files(void);
#endif
