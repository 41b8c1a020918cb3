#!/bin/sh
# Run every figure-family script of scripts/paper in one mode and time it.
#   sh scripts/paper/run.sh --quick|--full [OUTDIR]
# (make paper-quick / make paper).  Shared files (*common.lua) are not run.
mode=${1:---quick}
out=${2:-out/paper}
mkdir -p "$out"
status=0
for s in scripts/paper/*.lua; do
    case "$s" in *common.lua) continue ;; esac
    start=$(date +%s)
    echo "== $s $mode"
    if ./tsim "$s" "$mode" --out "$out"; then r=ok; else r=FAILED; status=1; fi
    echo "== $s: $r in $(( $(date +%s) - start )) s"
done
exit $status
