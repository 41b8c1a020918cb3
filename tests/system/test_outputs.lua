-- test_outputs — no file is lost (docs/output.md, "No file is lost"): every kind of
-- output a user names (H5MD `output`, its XDMF sidecar, `xyz`, `dump`, `checkpoint`,
-- the rheometer's `tables`, tsim.h5.create) is refused when it exists unless
-- overwrite = true, before any work starts (the tissue's step count and the file's
-- bytes are unchanged); overwrite = true replaces it; tsim.check_output and
-- tsim.prepare{ outputs } check ahead; a run killed with SIGKILL leaves an XDMF sidecar
-- that opens every frame it names.
local T = require "check"
local readfile, writefile, q = T.readfile, T.writefile, T.q
local build = os.getenv("TSIM_TEST_BUILD") or "build"
local dir = os.tmpname()
os.remove(dir)
os.execute("mkdir -p " .. q(dir))
local function p(name) return dir .. "/" .. name end
local SENTINEL = "someone's data, not tsim's\n"

local t = tsim.tissue{ n = 40, phi = 0.75, seed = 2 }
t:relax{ max_iter = 300 }
local base = { rate = 1e-4, strain = 0.02, dt = 20, every = 0.01 }
local function with(extra)
  local o = {}
  for k, v in pairs(base) do o[k] = v end
  for k, v in pairs(extra) do o[k] = v end
  return o
end

-- one output kind: the file exists; the call is refused before any step, the file is
-- kept byte for byte; with overwrite = true it is replaced
local function walk(kind, file, call, extra_check)
  writefile(file, SENTINEL)
  local step0 = t:step()
  local ok, err = pcall(call, false)
  T.ok(not ok and tostring(err):find("' exists (field '", 1, true) and tostring(err):find("; give overwrite = true to replace it)", 1, true)
       and tostring(err):find(file, 1, true), kind .. ": an existing file is refused, naming it", tostring(err))
  T.ok(readfile(file) == SENTINEL and t:step() == step0, kind .. ": ... before any work (file kept, no step taken)")
  local ok2, err2 = pcall(call, true)
  T.ok(ok2 and readfile(file) ~= SENTINEL, kind .. ": overwrite = true replaces it", tostring(err2))
  if extra_check then extra_check() end
end

walk("t:shear output", p("s.h5"), function(ow) return t:shear(with{ output = p("s.h5"), overwrite = ow }) end)
walk("t:shear xyz", p("s.xyz"), function(ow) return t:shear(with{ xyz = p("s.xyz"), frames = 1, overwrite = ow }) end)
walk("t:shear dump", p("s.dump"), function(ow) return t:shear(with{ dump = p("s.dump"), frames = 1, overwrite = ow }) end)
walk("t:shear's XDMF sidecar", p("x.xdmf"), function(ow) return t:shear(with{ output = p("x.h5"), frames = 1, overwrite = ow }) end,
     function()
       local x = readfile(p("x.xdmf")) or ""
       T.ok(x:find("</Xdmf>\n$") and select(2, x:gsub("<Grid Name=\"frame", "")) == 3,
            "... the new sidecar names the run's 3 frames", x:sub(1, 200))
     end)
os.remove(p("x.h5"))
writefile(p("x.xdmf"), SENTINEL)
local okx = pcall(function() return t:shear(with{ output = p("x.h5") }) end)
T.ok(okx and readfile(p("x.xdmf")) == SENTINEL, "without frames there is no sidecar: an existing x.xdmf is left alone")
okx = pcall(function() return t:shear(with{ output = p("x.h5"), overwrite = true }) end)
T.ok(okx and readfile(p("x.xdmf")) == nil, "overwrite = true without frames: the replaced file's stale sidecar is removed")
walk("t:shear checkpoint", p("s.ckpt"), function(ow) return t:shear(with{ checkpoint = p("s.ckpt"), checkpoint_every = 1, overwrite = ow }) end)
walk("t:run xyz", p("r.xyz"), function(ow)
  return t:run(tsim.protocol.rest{ time = 200 }, { dt = 20, every = 100, xyz = p("r.xyz"), frames = 1, overwrite = ow })
end)
walk("t:age dump", p("a.dump"), function(ow) return t:age{ time = 200, dt = 20, dump = p("a.dump"), frames = 1, overwrite = ow } end,
     function()
       local d = readfile(p("a.dump")) or ""
       T.ok(select(2, d:gsub("ITEM: TIMESTEP\n", "")) == 11, "t:age{ dump, frames = 1 } (no every): a frame at each of the 11 samples of 10 steps",
            select(2, d:gsub("ITEM: TIMESTEP\n", "")))
     end)
walk("t:age xyz", p("a.xyz"), function(ow) return t:age{ time = 200, dt = 20, every = 100, xyz = p("a.xyz"), frames = 1, overwrite = ow } end,
     function()
       local x = readfile(p("a.xyz")) or ""
       T.ok(select(2, x:gsub("Lattice=", "")) == 3, "t:age{ xyz, every = 100, frames = 1 }: 3 frames")
     end)

-- the rheometer's tables: refused before build() runs even once
do
  local built = 0
  local function build_t(seed) built = built + 1; local u = tsim.tissue{ n = 30, phi = 0.7, seed = seed }; u:relax{ max_iter = 100 }; return u end
  writefile(p("tab.h5"), SENTINEL)
  local ok, err = pcall(tsim.rheometer.flow_curve, { build = build_t, rates = { 1e-4 }, strain = 0.01, replicas = 1, workers = 1,
                                                     quiet = true, tables = p("tab.h5") })
  T.ok(not ok and tostring(err):find("field 'tables'", 1, true) and tostring(err):find("exists", 1, true) and built == 0
       and readfile(p("tab.h5")) == SENTINEL, "rheometer tables: an existing file refused before any replica runs", tostring(err))
end

-- tsim.h5.create, and its sidecar in C: created exclusively unless overwrite
do
  writefile(p("c.h5"), SENTINEL)
  local ok, err = pcall(tsim.h5.create, { path = p("c.h5") })
  T.ok(not ok and tostring(err):find("already exists", 1, true) and readfile(p("c.h5")) == SENTINEL, "tsim.h5.create refuses an existing file", tostring(err))
  writefile(p("d.xdmf"), SENTINEL)
  local f = tsim.h5.create{ path = p("d.h5") }
  local okf, errf = pcall(function()
    f:frame{ step = 0, time = 0, positions = t:positions(), box = t:box() }
    f:flush()
  end)
  T.ok(not okf and tostring(errf):find("d.xdmf' exists", 1, true) and readfile(p("d.xdmf")) == SENTINEL,
       "tsim.h5.create (C writer): the first flush with frames refuses an existing sidecar", tostring(errf))
  pcall(f.close, f)
end

-- two outputs of a run with the same path
do
  local ok, err = pcall(function() return t:shear(with{ xyz = p("same"), dump = p("same"), frames = 1 }) end)
  T.ok(not ok and tostring(err):find("fields 'xyz' and 'dump' name the same file", 1, true), "xyz = dump: refused", tostring(err))
end

-- checking ahead: tsim.check_output{ run options } and tsim.prepare{ outputs }
do
  writefile(p("later.xyz"), SENTINEL)
  local ok, err = pcall(tsim.check_output, { output = p("later.h5"), xyz = p("later.xyz"), frames = 1 })
  T.ok(not ok and tostring(err):find("tsim.check_output: output '" .. p("later.xyz") .. "' exists (field 'xyz';", 1, true),
       "tsim.check_output{ output, xyz, frames }: names the field of the existing file", tostring(err))
  writefile(p("later.xdmf"), SENTINEL)
  ok, err = pcall(tsim.check_output, { output = p("later.h5"), frames = 2 })
  T.ok(not ok and tostring(err):find("XDMF sidecar", 1, true), "tsim.check_output{ output, frames }: checks the sidecar too", tostring(err))
  T.ok(pcall(tsim.check_output, { output = p("later.h5") }), "... and not without frames (no sidecar then)")
  local t0 = tsim.clock()
  ok, err = pcall(tsim.prepare, { n = 2000, age = 1e6, outputs = { xyz = p("later.xyz"), frames = 1 } })
  T.ok(not ok and tostring(err):find("exists", 1, true) and tsim.clock() - t0 < 1,
       ("tsim.prepare{ outputs }: refused before the preparation (%.3f s)"):format(tsim.clock() - t0), tostring(err))
  ok, err = pcall(tsim.check_output, { p("later.xyz") })
  T.ok(not ok and tostring(err):find("(field '[1]';", 1, true), "tsim.check_output{ path, ... }: the array part too", tostring(err))
  ok, err = pcall(tsim.check_output, { outptu = "x" })
  T.ok(not ok and tostring(err):find("unknown field 'outptu'", 1, true), "tsim.check_output: unknown fields refused", tostring(err))
end

-- SIGKILL mid-run: the sidecar is a whole document naming only flushed frames
do
  local scene = p("long.lua")
  writefile(scene, [[
local t = tsim.tissue{ n = 300, phi = 0.77, seed = 1 }
t:relax{ max_iter = 200 }
t:shear{ rate = 1e-5, strain = 50, dt = 10, every = 0.0005, frames = 1, output = arg[1] }
]])
  local h5 = p("killed.h5")
  os.execute(("%s/tsim %s %s > /dev/null 2>&1 & echo $! > %s"):format(build, q(scene), q(h5), q(p("pid"))))
  local pid = (readfile(p("pid")) or ""):match("%d+")
  for _ = 1, 300 do
    local x = readfile(p("killed.xdmf")) or ""
    if select(2, x:gsub("<Grid Name=\"frame", "")) >= 3 then break end
    os.execute("sleep 0.05")
  end
  os.execute("kill -KILL " .. pid .. "; while kill -0 " .. pid .. " 2>/dev/null; do sleep 0.02; done")
  local check = p("sidecar.py")
  writefile(check, [[
import sys, xml.etree.ElementTree as ET, h5py
root = ET.parse(sys.argv[1]).getroot()
grids = root.findall(".//Grid[@GridType='Uniform']")
with h5py.File(sys.argv[2], "r") as f:
    nf = min(f["particles/cells/position/" + k].shape[0] for k in ("step", "time", "value"))
    for g in grids:
        for item in g.iter("DataItem"):
            path = item.text.split(":", 1)[1]
            d = f[path][()]
            assert d.shape[0] > 0, path
print(len(grids), nf)
]])
  local out = io.popen(("/usr/bin/python3 %s %s %s 2>&1"):format(q(check), q(p("killed.xdmf")), q(h5))):read("a")
  local ng, nf = out:match("^(%d+) (%d+)")
  ng, nf = tonumber(ng), tonumber(nf)
  T.ok(ng and ng >= 3 and ng <= nf, ("SIGKILL: the sidecar parses and every one of its %s frames reads from the file (%s frames flushed)"):format(
       tostring(ng), tostring(nf)), out)
end
os.execute("rm -rf " .. q(dir))
T.done()
