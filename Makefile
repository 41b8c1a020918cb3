# tsim — build, test, benchmark.  See README.md.
#
#   make            build ./tsim, build/libtsim.a and build/tsim.so (Lua C module)
#   make test       build and run every test; ends with "N passed, N failed"
#                   (make test T=NAME: only the tests whose file name contains NAME)
#   make demo       the main job (scripts/demo.lua): N=1000 tissue, sheared to γ=0.5
#   make bench      regenerate docs/performance.md
#   make robustness regenerate docs/robustness.md (hard cases)
#   make paper      every figure family of the paper (full; hours); paper-quick: CI-sized
#   make valgrind   memcheck on a short scenario (build-vg/, no AVX-512)
#   make asan       build with AddressSanitizer + UBSan into build-asan/ and run the tests
#   make tsan       ThreadSanitizer over the threaded paths (tests/unit/test_perfpaths.c, build-tsan/)
#   make deps       install missing Debian packages (scripts/install-deps.sh)
#   make test-viewers  ParaView (pvpython) on the XDMF sidecars; installs paraview on demand
#
# Layout (docs/architecture.md): src/core the engine, src/analysis the analyses, src/io the
# files (together libtsim, no Lua), src/lua the Lua binding, src/app the executable,
# lua/*.lua the Lua layer (embedded into the binary), tests/ the tests.

# make MPI=1: the MPI build for sweeps under mpirun (Open MPI: sh scripts/install-deps.sh
# --mpi), in build-mpi/ unless BUILD is given: mpicc, -DTSIM_MPI (src/lua/l_mpi.c adds
# tsim.mpi; docs/sweeps.md).  The default build is unchanged by this block.
ifeq ($(MPI),1)
BUILD   ?= build-mpi
CC      := mpicc
override EXTRA_CFLAGS += -DTSIM_MPI
endif
BUILD   ?= build
CC      ?= gcc
ARCH    ?= -march=native
OPT     ?= -O3
# -ffp-contract=off: no silent FMA contraction, so results do not depend on -march.
CFLAGS  ?= $(OPT) $(ARCH) -g -ffp-contract=off -fno-math-errno
WARN    := -std=c11 -Wall -Wextra -Wshadow -Wmissing-prototypes -Wno-unused-parameter
PKGS    := lua5.4 gsl hdf5
PKG_CFLAGS := $(shell pkg-config --cflags $(PKGS) 2>/dev/null)
PKG_LIBS   := $(shell pkg-config --libs $(PKGS) 2>/dev/null)
ALL_CFLAGS = $(WARN) $(CFLAGS) $(EXTRA_CFLAGS) -fPIC -D_POSIX_C_SOURCE=200809L \
             -Isrc -I$(BUILD) $(PKG_CFLAGS) -MMD -MP
LDLIBS  = $(PKG_LIBS) $(EXTRA_LDLIBS) -lreadline -lm -lpthread
LDFLAGS ?=

