#!/bin/sh
# Run every C test program and every Lua test script; count "ok"/"not ok" lines and
# print "N passed, N failed" as the last line.  Usage: tests/run_all.sh [BUILD_DIR]
B=${1:-build}
TSIM="$B/tsim"
log=$(mktemp)
status=0
for t in "$B"/tests/test_*; do
    [ -x "$t" ] || continue
    echo "# $t"
    "$t" >"$log.out" 2>&1; rc=$?
    cat "$log.out"; cat "$log.out" >>"$log"
    if [ $rc -ne 0 ] && ! grep -q '^not ok' "$log.out"; then
        echo "not ok - $t exited with status $rc" | tee -a "$log"
    fi
done
for t in tests/lua/test_*.lua; do
    [ -f "$t" ] || continue
    echo "# $t"
    TSIM_TEST_BUILD="$B" LUA_PATH="tests/lua/?.lua;;" "$TSIM" "$t" >"$log.out" 2>&1; rc=$?
    cat "$log.out"; cat "$log.out" >>"$log"
    if [ $rc -ne 0 ] && ! grep -q '^not ok' "$log.out"; then
        echo "not ok - $t exited with status $rc" | tee -a "$log"
    fi
done
pass=$(grep -c '^ok' "$log")
fail=$(grep -c '^not ok' "$log")
rm -f "$log" "$log.out"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ] && [ "$pass" -gt 0 ]
