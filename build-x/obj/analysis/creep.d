build-x/obj/analysis/creep.o: src/analysis/creep.c src/analysis/creep.h \
 src/core/err.h
src/analysis/creep.h:
src/core/err.h:
