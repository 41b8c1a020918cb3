#!/bin/sh
# Run the tests and print "N passed, N failed" as the last line.
#   sh tests/run_all.sh [BUILD_DIR] [NAME]
# Tiers: tests/unit (one file per module, C programs built into BUILD/tests and Lua
# scripts), tests/system (whole-program runs: CLI, demo, paper quick, restart, sweeps,
# valgrind), tests/fixtures (scenes and helpers the tests call; not run by themselves).
# NAME (make test T=NAME) runs only the tests whose file name contains it.
# Every test prints TAP-style "ok"/"not ok" lines; a test that exits non-zero without
# a "not ok" line counts as one failure.  An "ok ... # SKIP reason" line is counted as
# skipped, not passed; a skip of a required check ("# SKIP (required) ...": a tool
# that scripts/install-deps.sh installs, a kernel path this CPU or qemu can run)
# counts as a failure, so a required check cannot vanish silently.
B=${1:-build}
only=${2:-}
TSIM="$B/tsim"
log=$(mktemp)
: >"$log"
run() {  # run FILE CMD...
    name=$1; shift
    case "$name" in *"$only"*) ;; *) return 0 ;; esac
    echo "# $name"
    "$@" >"$log.out" 2>&1; rc=$?
    cat "$log.out"; cat "$log.out" >>"$log"
    if [ $rc -ne 0 ] && ! grep -q '^not ok' "$log.out"; then
        echo "not ok - $name exited with status $rc" | tee -a "$log"
    fi
}
for t in "$B"/tests/test_*; do
    # only programs whose source is still in tests/unit (not a stale one of a removed test)
    [ -x "$t" ] && [ -f "tests/unit/$(basename "$t").c" ] && run "$t" "$t"
done
for tier in unit system; do
    for t in tests/$tier/test_*.lua; do
        [ -f "$t" ] && run "$t" env TSIM_TEST_BUILD="$B" LUA_PATH="tests/fixtures/?.lua;;" "$TSIM" "$t"
    done
done
skip=$(grep -c -i '^ok.*# *skip' "$log")
req=$(grep -i '^ok.*# *skip *(required)' "$log")
nreq=$(printf '%s' "$req" | grep -c .)
pass=$(( $(grep -c '^ok' "$log") - skip ))
fail=$(( $(grep -c '^not ok' "$log") + nreq ))
if [ "$nreq" -gt 0 ]; then
    echo "# required checks that were skipped (each counts as a failure):"
    printf '%s\n' "$req" | sed 's/^/#   /'
fi
rm -f "$log" "$log.out"
echo "$pass passed, $fail failed, $((skip - nreq)) skipped"
[ "$fail" -eq 0 ] && [ "$pass" -gt 0 ]
