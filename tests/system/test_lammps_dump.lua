-- test_lammps_dump — LAMMPS (Debian's `lmp`) reads tsim's dump: `read_dump ... box yes
-- add yes` into an empty triclinic box, and `read_dump ... box yes replace yes` onto a
-- matching data file; the positions and the tilt LAMMPS writes back (write_dump, %.17g)
-- are the dump's, and every cell lies in LAMMPS's box.  With wrap = "box" (tsim's old
-- wrapping) LAMMPS moves cells by L: the check bites.  Skipped without `lmp`.
local T = require "check"
local readfile, writefile, q = T.readfile, T.writefile, T.q

local lmp
for _, c in ipairs{ "lmp", "lmp_serial", "lmp_stable" } do
  local h = io.popen("command -v " .. c .. " 2>/dev/null")
  local p = h:read("l")
  h:close()
  if p and p ~= "" then lmp = p; break end
end
if not lmp then
  print("ok - # SKIP read_dump: no lmp (sh scripts/install-deps.sh --bench installs it)")
  T.done()
end
local dir = os.tmpname()
os.remove(dir)
os.execute("mkdir -p " .. q(dir))

local A = tsim.celltype{ name = "normal" }
local t = tsim.tissue{ n = 150, phi = 0.8, seed = 5, type = A }
t:assign(A:with{ name = "stiff", E = 5e-3 }, tsim.geometry.sphere{ radius = 8 })
t:relax{ max_iter = 2000 }
local t2 = t:clone()
-- strain 0.7: the offset passes L/2, so the tilt wraps
t:shear{ rate = 1e-4, strain = 0.7, dt = 20, every = 0.1, frames = 1, dump = dir .. "/cell.dump" }
t2:shear{ rate = 1e-4, strain = 0.7, dt = 20, every = 0.1, frames = 1, dump = dir .. "/box.dump", wrap = "box" }
local L, n, step = t:box(), t:n(), t:step()

-- the last frame of a dump (written by tsim or by LAMMPS): box line 1, atoms by id
local function last_frame(path)
  local text = readfile(path) or ""
  local at = 1
  for pos in text:gmatch("()ITEM: TIMESTEP\n") do at = pos end
  local fr = text:sub(at)
  local b1 = fr:match("ITEM: BOX BOUNDS[^\n]*\n([^\n]+)\n")
  local xlo, xhi, xy = (b1 or ""):match("(%S+) (%S+) (%S+)")
  local atoms = {}
  local cols = {}
  local head, body = fr:match("ITEM: ATOMS ([^\n]*)\n(.*)$")
  for c in (head or ""):gmatch("%S+") do cols[#cols + 1] = c end
  for line in (body or ""):gmatch("[^\n]+") do
    if line:match("^ITEM:") then break end
    local v, r = {}, {}
    for x in line:gmatch("%S+") do v[#v + 1] = tonumber(x) end
    for k, c in ipairs(cols) do r[c] = v[k] end
    if r.id then atoms[math.tointeger(r.id)] = r end
  end
  return { xlo = tonumber(xlo), xhi = tonumber(xhi), xy = tonumber(xy), atoms = atoms }
end

-- a data file of the tissue, its box tilted as the last frame (positions: the engine's)
local mine = last_frame(dir .. "/cell.dump")
do
  local p, sp = t:positions(), t:species()
  local s = { "tsim test_lammps_dump\n\n", n, " atoms\n2 atom types\n\n",
              ("0 %.17g xlo xhi\n0 %.17g ylo yhi\n0 %.17g zlo zhi\n%.17g 0 0 xy xz yz\n\nMasses\n\n1 1\n2 1\n\nAtoms # atomic\n\n"):format(L, L, L, mine.xy) }
  for i = 1, n do s[#s + 1] = ("%d %d %.17g %.17g %.17g\n"):format(i, sp[i], p[i].x, p[i].y, p[i].z) end
  writefile(dir .. "/tissue.data", table.concat(s))
end

local function run_lmp(name, setup, dump)
  local inp = dir .. "/in." .. name
  writefile(inp, ([[
units lj
atom_style atomic
boundary p p p
%s
read_dump %s %d x y z box yes %s
write_dump all custom %s/%s.out id type x y z modify sort id format float %%.17g
]]):format(setup, dump, step, name == "replace" and "replace yes" or "add yes", dir, name))
  local ok = os.execute(("%s -in %s -log %s -screen none -echo none > %s 2>&1"):format(
    lmp, q(inp), q(dir .. "/" .. name .. ".log"), q(dir .. "/" .. name .. ".screen")))
  return ok, last_frame(dir .. "/" .. name .. ".out"), (readfile(dir .. "/" .. name .. ".log") or "")
end

local empty_box = ("region box prism 0 %.17g 0 %.17g 0 %.17g 0 0 0\ncreate_box 2 box\nmass * 1"):format(L, L, L)
-- largest |LAMMPS − dump| over the positions, and the count of atoms read
local function compare(got, want)
  local worst, count = 0, 0
  for id, a in pairs(want.atoms) do
    local b = got.atoms[id]
    if b then
      count = count + 1
      for _, c in ipairs{ "x", "y", "z" } do worst = math.max(worst, math.abs(b[c] - a[c])) end
    else
      worst = math.huge
    end
  end
  return worst, count
end

T.ok(mine.xy and math.abs(mine.xy) <= L / 2 and math.abs(mine.xy - (t:offset() - L * math.floor(t:offset() / L + 0.5))) < 1e-9 * L,
     "setup: the dump's tilt is the offset wrapped into [-L/2, L/2)", tostring(mine.xy))
for _, name in ipairs{ "add", "replace" } do
  local ok, got, log = run_lmp(name, name == "add" and empty_box or ("read_data " .. dir .. "/tissue.data"), dir .. "/cell.dump")
  local worst, count = compare(got, mine)
  T.ok(ok and count == n, ("lmp read_dump ... box yes %s yes: %d atoms read"):format(name, n),
       tostring(count) .. " " .. log:sub(-400))
  T.ok(worst <= 1e-9 * L, ("... the positions LAMMPS writes back are the dump's (max |diff| %.3g um)"):format(worst), worst)
  T.ok(got.xy and math.abs(got.xy - mine.xy) <= 1e-12 * L and got.xlo and math.abs(got.xlo - mine.xlo) <= 1e-12 * L
       and math.abs(got.xhi - mine.xhi) <= 1e-12 * L, "... and its box: the same tilt and bounds",
       ("%s %s %s vs %s %s %s"):format(tostring(got.xlo), tostring(got.xhi), tostring(got.xy), mine.xlo, mine.xhi, mine.xy))
  local types = true
  for id, a in pairs(mine.atoms) do types = types and got.atoms[id] and got.atoms[id].type == a.type end
  if name == "replace" then T.ok(types, "... the data file's types kept, matching the dump's (species + 1)") end
end

-- the dump's positions are the engine's, moved by whole multiples of L in x
do
  local p, far = t:positions(), 0
  for i = 1, n do
    local a = mine.atoms[i]
    local k = (a.x - p[i].x) / L
    far = math.max(far, math.abs(k - math.floor(k + 0.5)) * L, math.abs(a.y - p[i].y), math.abs(a.z - p[i].z))
  end
  T.ok(far <= 1e-8 * L, "the dump's positions are t:positions() shifted by lattice vectors (x by whole L)", far)
end

-- wrap = "box": the engine's positions, outside the tilted cell; LAMMPS wraps them
do
  local boxed = last_frame(dir .. "/box.dump")
  local _, got = run_lmp("add_box", empty_box, dir .. "/box.dump")
  local moved = 0
  for id, a in pairs(boxed.atoms) do
    if got.atoms[id] and math.abs(got.atoms[id].x - a.x) > 0.5 * L then moved = moved + 1 end
  end
  T.ok(moved > 0, ("wrap = \"box\": LAMMPS moves %d cells by L into its cell (the default file needs no move)"):format(moved))
end
os.execute("rm -rf " .. q(dir))
T.done()
