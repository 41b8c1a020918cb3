build-w/obj/lua/l_build.o: src/lua/l_build.c src/core/tsim.h \
 src/core/api.h src/core/err.h src/core/interrupt.h src/lua/lbind.h \
 /usr/include/lua5.4/lua.h /usr/include/lua5.4/luaconf.h \
 /usr/include/lua5.4/lauxlib.h /usr/include/lua5.4/lua.h
src/core/tsim.h:
src/core/api.h:
src/core/err.h:
src/core/interrupt.h:
src/lua/lbind.h:
/usr/include/lua5.4/lua.h:
/usr/include/lua5.4/luaconf.h:
/usr/include/lua5.4/lauxlib.h:
/usr/include/lua5.4/lua.h:
