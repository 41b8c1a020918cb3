build-w/obj/analysis/tracks.o: src/analysis/tracks.c \
 src/analysis/tracks.h src/core/api.h src/core/err.h src/core/api.h
src/analysis/tracks.h:
src/core/api.h:
src/core/err.h:
src/core/api.h:
