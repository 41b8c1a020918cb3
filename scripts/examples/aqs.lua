-- Athermal quasistatic shear (tsim.protocol.aqs): minimise, then affine increments
-- each followed by a minimisation; stress drops.
-- usage: tsim scripts/examples/aqs.lua [OUT.h5]
local P = tsim.protocol
local t = tsim.tissue{ n = 120, phi = 0.8, seed = 7 }
t:relax()
local r = t:run(P.aqs{ step = 2e-3, strain = 0.06, ftol = 1e-6 }, { output = arg[1], overwrite = true })
local s = r.segments[1]
print(("%d increments; final −σxy %.4g Pa, energy %.4g pJ; %d stress drops"):format(#s.stress - 1, s.stress[#s.stress], s.energy[#s.energy], #s.drops))
for k, d in ipairs(s.drops) do if k <= 5 then print(("  drop at strain %.3f: %.3g Pa"):format(d.strain, d.size)) end end
