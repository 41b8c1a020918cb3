build-w/obj/core/minimise_cg.o: src/core/minimise_cg.c \
 src/core/minimise.h src/core/tissue_impl.h src/core/minimage.h \
 src/core/neighbour.h src/core/grid.h src/core/tsim.h src/core/api.h \
 src/core/err.h src/core/interrupt.h src/core/tissue_state.h
src/core/minimise.h:
src/core/tissue_impl.h:
src/core/minimage.h:
src/core/neighbour.h:
src/core/grid.h:
src/core/tsim.h:
src/core/api.h:
src/core/err.h:
src/core/interrupt.h:
src/core/tissue_state.h:
