build-w/obj/core/grid.o: src/core/grid.c src/core/grid.h
src/core/grid.h:
