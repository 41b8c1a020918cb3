build-w/obj/lua/l_dynamics.o: src/lua/l_dynamics.c src/lua/l_analysis.h \
 src/analysis/analysis.h src/analysis/pairs.h src/core/api.h \
 src/core/err.h src/core/api.h src/analysis/d2min.h src/analysis/rdf.h \
 src/analysis/histogram.h src/analysis/overlap.h src/analysis/dynamics.h \
 src/analysis/rheology.h src/analysis/gmm.h src/analysis/tracks.h \
 src/analysis/tracks_dynamics.h src/analysis/oscillatory.h \
 src/analysis/relaxation.h src/analysis/creep.h src/analysis/avalanches.h \
 src/analysis/fit.h src/analysis/avalanches.h src/analysis/bond_order.h \
 src/analysis/creep.h src/analysis/oscillatory.h \
 src/analysis/relaxation.h src/analysis/tracks_dynamics.h src/lua/lbind.h \
 /usr/include/lua5.4/lua.h /usr/include/lua5.4/luaconf.h \
 /usr/include/lua5.4/lauxlib.h /usr/include/lua5.4/lua.h
src/lua/l_analysis.h:
src/analysis/analysis.h:
src/analysis/pairs.h:
src/core/api.h:
src/core/err.h:
src/core/api.h:
src/analysis/d2min.h:
src/analysis/rdf.h:
src/analysis/histogram.h:
src/analysis/overlap.h:
src/analysis/dynamics.h:
src/analysis/rheology.h:
src/analysis/gmm.h:
src/analysis/tracks.h:
src/analysis/tracks_dynamics.h:
src/analysis/oscillatory.h:
src/analysis/relaxation.h:
src/analysis/creep.h:
src/analysis/avalanches.h:
src/analysis/fit.h:
src/analysis/avalanches.h:
src/analysis/bond_order.h:
src/analysis/creep.h:
src/analysis/oscillatory.h:
src/analysis/relaxation.h:
src/analysis/tracks_dynamics.h:
src/lua/lbind.h:
/usr/include/lua5.4/lua.h:
/usr/include/lua5.4/luaconf.h:
/usr/include/lua5.4/lauxlib.h:
/usr/include/lua5.4/lua.h:
