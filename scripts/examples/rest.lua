-- Stress relaxation at rest after a short shear (tsim.protocol.rest, log-spaced samples).
-- usage: tsim scripts/examples/rest.lua [OUT.h5]
local P = tsim.protocol
local t = tsim.tissue{ n = 150, phi = 0.8, seed = 2 }
t:relax()
local r = t:run(P.sequence{ P.steady{ rate = 1e-4, strain = 0.03 }, P.rest{ time = 2000, log_samples = 8 } },
                { dt = 10, output = arg[1], overwrite = true })
local s = r.segments[2]
for k = 1, #s.time do print(("t = %6.0f s   −σxy = %.4g Pa"):format(s.time[k], s.stress[k])) end
