-- test_io — the Lua binding of the H5MD writer/reader and the frame export:
-- tsim.h5.create / tsim.h5.open, tsim.write_xyz / tsim.write_dump, their errors, the
-- complete marker through close/__gc/__close, and scripts/check_h5md.py and
-- scripts/plot_stress.py run on a file written here.
local T = require "check"
local tsim = rawget(_G, "tsim") or require "tsim"

local readfile, q, run = T.readfile, T.q, T.capture
local TMP = run("mktemp -d"):gsub("\n$", "")
T.ok(TMP ~= "", "setup: a temporary folder")
local function tmp(name) return TMP .. "/" .. name end

-- test data: 4 cells, two frames, with image counts
local N = 4
local species, radius = {}, {}
local P0, P1, I1 = {}, {}, {}
for i = 1, N do
  species[i] = (i - 1) % 2
  radius[i] = 4.5 + 0.1 * i + 1 / 3e6
  P0[i] = { x = 1.1 * i, y = 2.2 * i + 1 / 7, z = 3.3 + i / 3 }
  P1[i] = { P0[i].x + 1 / 3, P0[i].y, P0[i].z - 1e-9 }
  I1[i] = { x = 0, y = (i == 2) and -1 or 0, z = (i == 3) and 2 or 0 }
end
local L, gamma1 = 20.0, 1e-3 / 3

------------------------------------------------------------------------------------
-- writing
local path = tmp("run.h5")
local f = tsim.h5.create { path = path, overwrite = false }
T.ok(tostring(f):find("tsim.H5File", 1, true) and getmetatable(f).__name == "tsim.H5File",
  "create returns a tsim.H5File")
T.ok(f:param("phi", 0.77) == f, "param returns the file (chainable)")
f:param("seed", 1234567890123)
f:param("integrator", "euler")
f:param("types/A/E", 1e-3, "MPa")
f:param("abp", false)
f:param("label", "lua test run")
f:particles { species = species, radius = radius, box = L }
f:frame { step = 0, time = 0, positions = P0, image = { { 0, 0, 0 }, { 0, 0, 0 }, { 0, 0, 0 }, { 0, 0, 0 } },
          box = L, offset = 0, strain = 0 }
f:frame { step = 10, time = 100, positions = P1, image = I1, box = L, offset = gamma1 * L, strain = gamma1 }
T.ok(f:nframes() == 2, "two frames written")
for k = 0, 4 do
  f:series("shear_stress", "Pa", 10 * k, 100 * k, 50 * k / 3)
  f:series("strain", "1", 10 * k, 100 * k, k * gamma1)
end
f:series("stress", "Pa", 0, 0, { 1, 1, 1.5, -2, 0, 0 }) -- xx yy zz xy xz yz, as the Lua layer writes
f:dataset("/tsim/analysis/d2min", "um^2", { 0.5, 0.25, 0.125 })
f:dataset("/tsim/analysis/J", "1", { { 1, 0.1, 0 }, { 0, 1, 0 }, { 0, 0, 1 } })
f:flush()

-- misuse raises, naming the function and the problem
T.raises(function() f:frame { step = 20, time = 200, positions = { P0[1] }, box = L } end,
  { "tsim.H5File:frame", "n = 1", "4 cells" }, "frame with another n raises")
T.raises(function() f:frame { step = 20, time = 200, positions = P0, box = L, offst = 1 } end,
  { "tsim.H5File:frame", "did you mean 'offset'" }, "unknown frame field names the near miss")
T.raises(function() f:frame { step = 20, time = 200, positions = { { x = 1, y = 2 } }, box = L } end,
  { "tsim.H5File:frame", "has no z" }, "2-D point raises")
T.raises(function() f:frame { step = 20, time = 200, positions = P0, box = 0 } end,
  { "tsim.H5File:frame", "field 'box'" }, "box = 0 raises")
T.raises(function() f:frame { step = 20, time = 200, positions = P0, box = L } end,
  { "tsim.H5File:frame", "image counts are required" }, "frame without image after frames with image raises")
T.raises(function() f:frame { step = 20, time = 200, positions = P0, image = { { 0.5, 0, 0 }, {}, {}, {} }, box = L } end,
  { "tsim.H5File:frame", "field 'image'" }, "non-integer image raises")
T.raises(function() f:series("stress", "Pa", 1, 1, { 1, 2 }) end,
  { "tsim.H5File:series", "6 components", "got 2" }, "series component mismatch raises")
T.raises(function() f:series("shear_stress", "MPa", 1, 1, 2) end,
  { "tsim.H5File:series", "unit \"Pa\"" }, "series unit mismatch raises")
T.raises(function() f:series("shear_stress", "Pa", 1.5, 1, 2) end,
  { "tsim.H5File:series", "step", "integer" }, "non-integer step raises")
T.raises(function() f:series("shear_stress", "Pa", 1, 1, "x") end,
  { "tsim.H5File:series", "value" }, "string value raises")
T.raises(function() f:param("x", 1, "µm") end, { "tsim.H5File:param", "\"um\"" }, "non-ASCII unit raises")
T.raises(function() f:param("bad key", 1) end, { "tsim.H5File:param", "key" }, "bad key raises")
T.raises(function() f:param("x", {}) end, { "tsim.H5File:param", "number, string or boolean" }, "table value raises")
T.raises(function() f:dataset("/elsewhere/x", "1", { 1 }) end, { "tsim.H5File:dataset", "/tsim/" },
  "dataset outside /tsim raises")
T.raises(function() f:dataset("/tsim/x", "1", { { 1, 2 }, { 3 } }) end, { "tsim.H5File:dataset", "row 2" },
  "ragged rows raise")
T.raises(function() f:particles { species = species, radius = radius, box = L } end,
  { "tsim.H5File:particles", "already" }, "particles twice raises")
T.raises(function() f.frame(nil, {}) end, { "tsim.H5File" }, "method without a file raises")

T.ok(f:close { complete = true } == true, "close{complete = true}")
T.ok(f:close { complete = true } == true and not f:isopen(), "close twice is a no-op")
T.raises(function() f:frame { step = 1, time = 1, positions = P0, box = L } end,
  { "tsim.H5File:frame", "is closed", path }, "writing to a closed file raises naming it")

------------------------------------------------------------------------------------
-- failures of the world raise with function, path and cause
T.raises(function() tsim.h5.create { path = path } end,
  { "tsim.h5.create", path, "already exists", "overwrite = true" }, "existing file without overwrite raises")
T.raises(function() tsim.h5.create { path = "/nonexistent-tsim-dir/run.h5", overwrite = true } end,
  { "tsim.h5.create", "/nonexistent-tsim-dir/run.h5", "No such file or directory" }, "unwritable path raises")
T.raises(function() tsim.h5.create { path = path, overwrit = true } end,
  { "tsim.h5.create", "did you mean 'overwrite'" }, "misspelt option raises")
T.raises(function() tsim.h5.open(tmp("missing.h5")) end, { "tsim.h5.open", "missing.h5" },
  "opening a missing file raises")

------------------------------------------------------------------------------------
-- reading back
local r = tsim.h5.open(path)
local info = r:info()
T.ok(info.complete == true and info.nframes == 2 and info.n == N and info.has_image, "info: complete, 2 frames, image")
T.ok(info.version == tsim.version or tsim.version == nil, "info: version matches tsim.version",
  tostring(info.version) .. " vs " .. tostring(tsim.version))
local fr = r:frame(2)
local same = fr.step == 10 and fr.time == 100 and fr.box == L and fr.offset == gamma1 * L and fr.strain == gamma1
for i = 1, N do
  same = same and fr.positions[i].x == P1[i][1] and fr.positions[i].y == P1[i][2] and fr.positions[i].z == P1[i][3]
  same = same and fr.image[i].y == I1[i].y and fr.image[i].z == I1[i].z
