build-x/obj/analysis/overlap.o: src/analysis/overlap.c \
 src/analysis/overlap.h src/core/err.h
src/analysis/overlap.h:
src/core/err.h:
