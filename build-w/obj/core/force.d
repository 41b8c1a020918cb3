build-w/obj/core/force.o: src/core/force.c src/core/hertz.h \
 src/core/kernels.h src/core/nlist_impl.h src/core/grid.h \
 src/core/neighbour.h src/core/tsim.h src/core/api.h src/core/err.h \
 src/core/interrupt.h src/core/parallel.h src/core/tissue_impl.h \
 src/core/minimage.h src/core/tissue_state.h
src/core/hertz.h:
src/core/kernels.h:
src/core/nlist_impl.h:
src/core/grid.h:
src/core/neighbour.h:
src/core/tsim.h:
src/core/api.h:
src/core/err.h:
src/core/interrupt.h:
src/core/parallel.h:
src/core/tissue_impl.h:
src/core/minimage.h:
src/core/tissue_state.h:
