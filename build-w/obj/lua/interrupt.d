build-w/obj/lua/interrupt.o: src/lua/interrupt.c \
 /usr/include/lua5.4/lauxlib.h /usr/include/lua5.4/luaconf.h \
 /usr/include/lua5.4/lua.h src/lua/interrupt.h /usr/include/lua5.4/lua.h \
 src/core/interrupt.h src/core/api.h
/usr/include/lua5.4/lauxlib.h:
/usr/include/lua5.4/luaconf.h:
/usr/include/lua5.4/lua.h:
src/lua/interrupt.h:
/usr/include/lua5.4/lua.h:
src/core/interrupt.h:
src/core/api.h:
