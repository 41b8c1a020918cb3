build-x/obj/analysis/dynamics.o: src/analysis/dynamics.c \
 src/analysis/dynamics.h src/core/err.h
src/analysis/dynamics.h:
src/core/err.h:
