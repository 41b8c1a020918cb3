-- Steady shear forward, then reversed back to the start (tsim.protocol.steady).
-- usage: tsim scripts/examples/steady.lua [OUT.h5]
local P = tsim.protocol
local t = tsim.tissue{ n = 150, phi = 0.8, seed = 1 }
t:relax()
local r = t:run(P.sequence{ P.steady{ rate = 1e-4, strain = 0.05 }, P.steady{ rate = -1e-4, strain = 0.05 } },
                { dt = 10, output = arg[1], overwrite = true })
local fwd, back = r.segments[1], r.segments[2]
print(("forward:  strain %.3f, stress %.3g Pa"):format(fwd.strain[#fwd.strain], fwd.stress[#fwd.stress]))
print(("reversed: strain %.3f (total %.2g), stress %.3g Pa (negative: −σxy follows the rate's sign)"):format(
  back.strain[#back.strain], r.strain[#r.strain], back.stress[#back.stress]))
