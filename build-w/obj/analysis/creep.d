build-w/obj/analysis/creep.o: src/analysis/creep.c src/analysis/creep.h \
 src/core/api.h src/core/err.h src/core/api.h
src/analysis/creep.h:
src/core/api.h:
src/core/err.h:
src/core/api.h:
