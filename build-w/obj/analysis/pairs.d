build-w/obj/analysis/pairs.o: src/analysis/pairs.c src/analysis/pairs.h \
 src/core/api.h src/core/err.h src/core/api.h src/core/minimage.h
src/analysis/pairs.h:
src/core/api.h:
src/core/err.h:
src/core/api.h:
src/core/minimage.h:
