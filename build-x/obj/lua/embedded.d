build-x/obj/lua/embedded.o: build-x/obj/lua/embedded.c src/lua/ltsim.h
src/lua/ltsim.h:
