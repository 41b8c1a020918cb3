-- The scan behind the creep controller's defaults (docs/protocols.md): recovery
-- (target 0, noise off) after a shear to 0.05, and creep at the flow stress at
-- 1e-4 1/s (noise on), for a few gains, integral times and control intervals.
-- usage: tsim scripts/dev/creep_gains.lua     (N = 150, phi = 0.8; about a minute)
local P = tsim.protocol
local base = tsim.tissue{ n = 150, phi = 0.8, seed = 5 }
base:relax()
local ref = base:clone(); ref:shear{ rate = 1e-4, strain = 0.05, noise = false, every = 0.01 }
local flow = base:clone(); local rf = flow:shear{ rate = 1e-4, strain = 0.3, every = 0.01 }
local m = 0; for k = 11, #rf.stress do m = m + rf.stress[k] end; m = m / (#rf.stress - 10)
local s0 = -ref:stress().xy
for _, c in ipairs{ {0.3, 10, 10}, {0.3, 30, 10}, {0.6, 10, 10}, {0.5, 20, 10}, {0.5, 20, 5}, {1.0, 20, 5}, {1.0, 20, 20} } do
  local g, ti, ev = c[1], c[2], c[3]
  local a = ref:clone()
  local ra = a:run(P.creep{ stress = 0, time = 1e4, gain = g, integral_time = ti * ev * 10, control_every = ev }, { noise = false })
  local mn = math.huge; for k = 1, #ra.stress do mn = math.min(mn, ra.stress[k]) end
  local b = flow:clone()
  local rb = b:run(P.creep{ stress = m, time = 3e4, gain = g, integral_time = ti * ev * 10, control_every = ev }, {})
  local cb = rb.segments[1].control
  print(("gain %.2g, integral time %d intervals, every %d steps | recovery from %.3g Pa: overshoot %.3g Pa, mean %.3g | creep at %.3g Pa: mean %.3g, sd %.3g"):format(
    g, ti, ev, s0, -mn, ra.segments[1].control.mean, m, cb.mean, cb.sd))
end
