build-w/obj/analysis/gmm.o: src/analysis/gmm.c src/analysis/gmm.h \
 src/core/api.h src/core/err.h src/core/api.h
src/analysis/gmm.h:
src/core/api.h:
src/core/err.h:
src/core/api.h:
