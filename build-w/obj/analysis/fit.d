build-w/obj/analysis/fit.o: src/analysis/fit.c src/analysis/fit.h \
 src/core/api.h src/core/err.h src/core/api.h
src/analysis/fit.h:
src/core/api.h:
src/core/err.h:
src/core/api.h:
