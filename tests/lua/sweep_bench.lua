-- Sweep throughput and per-task overhead (docs/sweeps.md, "Throughput").
--   tsim tests/lua/sweep_bench.lua [repeats=5] [n=1000] [steps=100] [replicas=6]
-- Runs tests/lua/sweep_scene.lua (24 tasks of a small sheared tissue by default) with
-- 1 and 2 workers, alternating, `repeats` times; reports the fastest wall time of
-- each (the least disturbed by other load) and the ratio.  Then the overhead per
-- task: 2000 empty tasks in this process (workers = 0) and in 1 and 2 forked workers,
-- without and with an output file (journal + HDF5).  A control measures how much of
-- the machine's two-fold parallelism other load leaves: two CPU-bound processes at once.
local o = { repeats = 5, n = 1000, steps = 100, replicas = 6 }
for i = 1, #arg do
  local k, v = arg[i]:match("^(%w+)=(.*)$")
  if k then o[k] = tonumber(v) end
end
local tsim_bin = arg[-1] or "tsim"
local dir = os.tmpname()
os.remove(dir)
os.execute("mkdir -p " .. dir)
local best = {}
for r = 1, o.repeats do
  for _, w in ipairs{ 1, 2 } do
    local t0 = tsim.clock()
    local ok = os.execute(("%s tests/lua/sweep_scene.lua %s/b%d.h5 %d n=%d steps=%d replicas=%d quiet=1 fresh=1"):format(
      tsim_bin, dir, w, w, o.n, o.steps, o.replicas))
    local dt = tsim.clock() - t0
    assert(ok, "the scene failed")
    best[w] = math.min(best[w] or math.huge, dt)
  end
end
-- control: how much parallel capacity the machine has right now (other load):
-- two independent CPU-bound processes at once vs one
local loop = [[%s -e "local x = 0 for i = 1, 1e8 do x = x + i end"]]
local c1, c2 = math.huge, math.huge
for _ = 1, o.repeats do
  local t0 = tsim.clock()
  os.execute(loop:format(tsim_bin))
  c1 = math.min(c1, tsim.clock() - t0)
  t0 = tsim.clock()
  os.execute(loop:format(tsim_bin) .. " & " .. loop:format(tsim_bin) .. " & wait")
  c2 = math.min(c2, tsim.clock() - t0)
end
local ntasks = 4 * o.replicas
print(("scene: %d tasks (tissue n=%d, 3-5 x %d steps of shear each), best of %d runs"):format(ntasks, o.n, o.steps, o.repeats))
print(("| workers | wall (s) | tasks/s |\n|---|---|---|\n| 1 | %.2f | %.2f |\n| 2 | %.2f | %.2f |"):format(
  best[1], ntasks / best[1], best[2], ntasks / best[2]))
print(("speed-up 2 vs 1 workers: %.2fx"):format(best[1] / best[2]))
print(("control, two independent processes vs one (the machine's free parallelism now): %.2fx"):format(2 * c1 / c2))

local N = 2000
print(("\noverhead: %d tasks that return {x, y} at once"):format(N))
print("| workers | output | us/task |\n|---|---|---|")
for _, out in ipairs{ false, true } do
  for _, w in ipairs{ 0, 1, 2 } do
    local b = math.huge
    for _ = 1, 3 do
      local t0 = tsim.clock()
      tsim.ensemble{ replicas = N, workers = w, output = out and (dir .. "/ovh.h5") or nil, overwrite = true,
                     resume = false, quiet = true, run = function(seed, i) return { x = seed % 7, y = i } end }
      b = math.min(b, tsim.clock() - t0)
    end
    print(("| %d | %s | %.0f |"):format(w, out and "journal + HDF5" or "none", 1e6 * b / N))
  end
end
os.execute("rm -rf " .. dir)
