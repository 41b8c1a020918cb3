build-x/obj/analysis/oscillatory.o: src/analysis/oscillatory.c \
 src/analysis/oscillatory.h src/core/err.h
src/analysis/oscillatory.h:
src/core/err.h:
