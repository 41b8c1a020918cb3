-- A shear killed with SIGKILL and restarted from its last checkpoint gives results
-- bitwise identical to the uninterrupted run: stress series, final positions, and
-- the HDF5 output (series and frames).
local T = require "check"
local build = os.getenv("TSIM_TEST_BUILD") or "build"
local dir = T.tmpdir()
local function run(tag, kill) return T.run_scene(build, "tests/fixtures/restart_scene.lua", dir, tag, kill) end
local ref, ok_ref = run("ref")
T.ok(ok_ref and ref:find("^return"), "uninterrupted run completes", ref)
local _, ok_killed, code = run("cut", 30) -- after frame 8 (sample 29), past the checkpoint of sample 26 (7 frames): the resume trims the XYZ and dump
T.ok(not ok_killed, "the victim run was killed (status " .. tostring(code) .. ")")
local f = io.open(dir .. "/cut.ckpt", "rb")
T.ok(f ~= nil, "the killed run left a checkpoint")
if f then f:close() end
local info = tsim.h5.open(dir .. "/cut.h5"):info()
T.ok(info.complete == false or info.complete == 0, "the killed run's file is marked incomplete")
local res, ok_res = run("cut")
T.ok(ok_res and res == ref, "restarted run prints bitwise identical stress, strain and positions", res:sub(1, 200))
local a, b = tsim.h5.open(dir .. "/ref.h5"), tsim.h5.open(dir .. "/cut.h5")
local sa, sb = a:series("shear_stress"), b:series("shear_stress")
local same = #sa.value == #sb.value
for k = 1, #sa.value do if sa.value[k] ~= sb.value[k] or sa.step[k] ~= sb.step[k] then same = false end end
T.ok(same and #sa.value == 41, "restarted file has the same shear-stress series (" .. #sb.value .. " samples)")
local ia, ib = a:info(), b:info()
T.ok(ia.nframes == ib.nframes and ia.nframes == 11, "restarted file has the same number of frames (" .. ib.nframes .. ")")
local fa, fb = a:frame(ia.nframes), b:frame(ib.nframes)
local same_frame = true
for i = 1, #fa.positions do
  if fa.positions[i].x ~= fb.positions[i].x or fa.positions[i].y ~= fb.positions[i].y then same_frame = false end
end
T.ok(same_frame and fa.step == fb.step, "restarted file's last frame is bitwise identical")
local fa3, fb3 = a:frame(3), b:frame(3)
T.ok(fa3.positions[5].z == fb3.positions[5].z and fa3.step == fb3.step, "frames from before the kill were carried over")
T.ok(ib.complete == true or ib.complete == 1, "restarted file is marked complete")
local function slurp(p) local f = io.open(p, "rb"); local s = f and f:read("a"); if f then f:close() end; return s end
local xa, xb = slurp(dir .. "/ref.h5.xyz"), slurp(dir .. "/cut.h5.xyz")
T.ok(xa and xa == xb, "restarted XYZ frame file is byte-identical to the uninterrupted one")
local da, db = slurp(dir .. "/ref.h5.dump"), slurp(dir .. "/cut.h5.dump")
T.ok(da and da == db and select(2, da:gsub("ITEM: TIMESTEP\n", "")) == 11,
     "restarted LAMMPS dump (with ITEM: UNITS/TIME) is byte-identical to the uninterrupted one (11 frames)")
local ma, mb = slurp(dir .. "/ref.xdmf"), slurp(dir .. "/cut.xdmf")
T.ok(ma and mb and ma:gsub("ref%.h5", "X") == mb:gsub("cut%.h5", "X") and select(2, mb:gsub("<Grid Name=\"frame", "")) == 11,
     "restarted XDMF sidecar names the same 11 frames as the uninterrupted one's")
os.execute("rm -rf " .. dir)
T.done()
