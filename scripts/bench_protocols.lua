-- bench_protocols.lua — the cost of each protocol's stepping, side by side: ns per
-- cell-step of steady, oscillate, step, path (function and points), cyclic and creep
-- on the same prepared tissue, repetitions interleaved (each case keeps its fastest,
-- so a burst of other load spoils one round, not one case).  Sampling is the same
-- for every case (at the start and the end), so the numbers compare the stepping:
-- the constant-rate integrator against the prescribed path (one path evaluation per
-- sub-step) and the stress control (the stress from the force pass every 5 steps).
-- Cost is the process's CPU time (os.clock) per cell-step, one thread: on a shared
-- machine the wall time mostly measures the other jobs.
-- Called by scripts/bench.sh; alone:
--   TSIM_THREADS=1 tsim scripts/bench_protocols.lua [--quick] [OUT.md]
local quick, out = false, nil
for _, a in ipairs(arg) do
  if a == "--quick" then quick = true else out = a end
end
local N, STEPS, REPS = 5000, 300, 7
if quick then N, STEPS, REPS = 500, 100, 1 end
local P = tsim.protocol
local base = tsim.tissue{ n = N, phi = 0.77, seed = 11 }
base:relax()
base:age{ steps = 50, dt = 10 }
local dt = 10
local T = STEPS * dt
local cases = {
  { "steady", P.steady{ rate = 1e-5, time = T, every = T } },
  { "oscillate", P.oscillate{ amplitude = 0.02, period = T / 2, cycles = 2, every = T } },
  { "step", P.step{ strain = 0.02, time = T, every = T } },
  { "path (function)", P.path{ strain = function(s) return 1e-5 * s + 0.01 * math.sin(s / 300) end, time = T, every = T } },
  { "path (points)", P.path{ points = { { 0, 0 }, { T / 2, 0.01 }, { T, 0 } }, time = T, every = T } },
  { "cyclic", P.cyclic{ amplitude = 0.01, rate = 4 * 0.01 / T, cycles = 1, every = T } },
  { "creep", P.creep{ stress = 1.0, time = T, every = T } },
}
local best = {}
for rep = 1, REPS do
  for _, c in ipairs(cases) do
    local t = base:clone()
    local t0 = os.clock()
    local r = t:run(c[2], { dt = dt })
    local ns = (os.clock() - t0) / (N * r.stats.steps) * 1e9
    best[c[1]] = math.min(best[c[1]] or math.huge, ns)
    t:close()
  end
end
local lines = {
  ("Protocols side by side: N = %d, %d steps of dt = %d s, %d interleaved repetitions (fastest kept), %d thread(s), CPU time"):format(
    N, STEPS, dt, REPS, tsim.threads()),
  "",
  "| protocol | CPU ns/cell-step | vs steady |",
  "|---|---|---|",
}
for _, c in ipairs(cases) do
  lines[#lines + 1] = ("| %s | %.1f | %+.1f %% |"):format(c[1], best[c[1]], 100 * (best[c[1]] / best.steady - 1))
end
local text = table.concat(lines, "\n") .. "\n"
io.write(text)
if out then
  local f = assert(io.open(out, "w"))
  f:write(text)
  f:close()
end
