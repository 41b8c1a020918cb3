-- test_viewers — the files tsim writes, opened by the tools users have: the H5MD file
-- through python/tsim_h5.py (numpy, and MDAnalysis), the extended XYZ through ASE, the
-- LAMMPS dump through MDAnalysis and ASE (tests/system/test_viewers_check.py).  Each
-- tool's positions, tilted box (its own distance search finds t:contacts() contacts),
-- types, radii and times are compared with the values tsim prints here (ref.txt).
-- ParaView (both XDMF readers) is `make test-viewers` (tests/system/test_viewers_paraview.py).
local T = require "check"
local function run(cmd)
  local p = io.popen(cmd .. " 2>&1", "r")
  local s = p:read("a")
  local ok, _, code = p:close()
  return s, ok and 0 or code
end
local TMP = run("mktemp -d"):gsub("\n$", "")
local function tmp(n) return TMP .. "/" .. n end

local A = tsim.celltype{ name = "normal", E = 1e-3, nu = 0.5, mu = 0.045, eta = 0.005, eta_spread = 0 }
local B = A:with{ name = "stiff", E = 5e-3 }
local t = tsim.tissue{ n = 60, phi = 0.8, radius = 4.5, polydispersity = 0.1, type = A, seed = 3 }
t:assign(B, tsim.geometry.sphere{ radius = 7 })
t:relax()
local t2 = t:clone() -- the same run again, for the dump without ITEM: UNITS/TIME (MDAnalysis)
-- strain 0.7: the offset passes L/2, so the written tilt wraps and cells carry y-images
local r = t:shear{ rate = 1e-4, strain = 0.7, dt = 20, every = 0.1, frames = 1, output = tmp("run.h5"),
                   xyz = tmp("frames.xyz"), dump = tmp("frames.dump"), author = "Test Author" }
T.ok(#r.strain == 8, "shear wrote 8 samples (frames)", #r.strain)
t2:shear{ rate = 1e-4, strain = 0.7, dt = 20, every = 0.1, frames = 1, dump = tmp("plain.dump"), dump_time = false }
local p1, p2 = t:positions(), t2:positions()
local same2 = true
for i = 1, t:n() do same2 = same2 and p1[i].x == p2[i].x and p1[i].y == p2[i].y and p1[i].z == p2[i].z end
T.ok(same2, "the clone's run (dump_time = false) ends bitwise where the first did")

-- what tsim says of the last frame (= the end state)
local f = assert(io.open(tmp("ref.txt"), "w"))
local function put(k, ...)
  local v = { ... }
  for i = 1, #v do v[i] = type(v[i]) == "number" and ("%.17g"):format(v[i]) or tostring(v[i]) end
  f:write(k, " ", table.concat(v, " "), "\n")
end
put("n", t:n()); put("nframes", #r.strain); put("box", t:box()); put("offset", t:offset())
put("strain", t:strain()); put("time", t:time()); put("step", t:step()); put("contacts", t:contacts())
put("shear_stress", r.stress[#r.stress])
for k, ct in ipairs(t:types()) do put("type", k - 1, ct.name) end
local pos, un, rad, sp = t:positions(), t:unwrapped(), t:radii(), t:species()
for i = 1, t:n() do
  put("cell", sp[i] - 1, rad[i], pos[i].x, pos[i].y, pos[i].z, un[i].x, un[i].y, un[i].z)
end
for k = 1, #r.time do put("frame_time", r.time[k]) end
f:close()

local out, code = run(("PYTHONPATH=python PYTHONWARNINGS=ignore /usr/bin/python3 -W ignore tests/system/test_viewers_check.py %q"):format(TMP))
io.write(out)
T.ok(code == 0, "python checks ran", "exit " .. tostring(code))
T.ok(out:find("ok - ", 1, true), "python checks printed results")

-- tsim's own reader: the new layout reads back the engine's images
local rd <close> = tsim.h5.open(tmp("run.h5"))
local fr = rd:frame(rd:info().nframes)
local im = t:images()
local same = true
for i = 1, t:n() do
  if fr.image[i].x ~= im[i].x or fr.image[i].y ~= im[i].y or fr.image[i].z ~= im[i].z then same = false end
end
T.ok(same, "tsim.h5.open gives back t:images() of the last frame (layout 2 stores them against the tilt)")
T.ok(rd:info().layout == 2, "layout_version 2")
local pt = rd:particles()
T.ok(pt.names[1] == "normal" and pt.names[2] == "stiff", "r:particles().names from the species enumeration")

-- the old layout (tests/fixtures/layout1.h5, written by the engine before layout 2)
local old <close> = tsim.h5.open("tests/fixtures/layout1.h5")
local oi = old:info()
T.ok(oi.layout == 1 and oi.nframes == 4 and oi.n == 40, "layout-1 fixture opens: 4 frames of 40 cells")
local op = old:particles()
T.ok(op.names[1] == "normal" and op.names[2] == "stiff", "layout-1 type names from /parameters/types")
local of = old:frame(4)
T.ok(math.abs(of.box - 28.057765678) < 1e-6 and of.image ~= nil, "layout-1 frame: box edge from the vector edges")
run("rm -rf " .. TMP)
T.done()
