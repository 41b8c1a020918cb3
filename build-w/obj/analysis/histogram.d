build-w/obj/analysis/histogram.o: src/analysis/histogram.c \
 src/analysis/histogram.h src/core/api.h src/core/err.h src/core/api.h
src/analysis/histogram.h:
src/core/api.h:
src/core/err.h:
src/core/api.h:
