build-w/obj/analysis/avalanches.o: src/analysis/avalanches.c \
 src/analysis/avalanches.h src/core/api.h src/core/err.h src/core/api.h
src/analysis/avalanches.h:
src/core/api.h:
src/core/err.h:
src/core/api.h:
