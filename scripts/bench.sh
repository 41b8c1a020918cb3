#!/bin/sh
# bench.sh [--quick | --paths] — `make bench`: time tsim, and LAMMPS on the same
# configuration in the same run, and regenerate docs/performance.md (and README.md's
# "bench" block).
#
#   sh scripts/bench.sh           full: N = 500 … 1e5, LAMMPS at N = 1000 and 5000
#                                 (installed with scripts/install-deps.sh --bench if
#                                 missing), 1 and 2 threads, the fast paths; ~15 min
#   sh scripts/bench.sh --quick   tiny sizes, one repetition, no installation; the
#                                 report goes to $BENCH_OUT/performance.md (default
#                                 out/bench-quick), docs/ is not touched; ~15 s
#   sh scripts/bench.sh --paths   only every kernel path beside the limit kernel and
#                                 LAMMPS at N = 1000 and 5000, with the profile, into
#                                 docs/performance-paths.md (BENCH_DOC); ~4 min
# Environment: TSIM (default build/tsim), BENCH_OUT (work folder: configurations,
# results.tsv, LAMMPS logs), BENCH_DOC (report path of the full run), BENCH_REUSE=1
# (keep the configurations already prepared in BENCH_OUT).
set -e
cd "$(dirname "$0")/.."
QUICK=0
PATHS_ONLY=0
for a in "$@"; do
    case $a in
        --quick) QUICK=1 ;;
        --paths) PATHS_ONLY=1 ;;
        -h | --help) sed -n '2,13s/^# \{0,1\}//p' "$0"; exit 0 ;;
        *) echo "bench.sh: unknown option '$a' (try --help)" >&2; exit 2 ;;
    esac
done
TSIM=${TSIM:-build/tsim}
if [ ! -x "$TSIM" ]; then echo "bench.sh: $TSIM is not built (run make)" >&2; exit 1; fi
if [ $QUICK = 1 ]; then
    OUT=${BENCH_OUT:-out/bench-quick}
    DOC=$OUT/performance.md
    NCMP="500"; NSCAN="500"; NFP=500; NMEM=500; REPS=1; TSKINS="5"; LSKINS="3"; SCANSKIN=5
    export BENCH_QUICK=1
elif [ $PATHS_ONLY = 1 ]; then
    OUT=${BENCH_OUT:-out/bench-paths}
    DOC=${BENCH_DOC:-docs/performance-paths.md}
    NCMP="1000 5000"; NSCAN=""; NFP=""; NMEM=""; REPS=5; TSKINS="5"; LSKINS="5"; SCANSKIN=5
else
    OUT=${BENCH_OUT:-out/bench}
    DOC=${BENCH_DOC:-docs/performance.md}
    export BENCH_README=${BENCH_README:-README.md}
    NCMP="1000 5000"; NSCAN="500 1000 2000 5000 10000 20000 50000 100000"; NFP=5000; NMEM=100000
    REPS=5; TSKINS="3 4 5 6 7"; LSKINS="2 3 4 5 6 8"; SCANSKIN=5
fi
# BENCH_REUSE=1 keeps the prepared configurations of an earlier run in $OUT
if [ "${BENCH_REUSE:-0}" = 1 ]; then rm -f "$OUT/results.tsv"; else rm -rf "$OUT"; fi
mkdir -p "$OUT"
say() { echo "bench: $*"; }

# ---- LAMMPS (the binary is lmp in Debian's package; lmp_serial elsewhere)
find_lmp() {
    for c in lmp lmp_serial lmp_mpi lmp_stable; do
        if command -v $c >/dev/null 2>&1; then echo $c; return; fi
    done
}
LMP=$(find_lmp)
if [ -z "$LMP" ] && [ $QUICK = 0 ]; then
    sh scripts/install-deps.sh --bench || say "could not install LAMMPS: the report will lack the comparison"
    LMP=$(find_lmp)
fi
LMPVER=""
if [ -n "$LMP" ]; then
    LMPVER="LAMMPS $($LMP -h 2>/dev/null | sed -n 's/^Large-scale Atomic\/Molecular Massively Parallel Simulator - //p' | head -1)"
fi

# ---- machine and build
{
    echo "date=$(date -u '+%Y-%m-%d %H:%M UTC')"
    echo "cpu=$(lscpu 2>/dev/null | sed -n 's/^Model name:[[:space:]]*//p' | head -1)"
    echo "cores=$(nproc 2>/dev/null || echo ?)"
    if grep -q avx512f /proc/cpuinfo 2>/dev/null; then echo "flags=AVX-512"; else echo "flags=no AVX-512"; fi
    echo "mem=$(awk '/MemTotal/ { printf "%.0f GiB RAM", $2 / 1048576 }' /proc/meminfo 2>/dev/null)"
    echo "tsim_version=$(cat VERSION 2>/dev/null)"
    echo "git=$(git rev-parse --short HEAD 2>/dev/null || echo ?)$(git diff --quiet HEAD -- src 2>/dev/null || echo '+local changes')"
    echo "cflags=$(make -s -n -B build/obj/core/force.o 2>/dev/null | grep -o -- '-O[0-3s] .*-fopenmp-simd' | head -1)"
    echo "kflags=$(make -s -n -B build/obj/core/kernels_avx2.o build/obj/core/kernels_avx512.o build/obj/core/kernels_neon.o 2>/dev/null | grep -o -- '-march=[^ ]* -DTSIM_KT_[A-Z0-9]*' | tr '\n' ';' | sed 's/;$//; s/;/; /g')"
    echo "lammps=${LMPVER:-not available}"
    echo "lmp=$LMP"
    echo "quick=$QUICK"
    echo "paths_only=$PATHS_ONLY"
    echo "cmd_time=TSIM_THREADS=1 $TSIM scripts/bench.lua time OUT workload N SKIN REPS cmp"
    echo "load0=$(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null)"
} > "$OUT/machine.txt"

# ---- configurations (not timed)
ALLN=$(echo $NCMP $NSCAN $NFP $NMEM | tr ' ' '\n' | sort -n | uniq)
for n in $ALLN; do
    [ -f "$OUT/tsim_$n.ckp" ] || TSIM_THREADS=2 "$TSIM" scripts/bench.lua prepare "$OUT" "$n"
done

lmp_run() { # n skin steps -> appends a results line
    n=$1; skin=$2; steps=$3
    kT=$(sed -n 's/^kT=//p' "$OUT/tsim_$n.meta")
    damp=$(sed -n 's/^damp=//p' "$OUT/tsim_$n.meta")
    log="$OUT/lammps_${n}_skin${skin}.txt"
    $LMP -in bench/in.tsim_workload.lmp -var data "$OUT/tsim_$n.data" -var skin "$skin" -var steps "$steps" \
        -var kT "$kT" -var damp "$damp" -var seed 4242 -var mode run -var dump none -log none -screen "$log" \
        || { say "LAMMPS failed, see $log"; return 0; }
    awk -v n="$n" -v skin="$skin" -v steps="$steps" '
        /^Loop time of/ { t = $4 }
        /^Pair / { pair = $NF } /^Neigh / { neigh = $NF } /^Modify / { modify = $NF }
        /^Neighbor list builds/ { builds = $NF }
        END { if (t > 0) printf "tool=lammps\ttag=cmp\tn=%d\tskin=%s\tsteps=%d\tns_min=%.2f\trebuild_every=%.1f\tpair_pct=%s\tneigh_pct=%s\tmodify_pct=%s\n",
                  n, skin, steps, t / steps / n * 1e9, steps / (builds > 0 ? builds : 1), pair, neigh, modify }' "$log" >> "$OUT/results.tsv"
    tail -1 "$OUT/results.tsv" | tr '\t' ' ' | sed 's/^/bench: /'
}

# ---- the same force: one step of LAMMPS on the prepared configuration
if [ -n "$LMP" ]; then
    for n in $NCMP; do
        $LMP -in bench/in.tsim_workload.lmp -var data "$OUT/tsim_$n.data" -var skin 2 -var steps 0 \
            -var kT 0 -var damp 10 -var seed 1 -var mode force -var dump "$OUT/lammps_forces_$n.dump" \
            -log none -screen "$OUT/lammps_force_$n.txt"
        "$TSIM" scripts/bench.lua forcecheck "$OUT" "$n" "$OUT/lammps_forces_$n.dump" "$OUT/lammps_force_$n.txt"
    done
fi

# ---- tsim beside LAMMPS, interleaved repetitions (side by side on a noisy machine)
for n in $NCMP; do
    lsteps=$(( 2000000 / n )); [ $lsteps -ge 500 ] || lsteps=500
    [ $QUICK = 0 ] || lsteps=200
    r=1
    while [ $r -le $REPS ]; do
        if [ -n "$LMP" ]; then for s in $LSKINS; do lmp_run "$n" "$s" "$lsteps"; done; fi
        for s in $TSKINS; do TSIM_THREADS=1 "$TSIM" scripts/bench.lua time "$OUT" workload "$n" "$s" 1 cmp; done
        r=$((r + 1))
    done
done

# ---- every kernel path this CPU runs, beside the limit kernel (../shared/bench/limit:
# a single-file measuring device of the same dynamics, built here from that source
# into $OUT, never part of tsim) and LAMMPS above, interleaved repetitions
PATHS=$("$TSIM" -e 'io.write((tsim.build_info().simd_available:gsub(",", "")))')
LIMIT_SRC=${LIMIT_SRC:-../shared/bench/limit/limit.c}
LIMIT_FLAGS="-O3 -fno-math-errno -fopenmp-simd -ffp-contract=off"
HAVE_LIMIT=0
if [ -f "$LIMIT_SRC" ] && [ "$(uname -m)" = x86_64 ]; then
    gcc $LIMIT_FLAGS -march=x86-64-v3 -o "$OUT/limit_avx2" "$LIMIT_SRC" -lm &&
    gcc $LIMIT_FLAGS -march=native -o "$OUT/limit_avx512" "$LIMIT_SRC" -lm && HAVE_LIMIT=1
fi
echo "limit=$([ $HAVE_LIMIT = 1 ] && echo "$LIMIT_SRC" || echo "not available")" >> "$OUT/machine.txt"
echo "paths=$PATHS" >> "$OUT/machine.txt"
limit_run() { # n variant(avx512|avx2) force rng
    n=$1; v=$2; steps=$(( 3000000 / n )); [ $QUICK = 0 ] || steps=200
    j=$("$OUT/limit_$v" run "$OUT/tsim_$n.data" $steps 5 100 $3 $4 2>/dev/null) || return 0
    f() { echo "$j" | sed -n "s/.*\"$1\": \([0-9.e+-]*\).*/\1/p"; }
    printf 'tool=limit\ttag=path_%s\tcase=workload\tn=%d\tskin=5\tthreads=1\tvariant=%s %s\tsteps=%d\tns_min=%s\tneigh_ns=%s\tforce_ns=%s\trng_ns=%s\tupdate_ns=%s\n' \
        "$v" "$n" "$3" "$4" "$steps" "$(f ns_per_cellstep)" "$(f neigh_ns)" "$(f force_ns)" "$(f rng_ns)" "$(f update_ns)" >> "$OUT/results.tsv"
    tail -1 "$OUT/results.tsv" | tr '\t' ' ' | sed 's/^/bench: /'
}
for n in $NCMP; do
    r=1
    while [ $r -le $REPS ]; do
        for p in $PATHS; do TSIM_SIMD=$p TSIM_THREADS=1 "$TSIM" scripts/bench.lua time "$OUT" workload "$n" 5 1 "path_$p"; done
        if [ $HAVE_LIMIT = 1 ]; then
            limit_run "$n" avx2 flatc2v zigv2
            case " $PATHS " in *" avx512 "*) limit_run "$n" avx512 flatc zigv ;; esac
        fi
        r=$((r + 1))
    done
done
# where each path spends its time (perf's samples per function), N = first of NCMP
if perf stat -e task-clock true >/dev/null 2>&1; then
    n=$(echo $NCMP | cut -d' ' -f1)
    for p in $PATHS; do
        TSIM_SIMD=$p TSIM_THREADS=1 perf record -q -o "$OUT/perf_$p.data" -- "$TSIM" scripts/bench.lua time "$OUT" workload "$n" 5 1 "profile_$p" >/dev/null 2>&1 || continue
        perf report -i "$OUT/perf_$p.data" --stdio --sort symbol 2>/dev/null |
            awk -v p="$p" -v n="$n" '/^ +[0-9.]+%/ { pct = $1; sub("%", "", pct); sym = $3; if (pct + 0 >= 0.5)
                printf "tool=profile\tpath=%s\tn=%d\tsym=%s\tpct=%s\n", p, n, sym, pct }' >> "$OUT/results.tsv"
    done
fi

if [ $PATHS_ONLY = 1 ]; then
    echo "load1=$(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null)" >> "$OUT/machine.txt"
    "$TSIM" scripts/bench.lua report "$OUT" "$DOC" paths
    exit 0
fi

# The sections below interleave their repetitions (one repetition of every case,
# then the next round), and the report keeps each case's fastest: a burst of other
# load on this shared machine then slows one repetition of many cases rather than
# every repetition of one case.

# ---- cost against N, 1 and 2 threads; after shearing to strain 3 (largest N)
for n in $NSCAN; do NLAST=$n; done
r=1
while [ $r -le $REPS ]; do
    for n in $NSCAN; do
        TSIM_THREADS=1 "$TSIM" scripts/bench.lua time "$OUT" workload "$n" $SCANSKIN 1 scan
        if [ "$n" -ge 8192 ]; then
            TSIM_THREADS=2 "$TSIM" scripts/bench.lua time "$OUT" workload "$n" $SCANSKIN 1 scan
        fi
    done
    TSIM_THREADS=1 "$TSIM" scripts/bench.lua time "$OUT" strain3 "$NLAST" $SCANSKIN 1 strain3
    if [ "$NLAST" -ge 8192 ]; then
        TSIM_THREADS=2 "$TSIM" scripts/bench.lua time "$OUT" strain3 "$NLAST" $SCANSKIN 1 strain3
    fi
    r=$((r + 1))
done

# ---- the fast paths
r=1
while [ $r -le $REPS ]; do
    for c in workload types2 types4 etaspread active2 nostress stress1 calls1 nonoise abp heun shear d2min; do
        TSIM_THREADS=1 "$TSIM" scripts/bench.lua time "$OUT" $c $NFP $SCANSKIN 1 fastpath
    done
    r=$((r + 1))
done

# ---- protocols side by side (scripts/bench_protocols.lua; numbers in docs/protocols.md)
if [ $QUICK = 1 ]; then PQ=--quick; else PQ=; fi
TSIM_THREADS=1 "$TSIM" scripts/bench_protocols.lua $PQ "$OUT/protocols.md"
# an AQS step beside LAMMPS's change_box + minimize (FIRE), same tolerance (scripts/bench_aqs.lua)
if [ $QUICK = 1 ]; then AQSN=500; else AQSN="1000 4000"; fi
TSIM_THREADS=1 "$TSIM" scripts/bench_aqs.lua "$OUT/aqs.md" $AQSN

# ---- memory
for n in $NMEM; do TSIM_THREADS=1 "$TSIM" scripts/bench.lua memory "$OUT" "$n"; done

echo "load1=$(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null)" >> "$OUT/machine.txt"
"$TSIM" scripts/bench.lua report "$OUT" "$DOC"
