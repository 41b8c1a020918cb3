build-w/obj/io/xyz.o: src/io/xyz.c src/io/xyz.h src/core/err.h \
 src/core/api.h src/core/minimage.h
src/io/xyz.h:
src/core/err.h:
src/core/api.h:
src/core/minimage.h:
