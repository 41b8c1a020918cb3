build-w/obj/analysis/dynamics.o: src/analysis/dynamics.c \
 src/analysis/dynamics.h src/core/api.h src/core/err.h src/core/api.h
src/analysis/dynamics.h:
src/core/api.h:
src/core/err.h:
src/core/api.h:
