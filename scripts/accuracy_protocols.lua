-- Accuracy of the protocols (issue 19, item 6): the error of what the rheometer reports
-- against its time resolution, on one noise-free scene (noise = false: the error is
-- deterministic, so it is resolved without replicas and has no statistical bar).
--   tsim scripts/accuracy_protocols.lua [--quick] [--out DIR]
--   (make accuracy, after scripts/accuracy.lua: fills the block "accuracy-protocols" of
--   docs/accuracy.md; --quick: tiny N, few points, fills a copy DIR/accuracy.md)
-- (a) G', G'' and I3/I1 of tsim.protocol.oscillate against steps per cycle (reference:
--     1024 steps per cycle) and against the number of cycles analysed (reference: the
--     late cycles of a long run at 1024 steps per cycle)
-- (b) the mean steady-shear stress against the strain per step rate·dt at several rates
--     (reference: rate·dt = 1e-5), with the fitted order of the error
local quick, outdir = false, "out/accuracy"
local i = 1
while arg[i] do
  if arg[i] == "--quick" then quick = true
  elseif arg[i] == "--out" then i = i + 1; outdir = arg[i]
  else error("accuracy_protocols.lua: unknown argument " .. tostring(arg[i]), 0) end
  i = i + 1
end
if not outdir then error("accuracy_protocols.lua: --out needs a directory", 0) end
os.execute("mkdir -p '" .. outdir .. "'")
local w_start = tsim.clock()
local function log(...) print(string.format(...)); io.stdout:flush() end

local N, PHI, SEED = quick and 60 or 1000, 0.75, 5
local PERIODS = quick and { 100 } or { 100, 1000 }  -- periods (s) of the steps-per-cycle study
local T, GAMMA0 = 1000, 0.05            -- period (s) of the cycles study; strain amplitude
local SPC = quick and { 16, 64, 256 } or { 8, 16, 32, 64, 128, 256 }
local SPC_REF = 1024
local NCYC = quick and { 2, 4 } or { 2, 4, 8 }
local RATES = quick and { 1e-2 } or { 1e-4, 1e-3, 1e-2 }
local STEPS = quick and { 1e-2, 3e-3, 1e-3 } or { 1e-1, 3e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4 }
local STEP_REF = quick and 1e-4 or 1e-5
local STRAIN = quick and 0.3 or 1      -- steady runs: mean stress over strain [STRAIN/2, STRAIN]
local TOL = 0.01                         -- the accuracy a default must give (relative)

local base = tsim.tissue{ n = N, phi = PHI, seed = SEED }
base:relax{ max_iter = 5000 }
local rbar = 0
for _, r in ipairs(base:radii()) do rbar = rbar + r end
rbar = rbar / N

-- (a) oscillation ---------------------------------------------------------------
local function oscillate(spc, cycles, period)
  local t = base:clone()
  period = period or T
  return t:run(tsim.protocol.oscillate{ amplitude = GAMMA0, period = period, cycles = cycles },
               { dt = period / spc, noise = false, progress = false })
end
local function analyse(r, skip, ncyc, period)
  local T = period or T
  local tm, st, ss = {}, {}, {}
  local tend = r.time[1] + (skip + ncyc) * T + 1e-9 * T
  for k = 1, #r.time do
    if r.time[k] <= tend then tm[#tm + 1], st[#st + 1], ss[#ss + 1] = r.time[k], r.strain[k], r.stress[k] end
  end
  local m = tsim.analysis.oscillatory{ time = tm, strain = st, stress = ss, period = T, skip = skip, start = r.time[1] }
  return { G1 = m.storage, G2 = m.loss, I3 = m.harmonics[3] }
end
local NA = 4                               -- cycles analysed in the steps-per-cycle study
local osc, refs = {}, {}
for _, P in ipairs(PERIODS) do
  local ref = analyse(oscillate(SPC_REF, 1 + NA, P), 1, NA, P)
  refs[#refs + 1] = { T = P, m = ref }
  log("(a) N = %d, phi = %g, R = %.2f um, gamma0 = %g, T = %g s; reference %d steps/cycle: G' %.5f G'' %.5f I3/I1 %.5f",
      N, PHI, rbar, GAMMA0, P, SPC_REF, ref.G1, ref.G2, ref.I3)
  for _, spc in ipairs(SPC) do
    local m = analyse(oscillate(spc, 1 + NA, P), 1, NA, P)
    local e = { T = P, spc = spc, dt = P / spc, G1 = math.abs(m.G1 / ref.G1 - 1), G2 = math.abs(m.G2 / ref.G2 - 1),
                I3 = math.abs(m.I3 - ref.I3) }
    osc[#osc + 1] = e
    log("  T %g s, %4d steps/cycle (dt %g s): rel.err G' %.2e  G'' %.2e  |d(I3/I1)| %.2e", P, spc, e.dt, e.G1, e.G2, e.I3)
  end
end
-- cycles: one long run; the reference is its late cycles (after 1 + 8 cycles, 8 cycles)
local late_skip, late_n = quick and 5 or 9, quick and 4 or 8
local long = oscillate(SPC_REF, late_skip + late_n)
local late = analyse(long, late_skip, late_n)
local cyc = {}
for _, n in ipairs(NCYC) do
  local m = analyse(long, 1, n)
  cyc[#cyc + 1] = { n = n, G1 = math.abs(m.G1 / late.G1 - 1), G2 = math.abs(m.G2 / late.G2 - 1), I3 = math.abs(m.I3 - late.I3) }
  log("  %d cycles after 1 skipped: rel.err G' %.2e  G'' %.2e  |d(I3/I1)| %.2e (vs cycles %d-%d)", n,
      cyc[#cyc].G1, cyc[#cyc].G2, cyc[#cyc].I3, late_skip + 1, late_skip + late_n)
end

-- (b) steady shear --------------------------------------------------------------
local function steady(rate, step)
  local t = base:clone()
  local r = t:run(tsim.protocol.steady{ rate = rate, strain = STRAIN }, { dt = step / rate, noise = false, progress = false })
  local s, c = 0, 0
  for k = 1, #r.strain do
    if r.strain[k] >= STRAIN / 2 then s, c = s + r.stress[k], c + 1 end
  end
  return s / c
end
-- least-squares slope of log(err) against log(x)
local function order(xs, es)
  local n, sx, sy, sxx, sxy = 0, 0, 0, 0, 0
  for k = 1, #xs do
    if es[k] > 0 then
      local x, y = math.log(xs[k]), math.log(es[k])
      n, sx, sy, sxx, sxy = n + 1, sx + x, sy + y, sxx + x * x, sxy + x * y
    end
  end
  if n < 2 then return 0 / 0 end
  return (n * sxy - sx * sy) / (n * sxx - sx * sx)
end
local flow = {}
for _, rate in ipairs(RATES) do
  local sref = steady(rate, STEP_REF)
  local row = { rate = rate, ref = sref, err = {} }
  for k, step in ipairs(STEPS) do row.err[k] = math.abs(steady(rate, step) / sref - 1) end
  row.order = order(STEPS, row.err)
  flow[#flow + 1] = row
  local parts = {}
  for k, step in ipairs(STEPS) do parts[#parts + 1] = ("%g: %.2e"):format(step, row.err[k]) end
  log("(b) rate %g 1/s: reference stress %.4f Pa (rate*dt %g); rel.err by rate*dt %s; order %.2f",
      rate, sref, STEP_REF, table.concat(parts, ", "), row.order)
end
local orders = {}
for _, row in ipairs(flow) do orders[#orders + 1] = ("%.2f"):format(row.order) end
log("euler steady orders %s", table.concat(orders, " "))
-- order in dt of the G', G'' error per period, over the finest three settings
local osc_orders = {}
for _, P in ipairs(PERIODS) do
  local xs, e1, e2 = {}, {}, {}
  for _, e in ipairs(osc) do
    if e.T == P and e.spc >= SPC[#SPC - 2] then xs[#xs + 1], e1[#e1 + 1], e2[#e2 + 1] = e.dt, e.G1, e.G2 end
  end
  osc_orders[#osc_orders + 1] = { T = P, G1 = order(xs, e1), G2 = order(xs, e2) }
  log("oscillation T %g s: order in dt G' %.2f G'' %.2f", P, osc_orders[#osc_orders].G1, osc_orders[#osc_orders].G2)
end

-- the defaults these numbers support ------------------------------------------------
local function first_spc_ok(P)   -- fewest steps per cycle from which on G', G'' are within TOL at period P
  local best
  for k = #osc, 1, -1 do
    local e = osc[k]
    if e.T == P then
      if e.G1 <= TOL and e.G2 <= TOL then best = e.spc else break end
    end
  end
  return best
end
local function largest_step_ok()  -- the largest rate·dt at which every rate is within TOL
  local best
  for k = #STEPS, 1, -1 do
    local ok = true
    for _, row in ipairs(flow) do ok = ok and row.err[k] <= TOL end
    if ok then best = STEPS[k] else break end
  end
  return best
end
local spc_ok, step_ok = {}, largest_step_ok()
for k, P in ipairs(PERIODS) do
  spc_ok[k] = { T = P, spc = first_spc_ok(P) }
  log("defaults: T %g s: G', G'' within %g from %s steps/cycle (default 64)", P, TOL, tostring(spc_ok[k].spc))
end
local wall = tsim.clock() - w_start
log("defaults: steady stress within %g for rate*dt <= %s (warning threshold 1e-3); wall %.1f s", TOL, tostring(step_ok), wall)

return dofile("scripts/accuracy_protocols_report.lua"){
  quick = quick, outdir = outdir, N = N, phi = PHI, seed = SEED, rbar = rbar, T = T, gamma0 = GAMMA0,
  spc_ref = SPC_REF, na = NA, refs = refs, spc = SPC, osc = osc, cyc = cyc, late = { skip = late_skip, n = late_n, m = late },
  flow = flow, steps = STEPS, step_ref = STEP_REF, strain = STRAIN, tol = TOL, wall = wall,
  spc_ok = spc_ok, step_ok = step_ok, osc_orders = osc_orders }
