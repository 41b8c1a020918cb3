build-w/obj/lua/l_mpi.o: src/lua/l_mpi.c
