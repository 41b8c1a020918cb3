#!/bin/sh
# Sensitivity of the headline numbers to the mean cell radius R̄, the one parameter the
# paper does not state (issue 11, item 4; docs/results.md, "Sensitivity to R̄").  Runs
# the quick modes of the paper scripts at R̄ = 4.5, 6.5 and 8.5 µm (η spread 0.1, every
# other parameter at its default) and prints the table (scripts/paper/sensitivity.py).
#   sh scripts/paper/sensitivity.sh [TSIM] [OUT]     (default ./tsim, out/sensitivity)
set -eu
TSIM=${1:-./tsim}
OUT=${2:-out/sensitivity}
for r in 4.5 6.5 8.5; do
  d="$OUT/r$r"
  mkdir -p "$d"
  for s in yielding forms random_subset stiff_sphere; do
    t0=$(date +%s)
    "$TSIM" scripts/paper/$s.lua --quick --no-plot --radius "$r" --out "$d" > "$d/$s.log" 2>&1
    echo "R = $r um: $s --quick $(( $(date +%s) - t0 )) s" | tee -a "$OUT/walls.txt"
  done
  t0=$(date +%s)
  "$TSIM" scripts/paper/appendix_uniform.lua --quick --no-plot --only steady --radius "$r" --out "$d" > "$d/appendix_uniform.log" 2>&1
  echo "R = $r um: appendix_uniform --quick --only steady $(( $(date +%s) - t0 )) s" | tee -a "$OUT/walls.txt"
done
/usr/bin/python3 scripts/paper/sensitivity.py "$OUT"
