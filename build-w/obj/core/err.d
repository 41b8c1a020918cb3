build-w/obj/core/err.o: src/core/err.c src/core/err.h src/core/api.h
src/core/err.h:
src/core/api.h:
