-- steps_per_cycle — G', G'' against steps per cycle, Euler (default) or an integrator
-- given as arg[1] (docs/rheometer.md).  usage: tsim scripts/dev/steps_per_cycle.lua [heun]
local base = tsim.tissue{ n = 100, phi = 0.75, seed = 5 }
base:relax{ max_iter = 5000 }
local T = 1000
local ref
for _, spc in ipairs{ 2048, 8, 16, 32, 64, 128, 256, 512, 1024 } do
  local t = base:clone()
  local r = t:run(tsim.protocol.oscillate{ amplitude = 0.02, period = T, cycles = 3 }, { dt = T / spc, noise = false, progress = false, integrator = arg and arg[1] })
  local m = tsim.analysis.oscillatory{ time = r.time, strain = r.strain, stress = r.stress, period = T }
  if spc == 2048 then ref = m end
  print(("steps/cycle %4d  G' %.5f  G'' %.5f  rel.err G' %.2e  G'' %.2e"):format(spc, m.storage, m.loss,
        math.abs(m.storage / ref.storage - 1), math.abs(m.loss / ref.loss - 1)))
end