end
T.ok(same, "frame 2 reads back exactly (positions, image, offset, strain)")
T.raises(function() r:frame(3) end, { "tsim.H5Reader:frame", "out of range" }, "frame 3 out of range raises")
local pt = r:particles()
local okp = #pt.species == N
for i = 1, N do okp = okp and pt.species[i] == species[i] and pt.radius[i] == radius[i] end
T.ok(okp and pt.box == L, "particles read back exactly")
local s = r:series("shear_stress")
T.ok(#s.value == 5 and s.value[4] == 50 * 3 / 3 and s.step[5] == 40 and s.time[2] == 100 and s.unit == "Pa",
  "scalar series reads back")
local sv = r:series("stress")
T.ok(sv.ncomp == 6 and sv.value[1][4] == -2 and sv.value[1][3] == 1.5, "vector series reads back")
local v, u = r:param("types/A/E")
T.ok(v == 1e-3 and u == "MPa", "nested parameter with unit")
T.ok(r:param("seed") == 1234567890123 and math.type(r:param("seed")) == "integer", "integer parameter exact")
T.ok(r:param("integrator") == "euler" and r:param("abp") == "false", "string and boolean parameters")
T.raises(function() r:param("nope") end, { "tsim.H5Reader:param", "no parameter" }, "missing parameter raises")
r:close()
T.ok(r:close() == true, "reader close twice is a no-op")

------------------------------------------------------------------------------------
-- complete = false unless asked: __gc, __close, plain close, an error in scope
local function complete_of(p)
  local rr = tsim.h5.open(p)
  local c = rr:info().complete
  rr:close()
  return c
end
do
  local g = tsim.h5.create { path = tmp("gc.h5") }
  g:param("x", 1)
  g = nil
end
collectgarbage()
collectgarbage()
T.ok(complete_of(tmp("gc.h5")) == false, "__gc closes as incomplete")
do
  local c <close> = tsim.h5.create { path = tmp("close.h5") }
  c:param("x", 1)
end
T.ok(complete_of(tmp("close.h5")) == false, "__close closes as incomplete")
do
  local c <close> = tsim.h5.create { path = tmp("close2.h5") }
  c:close { complete = true }
end
T.ok(complete_of(tmp("close2.h5")) == true, "__close after close{complete=true} keeps it complete")
local okerr = pcall(function()
  local c <close> = tsim.h5.create { path = tmp("err.h5") }
  c:series("x", "Pa", 0, 0, 1)
  error("boom")
end)
T.ok(not okerr and complete_of(tmp("err.h5")) == false, "an error in scope leaves the file readable and incomplete")
local p = tsim.h5.create { path = tmp("plain.h5") }
p:close()
T.ok(complete_of(tmp("plain.h5")) == false, "close() without complete = true is incomplete")
local ow = tsim.h5.create { path = tmp("plain.h5"), overwrite = true }
ow:close(true)
T.ok(complete_of(tmp("plain.h5")) == true, "overwrite = true replaces; close(true) completes")

------------------------------------------------------------------------------------
-- frame export
local xyz = tmp("frames.xyz")
tsim.write_xyz { path = xyz, positions = P0, species = species, radius = radius, box = L, offset = 0.75 * L,
                 step = 3, time = 30 }
tsim.write_xyz { path = xyz, positions = P1, species = species, radius = radius, box = L, offset = 0.1 * L,
                 step = 4, time = 40, append = true }
