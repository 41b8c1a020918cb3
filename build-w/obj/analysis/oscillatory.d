build-w/obj/analysis/oscillatory.o: src/analysis/oscillatory.c \
 src/analysis/oscillatory.h src/core/api.h src/core/err.h src/core/api.h
src/analysis/oscillatory.h:
src/core/api.h:
src/core/err.h:
src/core/api.h:
