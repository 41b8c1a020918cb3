build-w/obj/core/integrate.o: src/core/integrate.c src/core/kern_loops.h \
 src/core/kernels.h src/core/nlist_impl.h src/core/grid.h \
 src/core/neighbour.h src/core/tsim.h src/core/api.h src/core/err.h \
 src/core/interrupt.h src/core/parallel.h src/core/tissue_impl.h \
 src/core/minimage.h src/core/tissue_state.h src/core/rng.h
src/core/kern_loops.h:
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
src/core/rng.h:
