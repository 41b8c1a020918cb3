-- A rheometer's procedure as one composed programme: pre-shear (conditioning),
-- rest, then an amplitude sweep (oscillations of growing amplitude), in one run
-- with one output file.  With tsim.rheometer.amplitude_sweep (replicas on all
-- cores) the sweep would be a programme of its own; here it is a sequence of
-- oscillate steps on one tissue.
-- usage: tsim scripts/examples/programme.lua [OUT.h5]
local P = tsim.protocol
local t = tsim.tissue{ n = 200, phi = 0.8, seed = 10 }
t:relax()
local sweep = {}
for k, g0 in ipairs{ 0.005, 0.01, 0.02, 0.04 } do sweep[k] = P.oscillate{ amplitude = g0, period = 1280, cycles = 2 } end
local prog = P.sequence{ P.steady{ rate = 1e-4, strain = 0.1 }, P.rest{ time = 1000 }, P.sequence(sweep) }
local r = t:run(prog, { dt = 10, output = arg[1], overwrite = true })
for k = 3, #r.segments do
  local s = r.segments[k]
  local g0 = s.options.amplitude
  if s.moduli then
    print(("amplitude %.3f: G' = %.4g Pa, G'' = %.4g Pa"):format(g0, s.moduli.storage, s.moduli.loss))
  else -- first-harmonic projection over whole cycles, by hand
    local w, a, b = 2 * math.pi / s.period, 0, 0
    for i = 2, #s.time do
      local dtk = s.time[i] - s.time[i - 1]
      a = a + s.stress[i] * math.sin(w * s.time[i]) * dtk
      b = b + s.stress[i] * math.cos(w * s.time[i]) * dtk
    end
    local T = s.time[#s.time]
    print(("amplitude %.3f: G' ~ %.4g Pa, G'' ~ %.4g Pa"):format(g0, 2 * a / T / g0, 2 * b / T / g0))
  end
end
