-- Ensembles, sweeps, phase diagrams (lua/sweep.lua, src/lua/l_proc.c, src/lua/l_mpi.c):
-- statistics, seeds, identical files for 0/1/2/3 workers and under mpirun, SIGKILL and
-- restart, failing and crashing tasks, --task/--tasks slices and --merge, phase
-- diagram and its plot.  Files are compared with tests/fixtures/sweep_h5cmp.py (h5py),
-- which ignores timing metadata only.
local T = require "check"
local build = os.getenv("TSIM_TEST_BUILD") or "build"
local TSIM = build .. "/tsim"
local SCENE = "tests/fixtures/sweep_scene.lua"
local PY = "/usr/bin/python3"
local dir = os.tmpname()
os.remove(dir)
os.execute("mkdir -p " .. dir)
local function path(name) return dir .. "/" .. name end

local function sh(cmd)
  local p = io.popen(cmd .. " 2>&1")
  local out = p:read("a")
  local ok, _, code = p:close()
  return out, ok, code
end

local function same_files(a, b)
  local out, ok = sh(("%s tests/fixtures/sweep_h5cmp.py %s %s"):format(PY, a, b))
  return ok and out:find("^same") ~= nil, out
end

local function read(p)
  local f = io.open(p, "rb")
  if not f then return nil end
  local s = f:read("a")
  f:close()
  return s
end

local function lines_of(p)
  local t = {}
  for l in (read(p) or ""):gmatch("[^\n]+") do t[#t + 1] = l end
  return t
end

local function scene(out, workers, extra)
  return sh(("%s %s %s %s %s"):format(TSIM, SCENE, out, workers, extra or ""))
end

-- ------------------------------------------------------------------ seeds
-- splitmix64 seeded with 0: first output 0xE220A8397B1DCDAF (the reference vector)
T.ok(tsim.task_seed(0, 1) == 0xE220A8397B1DCDAF >> 12, "task seed = splitmix64 output k >> 12 (reference vector)")
T.ok(tsim.task_seed(1, 2) ~= tsim.task_seed(2, 1) and tsim.task_seed(5, 3) >= 0 and tsim.task_seed(5, 3) < 2 ^ 52,
     "task seeds differ and lie in [0, 2^52)")

-- ------------------------------------------------------------------ statistics
do
  local vals = { 1.0, 2.0, 4.0, 7.0 }
  local e = tsim.ensemble{ replicas = 4, seed = 3, workers = 0, quiet = true,
    run = function(seed, i)
      local c = {}
      for j = 1, 2 + i do c[j] = vals[i] * j end
      return { x = vals[i], c = c, nest = { y = 2 * vals[i], deep = { z = i } } }
    end }
  local m = (1 + 2 + 4 + 7) / 4
  local q = ((1 - m) ^ 2 + (2 - m) ^ 2 + (4 - m) ^ 2 + (7 - m) ^ 2) / 3
  T.close(e.mean.x, m, 1e-15, "ensemble mean")
  T.close(e.se.x, math.sqrt(q / 4), 1e-14, "ensemble standard error = std (n-1) / sqrt(n)")
  T.close(e.mean.nest.y, 2 * m, 1e-15, "nested field mean")
  T.close(e.mean.nest.deep.z, 2.5, 1e-15, "doubly nested field mean")
  T.ok(#e.mean.c == 3 and e.truncated and e.truncated.c.shortest == 3 and e.truncated.c.longest == 6,
       "arrays of unequal length: truncated to the shortest and reported in .truncated")
  T.close(e.mean.c[3], 3 * m, 1e-15, "elementwise mean of arrays")
  T.ok(e.n == 4 and #e.replicas == 4 and e.replicas[2].x == 2.0 and e.seeds[1] == tsim.task_seed(3, 1),
       "ensemble returns the replicas and their seeds")
  T.ok(e.notes and e.notes[1]:find("first 3 entries", 1, true), "truncation is described in .notes")
  local e2 = tsim.ensemble{ replicas = 4, seed = 3, workers = 2, quiet = true,
    run = function(seed, i)
      local c = {}
      for j = 1, 2 + i do c[j] = vals[i] * j end
      return { x = vals[i], c = c, nest = { y = 2 * vals[i], deep = { z = i } } }
    end }
  T.ok(e2.mean.x == e.mean.x and e2.se.x == e.se.x and e2.mean.c[2] == e.mean.c[2] and e2.seeds[4] == e.seeds[4],
       "forked workers give bitwise the same statistics as in-process runs")
  local one = tsim.ensemble{ replicas = 1, workers = 0, run = function() return { x = 5 } end }
  T.ok(one.mean.x == 5 and one.se.x ~= one.se.x, "one replica: se NaN, not 0")
end

-- ------------------------------------------------------------------ sweep shape and errors
do
  local seen = {}
  local s = tsim.sweep{ params = { b = { 1, 2 }, a = { 10, 20, 30 } }, replicas = 2, seed = 5, workers = 2, quiet = true,
    run = function(p, seed, i)
      if p.a == 20 and p.b == 2 and i == 1 then error("deliberate failure") end
      return { v = p.a + p.b, s = seed, i = i }
    end }
  T.ok(#s.points == 6 and s.ntasks == 12 and s.names[1] == "a" and s.names[2] == "b",
       "grid: points in sorted-name order, 12 tasks")
  T.ok(s.points[1].params.a == 10 and s.points[2].params.b == 2 and s.points[3].params.a == 20,
       "the first name varies slowest")
  local ok = true
  for k, t in ipairs(s.tasks) do
    if t.seed ~= tsim.task_seed(5, k) then ok = false end
    if t.ok and (t.result.s ~= t.seed or t.result.i ~= t.replica) then ok = false end
  end
  T.ok(ok, "run gets (params, seed of task k, replica index)")
  T.ok(#s.failed == 1 and s.failed[1].params.a == 20 and s.failed[1].params.b == 2 and s.failed[1].replica == 1 and
       s.failed[1].error:find("deliberate failure", 1, true), "a failing task is reported with its parameters and error")
  T.ok(s.points[4].n == 1 and s.points[4].mean.v == 22 and s.points[5].n == 2, "the other tasks complete")
  local s2 = tsim.sweep{ points = { { x = 1 }, { x = 2 } }, workers = 0, quiet = true,
    run = function(p) if p.x == 2 then return { y = "text" } end return 7 end }
  T.ok(#s2.failed == 2 and s2.failed[1].error:find("must return a table", 1, true) and
       s2.failed[2].error:find("field 'y' is a string", 1, true), "bad results are reported as failed tasks")
  T.raises(function() tsim.sweep{ params = { a = { 1 } }, run = function() end, replica = 2 } end,
           { "unknown field 'replica'", "did you mean 'replicas'" }, "unknown option names the near miss")
  T.raises(function() tsim.sweep{ params = { a = {} }, run = function() end } end, "has no values", "empty parameter")
  T.raises(function() tsim.sweep{ params = { ["a b"] = { 1 } }, run = function() end } end, "parameter name",
           "bad parameter name")
  T.raises(function() tsim.sweep{ run = function() end } end, "exactly one of 'params'", "params or points needed")
  T.raises(function() tsim.ensemble{ replicas = 2 } end, "field 'run' is required", "run is required")
  local crash = tsim.sweep{ params = { a = { 1, 2, 3 } }, workers = 2, quiet = true,
    run = function(p) if p.a == 2 then os.execute("kill -9 " .. tsim.proc.pid()) end return { a = p.a } end }
  T.ok(#crash.failed == 1 and crash.failed[1].signal == 9 and crash.failed[1].error:find("SIGKILL", 1, true) and
       crash.points[1].n == 1 and crash.points[3].n == 1,
       "a worker killed (twice) fails its task with the signal; the sweep goes on")
end

-- ------------------------------------------------------------------ identical files for any worker count
local ref = path("ref.h5")
local out, ok = scene(ref, 2, "log=" .. path("ref.log"))
T.ok(ok and out:find("points 4 tasks 12 failed 0", 1, true), "scene sweep runs (2 workers)", out)
local ref_text = out
for _, w in ipairs{ 0, 1, 3 } do
  local f = path("w" .. w .. ".h5")
  local o2, ok2 = scene(f, w)
  local same, diff = same_files(ref, f)
  T.ok(ok2 and o2 == ref_text and same, ("%d workers: same results and the same file as 2 workers"):format(w), diff)
end
do
  local pids = {}
  for _, l in ipairs(lines_of(path("ref.log"))) do pids[l:match("(%d+)$")] = true end
  local n = 0
  for _ in pairs(pids) do n = n + 1 end
  T.ok(n == 2, "2 workers: tasks ran in 2 processes (" .. n .. ")")
end

-- dynamic scheduling: a task 100x longer than the others does not hold them back
local function dynamic_ok(log)
  local pid_of = {}
  for _, l in ipairs(lines_of(log)) do
    local k, pid = l:match("^(%d+) (%d+)")
    pid_of[tonumber(k)] = pid
  end
  local ok = pid_of[1] ~= nil
  for k = 2, 8 do if not pid_of[k] or pid_of[k] == pid_of[1] then ok = false end end
  return ok
end
do
  local log = path("dyn.log")
  local o, ok = sh(("%s tests/fixtures/sweep_dynamic.lua %s 2"):format(TSIM, log))
  T.ok(ok and dynamic_ok(log), "dynamic scheduling: while one worker runs a 100x task the other runs the rest", o)
end

-- ------------------------------------------------------------------ the HDF5 layout
do
  local o3 = sh(("h5ls -r %s"):format(ref))
  T.ok(o3:find("/tsim/sweep/tasks/params/phi", 1, true) and o3:find("/tsim/sweep/task/01/curve", 1, true) and
       o3:find("/tsim/sweep/points/mean/stress", 1, true) and o3:find("/tsim/sweep/point/1/mean/curve", 1, true) and
       o3:find("/tsim/sweep/tasks/result/info/contacts", 1, true),
       "file holds task parameters, per-task results, per-point statistics", o3:sub(1, 300))
  local o4 = sh(("%s -c \"import h5py; f = h5py.File('%s'); print(f['/tsim/sweep/points/mean/stress'].attrs['unit'], " ..
                 "list(f['/tsim/sweep/tasks/seed'][:3]), f['/parameters/sweep/seed'][()])\""):format(PY, ref))
  T.ok(o4:find("Pa") and o4:find(tostring(tsim.task_seed(11, 1)), 1, true) and o4:find("11"),
       "units and task seeds are in the file", o4)
end

-- ------------------------------------------------------------------ SIGKILL and restart
do
  local cut = path("cut.h5")
  local _, okk = scene(cut, 2, "kill=7 log=" .. path("cut1.log"))
  local jtext = read(cut .. ".journal") or ""
  local done1 = {}
  for k in jtext:gmatch("return {%[\"k\"%]=(%d+)") do done1[tonumber(k)] = true end
  local n1 = 0
  for _ in pairs(done1) do n1 = n1 + 1 end
  T.ok(not okk and n1 >= 1 and n1 < 12, ("the sweep was killed with %d of 12 tasks journaled"):format(n1))
  local o5, ok5 = scene(cut, 2, "log=" .. path("cut2.log"))
  local rerun = false
  local ran2 = 0
  for _, l in ipairs(lines_of(path("cut2.log"))) do
    ran2 = ran2 + 1
    if done1[tonumber(l:match("^(%d+)"))] then rerun = true end
  end
  T.ok(ok5 and not rerun and ran2 == 12 - n1, ("restart ran only the %d unfinished tasks"):format(12 - n1), o5)
  local same, diff = same_files(ref, cut)
  T.ok(same and o5:gsub("[^\n]*resuming[^\n]*\n", "") == ref_text, "restarted sweep ends with the same file and results", diff)
  -- a torn record at the end of the journal is dropped
  local j = io.open(cut .. ".journal", "ab"); j:write("123 abc\nreturn {"); j:close()
  local o6, ok6 = scene(cut, 2)
  local same2 = same_files(ref, cut)
  T.ok(ok6 and same2 and o6:find("dropped", 1, true), "an unfinished journal record is dropped on resume", o6)
  -- another sweep's journal is refused
  local o7, ok7 = scene(cut, 2, "replicas=2")
  T.ok(not ok7 and o7:find("belongs to a different sweep", 1, true), "a journal of another sweep is refused", o7)
end

-- ------------------------------------------------------------------ a failing and a crashing task (CLI)
do
  local f = path("fail.h5")
  local o8, ok8 = scene(f, 2, "fail=5")
  T.ok(ok8 and o8:find("task 5 of 12 (mu = 0.02, phi = 0.65, replica 2, seed", 1, true) and
       o8:find("boom at task 5", 1, true) and o8:find("points 4 tasks 12 failed 1", 1, true),
       "a task's error is reported with its parameters; the others complete", o8)
  local h = sh(("%s -c \"import h5py; f = h5py.File('%s'); print(f['/parameters/sweep/failed/05/error'][()].decode(), " ..
                "list(f['/tsim/sweep/tasks/status'][:6]))\""):format(PY, f))
  T.ok(h:find("boom at task 5", 1, true) and h:find("0.0", 1, true), "the failure is in the file", h)
  local c = path("crash.h5")
  local o9, ok9 = scene(c, 2, "crash=4 crashonce=" .. path("crash.mark"))
  local same = same_files(ref, c)
  T.ok(ok9 and o9:find("trying the task once more", 1, true) and same,
       "a worker that dies is replaced and its task re-run once: same file", o9)
end

-- ------------------------------------------------------------------ slices and merge
do
  local base = path("sl.h5")
  local all_ok = true
  for i = 1, 3 do
    local _, oks = scene(base, 1, ("--task %d --tasks 3"):format(i))
    all_ok = all_ok and oks
  end
  local slices = path("sl.task1of3.h5") .. " " .. path("sl.task2of3.h5") .. " " .. path("sl.task3of3.h5")
  T.ok(all_ok and read(path("sl.task2of3.h5")) ~= nil, "--task I --tasks N runs a slice into <output>.taskIofN.h5")
  local o10, ok10 = sh(("%s --merge %s %s"):format(TSIM, path("merged.h5"), slices))
  local same, diff = same_files(ref, path("merged.h5"))
  T.ok(ok10 and same, "tsim --merge of the slices equals the full run", o10 .. diff)
  local o11, ok11 = sh(("%s --merge %s %s %s"):format(TSIM, path("part.h5"), path("sl.task1of3.h5"), path("sl.task3of3.h5")))
  T.ok(not ok11 and o11:find("4 of 12 tasks are in none of the inputs", 1, true), "merge names missing tasks", o11)
end

-- ------------------------------------------------------------------ phase diagram and plot
do
  local f = path("phase.h5")
  local o12, ok12 = scene(f, 2, "phase=1")
  local h = sh(("%s -c \"import h5py; f = h5py.File('%s'); g = f['/tsim/phase/stress']; " ..
                "print(g['mean'].shape, list(g['x'][:]), list(g['y'][:]), g['n'][0, 0], f['/tsim/sweep/points/mean/stress'][1] == g['mean'][0, 1])\""):format(PY, f))
  T.ok(ok12 and h:find("(2, 2) [0.55, 0.65] [0.02, 0.05] 3.0 True", 1, true), "phase diagram: grid of means in /tsim/phase/stress", o12 .. h)
  local png = path("phase.png")
  local o13, ok13 = sh(("%s scripts/plot_phase.py %s --field stress -o %s"):format(PY, f, png))
  local img = read(png)
  T.ok(ok13 and img and img:sub(2, 4) == "PNG", "scripts/plot_phase.py draws a PNG heat map", o13)
  local same = same_files(ref, f)
  T.ok(not same, "(the phase file differs from the reference only by the phase groups)")
  local s = tsim.sweep{ params = { x = { 1, 2, 3 }, y = { 0.1, 0.2 }, z = { 5, 6 } }, replicas = 2, workers = 0, quiet = true,
    run = function(p, seed, i) return { v = p.x * 10 + p.y + p.z * i } end }
  local ph = tsim.phase_diagram{ sweep = s, x = "x", y = "y", field = "v", fixed = { z = 6 }, write = false }
  T.ok(#ph.mean == 2 and #ph.mean[1] == 3 and ph.mean[2][3] == 30 + 0.2 + 6 * 1.5 and ph.n[1][1] == 2,
       "phase diagram of a 3-parameter sweep at a fixed third parameter")
  T.raises(function() tsim.phase_diagram{ sweep = s, x = "x", y = "y", field = "v" } end, "fixed = { z = ... }",
           "a third parameter must be fixed")
  T.raises(function() tsim.phase_diagram{ sweep = s, x = "x", y = "q", field = "v" } end, "not a parameter",
           "unknown axis")
end

-- ------------------------------------------------------------------ MPI
do
  local mpirun = sh("command -v mpirun"):match("%S+")
  local mpicc = sh("command -v mpicc"):match("%S+")
  local mpibuild = os.getenv("TSIM_MPI_BUILD") or "build-mpi"
  local have = mpirun and (mpicc or read(mpibuild .. "/tsim"))
  if have and mpicc then
    -- build (or bring up to date) the MPI variant: a few seconds
    -- env -u: a sanitizer build's MAKEFLAGS (make asan) must not leak into the MPI build
    local ob, okb = sh(("env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL make -s MPI=1 BUILD=%s %s/tsim"):format(mpibuild, mpibuild))
    if not okb then have = false; print("# MPI build failed: " .. ob:sub(1, 500)) end
  end
  if not have or not read(mpibuild .. "/tsim") then
    print("ok - mpi sweep # skip: MPI not available (no mpirun/mpicc; sh scripts/install-deps.sh --mpi)")
  else
    local env = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1"
    for _, np in ipairs{ 2, 3 } do
      local f = path("mpi" .. np .. ".h5")
      local log = path("mpi" .. np .. ".log")
      local o14, ok14 = sh(("%s timeout 120 %s -np %d --oversubscribe %s/tsim %s %s 2 log=%s"):format(
        env, mpirun, np, mpibuild, SCENE, f, log))
      local ranks = {}
      for _, l in ipairs(lines_of(log)) do ranks[tonumber(l:match("^%d+ (%d+)"))] = true end
      local nr = 0
      for r in pairs(ranks) do nr = nr + 1; if r == 0 then nr = -99 end end
      local same, diff = same_files(ref, f)
      local first = o14:match("^[^\n]*\n.-\n") -- every rank prints the same lines
      T.ok(ok14 and same and nr == np - 1 and o14:find("points 4 tasks 12 failed 0", 1, true),
           ("mpirun -np %d: tasks spread over %d worker ranks, the same file as a local run"):format(np, np - 1),
           (first or "") .. o14:sub(1, 400) .. diff)
    end
    local dlog = path("mpidyn.log")
    local o16, ok16 = sh(("%s timeout 120 %s -np 3 --oversubscribe %s/tsim tests/fixtures/sweep_dynamic.lua %s 0"):format(
      env, mpirun, mpibuild, dlog))
    T.ok(ok16 and dynamic_ok(dlog), "mpirun -np 3: rank 0 hands out tasks as ranks ask (a 100x task holds nothing back)", o16)
    local o15, ok15 = sh(("%s timeout 120 %s -np 2 --oversubscribe %s %s 2"):format(env, mpirun, TSIM, SCENE .. " " .. path("nompi.h5")))
    if build ~= mpibuild and not TSIM:find("mpi") then
      T.ok(not ok15 and o15:find("built without MPI", 1, true), "a non-MPI tsim under mpirun refuses to run the sweep on every rank", o15)
    end
  end
end

-- ------------------------------------------------------------------ progress line
do
  local o16 = scene(path("prog.h5"), 2, "progress=1")
  T.ok(o16:find("tsim.sweep: 12/12 tasks", 1, true) and o16:find("tasks/s", 1, true) and o16:find("left", 1, true),
       "progress line: tasks done/total, rate, time left", o16:sub(1, 300))
end

-- forked workers run the engine on one thread each (the workers fill the cores)
do
  local e = tsim.ensemble{ replicas = 3, workers = 2, quiet = true, run = function() return { th = tsim.threads() } end }
  local all1 = #e.replicas == 3
  for _, r in ipairs(e.replicas) do all1 = all1 and r.th == 1 end
  T.ok(all1, "forked sweep workers use one engine thread each")
end

os.execute("rm -rf " .. dir)
T.done()
