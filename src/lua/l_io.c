/* Placeholder until the io binding lands. */
#include "lua/lbind.h"
int tsimL_open_io(lua_State *L) { (void)L; return 0; }
