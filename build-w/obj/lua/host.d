build-w/obj/lua/host.o: src/lua/host.c /usr/include/lua5.4/lauxlib.h \
 /usr/include/lua5.4/luaconf.h /usr/include/lua5.4/lua.h \
 /usr/include/lua5.4/lualib.h src/core/tsim.h src/core/api.h \
 src/core/err.h src/core/interrupt.h src/lua/interrupt.h \
 /usr/include/lua5.4/lua.h src/core/interrupt.h src/lua/tsim_lua.h \
 src/core/api.h
/usr/include/lua5.4/lauxlib.h:
/usr/include/lua5.4/luaconf.h:
/usr/include/lua5.4/lua.h:
/usr/include/lua5.4/lualib.h:
src/core/tsim.h:
src/core/api.h:
src/core/err.h:
src/core/interrupt.h:
src/lua/interrupt.h:
/usr/include/lua5.4/lua.h:
src/core/interrupt.h:
src/lua/tsim_lua.h:
src/core/api.h:
