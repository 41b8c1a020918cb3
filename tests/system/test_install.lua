-- test_install — `make install` / `make uninstall` into temporary folders, and what a
-- user does with the installed files: run the installed tsim, require the installed
-- tsim.so from a stock lua5.4, build the two hosts of docs/embedding.md
-- (docs/examples/host_c.c, host_lua.c) with `pkg-config --cflags --libs tsim` against
-- the shared and the static libtsim, and run them.  Nothing is written outside $TMP.
local T = require "check"

local B = os.getenv("TSIM_TEST_BUILD") or "build"

local readfile, writefile, q, run = T.readfile, T.writefile, T.q, T.capture
local function chomp(s) return (s:gsub("\n$", "")) end
local function plain(s) return (s:gsub("%p", "%%%0")) end

if B ~= "build" then
  -- make install installs the default build (build/); a sanitizer build's objects
  -- cannot be linked into a plain host
  T.ok(true, "install: skipped for the build in " .. B .. " (make install uses build/) # SKIP")
  T.done()
end

local ROOT = chomp(run("pwd"))
local TMP = chomp(run("mktemp -d"))
local P = TMP .. "/prefix"       -- make install PREFIX=$P
local STAGE = TMP .. "/stage"    -- make install DESTDIR=$STAGE (PREFIX /usr/local)
local version = (readfile(ROOT .. "/VERSION") or ""):match("^%s*(%S+)") or "0.0.0"
local major = version:match("^(%d+)")
local PY = "/usr/bin/python3"
local pyver = T.capture(PY .. " -c 'import sys; print(\"%d.%d\" % sys.version_info[:2])'"):gsub("\n$", "")

-- Run a shell command; returns stdout, stderr, exit status (128+n if killed).
local function sh(cmd)
  local ok, how, code = os.execute("( " .. cmd .. " ) >" .. q(TMP .. "/out") .. " 2>" .. q(TMP .. "/err"))
  if how == "signal" then code = 128 + code end
  return readfile(TMP .. "/out") or "", readfile(TMP .. "/err") or "", code
end
local function has(cmd) return os.execute("command -v " .. cmd .. " >/dev/null 2>&1") end
-- make from inside `make test`: not the outer make's jobserver or variables
local MAKE = "env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL -u DESTDIR make --no-print-directory -C " .. q(ROOT)
local CC = os.getenv("CC") or "cc"
local function files_under(dir)  -- regular files and symlinks, sorted, relative
  local out = run("cd " .. q(dir) .. " 2>/dev/null && find . \\( -type f -o -type l \\) | sort")
  local t = {}
  for line in out:gmatch("[^\n]+") do t[#t + 1] = line:sub(3) end
  return t
end

-- install into $P -------------------------------------------------------------------
local _, err, rc = sh(MAKE .. " install PREFIX=" .. q(P))
T.ok(rc == 0, "make install PREFIX=<tmp> succeeds", err)
local want = {
  "bin/tsim", "lib/libtsim.a", "lib/libtsim.so", "lib/libtsim.so." .. major,
  "lib/libtsim.so." .. version, "lib/lua/5.4/tsim.so", "lib/pkgconfig/tsim.pc",
  "include/tsim/core/tsim.h", "include/tsim/core/err.h", "include/tsim/core/interrupt.h",
  "include/tsim/analysis/analysis.h", "include/tsim/analysis/fit.h", "include/tsim/io/h5md.h",
  "include/tsim/lua/tsim_lua.h", "share/man/man1/tsim.1", "share/doc/tsim/README.md",
  "share/doc/tsim/cli.md", "share/doc/tsim/embedding.md", "share/doc/tsim/examples/host_c.c",
  "share/doc/tsim/examples/host_lua.c", "lib/python" .. pyver .. "/dist-packages/tsim_h5.py",
}
do
  local missing = {}
  for _, f in ipairs(want) do
    if not readfile(P .. "/" .. f) then missing[#missing + 1] = f end
  end
  T.ok(#missing == 0, "installed: program, Lua module, libtsim (static, shared, links), "
       .. "headers, tsim.pc, man page, docs and examples", table.concat(missing, " "))
  T.ok(readfile(P .. "/bin/tsim") == readfile(ROOT .. "/build/tsim")
       and readfile(P .. "/lib/lua/5.4/tsim.so") == readfile(ROOT .. "/build/tsim.so"),
       "the installed tsim and tsim.so are the built ones")
  -- every installed header compiles on its own (its includes are installed too)
  local bad = {}
  for _, h in ipairs(want) do
    if h:match("^include/.*%.h$") then
      writefile(TMP .. "/inc.c", '#include "' .. h:gsub("^include/tsim/", "") .. '"\nint main(void) { return 0; }\n')
      local _, e2, r2 = sh(CC .. " -std=c11 -Wall -Wextra -Werror -fsyntax-only -I" .. q(P .. "/include/tsim")
                           .. " " .. run("pkg-config --cflags lua5.4"):gsub("\n", "") .. " " .. q(TMP .. "/inc.c"))
      if r2 ~= 0 then bad[#bad + 1] = h .. ": " .. e2 end
    end
  end
  T.ok(#bad == 0, "each installed header compiles alone with -I<prefix>/include/tsim", table.concat(bad, "\n"))
end

-- the shared library: soname, exports ------------------------------------------------
do
  local so = P .. "/lib/libtsim.so." .. version
  local dyn = run("readelf -d " .. q(so) .. " 2>&1")
  T.ok(dyn:find("Library soname: [libtsim.so." .. major .. "]", 1, true), "soname libtsim.so." .. major, dyn)
  T.ok(chomp(run("readlink " .. q(P .. "/lib/libtsim.so"))) == "libtsim.so." .. major
       and chomp(run("readlink " .. q(P .. "/lib/libtsim.so." .. major))) == "libtsim.so." .. version,
       "libtsim.so -> libtsim.so." .. major .. " -> libtsim.so." .. version)
  local syms = "\n" .. run("nm -D --defined-only " .. q(so) .. " | awk '{print $3}'")
  local other = {}
  for s in syms:gmatch("[^\n]+") do
    if not (s:match("^tsim_") or s == "luaopen_tsim") then other[#other + 1] = s end
  end
  T.ok(syms:find("\nluaopen_tsim\n", 1, true) and syms:find("\ntsim_tissue_new\n", 1, true)
       and syms:find("\ntsim_lua_dostring\n", 1, true) and #other == 0,
       "libtsim.so exports luaopen_tsim, tsim_lua_*, tsim_* and nothing else (no tsimL_*)",
       table.concat(other, " "))
end

-- pkg-config --------------------------------------------------------------------------
local PC = "PKG_CONFIG_PATH=" .. q(P .. "/lib/pkgconfig") .. " pkg-config "
do
  local out = sh(PC .. "--modversion tsim")
  T.ok(chomp(out) == version, "pkg-config --modversion tsim is VERSION", out)
  local flags = sh(PC .. "--cflags --libs tsim")
  T.ok(flags:find("-I" .. P .. "/include/tsim", 1, true) and flags:find("-L" .. P .. "/lib -ltsim", 1, true)
       and flags:find("-llua5.4", 1, true), "pkg-config --cflags --libs tsim: the prefix's headers "
       .. "and library, and Lua 5.4 (public: tsim_lua.h)", flags)
  local static = sh(PC .. "--static --libs tsim")
  T.ok(static:find("-lgsl", 1, true) and static:find("-lhdf5", 1, true) and not flags:find("-lgsl", 1, true),
       "GSL and HDF5 only with --static (Requires.private)", static)
  T.ok(chomp((sh(PC .. "--variable=luacmoddir tsim"))) == P .. "/lib/lua/5.4", "luacmoddir names tsim.so's folder")
end

-- the Python reader, imported from the install ------------------------------------
do
  local pydir = chomp((sh(PC .. "--variable=pythondir tsim")))
  T.ok(pydir == P .. "/lib/python" .. pyver .. "/dist-packages"
       and readfile(pydir .. "/tsim_h5.py") == readfile(ROOT .. "/python/tsim_h5.py"),
       "pkg-config --variable=pythondir tsim names the folder of the installed tsim_h5.py", pydir)
  writefile(TMP .. "/mk.lua", "local t = tsim.tissue{ n = 50, phi = 0.75, seed = 4 }; t:relax{ max_iter = 300 }\n"
    .. "t:shear{ rate = 1e-4, strain = 0.02, dt = 20, every = 0.01, frames = 1, output = 'py.h5' }\n"
    .. "local p = t:positions(); print(('last %d %.17g %.17g %.17g'):format(t:n(), p[7].x, p[7].y, p[7].z))\n")
  local says = sh("cd " .. q(TMP) .. " && " .. q(P .. "/bin/tsim") .. " mk.lua")
  writefile(TMP .. "/open.py", "import tsim_h5, MDAnalysis\nprint('from', tsim_h5.__file__)\n"
    .. "u = tsim_h5.universe('py.h5')\nts = u.trajectory[-1]\nx = ts.positions[6]\n"
    .. "print('last %d %d %.9g %.9g %.9g' % (u.trajectory.n_frames, len(u.atoms), x[0], x[1], x[2]))\n")
  -- from $TMP (not the source tree), with the prefix's folder as the only addition
  local out, e2, r2 = sh("cd " .. q(TMP) .. " && env -u PYTHONPATH PYTHONPATH=" .. q(pydir) .. " PYTHONWARNINGS=ignore " .. PY
                         .. " -W ignore open.py")
  T.ok(r2 == 0 and out:find("from " .. pydir .. "/tsim_h5.py\n", 1, true), "python3 imports tsim_h5 from the install", out .. e2)
  local n, x, y, z = says:match("last (%d+) (%S+) (%S+) (%S+)")
  local nf, na, a, b, c = out:match("last (%d+) (%d+) (%S+) (%S+) (%S+)")
  local close = n and a and math.abs(a - x) + math.abs(b - y) + math.abs(c - z) < 1e-4
  T.ok(close and tonumber(nf) == 3 and na == n, "... and opens a run through MDAnalysis (tsim_h5.universe): 3 frames, "
       .. "the cells and the last frame's positions of the run", says .. out .. e2)
  if has("lua5.4") then
    local dry = run(MAKE .. " -n install PREFIX=/usr/local DESTDIR=/nonexistent 2>&1")
    local d1 = dry:match("tsim_h5%.py /nonexistent(%S+)") or "?"
    dry = run(MAKE .. " -n install PREFIX=/usr DESTDIR=/nonexistent 2>&1")
    local d2 = dry:match("tsim_h5%.py /nonexistent(%S+)") or "?"
    local path = run(PY .. " -c 'import sys; print(sys.path)'")
    T.ok(path:find("'" .. d1 .. "'", 1, true) and path:find("'" .. d2 .. "'", 1, true) and d2 == "/usr/lib/python3/dist-packages",
         ("PREFIX=/usr/local: tsim_h5.py into %s, PREFIX=/usr: into %s, both on %s's default sys.path"):format(d1, d2, PY), path)
  end
end

-- the installed tsim -----------------------------------------------------------------
local scene = "t = tsim.tissue{n = %d, phi = 0.8, seed = 7}; t:relax(); "
  .. "t:advance{steps = %d, dt = 10, rate = 1e-4}; print(('sigma_xy %%.17g'):format(t:stress().xy))"
local N, STEPS = 200, 60
local tsim_says
do
  writefile(TMP .. "/run.lua", "print(tsim.version, select('#', ...), ...)\n" .. scene:format(N, STEPS) .. "\n")
  local out, e2, r2 = sh("cd " .. q(TMP) .. " && env -u LUA_PATH -u LUA_CPATH " .. q(P .. "/bin/tsim") .. " run.lua a b")
  tsim_says = out:match("sigma_xy (%S+)\n")
  T.ok(r2 == 0 and out:find("^" .. plain(version) .. "\t2\ta\tb\n") and tsim_says,
       "the installed tsim runs a script with arguments, from another folder", out .. e2)
  local help = sh(q(P .. "/bin/tsim") .. " --help")
  local man = readfile(P .. "/share/man/man1/tsim.1") or ""
  local missing = {}
  for opt in help:gmatch("\n%s+(%-%-?[%w-]+)") do
    if not man:find(opt:gsub("%-", "\\-"), 1, true) then missing[#missing + 1] = opt end
  end
  T.ok(#missing == 0 and man:find("TSIM_THREADS", 1, true) and man:find(".SH EXIT STATUS", 1, true)
       and man:find('.TH TSIM 1 "[^"]*" "tsim ' .. plain(version) .. '"'),
       "the man page: every option of --help, TSIM_THREADS, exit status, this version",
       table.concat(missing, " "))
  if has("man") then
    local txt, e3 = sh("MANWIDTH=80 man --warnings -l " .. q(P .. "/share/man/man1/tsim.1"))
    T.ok(txt:find("SYNOPSIS", 1, true) and e3 == "", "man -l renders tsim.1 without warnings", e3)
  end
end

-- lua5.4 requires the installed tsim.so ----------------------------------------------
if has("lua5.4") then
  local out, e2, r2 = sh("cd " .. q(TMP) .. " && env -u LUA_CPATH_5_4 LUA_CPATH=" .. q(P .. "/lib/lua/5.4/?.so")
    .. " lua5.4 -e " .. q("local tsim = require 'tsim'; print(tsim.version, package.searchpath('tsim', package.cpath)); "
    .. scene:format(N, STEPS)))
  T.ok(r2 == 0 and out:find("^" .. plain(version) .. "\t" .. plain(P) .. "/lib/lua/5%.4/tsim%.so\n"),
       "lua5.4 requires the installed tsim.so (LUA_CPATH=<prefix>/lib/lua/5.4/?.so)", out .. e2)
  T.ok(tsim_says and out:match("sigma_xy (%S+)\n") == tsim_says, "... and gets the tsim program's stress, bitwise",
       out .. " vs " .. tostring(tsim_says))
else
  T.ok(false, "lua5.4 requires the installed tsim.so", "lua5.4 not installed (scripts/install-deps.sh)")
end

-- the two hosts of docs/embedding.md ---------------------------------------------------
do
  local ex = ROOT .. "/docs/examples/"
  local function build(src, exe, flags)
    return sh(CC .. " -std=c11 -Wall -Wextra -Werror -o " .. q(TMP .. "/" .. exe) .. " " .. q(ex .. src) .. " " .. flags)
  end
  local shared = "$(" .. PC .. "--cflags --libs tsim) -Wl,-rpath," .. q(P .. "/lib")
  -- static libtsim: the same flags with --static, libtsim.a named instead of -ltsim
  local static = "$(" .. PC .. "--static --cflags --libs tsim | sed 's/-ltsim /-l:libtsim.a /')"

  local _, e1, r1 = build("host_c.c", "host_c", shared)
  T.ok(r1 == 0, "host_c.c builds with pkg-config --cflags --libs tsim (shared)", e1)
  local ldd = run("ldd " .. q(TMP .. "/host_c") .. " 2>&1")
  T.ok(ldd:find("libtsim.so." .. major .. " => " .. P .. "/lib/libtsim.so." .. major, 1, true),
       "host_c loads the installed libtsim.so." .. major, ldd)
  local out, e2, r2 = sh(q(TMP .. "/host_c") .. " " .. N .. " " .. STEPS)
  local c_says = out:match("sigma_xy (%S+)\n")
  T.ok(r2 == 0 and c_says and out:find("strain 0.060000 time 600.0 s", 1, true), "host_c runs", out .. e2)
  T.ok(c_says and c_says == tsim_says, "host_c's sigma_xy is the tsim program's, bitwise (same scene, "
       .. "C API alone)", tostring(c_says) .. " vs " .. tostring(tsim_says))

  local _, e3, r3 = build("host_c.c", "host_c_static", static)
  local ldd2 = run("ldd " .. q(TMP .. "/host_c_static") .. " 2>&1")
  local out2 = sh(q(TMP .. "/host_c_static") .. " " .. N .. " " .. STEPS)
  T.ok(r3 == 0 and not ldd2:find("libtsim", 1, true) and out2 == out,
       "host_c built with the static libtsim.a (pkg-config --static) prints the same", e3 .. ldd2 .. out2)

  local _, e4, r4 = build("host_lua.c", "host_lua", shared)
  T.ok(r4 == 0, "host_lua.c builds with pkg-config --cflags --libs tsim", e4)
  local lout, le, lrc = sh(q(TMP .. "/host_lua") .. " " .. N .. " " .. STEPS)
  T.ok(lrc == 0 and lout:find("strain 0.060000 contacts %d+\n") and lout:match("sigma_xy (%S+)\n") == tsim_says,
       "host_lua runs the scenario string; the stress it reads back is the tsim program's, bitwise",
       lout .. le .. " vs " .. tostring(tsim_says))
  -- an error in the scenario: the chunk's line and the function's message, status 1
  local _, be, brc = sh(q(TMP .. "/host_lua") .. " -e " .. q("local x = 1\nlocal t = tsim.tissue{n = 10, phi = 1.5}"))
  T.ok(brc == 1 and be:find("scenario:2: tsim.tissue: field 'phi' must be in (0, 1), got 1.5", 1, true),
       "host_lua: a bad scenario gives scenario:2: and the field's message, status 1", be .. " rc=" .. brc)
  -- Ctrl-C during a long engine loop: the run stops with "interrupted", status 130
  local mark = TMP .. "/running"
  local iout, ie, irc = sh(q(TMP .. "/host_lua") .. " -e " .. q("local t = tsim.tissue{n = 200, phi = 0.8, seed = 1}; "
    .. "io.write('running\\n'); io.flush(); io.open(" .. string.format("%q", mark) .. ", 'w'):close(); "
    .. "t:advance{steps = 100000000, dt = 10}") .. " & pid=$!; i=0; while [ ! -f " .. q(mark)
    .. " ] && [ $i -lt 400 ]; do sleep 0.05; i=$((i+1)); done; sleep 0.2; kill -INT $pid; wait $pid; echo \"rc=$?\"")
  T.ok(iout:find("running\nrc=130\n", 1, true) and ie:find("interrupted", 1, true),
       "host_lua: SIGINT stops a long t:advance with 'interrupted', status 130", iout .. ie)
end

-- the rockspec: luarocks make into a tree under $TMP (luarocks is not a dependency of
-- tsim: checked when it is installed) ----------------------------------------------
do
  local spec = "tsim-" .. version .. "-1.rockspec"
  local text = readfile(ROOT .. "/" .. spec)
  T.ok(text and text:find('\nversion = "' .. plain(version) .. '%-1"\n'), spec .. " exists, for VERSION")
  if has("luarocks") and text then
    local tree = TMP .. "/rocks"
    local out, e2, r2 = sh("cd " .. q(ROOT) .. " && env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL HOME=" .. q(TMP)
      .. " luarocks --lua-version=5.4 --tree " .. q(tree) .. " make " .. spec)
    local so = tree .. "/lib/lua/5.4/tsim.so"
    T.ok(r2 == 0 and readfile(so) == readfile(ROOT .. "/build/tsim.so"),
         "luarocks make installs build/tsim.so into the tree's lib/lua/5.4", out .. e2)
    out, e2 = sh("cd " .. q(TMP) .. " && eval \"$(HOME=" .. q(TMP) .. " luarocks --lua-version=5.4 --tree " .. q(tree)
      .. " path)\" && lua5.4 -e " .. q("print(require('tsim').version, package.searchpath('tsim', package.cpath))"))
    T.ok(out == version .. "\t" .. so .. "\n", "lua5.4 requires it with luarocks path", out .. e2)
  end
end

-- DESTDIR: staged under $STAGE with the real prefix written in; make uninstall -------
do
  local _, e1, r1 = sh(MAKE .. " install DESTDIR=" .. q(STAGE))
  local staged = files_under(STAGE .. "/usr/local")
  T.ok(r1 == 0 and #staged == #files_under(P), "make install DESTDIR=<tmp>: the same files under "
       .. "<tmp>/usr/local", e1 .. " " .. #staged .. " vs " .. #files_under(P))
  local pc = readfile(STAGE .. "/usr/local/lib/pkgconfig/tsim.pc") or ""
  T.ok(pc:find("\nprefix=/usr/local\n", 1, true) and run("grep -rl " .. q(STAGE) .. " " .. q(STAGE)) == "",
       "the staged tsim.pc says prefix=/usr/local; no staged file names DESTDIR")
  if has("lua5.4") then
    local cpath = run("env -u LUA_CPATH -u LUA_CPATH_5_4 lua5.4 -e 'print(package.cpath)'")
    T.ok(readfile(STAGE .. "/usr/local/lib/lua/5.4/tsim.so") and cpath:find("/usr/local/lib/lua/5.4/?.so", 1, true),
         "tsim.so goes to /usr/local/lib/lua/5.4, on lua5.4's default package.cpath", cpath)
    local dry = run(MAKE .. " -n install PREFIX=/usr DESTDIR=/nonexistent 2>&1")
    local dir = dry:match("/nonexistent(%S+)/tsim%.so") or "?"
    T.ok(cpath:find(dir .. "/?.so", 1, true), "PREFIX=/usr: tsim.so into " .. dir .. ", also on it", dry)
  end
  _, e1, r1 = sh(MAKE .. " uninstall DESTDIR=" .. q(STAGE))
  local left = files_under(STAGE)
  T.ok(r1 == 0 and #left == 0, "make uninstall DESTDIR=<tmp> removes every file", e1 .. table.concat(left, " "))
  _, e1, r1 = sh(MAKE .. " uninstall PREFIX=" .. q(P))
  left = files_under(P)
  T.ok(r1 == 0 and #left == 0, "make uninstall PREFIX=<tmp> removes every file", e1 .. table.concat(left, " "))
  -- build/tsim.pc back to the default prefix for whoever runs make next
  sh(MAKE .. " build/tsim.pc")
end

os.execute("rm -rf " .. q(TMP))
T.done()
