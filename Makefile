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
# The version is set here once, from the VERSION file, for every object and test
# (the only fallback, for a compile without this Makefile, is in src/core/tsim.h).
VERSION := $(shell cat VERSION 2>/dev/null || echo 0.0.0)
ALL_CFLAGS = $(WARN) $(CFLAGS) $(EXTRA_CFLAGS) -fPIC -D_POSIX_C_SOURCE=200809L \
             -DTSIM_VERSION='"$(VERSION)"' -Isrc -I$(BUILD) $(PKG_CFLAGS) -MMD -MP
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

# The commit tsim is built from, recorded in every H5MD file (/tsim git_commit):
# build/git_commit.h, rewritten only when the commit changes.
GIT_COMMIT := $(shell git rev-parse --short HEAD 2>/dev/null || echo unknown)

.PHONY: FORCE test-viewers all test demo bench accuracy asan tsan deps clean ctest build-tests valgrind valgrind-build robustness paper paper-quick
all: $(BUILD)/tsim $(BUILD)/tsim.so $(if $(filter build,$(BUILD)),tsim)

$(BUILD)/obj/%.o: src/%.c | $(BUILD)/stamp
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) -c $< -o $@
$(BUILD)/git_commit.h: FORCE | $(BUILD)/stamp
	@echo '#define TSIM_GIT "$(GIT_COMMIT)"' > $@.tmp; if cmp -s $@.tmp $@; then rm -f $@.tmp; else mv -f $@.tmp $@; fi
$(BUILD)/obj/io/h5md_write.o: $(BUILD)/git_commit.h
FORCE:
# The docs' sections for help() at the prompt (lua/help.lua), embedded as tsim.help_docs.
HELP_DOCS := docs/api.md docs/analysis.md docs/sweeps.md docs/output.md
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
PUB_HDR    := tsim.h core/tsim.h core/err.h core/interrupt.h \
              $(patsubst src/%,%,$(wildcard src/analysis/*.h)) io/h5md.h lua/tsim_lua.h
DOC_FILES  := README.md $(wildcard docs/*.md docs/*.png)
DOC_RESULTS := $(wildcard docs/results/*.md)
DOC_FIGURES := $(wildcard docs/results/figures/*.png)
DOC_EXAMPLES := $(wildcard docs/examples/*.c)

# after a real install (no DESTDIR) into a directory of ld.so's cache (/usr/local/lib):
# refresh the cache, so that programs find libtsim.so.MAJOR without an rpath
LDCONFIG = [ -n "$(DESTDIR)" ] || ! ldconfig -vN 2>/dev/null | grep -q '^$(LIBDIR):' \
	   || ldconfig || echo "make: ldconfig failed: run it as root before using $(SONAME)"

.PHONY: lib install uninstall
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
	  -e 's|@LUA_CMOD@|$(LUA_CMOD)|g' -e 's|@VERSION@|$(VERSION)|g' tsim.pc.in > $@.tmp && \
	  if cmp -s $@.tmp $@; then rm -f $@.tmp; else mv $@.tmp $@ && echo "made $@ (prefix $(PREFIX))"; fi

install: all
	$(INSTALL) -d $(DESTDIR)$(BINDIR) $(DESTDIR)$(LIBDIR) $(DESTDIR)$(PKGCONFIGDIR) \
	  $(DESTDIR)$(LUA_CMOD) $(DESTDIR)$(MANDIR)/man1 $(DESTDIR)$(DOCDIR)/examples \
	  $(DESTDIR)$(DOCDIR)/results/figures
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
	  $(DESTDIR)$(MANDIR)/man1/tsim.1
	rm -rf $(DESTDIR)$(INCLUDEDIR)/tsim
	rm -f $(addprefix $(DESTDIR)$(DOCDIR)/,$(notdir $(DOC_FILES))) \
	  $(addprefix $(DESTDIR)$(DOCDIR)/results/,$(notdir $(DOC_RESULTS))) \
	  $(addprefix $(DESTDIR)$(DOCDIR)/results/figures/,$(notdir $(DOC_FIGURES))) \
	  $(addprefix $(DESTDIR)$(DOCDIR)/examples/,$(notdir $(DOC_EXAMPLES)))
	rmdir $(DESTDIR)$(DOCDIR)/results/figures $(DESTDIR)$(DOCDIR)/results \
	  $(DESTDIR)$(DOCDIR)/examples $(DESTDIR)$(DOCDIR) 2>/dev/null || true
	@$(LDCONFIG)