local text = readfile(xyz) or ""
local nlines = select(2, text:gsub("\n", ""))
T.ok(nlines == 2 * (N + 2), "xyz: two frames appended", nlines)
T.ok(text:find('Lattice="20 0 0 -5 20 0 0 0 20"', 1, true) ~= nil, "xyz: Lees-Edwards tilt wrapped to [-L/2, L/2)")
T.ok(text:find("Properties=type:S:1:pos:R:3:radius:R:1:type_id:I:1", 1, true) ~= nil, "xyz: properties line")
T.ok(text:find("\ntype1 ", 1, true) and text:find("\ntype0 ", 1, true), "xyz: type names default to type<k>")
tsim.write_xyz { path = xyz, positions = P0, species = species, radius = radius, box = L, names = { "normal", "stiff" } }
T.ok((readfile(xyz) or ""):find("\nstiff ", 1, true), "xyz: names = {...} name the types")
local dump = tmp("frames.dump")
tsim.write_dump { path = dump, positions = P0, species = species, box = L, offset = 2, step = 7 }
local dt = readfile(dump) or ""
T.ok(dt:find("^ITEM: UNITS\nlength:um time:s\nITEM: TIME\n0\nITEM: TIMESTEP\n7\n") and dt:find("ITEM: BOX BOUNDS xy xz yz pp pp pp\n0 22 2\n", 1, true)
  and dt:find("ITEM: ATOMS id type x y z\n1 1 ", 1, true), "dump: timestep, triclinic bounds, atoms")
tsim.write_dump { path = dump, positions = { { 0.5, 19, 1 } }, box = L, offset = 2, step = 1, dump_time = false }
dt = readfile(dump) or ""
T.ok(dt:find("^ITEM: TIMESTEP\n1\n") and dt:find("\n1 1 20.5 19 1\n", 1, true),
     "dump_time = false: no UNITS/TIME; (0.5, 19) left of the cell tilted by 2 is written at x + L", dt)
tsim.write_dump { path = dump, positions = { { 0.5, 19, 1 } }, box = L, offset = 2, wrap = "box" }
T.ok((readfile(dump) or ""):find("\n1 1 0.5 19 1\n", 1, true), "wrap = \"box\": the position as given")
T.raises(function() tsim.write_dump { path = dump, positions = P0, box = L, wrap = "tilted" } end,
  { "tsim.write_dump", "field 'wrap'", "\"cell\" or \"box\"" }, "wrap must be cell or box")
T.raises(function() tsim.write_xyz { path = xyz, positions = P0, box = L, dump_time = false } end,
  { "tsim.write_xyz", "dump_time" }, "dump_time is for the dump only")
T.raises(function() tsim.write_xyz { path = "/nonexistent-tsim-dir/a.xyz", positions = P0, box = L } end,
  { "tsim.write_xyz", "/nonexistent-tsim-dir/a.xyz", "No such file" }, "xyz to an unwritable path raises")
T.raises(function() tsim.write_dump { path = dump, positions = P0, species = { 0 }, box = L } end,
  { "tsim.write_dump", "species" }, "species length mismatch raises")
T.raises(function() tsim.write_xyz { path = xyz, positions = P0 } end, { "tsim.write_xyz", "field 'box'" },
  "missing box raises")

------------------------------------------------------------------------------------
-- the validator and the plot script on the file written above
local PY = "/usr/bin/python3"
local has_h5py = os.execute(PY .. " -c 'import h5py' >/dev/null 2>&1")
if not has_h5py then
  print("ok - check_h5md.py accepts the file # SKIP (required) " .. PY .. " lacks h5py")
  print("ok - check_h5md.py reports an incomplete file # SKIP (required) " .. PY .. " lacks h5py")
  for _, name in ipairs { "writes a PNG", "plots -xy of a 6-component stress series", "explains a file without stress" } do
    print("ok - plot_stress.py " .. name .. " # SKIP (required) " .. PY .. " lacks h5py")
  end
else
  local okv = os.execute(PY .. " scripts/check_h5md.py " .. q(path) .. " >" .. q(tmp("v.out")) .. " 2>&1")
  T.ok(okv, "check_h5md.py accepts the file", readfile(tmp("v.out")))
  local badv = os.execute(PY .. " scripts/check_h5md.py " .. q(tmp("gc.h5")) .. " >" .. q(tmp("v2.out")) .. " 2>&1")
  T.ok(not badv and (readfile(tmp("v2.out")) or ""):find("incomplete", 1, true),
    "check_h5md.py reports an incomplete file", readfile(tmp("v2.out")))
  local png = tmp("stress.png")
  local has_mpl = os.execute(PY .. " -c 'import matplotlib' >/dev/null 2>&1")
  if has_mpl then
    local okp2 = os.execute(PY .. " scripts/plot_stress.py " .. q(path) .. " " .. q(path)
      .. " --label a --label b --mean --out " .. q(png) .. " >" .. q(tmp("p.out")) .. " 2>&1")
    local head = (readfile(png) or ""):sub(1, 8)
    T.ok(okp2 and head == "\137PNG\r\n\26\n", "plot_stress.py writes a PNG", readfile(tmp("p.out")))
    os.remove(png)
    local okp3 = os.execute(PY .. " scripts/plot_stress.py " .. q(path) .. " --series stress --out " .. q(png)
      .. " >" .. q(tmp("p.out")) .. " 2>&1")
    T.ok(okp3 and readfile(png), "plot_stress.py plots -xy of a 6-component stress series", readfile(tmp("p.out")))
    local okp4 = os.execute(PY .. " scripts/plot_stress.py " .. q(tmp("gc.h5")) .. " --out " .. q(png)
      .. " >" .. q(tmp("p.out")) .. " 2>&1")
    T.ok(not okp4 and (readfile(tmp("p.out")) or ""):find("no /observables", 1, true),
      "plot_stress.py explains a file without stress", readfile(tmp("p.out")))
  else
    for _, name in ipairs { "writes a PNG", "plots -xy of a 6-component stress series", "explains a file without stress" } do
      print("ok - plot_stress.py " .. name .. " # SKIP (required) no matplotlib")
    end
  end
end

------------------------------------------------------------------------------------
-- layout 2 options: author, xdmf, f:meta, names; provenance of a tissue
do
  local p = tmp("opts.h5")
  local g = tsim.h5.create { path = p, author = "Ada", xdmf = "none" }
  T.ok(g:meta("provenance/note", "hello") == g and g:meta("provenance/x", 1.5, "um") == g, "f:meta writes under /tsim")
  g:particles { species = { 0, 1 }, radius = { 4, 5 }, box = 20, names = { "a", "b" } }
  g:frame { step = 0, time = 0, positions = { { 1, 2, 3 }, { 4, 5, 6 } }, box = 20 }
  g:close { complete = true }
  T.ok(readfile(tmp("opts.xdmf")) == nil, "xdmf = \"none\": no sidecar")
  local out = run(("h5dump -a /h5md/author/name %s; h5dump -d /tsim/provenance/x %s"):format(q(p), q(p)))
  T.ok(out:find('"Ada"', 1, true) and out:find("1.5", 1, true), "author and meta stored", out)
  local rr <close> = tsim.h5.open(p)
  T.ok(rr:particles().names[2] == "b", "names read back")
  local ok1, e1 = pcall(tsim.h5.create, { path = tmp("bad.h5"), xdmf = "sideways" })
  T.ok(not ok1 and tostring(e1):find("field 'xdmf' must be", 1, true), "bad xdmf mode rejected", e1)
  local ok2, e2 = pcall(g.particles, tsim.h5.create { path = tmp("bad2.h5") },
                        { species = { 0 }, box = 20, names = { 1 } })
  T.ok(not ok2 and tostring(e2):find("field 'names'[1] must be a string", 1, true), "names must be strings", e2)
end
do
  local t = tsim.tissue { n = 30, phi = 0.7, radius = 4.5, polydispersity = 0.1, seed = 2 }
  t:relax { max_iter = 300 }
  t:age { steps = 2, dt = 10 }
  local st = tsim.provenance(t)
  T.ok(#st == 3 and st[1].kind == "tissue" and st[2].kind == "relax" and st[3].kind == "age",
    "tsim.provenance: tissue, relax, age", #st)
  T.ok(st[1].asked_polydispersity == 0.1 and st[1].mean_radius > 0 and st[2].asked_max_iter == 300 and
       st[2].iterations ~= nil and st[3].duration == 20, "provenance records settings and results")
end
os.execute("rm -rf " .. q(TMP))
T.done()
