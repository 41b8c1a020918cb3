build-w/obj/analysis/rdf.o: src/analysis/rdf.c src/analysis/rdf.h \
 src/core/api.h src/core/err.h src/core/api.h src/analysis/pairs.h
src/analysis/rdf.h:
src/core/api.h:
src/core/err.h:
src/core/api.h:
src/analysis/pairs.h:
