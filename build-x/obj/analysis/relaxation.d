build-x/obj/analysis/relaxation.o: src/analysis/relaxation.c \
 src/analysis/relaxation.h src/core/err.h
src/analysis/relaxation.h:
src/core/err.h:
