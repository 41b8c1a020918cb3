build-w/tests/test_perfpaths: tests/unit/test_perfpaths.c \
 tests/unit/check.h src/core/kernels.h src/core/nlist_impl.h \
 src/core/grid.h src/core/neighbour.h src/core/tsim.h src/core/api.h \
 src/core/err.h src/core/interrupt.h src/core/parallel.h \
 src/core/tissue_impl.h src/core/minimage.h src/core/tissue_state.h \
 src/core/parallel.h src/core/rng.h src/core/tsim.h
tests/unit/check.h:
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
src/core/parallel.h:
src/core/rng.h:
src/core/tsim.h:
