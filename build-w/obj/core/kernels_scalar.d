build-w/obj/core/kernels_scalar.o: src/core/kernels_scalar.c \
 src/core/hertz.h src/core/kern_loops.h src/core/kernels.h \
 src/core/minimage.h src/core/nlist_impl.h src/core/grid.h \
 src/core/neighbour.h src/core/tsim.h src/core/api.h src/core/err.h \
 src/core/interrupt.h src/core/parallel.h src/core/rng.h
src/core/hertz.h:
src/core/kern_loops.h:
src/core/kernels.h:
src/core/minimage.h:
src/core/nlist_impl.h:
src/core/grid.h:
src/core/neighbour.h:
src/core/tsim.h:
src/core/api.h:
src/core/err.h:
src/core/interrupt.h:
src/core/parallel.h:
src/core/rng.h:
