build-w/obj/core/parallel.o: src/core/parallel.c src/core/parallel.h \
 src/core/tsim.h src/core/api.h src/core/err.h src/core/interrupt.h
src/core/parallel.h:
src/core/tsim.h:
src/core/api.h:
src/core/err.h:
src/core/interrupt.h:
