-- Step strain (tsim.protocol.step): an affine jump, then hold; G(t) = σ(t)/γ0.
-- usage: tsim scripts/examples/step.lua [OUT.h5]
local P = tsim.protocol
local t = tsim.tissue{ n = 150, phi = 0.8, seed = 4 }
t:relax()
local r = t:run(P.step{ strain = 0.02, time = 2000, log_samples = 8 }, { dt = 10, output = arg[1], overwrite = true })
local s = r.segments[1]
for k = 1, #s.time do print(("t = %6.0f s   G(t) = %.4g Pa"):format(s.time[k], s.stress[k] / 0.02)) end
