#!/bin/sh
# make deb — a Debian package of the portable build (docs/embedding.md, "Debian package"):
# the program, libtsim (shared and static), the headers, tsim.pc, the Lua module, the
# Python reader, the man page and the docs, installed with PREFIX=/usr into a staging
# tree and packed with dpkg-deb; then checked: dpkg-deb --contents must list each of
# those files, the packed tsim must run from an extracted copy, and lintian (when it is
# installed) must report no error.
# Usage: sh scripts/deb.sh [BUILD]   (default build-deb; ARCH= : no -march=native)
set -eu
B=${1:-build-deb}
MAKE=${MAKE:-make}
VERSION=$(cat VERSION)
DARCH=$(dpkg --print-architecture)
ROOT=$PWD/$B/deb-root
DEB=$B/tsim_${VERSION}-1_${DARCH}.deb
# the Maintainer: DEB_MAINTAINER, else the git identity of the tree, else a placeholder
# (that lintian rejects: set DEB_MAINTAINER)
GIT_ID=$(n=$(git config user.name 2>/dev/null) && m=$(git config user.email 2>/dev/null) && echo "$n <$m>" || true)
MAINT=${DEB_MAINTAINER:-${GIT_ID:-tsim developers <tsim@localhost>}}

rm -rf "$ROOT"
# the portable build: the compiler's baseline for the architecture, no -march=native
$MAKE --no-print-directory BUILD="$B" ARCH= all
$MAKE --no-print-directory BUILD="$B" ARCH= PREFIX=/usr DESTDIR="$ROOT" install >/dev/null
$MAKE --no-print-directory build/tsim.pc >/dev/null # back to the default prefix

# Debian's conventions: stripped objects, compressed man page, copyright, changelog
find "$ROOT" -type f \( -name '*.so*' -o -path '*/bin/*' \) -exec strip --strip-unneeded \
  --remove-section=.comment --remove-section=.note {} \;
strip --strip-debug "$ROOT/usr/lib/libtsim.a"
chmod 644 "$ROOT/usr/lib/libtsim.so.$VERSION" "$ROOT/usr/lib/lua/5.4/tsim.so" # libraries are not executables
gzip -9n "$ROOT/usr/share/man/man1/tsim.1"
DOC=$ROOT/usr/share/doc/tsim
printf 'tsim (%s-1) unstable; urgency=low\n\n  * Package built by make deb.\n\n -- %s  %s\n' \
  "$VERSION" "$MAINT" "$(date -R)" | gzip -9n > "$DOC/changelog.Debian.gz"
cat > "$DOC/copyright" <<EOT
Format: https://www.debian.org/doc/packaging-manuals/copyright-format/1.0/
Upstream-Name: tsim
Comment: The project has not chosen a licence yet (see the rockspec, license =
 "unspecified"); until it does, no licence is granted by this package.

Files: *
Copyright: 2026 the tsim authors
License: unspecified
 No licence has been chosen.
EOT

# Depends: the packages of the shared libraries the objects link (NEEDED entries)
deps=$(for f in "$ROOT/usr/bin/tsim" "$ROOT/usr/lib/libtsim.so.$VERSION"; do
  for lib in $(objdump -p "$f" | awk '$1 == "NEEDED" {print $2}'); do
    p=$(ldd "$f" | awk -v l="$lib" '$1 == l {print $3}')
    [ -n "$p" ] || continue
    dpkg -S "$p" 2>/dev/null || dpkg -S "/usr$p" 2>/dev/null || dpkg -S "$(readlink -f "$p")" 2>/dev/null || true
  done
done | cut -d: -f1 | sort -u | paste -sd, - | sed 's/,/, /g')
mkdir -p "$ROOT/DEBIAN"
cat > "$ROOT/DEBIAN/control" <<EOT
Package: tsim
Version: $VERSION-1
Architecture: $DARCH
Maintainer: $MAINT
Installed-Size: $(du -sk "$ROOT/usr" | cut -f1)
Depends: $deps, python3
Recommends: python3-h5py, python3-numpy
Suggests: python3-mdanalysis, python3-ase, liblua5.4-dev, libgsl-dev, libhdf5-dev, lammps
Section: science
Priority: optional
Description: shear rheology of 3D model tissues (C11 engine, Lua 5.4 API)
 tsim simulates tissues of soft, polydisperse, active cells under simple shear
 with Lees-Edwards boundaries and analyses their yielding.  This package holds
 the tsim program, libtsim with its headers and pkg-config file, the Lua 5.4
 module tsim.so, the Python reader tsim_h5 and the documentation.
EOT
echo "activate-noawait ldconfig" > "$ROOT/DEBIAN/triggers"
echo "libtsim ${VERSION%%.*} tsim (>= $VERSION)" > "$ROOT/DEBIAN/shlibs"
chmod 644 "$ROOT/DEBIAN/control" "$ROOT/DEBIAN/triggers" "$ROOT/DEBIAN/shlibs"
fakeroot dpkg-deb --build "$ROOT" "$DEB" >/dev/null

# checks
list=$(dpkg-deb --contents "$DEB")
bad=0
for f in ./usr/bin/tsim ./usr/lib/libtsim.so.$VERSION ./usr/lib/libtsim.a ./usr/include/tsim/core/tsim.h \
         ./usr/lib/pkgconfig/tsim.pc ./usr/lib/lua/5.4/tsim.so ./usr/lib/python3/dist-packages/tsim_h5.py \
         ./usr/share/man/man1/tsim.1.gz ./usr/share/doc/tsim/copyright ./usr/share/doc/tsim/README.md; do
  printf '%s\n' "$list" | awk '{print $6}' | grep -qx "$f" || { echo "deb: $f missing from $DEB" >&2; bad=1; }
done
printf '%s\n' "$list" | grep -q 'root/root' || { echo "deb: files not owned by root" >&2; bad=1; }
x=$(mktemp -d)
dpkg-deb -x "$DEB" "$x"
out=$("$x/usr/bin/tsim" -e 'print(tsim.version)' 2>&1) || true
[ "$out" = "$VERSION" ] || { echo "deb: the packed tsim does not run: $out" >&2; bad=1; }
grep -q '^pythondir=/usr/lib/python3/dist-packages$' "$x/usr/lib/pkgconfig/tsim.pc" || { echo "deb: tsim.pc pythondir" >&2; bad=1; }
rm -rf "$x"
if command -v lintian >/dev/null 2>&1; then
  # errors fail; the warnings of a one-package layout (libtsim0/-dev not split) are shown
  lintian --tag-display-limit 0 "$DEB" 2>&1 | grep -v '^running with root privileges' || true
  lintian --tag-display-limit 0 "$DEB" >/dev/null 2>&1 || { echo "deb: lintian reports errors" >&2; bad=1; }
else
  echo "deb: lintian not installed: not run"
fi
[ $bad -eq 0 ] || exit 1
echo "made $DEB ($(du -k "$DEB" | cut -f1) KiB; dpkg-deb --contents checked)"
