build-w/obj/analysis/overlap.o: src/analysis/overlap.c \
 src/analysis/overlap.h src/core/api.h src/core/err.h src/core/api.h
src/analysis/overlap.h:
src/core/api.h:
src/core/err.h:
src/core/api.h:
