#!/bin/sh
# test_arm64.sh [BUILD] — `make test-arm64`: cross-build the engine (src/core and the
# checkpoint file: libc and pthreads only) and its unit tests for aarch64 with Debian's
# aarch64-linux-gnu-gcc, statically linked, and run them under qemu-aarch64: the NEON
# kernels against the scalar reference (test_perfpaths), the physics and robustness
# tests of the core.  Prints the usual "N passed, N failed" last.
set -u
cd "$(dirname "$0")/.."
B=${1:-build-arm64}
CC=${ARM_CC:-aarch64-linux-gnu-gcc}
QEMU=${ARM_QEMU:-qemu-aarch64}
for tool in "$CC" "$QEMU"; do
    if ! command -v "$tool" >/dev/null 2>&1; then
        echo "test-arm64: $tool not found (sh scripts/install-deps.sh --qemu installs it)" >&2
        echo "0 passed, 1 failed"
        exit 1
    fi
done
mkdir -p "$B/obj" "$B/tests" "$B/inc"
# Random123 is header-only: its folder alone, not the host's /usr/include
[ -e "$B/inc/Random123" ] || ln -s /usr/include/Random123 "$B/inc/Random123"
FLAGS="-std=c11 -Wall -Wextra -Wshadow -Wmissing-prototypes -Wno-unused-parameter -O2 -g -ffp-contract=off
-fno-math-errno -fopenmp-simd -D_POSIX_C_SOURCE=200809L -DTSIM_VERSION=\"$(cat VERSION)\" -Isrc -I$B/inc"
objs=""
for f in src/core/*.c src/io/checkpoint.c; do
    o="$B/obj/$(echo "$f" | tr / _ | sed 's/\.c$/.o/')"
    extra=""
    [ "$f" = src/core/kernels.c ] && { extra="-DTSIM_KT_NEON"; o="$B/obj/kernels_neon.o"; }
    $CC $FLAGS $extra -c "$f" -o "$o" || { echo "0 passed, 1 failed"; exit 1; }
    objs="$objs $o"
done
tests="test_core test_hertz test_minimage test_perfpaths test_robust"
for t in $tests; do
    $CC $FLAGS -Itests/unit -static -o "$B/tests/$t" "tests/unit/$t.c" $objs -lm -lpthread ||
        { echo "0 passed, 1 failed"; exit 1; }
done
log="$B/test.log"
: > "$log"
for t in $tests; do
    echo "# $t (aarch64, $QEMU)"
    # the full kernel comparisons are slow under emulation: their paths-only mode
    env=""; [ "$t" = test_perfpaths ] && env="TSIM_PATHS_ONLY=1"
    env $env "$QEMU" "$B/tests/$t" > "$B/$t.out" 2>&1; rc=$?
    cat "$B/$t.out"; cat "$B/$t.out" >> "$log"
    if [ $rc -ne 0 ] && ! grep -q '^not ok' "$B/$t.out"; then echo "not ok - $t exited with status $rc" | tee -a "$log"; fi
done
if ! grep -q '^ok - neon' "$log"; then echo "not ok - the NEON path was not compared with scalar" | tee -a "$log"; fi
skip=$(grep -c -i '^ok.*# *skip' "$log")
pass=$(( $(grep -c '^ok' "$log") - skip ))
fail=$(grep -c '^not ok' "$log")
echo "$pass passed, $fail failed, $skip skipped"
[ "$fail" -eq 0 ] && [ "$pass" -gt 0 ]
