-- Ctrl-C (SIGINT) and SIGTERM stop a long C loop (t:shear -> t:advance) promptly;
-- the HDF5 output is closed, readable, holds every sample written so far and is
-- marked incomplete.
local T = require "check"
local build = os.getenv("TSIM_TEST_BUILD") or "build"
local dir = os.tmpname()
os.remove(dir)
os.execute("mkdir -p " .. dir)
local scene = dir .. "/long.lua"
local f = assert(io.open(scene, "w"))
f:write([[
local t = tsim.tissue{ n = 2000, phi = 0.77, seed = 1 }
t:relax{ max_iter = 300 }
io.stdout:write("started\n"); io.stdout:flush()
t:shear{ rate = 1e-5, strain = 50, dt = 10, every = 0.001, output = arg[1], overwrite = true }
]])
f:close()
for _, sig in ipairs{ { "INT", 130 }, { "TERM", 143 } } do
  local h5 = ("%s/run_%s.h5"):format(dir, sig[1])
  -- start in the background, wait until the shear is running and a few samples are on disk
  local pidfile = dir .. "/pid"
  os.execute(("%s/tsim %s %s > %s/out_%s 2>&1 & echo $! > %s"):format(build, scene, h5, dir, sig[1], pidfile))
  local pid = io.open(pidfile):read("l")
  local started = false
  for _ = 1, 200 do
    local o = io.open(("%s/out_%s"):format(dir, sig[1]))
    local text = o and o:read("a") or ""
    if o then o:close() end
    if text:find("started") then started = true break end
    os.execute("sleep 0.05")
  end
  os.execute("sleep 0.5")
  local t0 = tsim.clock()
  os.execute(("kill -%s %s"):format(sig[1], pid))
  -- wait until the run reports the interruption (its traceback ends the output)
  local out, waited = "", 0
  repeat
    local o = io.open(("%s/out_%s"):format(dir, sig[1]))
    out = o and o:read("a") or ""
    if o then o:close() end
    waited = tsim.clock() - t0
  until out:find("stack traceback") or waited > 5
  os.execute(("while kill -0 %s 2>/dev/null; do sleep 0.02; done"):format(pid))
  T.ok(started and waited < 0.5, ("SIG%s stops the running shear within 0.5 s (%.3f s)"):format(sig[1], waited), out)
  T.ok(out:find("interrupted"), ("SIG%s reports 'interrupted'"):format(sig[1]), out)
  local ok, r = pcall(tsim.h5.open, h5)
  T.ok(ok, ("SIG%s: the output opens after the interruption"):format(sig[1]), tostring(r))
  if ok then
    local info = r:info()
    local s = r:series("shear_stress")
    T.ok((info.complete == false or info.complete == 0) and #s.value >= 1,
         ("SIG%s: output marked incomplete with %d samples kept"):format(sig[1], #s.value))
    r:close()
  end
end
-- the exit status, checked with a foreground run through the shell
local code = io.popen(("( %s/tsim %s %s/run_c.h5 >/dev/null 2>&1 & p=$!; sleep 1.5; kill -INT $p; wait $p; echo $? )"):format(build, scene, dir)):read("a")
T.ok(tonumber(code) == 130, "exit status after SIGINT is 130 (got " .. tostring(code):gsub("%s", "") .. ")")
os.execute("rm -rf " .. dir)
T.done()
