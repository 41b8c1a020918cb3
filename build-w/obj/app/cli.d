build-w/obj/app/cli.o: src/app/cli.c /usr/include/lua5.4/lauxlib.h \
 /usr/include/lua5.4/luaconf.h /usr/include/lua5.4/lua.h \
 /usr/include/lua5.4/lua.h /usr/include/lua5.4/lualib.h src/app/cli.h \
 src/lua/tsim_lua.h src/core/api.h
/usr/include/lua5.4/lauxlib.h:
/usr/include/lua5.4/luaconf.h:
/usr/include/lua5.4/lua.h:
/usr/include/lua5.4/lua.h:
/usr/include/lua5.4/lualib.h:
src/app/cli.h:
src/lua/tsim_lua.h:
src/core/api.h:
