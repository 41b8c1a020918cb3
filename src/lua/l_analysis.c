/* Placeholder until the analysis binding lands. */
#include "lua/lbind.h"
int tsimL_open_analysis(lua_State *L) { (void)L; return 0; }
