build-w/obj/analysis/bond_order.o: src/analysis/bond_order.c \
 src/analysis/bond_order.h src/core/api.h src/core/err.h src/core/api.h \
 src/core/minimage.h
src/analysis/bond_order.h:
src/core/api.h:
src/core/err.h:
src/core/api.h:
src/core/minimage.h:
