#!/bin/sh
# install-deps.sh [--bench] [--mpi] [--paraview] — install the Debian packages tsim needs
# (LAMMPS among them: make test compares the shear protocols against it).
#
# Quiet and idempotent: asks dpkg-query which packages are missing and, only if
# some are, runs apt-get update + apt-get install (through sudo when not root).
# Prints one line saying what it did; exits non-zero if the installation fails.
#   --bench  also the benchmark peers (lammps; now always installed, kept for old callers)
#   --mpi    also MPI (libopenmpi-dev openmpi-bin)
#   --paraview  also ParaView (pvpython, for make test-viewers; large)
#   --qemu   also qemu-user and the aarch64 cross compiler: make test runs the x86-64
#            kernel paths this CPU lacks under qemu, make test-arm64 the NEON path
# Called by `make deps` (and so by `make test`, `make demo`).
PKGS="build-essential pkg-config liblua5.4-dev lua5.4 libgsl-dev libhdf5-dev hdf5-tools
librandom123-dev libreadline-dev python3-matplotlib python3-h5py python3-numpy
python3-mdanalysis python3-ase lammps"
BENCH_PKGS=""
MPI_PKGS="libopenmpi-dev openmpi-bin"
PARAVIEW_PKGS="paraview"
QEMU_PKGS="qemu-user gcc-aarch64-linux-gnu libc6-dev-arm64-cross"
me="install-deps.sh"

for a in "$@"; do
    case $a in
        --bench) PKGS="$PKGS $BENCH_PKGS" ;;
        --mpi) PKGS="$PKGS $MPI_PKGS" ;;
        --paraview) PKGS="$PKGS $PARAVIEW_PKGS" ;;
        --qemu) PKGS="$PKGS $QEMU_PKGS" ;;
        -h | --help) sed -n '2,12s/^# \{0,1\}//p' "$0"; exit 0 ;;
        *) echo "$me: unknown option '$a' (try --help)" >&2; exit 2 ;;
    esac
done

if ! command -v dpkg-query >/dev/null 2>&1; then
    echo "$me: dpkg-query not found (not Debian/Ubuntu?): install by hand:" $PKGS >&2
    exit 1
fi

# One dpkg-query call; packages it does not know print nothing (stderr dropped).
installed=$(dpkg-query -W -f='${Package} ${Status}\n' $PKGS 2>/dev/null |
            awk '$NF == "installed" { print $1 }')
missing=""
for p in $PKGS; do
    case " $(echo $installed) " in
        *" $p "*) ;;
        *) missing="$missing $p" ;;
    esac
done
missing=${missing# }
n=$(echo $PKGS | wc -w)
if [ -z "$missing" ]; then
    echo "deps: all $n Debian packages present"
    exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null 2>&1; then
        SUDO="sudo"
    else
        echo "$me: missing packages ($missing) and not root, no sudo: run as root:" >&2
        echo "  apt-get update && apt-get install -y $missing" >&2
        exit 1
    fi
fi

log=$(mktemp "${TMPDIR:-/tmp}/tsim-deps.XXXXXX") || exit 1
if $SUDO apt-get update -qq >"$log" 2>&1 &&
   $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $missing >>"$log" 2>&1; then
    rm -f "$log"
    echo "deps: installed $missing"
    exit 0
fi
echo "$me: installing '$missing' failed; the end of apt-get's output:" >&2
tail -n 20 "$log" >&2
rm -f "$log"
exit 1
