#!/bin/sh
# check_layers.sh [BUILD_DIR] — the direction of dependencies between tsim's layers
# (docs/architecture.md).  Prints TAP-style "ok - ..." / "not ok - ..." lines and
# exits non-zero if a check fails.  Run from the repository root (make test runs it
# through tests/unit/test_layers.lua).
#
#   1. includes: every #include "..." of src/<layer>/*.{c,h} stays in the layers
#      its layer may use:
#        core      core
#        analysis  core, analysis
#        io        core, io
#        lua       core, analysis, io, lua   (never app)
#        app       everything
#      and src/core, src/analysis, src/io include no Lua header (<lua.h>,
#      <lauxlib.h>, <lualib.h>); no file outside src/core includes a private
#      header of the core (src/core/*_impl.h: the tissue's layout, the list's):
#      the other layers reach a tissue through core functions only.
#   2. no include circle between the files of src/ (a file that reaches itself
#      through its includes).
#   3. with BUILD_DIR (its obj/ folder built): no circle of calls between the .c
#      files (object a uses a symbol defined by object b: a -> b, from nm), and no
#      call from a layer into one it may not use.
#
# An include is resolved as the compiler does with -Isrc: first next to the file,
# then under src/; includes found in neither (system, generated) are not checked
# except for the Lua headers.
B=${1:-}
cd "$(dirname "$0")/../.." || exit 2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0

# ---- the include edges: "FROM TO" (paths under src/), and Lua headers in the library
for f in $(find src -name '*.c' -o -name '*.h' | sort); do
    d=$(dirname "$f")
    sed -n 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"\([^"]*\)".*/\1/p' "$f" | while read -r inc; do
        if [ -f "$d/$inc" ]; then t="$d/$inc"
        elif [ -f "src/$inc" ]; then t="src/$inc"
        else continue; fi
        # normalise a/b/../c
        t=$(echo "$t" | sed -e ':a' -e 's|[^/]*/\.\./||' -e 'ta' -e 's|/\./|/|g')
        echo "$f $t"
    done
    case "$f" in
    src/core/* | src/analysis/* | src/io/*)
        grep -nE '^[[:space:]]*#[[:space:]]*include[[:space:]]*[<"](lua|lauxlib|lualib)\.h[>"]' "$f" |
            sed "s|^|$f:|" >>"$tmp/luahdr" ;;
    esac
done >"$tmp/inc"

# allowed(FROM_LAYER, TO_LAYER) -> 0/1 (awk functions shared by checks 1 and 3)
cat >"$tmp/rules.awk" <<'EOF'
function layer(p,   a) { split(p, a, "/"); return a[1] == "src" ? a[2] : a[1] }
function allowed(from, to) {
    if (from == to) return 1
    if (from == "core") return 0
    if (from == "analysis" || from == "io") return to == "core"
    if (from == "lua") return to != "app"
    if (from == "app") return 1
    return 1
}
EOF

# ---- 1. layers of the includes
awk "$(cat "$tmp/rules.awk")"' { lf = layer($1); lt = layer($2); if (!allowed(lf, lt)) print "  " $1 " includes " $2 " (" lf " -> " lt ")" }' \
    "$tmp/inc" >"$tmp/bad"
n=$(wc -l <"$tmp/inc")
if [ -s "$tmp/bad" ]; then
    echo "not ok - layers: an include crosses a layer the wrong way:"; cat "$tmp/bad"; fail=1
else
    echo "ok - layers: the $n includes of src/ go only down (core <- analysis, io <- lua <- app)"
fi
if [ -s "$tmp/luahdr" ]; then
    echo "not ok - layers: a Lua header in src/core, src/analysis or src/io:"; sed 's/^/  /' "$tmp/luahdr"; fail=1
else
    echo "ok - layers: no Lua header in src/core, src/analysis, src/io"
fi

# ---- 1b. the core's private headers stay in the core
awk '$1 !~ /^src\/core\// && $2 ~ /^src\/core\/[^\/]*_impl\.h$/ { print "  " $1 " includes " $2 }' \
    "$tmp/inc" >"$tmp/impl"
if [ -s "$tmp/impl" ]; then
    echo "not ok - layers: a private core header (src/core/*_impl.h) included outside src/core:"; cat "$tmp/impl"; fail=1
else
    echo "ok - layers: src/core/*_impl.h included only inside src/core"
fi

# ---- cycle search over "FROM TO" edges on stdin: prints one cycle, if any
cat >"$tmp/cycle.awk" <<'EOF'
{ nadj[$1]++; adj[$1, nadj[$1]] = $2; node[$1] = 1; node[$2] = 1 }
function dfs(u,   k, v, i, s) {
    state[u] = 1; stack[++sp] = u
    for (k = 1; k <= nadj[u]; k++) {
        v = adj[u, k]
        if (state[v] == 1) {            # back edge: the cycle is the stack from v
            s = ""
            for (i = 1; i <= sp; i++) if (stack[i] == v) break
            for (; i <= sp; i++) s = s stack[i] " -> "
            print s v; found = 1; return 1
        }
        if (!state[v] && dfs(v)) return 1
    }
    state[u] = 2; sp--
    return 0
}
END { for (u in node) if (!state[u] && dfs(u)) exit 0 }
EOF

# ---- 2. include circles
cyc=$(awk -f "$tmp/cycle.awk" "$tmp/inc")
if [ -n "$cyc" ]; then
    echo "not ok - includes: a circle: $cyc"; fail=1
else
    echo "ok - includes: no circle between the files of src/"
fi

# ---- 3. calls between the objects
if [ -n "$B" ]; then
    objs=$(find "$B/obj" -name '*.o' 2>/dev/null | sort)
    if [ -z "$objs" ]; then
        echo "not ok - calls: no objects under $B/obj (build first)"; fail=1
    else
        for o in $objs; do
            r=src/${o#"$B"/obj/}
            nm -P "$o" | awk -v o="$r" '$2 == "U" { print "U", o, $1 } $2 ~ /^[TDBRCV]$/ { print "D", o, $1 }'
        done >"$tmp/syms"
        awk '$1 == "D" { def[$3] = $2; next } { use[++n] = $2 " " $3 }
             END { for (k = 1; k <= n; k++) { split(use[k], a, " "); if ((a[2] in def) && def[a[2]] != a[1]) print a[1], def[a[2]] } }' \
            "$tmp/syms" | sort -u >"$tmp/calls"
        cyc=$(awk -f "$tmp/cycle.awk" "$tmp/calls")
        if [ -n "$cyc" ]; then
            echo "not ok - calls: a circle between .c files: $cyc"; fail=1
        else
            echo "ok - calls: no circle between the .c files ($(wc -l <"$tmp/calls") caller -> callee pairs of objects)"
        fi
        awk "$(cat "$tmp/rules.awk")"' { lf = layer($1); lt = layer($2); if (!allowed(lf, lt)) print "  " $1 " calls into " $2 }' \
            "$tmp/calls" >"$tmp/badcalls"
        if [ -s "$tmp/badcalls" ]; then
            echo "not ok - calls: a call crosses a layer the wrong way:"; cat "$tmp/badcalls"; fail=1
        else
            echo "ok - calls: every call between objects goes down the layers"
        fi
    fi
fi
exit $fail
