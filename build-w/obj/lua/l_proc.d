build-w/obj/lua/l_proc.o: src/lua/l_proc.c src/lua/lbind.h \
 /usr/include/lua5.4/lua.h /usr/include/lua5.4/luaconf.h \
 /usr/include/lua5.4/lauxlib.h /usr/include/lua5.4/lua.h \
 src/lua/interrupt.h src/core/interrupt.h src/core/api.h
src/lua/lbind.h:
/usr/include/lua5.4/lua.h:
/usr/include/lua5.4/luaconf.h:
/usr/include/lua5.4/lauxlib.h:
/usr/include/lua5.4/lua.h:
src/lua/interrupt.h:
src/core/interrupt.h:
src/core/api.h:
