build-x/obj/analysis/avalanches.o: src/analysis/avalanches.c \
 src/analysis/avalanches.h src/core/err.h
src/analysis/avalanches.h:
src/core/err.h:
