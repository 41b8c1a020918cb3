build-x/obj/analysis/histogram.o: src/analysis/histogram.c \
 src/analysis/histogram.h src/core/err.h
src/analysis/histogram.h:
src/core/err.h:
