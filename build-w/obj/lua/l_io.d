build-w/obj/lua/l_io.o: src/lua/l_io.c src/lua/lbind.h \
 /usr/include/lua5.4/lua.h /usr/include/lua5.4/luaconf.h \
 /usr/include/lua5.4/lauxlib.h /usr/include/lua5.4/lua.h src/io/h5md.h \
 src/core/api.h src/core/err.h src/core/api.h src/io/xyz.h
src/lua/lbind.h:
/usr/include/lua5.4/lua.h:
/usr/include/lua5.4/luaconf.h:
/usr/include/lua5.4/lauxlib.h:
/usr/include/lua5.4/lua.h:
src/io/h5md.h:
src/core/api.h:
src/core/err.h:
src/core/api.h:
src/io/xyz.h:
