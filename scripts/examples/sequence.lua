-- Sequences and repetition (tsim.protocol.sequence, p:rep): three shear-rest cycles.
-- usage: tsim scripts/examples/sequence.lua [OUT.h5]
local P = tsim.protocol
local t = tsim.tissue{ n = 150, phi = 0.8, seed = 9 }
t:relax()
local cycle = P.sequence{ P.steady{ rate = 1e-4, strain = 0.02 }, P.rest{ time = 500 } }
local r = t:run(cycle:rep(3), { dt = 10, output = arg[1], overwrite = true })
for k, s in ipairs(r.segments) do
  print(("segment %d (%s): %d samples, ends at −σxy = %.4g Pa"):format(k, s.kind, #s.stress, s.stress[#s.stress]))
end
