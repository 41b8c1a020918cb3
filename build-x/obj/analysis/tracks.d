build-x/obj/analysis/tracks.o: src/analysis/tracks.c \
 src/analysis/tracks.h src/core/err.h
src/analysis/tracks.h:
src/core/err.h:
