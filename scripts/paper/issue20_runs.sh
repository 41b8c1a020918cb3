#!/bin/sh
# The small runs behind the issue-20 rows of docs/results.md and docs/results/*.md (the
# paper's open choices measured both ways). One thread each, one after the other; the
# wall times of the 2026-12-20 run on the shared 2-core machine are in the comments.
#   sh scripts/paper/issue20_runs.sh [TSIM] [OUT]     (defaults ./tsim, out/issue20)
set -u
TSIM=${1:-./tsim}
O=${2:-out/issue20}
mkdir -p "$O"
run() { name=$1; shift; s=$(date +%s); TSIM_THREADS=1 "$TSIM" "$@" > "$O/$name.log" 2>&1
        echo "$name rc=$? wall=$(( $(date +%s) - s )) s: $*" >> "$O/walls.txt"; }
run nonaffine_m scripts/paper/nonaffine.lua --medium --no-plot --n 500 --replicas 16 --out "$O/nonaffine_m"   # 117 s
run nonaffine_m32 scripts/paper/nonaffine.lua --medium --no-plot --n 500 --replicas 32 --out "$O/nonaffine_m32" # 153 s
run forms_m scripts/paper/forms.lua --medium --no-plot --n 500 --replicas 6 --out "$O/forms_m"                # 100 s
run forms_n1000 scripts/paper/forms.lua --medium --no-plot --n 1000 --replicas 6 --out "$O/forms_n1000"      # 186 s (the full mode's sizes)
run yielding_m scripts/paper/yielding.lua --medium --no-plot --n 500 --replicas 4 --out "$O/yielding_m"       # 83 s
run steady_m scripts/paper/appendix_uniform.lua --medium --no-plot --only steady --n 500 --out "$O/steady_m"  # 30 s
run steady_slow scripts/paper/appendix_uniform.lua --full --no-plot --only steady_slow --n 500 --replicas 1 --out "$O/steady_slow" # 59 s
run steady_slow_full scripts/paper/appendix_uniform.lua --full --no-plot --only steady_slow --out "$O/steady_slow_full"            # 304 s
run stiff_m100 scripts/paper/stiff_sphere.lua --medium --n 400 --replicas 8 --out "$O/stiff_m100"             # 25 s
run stiff_m1000 scripts/paper/stiff_sphere.lua --medium --n 400 --replicas 8 --lag 1000 --out "$O/stiff_m1000" # 33 s
