-- Creep and recovery (tsim.protocol.creep): −σxy held at a stress, then at 0.
-- usage: tsim scripts/examples/creep.lua [OUT.h5]
local P = tsim.protocol
local t = tsim.tissue{ n = 150, phi = 0.8, seed = 5 }
t:relax()
local r = t:run(P.sequence{ P.creep{ stress = 1.0, time = 3000 }, P.creep{ stress = 0, time = 3000 } },
                { dt = 10, output = arg[1], overwrite = true })
for k, s in ipairs(r.segments) do
  local c = s.control
  print(("creep %d: target %.3g Pa, −σxy − target = %.3g ± %.3g Pa (mean ± sd, %d control samples), strain %.4g"):format(
    k, c.target, c.mean, c.sd, c.samples, s.strain[#s.strain]))
end
