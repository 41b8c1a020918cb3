-- strain_step — the steady stress against the strain per step rate*dt (docs/protocols.md).
-- usage: tsim scripts/dev/strain_step.lua
local base = tsim.tissue{ n = 100, phi = 0.75, seed = 5 }
base:relax{ max_iter = 5000 }
for _, dt in ipairs{ 10, 1, 0.1 } do
  local t = base:clone()
  local r = t:run(tsim.protocol.steady{ rate = 0.01, strain = 2 }, { dt = dt, noise = false, progress = false })
  local m, c = 0, 0
  for i = 1, #r.strain do if r.strain[i] >= 1 then m, c = m + r.stress[i], c + 1 end end
  print(("dt %5.2f s  rate*dt %.3g  mean stress over strain 1-2: %.3f Pa"):format(dt, 0.01 * dt, m / c))
end
