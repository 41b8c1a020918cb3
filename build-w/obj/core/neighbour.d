build-w/obj/core/neighbour.o: src/core/neighbour.c src/core/grid.h \
 src/core/hertz.h src/core/kernels.h src/core/nlist_impl.h \
 src/core/neighbour.h src/core/tsim.h src/core/api.h src/core/err.h \
 src/core/interrupt.h src/core/parallel.h
src/core/grid.h:
src/core/hertz.h:
src/core/kernels.h:
src/core/nlist_impl.h:
src/core/neighbour.h:
src/core/tsim.h:
src/core/api.h:
src/core/err.h:
src/core/interrupt.h:
src/core/parallel.h:
