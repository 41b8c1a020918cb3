#!/bin/sh
# Print the functions longer than the project's limit (docs/architecture.md, issue 22):
# C functions in src/ longer than 80 lines, Lua functions in lua/ longer than 100.
#   sh scripts/dev/check_lengths.sh [ROOT]
# One line per offender, "FILE:LINE NAME LINES" (LINES counts the body from its
# opening to its closing line, both included).  Exit status 0 in every case: the
# test tests/unit/test_lengths.lua compares this list with the allow-list
# scripts/dev/long_functions.txt.
# C: the project's style opens a function body with "{" in column 0 and closes it
# with "}" in column 0; the name is the identifier before the first "(" on the lines
# since the previous blank or closing line.  Lua: luac5.4 -l gives each function's
# first and last line, exactly.
set -eu
ROOT=${1:-.}
C_MAX=80
LUA_MAX=100
LUAC=$(command -v luac5.4 || command -v luac || true)
[ -n "$LUAC" ] || { echo "check_lengths.sh: luac5.4 not found (Debian package lua5.4)" >&2; exit 2; }
cd "$ROOT"
for f in $(find src -name '*.c' -o -name '*.h' | sort); do
  awk -v max="$C_MAX" -v file="$f" '
    /^[ \t]*$/ || /^}/ || /^#/ { if (!inbody) sig = "" }
    !inbody && /^[A-Za-z_]/ { sig = sig " " $0 }
    /^\{/ && !inbody { inbody = 1; start = FNR; name = sig; next }
    /^}/ && inbody {
      inbody = 0; n = FNR - start + 1
      if (n > max) {
        sub(/\(.*/, "", name); k = split(name, w, /[ \t*]+/); nm = w[k]
        printf "%s:%d %s %d\n", file, start, nm, n
      }
      sig = ""
    }' "$f"
done
for f in $(find lua -name '*.lua' | sort); do
  "$LUAC" -p -l "$f" | awk -v max="$LUA_MAX" -v file="$f" '
    /^function </ {
      s = $2; sub(/^<[^:]*:/, "", s); sub(/>.*/, "", s); split(s, r, ",")
      n = r[2] - r[1] + 1
      if (n > max) printf "%d %d\n", r[1], n
    }' | while read -r line n; do
    # the name from the defining line: local function f / function M.f / f = function
    # / return function (a module's closure)
    name=$(sed -n "${line}p" "$f" | sed -n \
      -e 's/.*local function \([A-Za-z_][A-Za-z0-9_]*\).*/\1/p' \
      -e 't' -e 's/.*function \([A-Za-z_][A-Za-z0-9_.:]*\).*/\1/p' \
      -e 't' -e 's/.*[^A-Za-z0-9_.]\([A-Za-z_][A-Za-z0-9_.]*\) *= *function.*/\1/p' \
      -e 't' -e 's/^ *\([A-Za-z_][A-Za-z0-9_.]*\) *= *function.*/\1/p' \
      -e 't' -e 's/^ *return function.*/(module)/p')
    printf '%s:%d %s %d\n' "$f" "$line" "${name:-(anonymous)}" "$n"
  done
done
