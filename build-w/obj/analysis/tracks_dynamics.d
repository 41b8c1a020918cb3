build-w/obj/analysis/tracks_dynamics.o: src/analysis/tracks_dynamics.c \
 src/analysis/tracks_dynamics.h src/core/api.h src/core/err.h \
 src/core/api.h src/analysis/dynamics.h src/analysis/tracks.h
src/analysis/tracks_dynamics.h:
src/core/api.h:
src/core/err.h:
src/core/api.h:
src/analysis/dynamics.h:
src/analysis/tracks.h:
