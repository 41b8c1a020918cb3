build-w/obj/app/repl.o: src/app/repl.c /usr/include/lua5.4/lauxlib.h \
 /usr/include/lua5.4/luaconf.h /usr/include/lua5.4/lua.h \
 /usr/include/lua5.4/lua.h src/app/cli.h src/app/repl.h \
 src/lua/tsim_lua.h src/core/api.h
/usr/include/lua5.4/lauxlib.h:
/usr/include/lua5.4/luaconf.h:
/usr/include/lua5.4/lua.h:
/usr/include/lua5.4/lua.h:
src/app/cli.h:
src/app/repl.h:
src/lua/tsim_lua.h:
src/core/api.h:
