-- A rheometer's procedure as one composed programme: pre-shear (conditioning),
-- rest, then an amplitude sweep (oscillations of growing amplitude), in one run
-- with one output file.  With tsim.rheometer.amplitude_sweep (replicas on all
-- cores) the sweep would be a programme of its own; here it is a sequence of
-- oscillate steps on one tissue.  Each number is printed with its standard error over
-- the analysed cycles (cycles 2–4; NaN would mean none can be given), I3/I1 against the
-- noise floor of the even harmonics, and the per-cycle trend test.
-- usage: tsim scripts/examples/programme.lua [OUT.h5]
local P = tsim.protocol
local t = tsim.tissue{ n = 200, phi = 0.8, seed = 10 }
t:relax()
local sweep = {}
for k, g0 in ipairs{ 0.005, 0.01, 0.02, 0.04 } do sweep[k] = P.oscillate{ amplitude = g0, period = 1280, cycles = 4 } end
local prog = P.sequence{ P.steady{ rate = 1e-4, strain = 0.1 }, P.rest{ time = 1000 }, P.sequence(sweep) }
local r = t:run(prog, { dt = 10, output = arg[1], overwrite = true })
for k = 3, #r.segments do
  local s = r.segments[k]
  local g0 = s.options.amplitude
  local m = s.moduli
  if m then
    print(("amplitude %.3f: G' = %.4g ± %.2g Pa, G'' = %.4g ± %.2g Pa, tan delta = %.3g ± %.2g"):format(
      g0, m.storage, m.se.storage, m.loss, m.se.loss, m.tan_delta, m.se.tan_delta))
    print(("    I3/I1 = %.3g ± %.2g (noise floor %.2g: %s)%s"):format(m.harmonics[3] or 0 / 0, m.se.harmonics[3] or 0 / 0,
      m.floor, m.resolved[3] and "resolved" or "below twice the floor, unresolved",
      m.trend.drifting and "; the cycles drift (G' not stationary)" or ""))
  else
    print(("amplitude %.3f: the analysis failed: %s"):format(g0, tostring(s.moduli_error)))
  end
end
