-- rheology_demo — every programme and test of the rheometer on a small tissue, written
-- as the tables scripts/plot_rheology.py draws (docs/rheometer.md):
--   tsim scripts/rheology_demo.lua OUTDIR [N]
--   /usr/bin/python3 scripts/plot_rheology.py --amplitude OUTDIR/amp.h5 --frequency OUTDIR/freq.h5 \
--       --flow OUTDIR/flow.h5 --tests OUTDIR/tests.h5 -o OUTDIR/rheology.png
local out, N = arg[1] or "/tmp/rheology_demo", tonumber(arg[2] or 128)
os.execute("mkdir -p '" .. out .. "'")
local P, A = tsim.protocol, tsim.analysis
local function build(seed)
  local t = tsim.tissue{ n = N, phi = 0.8, seed = seed }
  t:relax()
  return t
end
local c0 = tsim.clock()
local common = { build = build, replicas = 3, noise = false, overwrite = true, quiet = true }
local function with(t) for k, v in pairs(common) do t[k] = t[k] == nil and v or t[k] end return t end
tsim.rheometer.amplitude_sweep(with{ period = 2000, amplitudes = { 0.005, 0.02, 0.08, 0.3 }, cycles = 3,
                                     tables = out .. "/amp.h5" })
tsim.rheometer.frequency_sweep(with{ amplitude = 0.02, periods = { 400, 1600, 6400 }, cycles = 3,
                                     tables = out .. "/freq.h5" })
tsim.rheometer.flow_curve(with{ rates = { 3e-5, 1e-4, 3e-4, 1e-3, 3e-3 }, strain = 0.4, tables = out .. "/flow.h5" })
-- single tests on one tissue: step strain, creep, AQS
local t = build(1)
local r = t:run(P.step{ strain = 0.02, time = 2e4, log_samples = 40 }, { noise = false })
local rel = A.relaxation{ time = r.time, stress = r.stress, strain = 0.02 }
t = build(1)
local s0 = 0.5 * rel.G[1] * 0.02
r = t:run(P.creep{ stress = s0, time = 2e4, log_samples = 40 }, { noise = false })
local crp = A.creep{ time = r.time, strain = r.strain, stress = s0 }
t = build(1)
r = t:run(P.aqs{ step = 2e-3, strain = 0.3 }, { noise = false })
local seg = r.segments[1]
local av = A.avalanches{ strain = seg.strain, stress = seg.stress, energy = seg.energy }
local idx = {}
for k, d in ipairs(av.drops) do idx[k] = d.index end
tsim.rheometer.save{ path = out .. "/tests.h5", overwrite = true, relaxation = rel, creep = crp,
                     aqs = { strain = seg.strain, stress = seg.stress, energy = seg.energy },
                     avalanches = { strain = av.strain, size = av.size, energy = av.energy, index = idx } }
print(("rheology_demo: N = %d, wrote %s/{amp,freq,flow,tests}.h5 in %.0f s; %d AQS drops"):format(N, out, tsim.clock() - c0, av.n))
