build-w/obj/analysis/d2min.o: src/analysis/d2min.c src/analysis/d2min.h \
 src/core/api.h src/core/err.h src/core/api.h src/analysis/pairs.h \
 src/core/minimage.h src/analysis/rdf.h
src/analysis/d2min.h:
src/core/api.h:
src/core/err.h:
src/core/api.h:
src/analysis/pairs.h:
src/core/minimage.h:
src/analysis/rdf.h:
