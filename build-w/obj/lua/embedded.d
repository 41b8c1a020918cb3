build-w/obj/lua/embedded.o: build-w/obj/lua/embedded.c src/lua/ltsim.h \
 src/core/api.h
src/lua/ltsim.h:
src/core/api.h:
