build-x/obj/analysis/rheology.o: src/analysis/rheology.c \
 src/analysis/rheology.h src/core/err.h
src/analysis/rheology.h:
src/core/err.h:
