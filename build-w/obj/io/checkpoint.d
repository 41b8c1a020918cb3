build-w/obj/io/checkpoint.o: src/io/checkpoint.c src/core/tissue_state.h \
 src/core/tsim.h src/core/api.h src/core/err.h src/core/interrupt.h
src/core/tissue_state.h:
src/core/tsim.h:
src/core/api.h:
src/core/err.h:
src/core/interrupt.h:
