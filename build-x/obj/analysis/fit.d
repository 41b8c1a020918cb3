build-x/obj/analysis/fit.o: src/analysis/fit.c src/analysis/fit.h \
 src/core/err.h
src/analysis/fit.h:
src/core/err.h:
