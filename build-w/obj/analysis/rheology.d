build-w/obj/analysis/rheology.o: src/analysis/rheology.c \
 src/analysis/rheology.h src/core/api.h src/core/err.h src/core/api.h
src/analysis/rheology.h:
src/core/api.h:
src/core/err.h:
src/core/api.h:
