#!/bin/sh
# make test-viewers: ParaView's pvpython opens the XDMF sidecars tsim writes (both XDMF
# readers, relative and absolute paths).  Not part of `make test` (ParaView is large;
# the Makefile target installs it on demand).  usage: sh THIS [BUILD_DIR]
B=${1:-build}
if ! command -v pvpython >/dev/null 2>&1; then
    echo "not ok - pvpython not found (apt-get install paraview)"; echo "0 passed, 1 failed"; exit 1
fi
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
"$B/tsim" tests/fixtures/viewers_scene.lua "$d" || { echo "not ok - viewers_scene.lua failed"; exit 1; }
out=$(pvpython --force-offscreen-rendering tests/system/test_viewers_paraview.py "$d" 2>&1)
rc=$?
printf '%s\n' "$out" | grep -v -e '^Skipping' -e 'Warning' || true
pass=$(printf '%s\n' "$out" | grep -c '^ok')
fail=$(printf '%s\n' "$out" | grep -c '^not ok')
[ $rc -eq 0 ] || [ "$fail" -gt 0 ] || { echo "not ok - pvpython exited with status $rc"; fail=$((fail + 1)); }
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ] && [ "$pass" -gt 0 ]
