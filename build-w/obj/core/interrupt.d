build-w/obj/core/interrupt.o: src/core/interrupt.c src/core/interrupt.h \
 src/core/api.h
src/core/interrupt.h:
src/core/api.h:
