-- Cyclic shear at constant |rate| (tsim.protocol.cyclic): a triangle wave.
-- usage: tsim scripts/examples/cyclic.lua [OUT.h5]
local P = tsim.protocol
local t = tsim.tissue{ n = 150, phi = 0.8, seed = 8 }
t:relax()
local r = t:run(P.cyclic{ amplitude = 0.02, rate = 1e-4, cycles = 2 }, { dt = 10, output = arg[1], overwrite = true })
local s = r.segments[1]
for k = 1, #s.time, 8 do print(("t = %5.0f s  strain %+.4f  −σxy %+.4g Pa"):format(s.time[k], s.strain[k], s.stress[k])) end
