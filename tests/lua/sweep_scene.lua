-- A small sweep for tests/lua/test_sweep.lua (and the throughput measurement in
-- docs/sweeps.md).  Usage:
--   tsim tests/lua/sweep_scene.lua OUTPUT WORKERS [key=value ...] [--task I --tasks N]
-- keys: log=FILE (append "k rank pid" per run), kill=K (task K SIGKILLs the sweep's
-- process), fail=K (task K raises an error), crash=K (task K kills its own worker, once
-- if crashonce=FILE marks it), n=cells, steps=, replicas=, spin=seconds (busy work per
-- task instead of a tissue, for throughput), progress=1, fresh=1 (resume = false), quiet=1
local out, workers = arg[1], tonumber(arg[2])
local o = {}
for i = 3, #arg do
  local k, v = arg[i]:match("^(%w+)=(.*)$")
  if k then o[k] = v end
end
local n, steps = tonumber(o.n or 30), tonumber(o.steps or 10)
local kill, fail, crash = tonumber(o.kill), tonumber(o.fail), tonumber(o.crash)
local spin = tonumber(o.spin)
local replicas = tonumber(o.replicas or 3)
local rank = (tsim.mpi and tsim.mpi.launched()) and select(1, tsim.mpi.init()) or 0
local parent = tsim.proc.pid()

local function task_index(p, i)
  -- the same numbering as tsim.sweep: points in sorted-name order, first name slowest
  local phis, mus = { 0.55, 0.65 }, { 0.02, 0.05 }
  local a, b
  for j, v in ipairs(mus) do if v == p.mu then a = j end end
  for j, v in ipairs(phis) do if v == p.phi then b = j end end
  return ((a - 1) * #phis + (b - 1)) * replicas + i
end

local s = tsim.sweep{
  params = { phi = { 0.55, 0.65 }, mu = { 0.02, 0.05 } },
  replicas = replicas, seed = 11, workers = workers, output = out, overwrite = true,
  units = { stress = "Pa", curve = "Pa", phi = "1", mu = "um/s^0.5" },
  progress = o.progress == "1", resume = o.fresh ~= "1",
  run = function(p, seed, i)
    local k = task_index(p, i)
    if o.log then
      local f = io.open(o.log, "a"); f:write(k, " ", rank, " ", tsim.proc.pid(), "\n"); f:close()
    end
    if kill == k then os.execute("kill -9 " .. parent); tsim.proc.exit(9) end
    if fail == k then error("boom at task " .. k) end
    if crash == k then
      local marked = o.crashonce and io.open(o.crashonce, "r")
      if marked then marked:close() else
        if o.crashonce then local f = io.open(o.crashonce, "w"); f:write("x"); f:close() end
        os.execute("kill -9 " .. tsim.proc.pid())
      end
    end
    if spin then
      local t0, x = tsim.clock(), 0
      while tsim.clock() - t0 < spin do for j = 1, 1000 do x = x + math.sin(j) end end
      return { x = x % 1, seed = seed % 1000 }
    end
    local ct = tsim.celltype{ mu = p.mu }
    local t = tsim.tissue{ n = n, phi = p.phi, seed = seed, type = ct }
    local curve = {}
    for j = 1, 3 + (k % 3) do -- arrays of unequal length across replicas
      t:advance{ steps = steps, dt = 10, rate = 1e-4 }
      curve[j] = -t:stress().xy
    end
    return { stress = -t:stress().xy, energy = t:energy(), curve = curve, info = { contacts = t:contacts(), k = k } }
  end,
}
if not o.quiet then
  print(("points %d tasks %d failed %d"):format(#s.points, s.ntasks, #s.failed))
  for _, pt in ipairs(s.points) do
    if pt.n > 0 then
      print(("%s %s n=%d stress %a se %a curve[1] %a"):format(pt.params.phi, pt.params.mu, pt.n, pt.mean.stress,
        pt.se.stress, pt.mean.curve[1]))
    end
  end
  for _, t in ipairs(s.failed) do print("failed", t.index, t.params.phi, t.params.mu, t.error) end
end
if o.phase and (not tsim.mpi or rank == 0) then
  tsim.phase_diagram{ sweep = s, x = "phi", y = "mu", field = "stress" }
end
