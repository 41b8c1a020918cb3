build-w/obj/core/tissue.o: src/core/tissue.c src/core/rng.h \
 src/core/neighbour.h src/core/grid.h src/core/tsim.h src/core/api.h \
 src/core/err.h src/core/interrupt.h src/core/tissue_impl.h \
 src/core/minimage.h src/core/tissue_state.h
src/core/rng.h:
src/core/neighbour.h:
src/core/grid.h:
src/core/tsim.h:
src/core/api.h:
src/core/err.h:
src/core/interrupt.h:
src/core/tissue_impl.h:
src/core/minimage.h:
src/core/tissue_state.h:
