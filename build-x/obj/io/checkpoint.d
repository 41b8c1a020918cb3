build-x/obj/io/checkpoint.o: src/io/checkpoint.c src/core/neighbour.h \
 src/core/grid.h src/core/tsim.h src/core/err.h src/core/interrupt.h \
 src/core/tissue_impl.h src/core/minimage.h src/core/neighbour.h
src/core/neighbour.h:
src/core/grid.h:
src/core/tsim.h:
src/core/err.h:
src/core/interrupt.h:
src/core/tissue_impl.h:
src/core/minimage.h:
src/core/neighbour.h:
