build-w/obj/analysis/relaxation.o: src/analysis/relaxation.c \
 src/analysis/relaxation.h src/core/api.h src/core/err.h src/core/api.h
src/analysis/relaxation.h:
src/core/api.h:
src/core/err.h:
src/core/api.h:
