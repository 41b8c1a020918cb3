-- Small-amplitude oscillatory shear (tsim.protocol.oscillate): G', G'' when
-- tsim.analysis.oscillatory is available, else the stress amplitude.
-- usage: tsim scripts/examples/oscillate.lua [OUT.h5]
local P = tsim.protocol
local t = tsim.tissue{ n = 150, phi = 0.8, seed = 3 }
t:relax()
local r = t:run(P.oscillate{ amplitude = 0.02, period = 1280, cycles = 2 }, { dt = 10, noise = false, output = arg[1], overwrite = true })
local s = r.segments[1]
if s.moduli then
  print(("G' = %.4g Pa, G'' = %.4g Pa"):format(s.moduli.storage, s.moduli.loss))
else
  local lo, hi = math.huge, -math.huge
  for _, v in ipairs(s.stress) do lo, hi = math.min(lo, v), math.max(hi, v) end
  print(("%d samples over 2 cycles; stress amplitude %.4g Pa; |G*| ~ %.4g Pa"):format(#s.stress, (hi - lo) / 2, (hi - lo) / 2 / 0.02))
end
