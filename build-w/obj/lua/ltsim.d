build-w/obj/lua/ltsim.o: src/lua/ltsim.c /usr/include/lua5.4/lua.h \
 /usr/include/lua5.4/luaconf.h /usr/include/lua5.4/lauxlib.h \
 /usr/include/lua5.4/lua.h src/lua/lbind.h src/lua/ltsim.h src/core/api.h
/usr/include/lua5.4/lua.h:
/usr/include/lua5.4/luaconf.h:
/usr/include/lua5.4/lauxlib.h:
/usr/include/lua5.4/lua.h:
src/lua/lbind.h:
src/lua/ltsim.h:
src/core/api.h:
