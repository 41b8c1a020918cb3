# tsim — build, test, benchmark.  See README.md.
#
#   make            build ./tsim, build/libtsim.a and build/tsim.so (Lua C module)
#   make test       build and run every test; ends with "N passed, N failed"
#                   (make test T=NAME: only the tests whose file name contains NAME)
#   make demo       the main job (scripts/demo.lua): N=1000 tissue, sheared to γ=0.5;
#                   its numbers into README.md (between <!-- demo:begin/end -->)
#   make bench      regenerate docs/performance.md
#   make robustness regenerate docs/robustness.md (hard cases)
#   make paper      every figure family of the paper (full; hours); paper-quick: CI-sized
#   make valgrind   memcheck on a short scenario (build-vg/, no AVX-512)
#   make asan       build with AddressSanitizer + UBSan into build-asan/ and run the tests
#                   (test_perfpaths runs every kernel path this CPU has under them)
#   make tsan       ThreadSanitizer over the threaded paths (tests/unit/test_perfpaths.c, build-tsan/)
#   make deps       install missing Debian packages (scripts/install-deps.sh)
#   make test-arm64 cross-build the engine and its unit tests for aarch64, run them under
#                   qemu-aarch64 (the NEON kernels against scalar; scripts/test_arm64.sh)
#   make test-viewers  ParaView (pvpython) on the XDMF sidecars; installs paraview on demand
#   make deb        a Debian package of the portable build (build-deb/, dpkg-deb; scripts/deb.sh)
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
# make predefines CC=cc, so `?=` would never apply: take gcc unless CC came from the
# command line or the environment.
ifeq ($(origin CC),default)
CC      := gcc
endif
# ARCH: the baseline every object but the kernels is built for.  Empty (the
# compiler's default: x86-64, or aarch64) gives a binary that runs on every CPU of the
# architecture; the hot kernels are built per vector target and chosen at run time
# (src/core/dispatch.c).  ARCH=-march=native builds the rest for this machine only.
ARCH    ?=
OPT     ?= -O3
# -ffp-contract=off: no silent FMA contraction, so results do not depend on -march.
# -fopenmp-simd: `#pragma omp simd` takes effect (no OpenMP runtime is used).
CFLAGS  ?= $(OPT) $(ARCH) -g -ffp-contract=off -fno-math-errno -fopenmp-simd
WARN    := -std=c11 -Wall -Wextra -Wshadow -Wmissing-prototypes -Wno-unused-parameter
PKGS    := lua5.4 gsl hdf5
PKG_CFLAGS := $(shell pkg-config --cflags $(PKGS) 2>/dev/null)
PKG_LIBS   := $(shell pkg-config --libs $(PKGS) 2>/dev/null)
# The version is set here once, from the VERSION file, for every object and test
# (the only fallback, for a compile without this Makefile, is in src/core/tsim.h).
VERSION := $(shell cat VERSION 2>/dev/null || echo 0.0.0)
# -fvisibility=hidden: libtsim.so and tsim.so export only the functions marked TSIM_API
# (src/core/api.h): the public C API and luaopen_tsim, no internal `*_` name.
ALL_CFLAGS = $(WARN) $(CFLAGS) $(EXTRA_CFLAGS) -fPIC -fvisibility=hidden -D_POSIX_C_SOURCE=200809L \
             -DTSIM_VERSION='"$(VERSION)"' -Isrc -I$(BUILD) $(PKG_CFLAGS) -MMD -MP
LDLIBS  = $(PKG_LIBS) $(EXTRA_LDLIBS) -lreadline -lm -lpthread
LDFLAGS ?=

# The layers (docs/architecture.md): src/core (engine), src/analysis, src/io — the
# library libtsim —, src/lua (the binding), src/app (the executable).
CORE_SRC := $(filter-out src/core/kernels.c,$(wildcard src/core/*.c src/analysis/*.c src/io/*.c))
BIND_SRC := $(wildcard src/lua/*.c)
APP_SRC  := $(wildcard src/app/*.c)
LUA_SRC  := $(sort $(wildcard lua/*.lua))
# The vector kernels: one source (src/core/kernels.c over simd.h), one object per
# target of the architecture the compiler builds for (docs/architecture.md, "Kernels").
MACHINE  := $(shell $(CC) -dumpmachine 2>/dev/null)
ifneq ($(findstring x86_64,$(MACHINE)),)
KERN_TARGETS := avx2 avx512
else ifneq ($(findstring aarch64,$(MACHINE)),)
KERN_TARGETS := neon
endif
KFLAGS_avx2   := -march=x86-64-v3 -DTSIM_KT_AVX2
KFLAGS_avx512 := -march=x86-64-v4 -DTSIM_KT_AVX512
KFLAGS_neon   := -DTSIM_KT_NEON
KERN_OBJ := $(KERN_TARGETS:%=$(BUILD)/obj/core/kernels_%.o)
CORE_OBJ := $(CORE_SRC:src/%.c=$(BUILD)/obj/%.o) $(KERN_OBJ)
BIND_OBJ := $(BIND_SRC:src/%.c=$(BUILD)/obj/%.o) $(BUILD)/obj/lua/embedded.o
MAIN_OBJ := $(APP_SRC:src/%.c=$(BUILD)/obj/%.o)
CTEST_SRC := $(wildcard tests/unit/test_*.c)
CTEST_BIN := $(CTEST_SRC:tests/unit/%.c=$(BUILD)/tests/%)

# The commit tsim is built from, recorded in every H5MD file (/tsim git_commit):
# build/git_commit.h, rewritten only when the commit changes.
GIT_COMMIT := $(shell git rev-parse --short HEAD 2>/dev/null || echo unknown)

.PHONY: FORCE test-viewers test-arm64 all test demo bench accuracy asan tsan deps clean ctest build-tests valgrind valgrind-build robustness paper paper-quick
all: $(BUILD)/tsim $(BUILD)/tsim.so $(if $(filter build,$(BUILD)),tsim)

# build/flags holds the compile command's flags: objects are rebuilt when they change
# (a new ARCH, OPT or CC), so one build folder never mixes two targets.
$(BUILD)/flags: FORCE | $(BUILD)/stamp
	@echo '$(CC) $(ALL_CFLAGS)' > $@.tmp; if cmp -s $@.tmp $@; then rm -f $@.tmp; else mv -f $@.tmp $@; fi
$(BUILD)/obj/%.o: src/%.c $(BUILD)/flags | $(BUILD)/stamp
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) -c $< -o $@
$(KERN_OBJ): $(BUILD)/obj/core/kernels_%.o: src/core/kernels.c $(BUILD)/flags | $(BUILD)/stamp
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) $(KFLAGS_$*) -c $< -o $@
$(BUILD)/git_commit.h: FORCE | $(BUILD)/stamp
	@echo '#define TSIM_GIT "$(GIT_COMMIT)"' > $@.tmp; if cmp -s $@.tmp $@; then rm -f $@.tmp; else mv -f $@.tmp $@; fi
$(BUILD)/obj/io/h5md_write.o: $(BUILD)/git_commit.h
FORCE:
# The docs' sections for help() at the prompt (lua/help.lua), embedded as tsim.help_docs.
HELP_DOCS := docs/api.md docs/analysis.md docs/sweeps.md docs/output.md docs/protocols.md docs/rheometer.md
$(BUILD)/obj/lua/help_docs.lua: $(HELP_DOCS) scripts/help_docs.sh | $(BUILD)/stamp
	@mkdir -p $(dir $@)
	sh scripts/help_docs.sh $(HELP_DOCS) > $@.tmp && mv $@.tmp $@
$(BUILD)/obj/lua/embedded.c: $(LUA_SRC) $(BUILD)/obj/lua/help_docs.lua scripts/embed_lua.sh | $(BUILD)/stamp
	@mkdir -p $(dir $@)
	sh scripts/embed_lua.sh $(LUA_SRC) $(BUILD)/obj/lua/help_docs.lua > $@.tmp && mv $@.tmp $@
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
# test_alloc_fail: libtsim's allocations go through the test's failing allocator hook
$(BUILD)/tests/test_alloc_fail: LDLIBS += -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=aligned_alloc

$(BUILD)/stamp:
	mkdir -p $(BUILD)/obj $(BUILD)/tests && touch $@

deps:
	@sh scripts/install-deps.sh --qemu

test-arm64: deps
	@sh scripts/test_arm64.sh build-arm64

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

# The memcheck build (-O1; the kernel valgrind runs is the one its emulated CPU offers:
# valgrind 3.19 hides AVX-512, so avx2).
valgrind-build:
	@$(MAKE) --no-print-directory BUILD=build-vg OPT=-O1 ARCH= build-vg/tsim
valgrind: deps valgrind-build
	valgrind --error-exitcode=3 --leak-check=full --show-leak-kinds=definite \
	  --errors-for-leak-kinds=definite build-vg/tsim tests/fixtures/valgrind_scene.lua /tmp/tsim-valgrind.h5

demo: deps
	@$(MAKE) --no-print-directory all
	./tsim scripts/demo.lua --readme README.md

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
	./tsim scripts/accuracy_protocols.lua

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
	rm -rf build build-asan build-vg build-tsan build-mpi build-arm64 build-deb tsim

-include $(wildcard $(BUILD)/obj/*/*.d $(BUILD)/tests/*.d)

# ---- the installable library, make install / uninstall (docs/embedding.md) ----------
# build/lib/libtsim.{a,so.VERSION}: the engine (src/core, analysis, io) AND the Lua
# binding with its embedded Lua layer (src/lua: luaopen_tsim, tsim_lua.h) -- what a C
# host links.  (build/libtsim.a above stays the core alone, for the C unit tests.)
# The shared library exports tsim_* and luaopen_tsim only; soname libtsim.so.MAJOR.
PREFIX     ?= /usr/local
DESTDIR    ?=
BINDIR     ?= $(PREFIX)/bin
LIBDIR     ?= $(PREFIX)/lib
INCLUDEDIR ?= $(PREFIX)/include
DATADIR    ?= $(PREFIX)/share
MANDIR     ?= $(DATADIR)/man
DOCDIR     ?= $(DATADIR)/doc/tsim
PKGCONFIGDIR ?= $(LIBDIR)/pkgconfig
# Lua 5.4's C modules: $(PREFIX)/lib/lua/5.4 is on lua5.4's default package.cpath for
# PREFIX=/usr/local and /usr (Debian's INSTALL_CMOD, .../x86_64-linux-gnu/lua/5.4, is
# on it only for /usr).  Override with LUA_CMOD=... .
LUA_CMOD   ?= $(PREFIX)/lib/lua/5.4
INSTALL    ?= install
# The Python reader python/tsim_h5.py (docs/output.md, "Python"): Debian's scheme for
# the interpreter /usr/bin/python3 — PREFIX=/usr: /usr/lib/python3/dist-packages (the
# directory of modules for every Python 3); any other PREFIX:
# PREFIX/lib/python3.X/dist-packages (X of that interpreter: for /usr/local on its
# default sys.path; elsewhere put it on PYTHONPATH: pkg-config --variable=pythondir tsim).
PYTHON     ?= $(firstword $(wildcard /usr/bin/python3) python3)
PY_VER     := $(shell $(PYTHON) -c 'import sys; print("%d.%d" % sys.version_info[:2])' 2>/dev/null || echo 3)
PYTHONDIR  ?= $(if $(filter /usr,$(PREFIX)),$(PREFIX)/lib/python3/dist-packages,$(PREFIX)/lib/python$(PY_VER)/dist-packages)
PY_FILES   := python/tsim_h5.py
SOMAJOR    := $(firstword $(subst ., ,$(VERSION)))
SONAME     := libtsim.so.$(SOMAJOR)
LIB_OBJ    := $(CORE_OBJ) $(BIND_OBJ)
LIB_A      := $(BUILD)/lib/libtsim.a
LIB_SO     := $(BUILD)/lib/libtsim.so.$(VERSION)
# installed headers: what a host needs (tsim.h and its includes, the array analyses and
# fits, the H5MD writer/reader, the Lua host API), in the layout of src/, so that
# `#include "core/tsim.h"` is spelled the same in the tree (-Isrc) and installed
# (-I$(INCLUDEDIR)/tsim, from tsim.pc).
# (every analysis header: analysis.h is the umbrella that includes them)
PUB_HDR    := tsim.h core/api.h core/tsim.h core/err.h core/interrupt.h \
              $(patsubst src/%,%,$(wildcard src/analysis/*.h)) io/h5md.h lua/tsim_lua.h
DOC_FILES  := README.md $(wildcard docs/*.md docs/*.png)
DOC_RESULTS := $(wildcard docs/results/*.md)
DOC_FIGURES := $(wildcard docs/results/figures/*.png)
DOC_EXAMPLES := $(wildcard docs/examples/*.c)

# after a real install (no DESTDIR) into a directory of ld.so's cache (/usr/local/lib):
# refresh the cache, so that programs find libtsim.so.MAJOR without an rpath
LDCONFIG = [ -n "$(DESTDIR)" ] || ! ldconfig -vN 2>/dev/null | grep -q '^$(LIBDIR):' \
	   || ldconfig || echo "make: ldconfig failed: run it as root before using $(SONAME)"

# make deb: a Debian package of the portable build (ARCH=, in build-deb/), packed with
# dpkg-deb and checked (scripts/deb.sh; docs/embedding.md, "Debian package")
.PHONY: lib install uninstall deb
deb:
	@MAKE="$(MAKE)" sh scripts/deb.sh build-deb
lib: $(LIB_A) $(LIB_SO) $(BUILD)/tsim.pc
all: lib

$(BUILD)/lib/libtsim.map: | $(BUILD)/stamp
	@mkdir -p $(dir $@)
	printf '{\n  global: tsim_*; luaopen_tsim;\n  local: *;\n};\n' > $@
$(LIB_A): $(LIB_OBJ) | $(BUILD)/stamp
	@mkdir -p $(dir $@)
	rm -f $@ && ar rcs $@ $^
$(LIB_SO): $(LIB_OBJ) $(BUILD)/lib/libtsim.map
	$(CC) -shared $(CFLAGS) $(EXTRA_CFLAGS) $(LDFLAGS) -Wl,-soname,$(SONAME) \
	  -Wl,--version-script=$(BUILD)/lib/libtsim.map -o $@ $(LIB_OBJ) $(PKG_LIBS) $(EXTRA_LDLIBS) -lm -lpthread
	ln -sf $(notdir $@) $(BUILD)/lib/$(SONAME) && ln -sf $(SONAME) $(BUILD)/lib/libtsim.so
# The directories are written into tsim.pc, so it is made on every run (phony) and
# replaced only when its text changes (make install PREFIX=... after make).
.PHONY: $(BUILD)/tsim.pc
$(BUILD)/tsim.pc: | $(BUILD)/stamp
	@sed -e 's|@PREFIX@|$(PREFIX)|g' -e 's|@LIBDIR@|$(LIBDIR)|g' -e 's|@INCLUDEDIR@|$(INCLUDEDIR)|g' \
	  -e 's|@LUA_CMOD@|$(LUA_CMOD)|g' -e 's|@PYTHONDIR@|$(PYTHONDIR)|g' -e 's|@VERSION@|$(VERSION)|g' tsim.pc.in > $@.tmp && \
	  if cmp -s $@.tmp $@; then rm -f $@.tmp; else mv $@.tmp $@ && echo "made $@ (prefix $(PREFIX))"; fi

install: all
	$(INSTALL) -d $(DESTDIR)$(BINDIR) $(DESTDIR)$(LIBDIR) $(DESTDIR)$(PKGCONFIGDIR) \
	  $(DESTDIR)$(LUA_CMOD) $(DESTDIR)$(MANDIR)/man1 $(DESTDIR)$(DOCDIR)/examples \
	  $(DESTDIR)$(DOCDIR)/results/figures $(DESTDIR)$(PYTHONDIR)
	$(INSTALL) -m 755 $(BUILD)/tsim $(DESTDIR)$(BINDIR)/tsim
	$(INSTALL) -m 755 $(BUILD)/tsim.so $(DESTDIR)$(LUA_CMOD)/tsim.so
	$(INSTALL) -m 644 $(LIB_A) $(DESTDIR)$(LIBDIR)/libtsim.a
	$(INSTALL) -m 755 $(LIB_SO) $(DESTDIR)$(LIBDIR)/libtsim.so.$(VERSION)
	ln -sf libtsim.so.$(VERSION) $(DESTDIR)$(LIBDIR)/$(SONAME)
	ln -sf $(SONAME) $(DESTDIR)$(LIBDIR)/libtsim.so
	for h in $(PUB_HDR); do \
	  $(INSTALL) -d $(DESTDIR)$(INCLUDEDIR)/tsim/$$(dirname $$h) && \
	  $(INSTALL) -m 644 src/$$h $(DESTDIR)$(INCLUDEDIR)/tsim/$$h || exit 1; done
	$(INSTALL) -m 644 $(BUILD)/tsim.pc $(DESTDIR)$(PKGCONFIGDIR)/tsim.pc
	$(INSTALL) -m 644 $(PY_FILES) $(DESTDIR)$(PYTHONDIR)
	sed '/^\.TH/s/"tsim [^"]*"/"tsim $(VERSION)"/' docs/tsim.1 > $(DESTDIR)$(MANDIR)/man1/tsim.1 \
	  && chmod 644 $(DESTDIR)$(MANDIR)/man1/tsim.1
	$(INSTALL) -m 644 $(DOC_FILES) $(DESTDIR)$(DOCDIR)
	$(INSTALL) -m 644 $(DOC_RESULTS) $(DESTDIR)$(DOCDIR)/results
	$(INSTALL) -m 644 $(DOC_FIGURES) $(DESTDIR)$(DOCDIR)/results/figures
	$(INSTALL) -m 644 $(DOC_EXAMPLES) $(DESTDIR)$(DOCDIR)/examples
	@$(LDCONFIG)

uninstall:
	rm -f $(DESTDIR)$(BINDIR)/tsim $(DESTDIR)$(LUA_CMOD)/tsim.so \
	  $(DESTDIR)$(LIBDIR)/libtsim.a $(DESTDIR)$(LIBDIR)/libtsim.so $(DESTDIR)$(LIBDIR)/$(SONAME) \
	  $(DESTDIR)$(LIBDIR)/libtsim.so.$(VERSION) $(DESTDIR)$(PKGCONFIGDIR)/tsim.pc \
	  $(DESTDIR)$(MANDIR)/man1/tsim.1 $(addprefix $(DESTDIR)$(PYTHONDIR)/,$(notdir $(PY_FILES)))
	rm -rf $(DESTDIR)$(PYTHONDIR)/__pycache__/tsim_h5.*.pyc $(DESTDIR)$(INCLUDEDIR)/tsim
	rm -f $(addprefix $(DESTDIR)$(DOCDIR)/,$(notdir $(DOC_FILES))) \
	  $(addprefix $(DESTDIR)$(DOCDIR)/results/,$(notdir $(DOC_RESULTS))) \
	  $(addprefix $(DESTDIR)$(DOCDIR)/results/figures/,$(notdir $(DOC_FIGURES))) \
	  $(addprefix $(DESTDIR)$(DOCDIR)/examples/,$(notdir $(DOC_EXAMPLES)))
	rmdir $(DESTDIR)$(PYTHONDIR)/__pycache__ 2>/dev/null || true
	rmdir $(DESTDIR)$(DOCDIR)/results/figures $(DESTDIR)$(DOCDIR)/results \
	  $(DESTDIR)$(DOCDIR)/examples $(DESTDIR)$(DOCDIR) 2>/dev/null || true
	@$(LDCONFIG)
