build-w/obj/lua/l_tissue.o: src/lua/l_tissue.c src/lua/interrupt.h \
 /usr/include/lua5.4/lua.h /usr/include/lua5.4/luaconf.h \
 src/core/interrupt.h src/core/api.h src/lua/lbind.h \
 /usr/include/lua5.4/lauxlib.h /usr/include/lua5.4/lua.h src/core/tsim.h \
 src/core/err.h src/core/interrupt.h
src/lua/interrupt.h:
/usr/include/lua5.4/lua.h:
/usr/include/lua5.4/luaconf.h:
src/core/interrupt.h:
src/core/api.h:
src/lua/lbind.h:
/usr/include/lua5.4/lauxlib.h:
/usr/include/lua5.4/lua.h:
src/core/tsim.h:
src/core/err.h:
src/core/interrupt.h:
