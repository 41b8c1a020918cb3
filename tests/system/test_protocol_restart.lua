-- A sequence of protocols killed with SIGKILL (in the middle of the creep, and in
-- the middle of the oscillation) and resumed from its last checkpoint gives results
-- bitwise identical to the uninterrupted run (series, positions, the controller's
-- statistics, the HDF5 output); SIGINT during t:run leaves a valid file marked
-- incomplete.
local T = require "check"
local build = os.getenv("TSIM_TEST_BUILD") or "build"
local dir = T.tmpdir()
local function run(tag, kill) return T.run_scene(build, "tests/fixtures/protocol_restart_scene.lua", dir, tag, kill) end
local ref, ok_ref = run("ref")
T.ok(ok_ref and ref:find("^return"), "uninterrupted sequence completes", ref)
local function series(path, name)
  local f = tsim.h5.open(path)
  local s = f:series(name)
  local info = f:info()
  f:close()
  return s, info
end
-- samples: steady 5, creep 16, oscillate 97, step 12, rest 3; kill in the creep (12)
-- and in the oscillation (70)
for _, case in ipairs{ { "creep", 12 }, { "oscillation", 70 } } do
  local tag = "cut_" .. case[1]
  local _, ok_killed = run(tag, case[2])
  T.ok(not ok_killed, ("killed in the %s (sample %d)"):format(case[1], case[2]))
  local _, info = series(dir .. "/" .. tag .. ".h5", "shear_stress")
  T.ok(info.complete == false or info.complete == 0, "the killed run's file is marked incomplete")
  local res, ok_res = run(tag)
  T.ok(ok_res and res == ref, ("resumed after a kill in the %s: bitwise identical results"):format(case[1]), res:sub(1, 300))
  local a, ia = series(dir .. "/ref.h5", "shear_stress")
  local b, ib = series(dir .. "/" .. tag .. ".h5", "shear_stress")
  local sa, sb = series(dir .. "/ref.h5", "segment"), series(dir .. "/" .. tag .. ".h5", "segment")
  local same = #a.value == #b.value and #sa.value == #sb.value and #a.value == #sa.value
  for k = 1, #a.value do
    same = same and a.value[k] == b.value[k] and a.time[k] == b.time[k] and sa.value[k] == sb.value[k]
  end
  T.ok(same and #a.value == 133, ("resumed file: the same stress and segment series (%d samples)"):format(#b.value))
  T.ok(ia.nframes == ib.nframes and (ib.complete == true or ib.complete == 1), ("resumed file complete with the same %d frames"):format(ib.nframes))
end

-- SIGINT during t:run: a valid file, marked incomplete, with the samples so far
local scene = dir .. "/long.lua"
local f = assert(io.open(scene, "w"))
f:write([[
local t = tsim.tissue{ n = 2000, phi = 0.77, seed = 1 }
t:relax{ max_iter = 300 }
io.stdout:write("started\n"); io.stdout:flush()
t:run(tsim.protocol.oscillate{ amplitude = 0.01, period = 640, cycles = 1e4 }, { output = arg[1], overwrite = true })
]])
f:close()
local h5 = dir .. "/int.h5"
os.execute(("%s/tsim %s %s > %s/int.out 2>&1 & echo $! > %s/pid"):format(build, scene, h5, dir, dir))
local pid = io.open(dir .. "/pid"):read("l")
local started = false
for _ = 1, 300 do
  local o = io.open(dir .. "/int.out")
  local text = o and o:read("a") or ""
  if o then o:close() end
  if text:find("started") then started = true break end
  os.execute("sleep 0.05")
end
os.execute("sleep 0.7")
os.execute("kill -INT " .. pid)
os.execute(("while kill -0 %s 2>/dev/null; do sleep 0.02; done"):format(pid))
local o = io.open(dir .. "/int.out")
local out = o:read("a")
o:close()
T.ok(started and out:find("interrupted"), "SIGINT stops t:run with 'interrupted'", out)
local ok, rd = pcall(tsim.h5.open, h5)
T.ok(ok, "the interrupted run's file opens", tostring(rd))
if ok then
  local info = rd:info()
  local s = rd:series("shear_stress")
  T.ok((info.complete == false or info.complete == 0) and #s.value >= 1,
       ("the interrupted run's file is marked incomplete, %d samples kept"):format(#s.value))
  rd:close()
end
os.execute("rm -rf " .. dir)
T.done()