# The layers (docs/architecture.md): src/core (engine), src/analysis, src/io — the
# library libtsim —, src/lua (the binding), src/app (the executable).
CORE_SRC := $(wildcard src/core/*.c src/analysis/*.c src/io/*.c)
BIND_SRC := $(wildcard src/lua/*.c)
APP_SRC  := $(wildcard src/app/*.c)
LUA_SRC  := $(sort $(wildcard lua/*.lua))
CORE_OBJ := $(CORE_SRC:src/%.c=$(BUILD)/obj/%.o)
BIND_OBJ := $(BIND_SRC:src/%.c=$(BUILD)/obj/%.o) $(BUILD)/obj/lua/embedded.o
MAIN_OBJ := $(APP_SRC:src/%.c=$(BUILD)/obj/%.o)
CTEST_SRC := $(wildcard tests/unit/test_*.c)
CTEST_BIN := $(CTEST_SRC:tests/unit/%.c=$(BUILD)/tests/%)

VERSION := $(shell cat VERSION 2>/dev/null || echo 0.0.0)
# The commit tsim is built from, recorded in every H5MD file (/tsim git_commit):
# build/git_commit.h, rewritten only when the commit changes.
GIT_COMMIT := $(shell git rev-parse --short HEAD 2>/dev/null || echo unknown)

.PHONY: FORCE test-viewers all test demo bench accuracy asan tsan deps clean ctest build-tests valgrind valgrind-build robustness paper paper-quick
all: $(BUILD)/tsim $(BUILD)/tsim.so $(if $(filter build,$(BUILD)),tsim)

$(BUILD)/obj/%.o: src/%.c | $(BUILD)/stamp
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) -DTSIM_VERSION='"$(VERSION)"' -c $< -o $@
$(BUILD)/git_commit.h: FORCE | $(BUILD)/stamp
	@echo '#define TSIM_GIT "$(GIT_COMMIT)"' > $@.tmp; if cmp -s $@.tmp $@; then rm -f $@.tmp; else mv -f $@.tmp $@; fi
$(BUILD)/obj/io/h5md_write.o: $(BUILD)/git_commit.h
FORCE:
$(BUILD)/obj/lua/embedded.c: $(LUA_SRC) scripts/embed_lua.sh | $(BUILD)/stamp
	@mkdir -p $(dir $@)
	sh scripts/embed_lua.sh $(LUA_SRC) > $@.tmp && mv $@.tmp $@
$(BUILD)/obj/lua/embedded.o: $(BUILD)/obj/lua/embedded.c
	$(CC) $(ALL_CFLAGS) -c $< -o $@

$(BUILD)/libtsim.a: $(CORE_OBJ)
	rm -f $@ && ar rcs $@ $^
$(BUILD)/tsim: $(MAIN_OBJ) $(BIND_OBJ) $(BUILD)/libtsim.a
	$(CC) $(CFLAGS) $(EXTRA_CFLAGS) $(LDFLAGS) -o $@ $(MAIN_OBJ) $(BIND_OBJ) $(BUILD)/libtsim.a $(LDLIBS)
# ./tsim is the default build's executable; other builds (asan) stay in their folder.
tsim: build/tsim
	cp build/tsim $@.tmp && mv -f $@.tmp $@   # rename: works while an old ./tsim runs
# Lua C module: `package.cpath = "build/?.so;" .. package.cpath; local tsim = require "tsim"`
$(BUILD)/tsim.so: $(BIND_OBJ) $(CORE_OBJ)
	$(CC) -shared $(CFLAGS) $(EXTRA_CFLAGS) $(LDFLAGS) -o $@ $^ $(filter-out -llua5.4,$(PKG_LIBS)) $(EXTRA_LDLIBS) -lm -lpthread

$(BUILD)/tests/%: tests/unit/%.c $(BUILD)/libtsim.a tests/unit/check.h | $(BUILD)/stamp
	$(CC) $(ALL_CFLAGS) -Itests/unit -o $@ $< $(BUILD)/libtsim.a $(LDLIBS)

$(BUILD)/stamp:
	mkdir -p $(BUILD)/obj $(BUILD)/tests && touch $@

deps:
	@sh scripts/install-deps.sh

# Targets that may run on a fresh machine install the packages first, then build in
# a sub-make (pkg-config flags are read when make starts, so they must be read
# after the install).
build-tests: all $(CTEST_BIN)
ctest: deps
	@$(MAKE) --no-print-directory $(CTEST_BIN)
test: deps
	@$(MAKE) --no-print-directory build-tests
	@[ "$(BUILD)" != build ] || $(MAKE) --no-print-directory valgrind-build >/dev/null
	@sh tests/run_all.sh $(BUILD) $(T)

# ParaView's pvpython on the XDMF sidecars (both XDMF readers, relative and absolute
# paths): heavy, so not in `make test`; installs paraview on demand (docs/output.md).
test-viewers:
	@sh scripts/install-deps.sh --paraview
	@$(MAKE) --no-print-directory all
	@sh tests/system/test_viewers_paraview.sh $(BUILD)

# A build without AVX-512 (valgrind 3.19 cannot run it) for the memcheck test.
valgrind-build:
	@$(MAKE) --no-print-directory BUILD=build-vg OPT=-O1 ARCH=-march=x86-64-v2 build-vg/tsim
valgrind: deps valgrind-build
	valgrind --error-exitcode=3 --leak-check=full --show-leak-kinds=definite \
	  --errors-for-leak-kinds=definite build-vg/tsim tests/fixtures/valgrind_scene.lua /tmp/tsim-valgrind.h5

demo: deps
	@$(MAKE) --no-print-directory all
	./tsim scripts/demo.lua

bench: deps
	@$(MAKE) --no-print-directory all
	sh scripts/bench.sh

paper-quick: deps
	@$(MAKE) --no-print-directory all
	sh scripts/paper/run.sh --quick out/paper-quick

paper: deps
	@$(MAKE) --no-print-directory all
	sh scripts/paper/run.sh --full out/paper

robustness: deps
	@$(MAKE) --no-print-directory all
	./tsim scripts/robustness.lua

accuracy: deps
	@$(MAKE) --no-print-directory all
	./tsim scripts/accuracy.lua

asan:
	$(MAKE) BUILD=build-asan OPT=-O1 ARCH= \
	  EXTRA_CFLAGS="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined" \
	  EXTRA_LDLIBS="-fsanitize=address,undefined" test

# the pool's claims, the per-chunk outputs and reductions of every threaded loop
# (1, 2 and 3 threads in test_perfpaths) under ThreadSanitizer
tsan: deps
	$(MAKE) BUILD=build-tsan OPT=-O1 \
	  EXTRA_CFLAGS="-fsanitize=thread -fno-omit-frame-pointer" EXTRA_LDLIBS="-fsanitize=thread" \
	  build-tsan/tests/test_perfpaths
	TSAN_OPTIONS="halt_on_error=1" build-tsan/tests/test_perfpaths

clean:
	rm -rf build build-asan build-vg build-tsan build-mpi tsim

-include $(wildcard $(BUILD)/obj/*/*.d $(BUILD)/tests/*.d)
