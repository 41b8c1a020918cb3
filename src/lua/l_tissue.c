/* Placeholder until the tissue binding lands. */
#include "lua/lbind.h"
int tsimL_open_tissue(lua_State *L) { (void)L; return 0; }
