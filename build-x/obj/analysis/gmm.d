build-x/obj/analysis/gmm.o: src/analysis/gmm.c src/analysis/gmm.h \
 src/core/err.h
src/analysis/gmm.h:
src/core/err.h:
