build-w/obj/core/dispatch.o: src/core/dispatch.c src/core/kernels.h \
 src/core/tsim.h src/core/api.h src/core/err.h src/core/interrupt.h
src/core/kernels.h:
src/core/tsim.h:
src/core/api.h:
src/core/err.h:
src/core/interrupt.h:
