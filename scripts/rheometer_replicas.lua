-- How many replicas give G′ to 10 % at N = 1000 (docs/rheometer.md)?
--   tsim scripts/rheometer_replicas.lua [REPLICAS] [OUT.h5]
-- An amplitude sweep at period T = 1e4 s (dt = 10 s, 64 samples per cycle), 3 cycles
-- (the first skipped), γ0 = 0.02, 0.05, 0.1, on tissues of N = 1000 (φ = 0.77, relaxed,
-- aged 2·10⁴ s); from the replicas' scatter of G′ it prints the relative standard
-- error of the mean and the replicas needed for 10 %: n₁₀ = (sd/(0.1·G′))².
local R = tonumber(arg[1] or 12)
local out = arg[2] or "/tmp/rheometer_replicas.h5"
local function build(seed)
  local t = tsim.tissue{ n = 1000, phi = 0.77, seed = seed }
  t:relax()
  t:age{ time = 2e4 }
  return t
end
local c0 = tsim.clock()
local a = tsim.rheometer.amplitude_sweep{ build = build, period = 1e4, amplitudes = { 0.02, 0.05, 0.1 }, cycles = 3,
  replicas = R, seed = 7, tables = out, overwrite = true, quiet = true }
local wall = tsim.clock() - c0
print(("N = 1000, %d replicas per amplitude, wall %.0f s"):format(R, wall))
print("gamma0   G' (Pa)   sd(G') (Pa)   G'' (Pa)   rel. se of G' with these replicas   replicas for 10 %")
for k, g in ipairs(a.amplitude) do
  local pt = a.sweep.points[k]
  local m, s2 = 0, 0
  for _, r in ipairs(pt.replicas) do m = m + r.storage end
  m = m / #pt.replicas
  for _, r in ipairs(pt.replicas) do s2 = s2 + (r.storage - m) ^ 2 end
  local sd = math.sqrt(s2 / (#pt.replicas - 1))
  print(("%-7g  %8.3f  %10.3f  %9.3f  %10.3f  %8d"):format(g, a.storage[k], sd, a.loss[k], a.storage_rel_se[k],
        math.ceil((sd / (0.1 * math.abs(a.storage[k]))) ^ 2)))
end
