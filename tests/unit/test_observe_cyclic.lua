-- test_observe_cyclic — tsim.observe.stroboscopic: snapshots at the same phase of every
-- cycle (times exact), MSD and D²min between them zero for cells that follow the
-- prescribed path (no contacts, no noise), MSD = 3µ²T per cycle for free diffusion,
-- and its errors.
local T = require "check"
local P = tsim.protocol

-- 27 cells on a lattice, far apart: no contacts
local function lattice(seed)
  local cells = {}
  for i = 0, 2 do for j = 0, 2 do for k = 0, 2 do
    cells[#cells + 1] = { x = 10 + 30 * i, y = 10 + 30 * j, z = 10 + 30 * k, R = 4 }
  end end end
  return tsim.tissue{ box = 90, cells = cells, seed = seed }
end

local t = lattice(1)
T.ok(t:contacts() == 0, "lattice: no contacts")
local s = tsim.observe.stroboscopic{ phase = math.pi / 2, cutoff = 35 }
local per, cyc = 400, 4
t:run(P.oscillate{ amplitude = 0.3, period = per, cycles = cyc }, { dt = 10, noise = false, observers = { s } })
T.ok(#s.time == cyc, "stroboscopic: one snapshot per cycle at phase pi/2 (" .. #s.time .. ")")
local ok = true
for c = 1, #s.time do ok = ok and math.abs(s.time[c] - (c - 1 + 0.25) * per) < 1e-9 and s.cycle[c] == c - 1 end
T.ok(ok, "stroboscopic: times = (c + phase/2pi) T")
T.ok(math.abs(s.strain[2] - 0.3) < 1e-12, "stroboscopic: the strain at phase pi/2 is the amplitude", s.strain[2])
local worst = 0
for c = 2, #s.time do worst = math.max(worst, s.msd[c], s.msd_first[c], math.abs(s.d2min_mean[c])) end
T.near(worst, 0, 1e-20, "stroboscopic: MSD and D2min between cycles = 0 for cells on the prescribed path")

-- free diffusion (no contacts, noise on): MSD per cycle = 3 mu^2 T
local mu = tsim.celltype{}.mu
local acc, n = 0, 0
for seed = 1, 4 do
  local tt = lattice(seed)
  local o = tsim.observe.stroboscopic{ d2min = false }
  tt:run(P.oscillate{ amplitude = 0.1, period = per, cycles = 6 }, { dt = 10, observers = { o } })
  for c = 2, #o.msd do acc, n = acc + o.msd[c], n + 1 end
end
local want = 3 * mu * mu * per
-- 27 cells x 6 cycles x 4 runs: the relative sd of the mean is sqrt(2/3 / 648) = 3.2 %
T.close(acc / n, want, 0.13, "stroboscopic: free diffusion, MSD per cycle = 3 mu^2 T within 4 sd")

T.raises(function()
  lattice(1):run(P.steady{ rate = 1e-3, strain = 0.1 }, { observers = { tsim.observe.stroboscopic{} } })
end, { "tsim.observe.stroboscopic", "no oscillate" }, "stroboscopic: a run without oscillation is refused")
T.raises(function() tsim.observe.stroboscopic{ phase = 7 } end, { "phase" }, "stroboscopic: phase out of range named")
T.done()
