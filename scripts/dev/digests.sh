#!/bin/sh
# Digests of representative outputs, for refactors that must leave results bitwise
# unchanged (issue: layout).  Usage: sh scripts/dev/digests.sh [TSIM] > digests.txt
# Compares dataset contents (h5dump -A 0 -d of each dataset: values without their
# attributes), not file bytes, so metadata such as creation time, the version string
# or the encoding of unit attributes does not count.
set -eu
TSIM=${1:-./tsim}
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
"$TSIM" scripts/dev/digest_scene.lua "$d" >/dev/null
"$TSIM" scripts/demo.lua --quick --out "$d/demo" >/dev/null 2>&1 || true
"$TSIM" tests/fixtures/sweep_scene.lua "$d/sweep.h5" 1 quiet=1 >/dev/null 2>&1
"$TSIM" scripts/accuracy.lua --quick --out "$d/acc" >/dev/null 2>&1
( cd "$d"; sha256sum numbers.txt )
# frames.xyz without the provenance line of its first frame (it names the commit)
printf '%s  frames.xyz (without tsim_info)\n' "$(sed 's/ tsim_info="[^"]*"//' "$d/frames.xyz" | sha256sum | cut -d" " -f1)"
for h in "$d/shear.h5" "$d/demo/demo.h5" "$d/sweep.h5"; do
  for ds in $(h5ls -r "$h" | awk '$2 == "Dataset" {print $1}' | grep -v -e '/h5md' -e '/tsim/xdmf' -e 'version' -e 'wall' -e 'created' -e 'script' -e 'host' -e 'provenance'); do
    printf '%s %s %s\n' "$(h5dump -A 0 -d "$ds" -y -w 0 "$h" 2>/dev/null | sed -n '/DATA {/,$p' | sha256sum | cut -c1-16)" "$(basename "$h")" "$ds"
  done
done
# accuracy.csv without its wall-time column (cost_s)
printf '%s acc/accuracy.csv (without cost_s)\n' "$(cut -d, -f1-6,8- "$d/acc/accuracy.csv" | sha256sum | cut -c1-16)"
