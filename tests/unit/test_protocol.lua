-- The protocol layer (lua/protocol.lua, the strain paths and stress control of
-- src/core/integrate.c): exact paths against closed forms, the step ramp limit, the
-- creep controller, AQS, field errors and errors at the caller's line.
local T = require "check"
local P = tsim.protocol
local here = "test_protocol.lua"

-- ---------------------------------------------------------------- exact paths
-- Cells that never touch (R = 0.5 µm on a lattice of spacing 10 µm), no noise: the
-- motion is purely affine, so every unwrapped position obeys
-- x_u(t) − x_u(0) = (γ(t) − γ(0))·y_u, with γ(t) the closed form of the protocol.
local A = tsim.celltype{ mu = 0 }
local function dilute()
  local cells, k = {}, 0
  for i = 0, 3 do for j = 0, 3 do for l = 0, 3 do
    k = k + 1
    cells[k] = { x = 10 * i + 1 + (k * 0.37) % 3, y = 10 * j + 2 + (k * 0.11) % 2, z = 10 * l + 1, R = 0.5, type = A }
  end end end
  return tsim.tissue{ box = 40, cells = cells }
end

-- run `proto` on a dilute tissue; gamma(time since start) is the closed form.
-- Checks every sample: positions, the tissue's strain and r.strain.
local function exact(name, proto, gamma, opts)
  local t = dilute()
  local u0, g0 = t:unwrapped(), t:strain()
  local worst, wstrain, wnom, count = 0, 0, 0, 0
  opts = opts or {}
  opts.noise = false
  opts.observers = { function(tt, s)
    local want = gamma(s.time)
    local u = tt:unwrapped()
    for i = 1, #u do
      local dx = (u[i].x - u0[i].x) - want * u0[i].y
      worst = math.max(worst, math.abs(dx), math.abs(u[i].y - u0[i].y), math.abs(u[i].z - u0[i].z))
    end
    wstrain = math.max(wstrain, math.abs((tt:strain() - g0) - want))
    wnom = math.max(wnom, math.abs(s.strain - want))
    count = count + 1
  end }
  local r = t:run(proto, opts)
  T.ok(count >= 5 and worst < 1e-9, ("%s: cells follow γ(t)·y exactly (%d samples, max |Δx| error %.2g µm)"):format(name, count, worst))
  T.ok(wstrain < 1e-12 and wnom < 1e-12, ("%s: tissue strain and r.strain equal γ(t) (errors %.2g, %.2g)"):format(name, wstrain, wnom))
  return r, t
end

local two_pi = 2 * math.pi
exact("oscillate", P.oscillate{ amplitude = 0.3, period = 400, cycles = 2.5 },
      function(s) return 0.3 * math.sin(two_pi * s / 400) end)
exact("oscillate with phase (jump to γ0 sin φ at t = 0)", P.oscillate{ amplitude = 0.2, period = 300, cycles = 1, phase = 0.7 },
      function(s) return 0.2 * math.sin(two_pi * s / 300 + 0.7) end)
exact("step with ramp", P.step{ strain = 0.4, time = 400, ramp = 55 },
      function(s) return s < 55 and 0.4 * s / 55 or 0.4 end, { every = 5 })
exact("step without ramp (sample at t = 0 after the jump)", P.step{ strain = -0.25, time = 100 },
      function() return -0.25 end)
exact("path (function)", P.path{ strain = function(s) return 1e-3 * s + 0.1 * math.sin(s / 50) end, time = 500 },
      function(s) return 1e-3 * s + 0.1 * math.sin(s / 50) end)
exact("path (points)", P.path{ points = { { 0, 0 }, { 100, 0.5 }, { 250, -0.2 }, { 300, -0.2 } }, time = 400 },
      function(s)
        if s <= 100 then return 0.5 * s / 100 end
        if s <= 250 then return 0.5 - 0.7 * (s - 100) / 150 end
        return -0.2
      end, { every = 10 })
exact("cyclic (triangle at |rate|)", P.cyclic{ amplitude = 0.2, rate = 1e-3, cycles = 2 },
      function(s)
        local q = (s * 1e-3 / 0.2) % 4 -- quarter periods
        if q <= 1 then return 0.2 * q elseif q <= 3 then return 0.2 * (2 - q) else return 0.2 * (q - 4) end
      end, { every = 20 })
exact("steady with a negative rate", P.steady{ rate = -2e-3, strain = 1.3 },
      function(s) return -2e-3 * s end)
exact("oscillate with the Heun integrator", P.oscillate{ amplitude = 0.3, period = 400, cycles = 1 },
      function(s) return 0.3 * math.sin(two_pi * s / 400) end, { integrator = "heun" })
local _, tr = exact("reversal: steady +, steady − (returns to the start)",
      P.sequence{ P.steady{ rate = 1e-3, strain = 0.6 }, P.steady{ rate = -1e-3, strain = 0.6 } },
      function(s) return s <= 600 and 1e-3 * s or 1e-3 * (1200 - s) end)
do -- back at the start: positions (wrapped) and strain
  local t0 = dilute()
  local p0, p1 = t0:positions(), tr:positions()
  local d = 0
  for i = 1, #p0 do d = math.max(d, math.abs(p0[i].x - p1[i].x), math.abs(p0[i].y - p1[i].y)) end
  T.ok(d < 1e-9 and math.abs(tr:strain()) < 1e-14, ("reversal returns every cell to its start (%.2g µm, strain %.2g)"):format(d, tr:strain()))
end

-- the sequence's bookkeeping: r.segment, r.segments, r.time since the start
do
  local t = dilute()
  local r = t:run(P.sequence{ P.rest{ time = 100 }, P.steady{ rate = 1e-3, time = 200 } }:rep(2), { noise = false, every = 50 })
  T.ok(#r.segments == 4 and r.segment[1] == 1 and r.segment[#r.segment] == 4, "rep(2) of a sequence of two: 4 segments, r.segment numbers them")
  T.near(r.time[#r.time], 600, 1e-9, "r.time is the time since the start of the run")
  T.near(r.strain[#r.strain], 0.4, 1e-12, "r.strain accumulates over the segments")
  local s = r.segments[4]
  T.ok(s.kind == "steady" and s.time[1] == 0 and math.abs(s.strain[#s.strain] - 0.2) < 1e-12,
       "r.segments[k]: its own time and strain from its start")
end

-- ---------------------------------------------------------------- with contacts
local function dense(seed)
  local t = tsim.tissue{ n = 150, phi = 0.8, seed = seed or 5 }
  t:relax()
  return t
end
local base = dense()

-- step with ramp -> 0 converges to the jump (noise off): the final stress
-- difference shrinks with the ramp
do
  local function final(ramp)
    local t = base:clone()
    local r = t:run(P.step{ strain = 0.02, time = 300, ramp = ramp }, { noise = false })
    return r.stress[#r.stress], t
  end
  local s0 = final(0)
  local d = {}
  for k, ramp in ipairs{ 30, 3, 0.3, 0.03 } do d[k] = math.abs(final(ramp) - s0) end
  T.ok(d[1] > d[2] and d[2] > d[3] and d[3] > d[4] and d[4] < 1e-3 * math.abs(s0),
       ("step: ramp 30, 3, 0.3, 0.03 s -> |σ − σ(jump)| = %.3g, %.3g, %.3g, %.3g Pa (σ = %.3g)"):format(d[1], d[2], d[3], d[4], s0))
end

-- with stability sub-steps, each sub-step takes its exact increment: the strain
-- ends on the closed form (a dense tissue at dt = 40 s needs sub-steps)
do
  local t = base:clone()
  local g0 = t:strain()
  local r = t:run(P.oscillate{ amplitude = 0.05, period = 2000, cycles = 1.3 }, { dt = 40, every = 400 })
  local want = g0 + 0.05 * math.sin(two_pi * 1.3)
  T.ok(r.stats.substeps > 0 and math.abs(t:strain() - want) < 1e-14,
       ("oscillate with %d sub-steps: strain %.17g vs γ0 sin(2π·1.3) = %.17g"):format(r.stats.substeps, t:strain(), want))
end

-- the first sample of a step is just after the jump: it equals the stress of the
-- tissue moved affinely by hand
do
  local t, u = base:clone(), base:clone()
  u:affine(0.01)
  local r = t:run(P.step{ strain = 0.01, time = 100 }, { noise = false })
  T.ok(r.stress[1] == -u:stress().xy and r.time[1] == 0, "step: sample 1 (t = 0) is the affinely jumped state")
end

-- creep: the controller holds the mean stress (docs/protocols.md: within 2 % of the
-- target without noise, within 10 % with noise at N = 150)
do
  local ref = base:clone()
  local rs = ref:shear{ rate = 1e-4, strain = 0.05, noise = false, every = 0.01 }
  local target = 0.5 * rs.stress[#rs.stress]
  local t = base:clone()
  local r = t:run(P.creep{ stress = target, time = 2e4 }, { noise = false })
  local c = r.segments[1].control
  T.ok(math.abs(c.mean) < 0.02 * target and c.samples > 100,
       ("creep (noise off): mean(−σxy − target) = %.3g Pa for target %.3g Pa, sd %.3g (%d samples)"):format(c.mean, target, c.sd, c.samples))
  T.ok(math.abs(r.stress[#r.stress] - target) < 0.02 * target, ("creep (noise off): final stress %.4g Pa vs target %.4g"):format(r.stress[#r.stress], target))
  T.ok(c.saturated == 0, "creep (noise off): a held stress: control.saturated = 0", c.saturated)
  -- a rate_max far below the rate the stress needs: the controller saturates and says so
  local ts = base:clone()
  local rsat = ts:run(P.creep{ stress = target, time = 2e4, rate_max = 1e-9 }, { noise = false })
  local cs = rsat.segments[1].control
  T.ok(cs.saturated > 0.9 and math.abs(cs.mean) > 0.1 * target,
       ("creep with rate_max 1e-9: control.saturated = %.2g, the stress missed by %.3g Pa"):format(cs.saturated, cs.mean))
  local tn = base:clone()
  local rn = tn:run(P.creep{ stress = 2 * target, time = 2e4 }, {})
  local cn = rn.segments[1].control
  T.ok(math.abs(cn.mean) < 0.1 * 2 * target, ("creep (noise on): mean(−σxy − target) = %.3g Pa for target %.3g Pa, sd %.3g"):format(cn.mean, 2 * target, cn.sd))
  local z = base:clone()
  local rz = z:run(P.creep{ stress = 0, time = 1e4 }, { noise = false })
  T.ok(rz.segments[1].control.target == 0 and math.abs(rz.stress[#rz.stress]) < 0.02 * target,
       ("creep{stress = 0}: recovery holds −σxy near 0 (final %.3g Pa)"):format(rz.stress[#rz.stress]))
end

-- AQS: the energy never rises within a minimisation; the first elastic branch
-- matches the modulus from central finite differences of the minimised stress
do
  local t = base:clone()
  local ftol = 1e-10 -- the stress of a minimum is as exact as the forces are small
  local r = t:run(P.aqs{ step = 1e-4, strain = 1e-3, ftol = ftol })
  local s = r.segments[1]
  local rises = 0
  for j = 2, #s.energy do if s.energy[j] > s.energy_before[j] then rises = rises + 1 end end
  T.ok(rises == 0 and #s.energy == 11, ("aqs: E after each minimisation <= E after its affine increment (%d increments)"):format(#s.energy - 1))
  local allconv = true
  for _, c in ipairs(s.converged) do allconv = allconv and c end
  T.ok(allconv, "aqs: every minimisation converged")
  local function minimised(dg)
    local c = base:clone()
    c:relax{ ftol = ftol }
    if dg ~= 0 then c:affine(dg); c:relax{ ftol = ftol } end
    return -c:stress().xy
  end
  local eps = 2e-5
  local G_fd = (minimised(eps) - minimised(-eps)) / (2 * eps)
  local G_aqs = (s.stress[2] - s.stress[1]) / (s.strain[2] - s.strain[1])
  T.close(G_aqs, G_fd, 0.02, ("aqs: first elastic branch slope %.4g Pa vs finite differences %.4g Pa"):format(G_aqs, G_fd))
  T.ok(r.time[1] == r.time[#r.time], "aqs: time does not advance")
  local tc = base:clone()
  local rc = tc:run(P.aqs{ step = 2e-3, amplitude = 0.01, cycles = 1, ftol = 1e-5 })
  T.near(rc.strain[#rc.strain], 0, 1e-15, "cyclic aqs returns to strain 0")
  T.ok(#rc.strain == 1 + 20, "cyclic aqs: 4 quarter cycles of 5 increments, plus the start")
end

-- steady through the driver is bitwise t:shear
do
  local a, b = base:clone(), base:clone()
  local ra = a:shear{ rate = 1e-4, strain = 0.02, dt = 10 }
  local rb = b:run(P.steady{ rate = 1e-4, strain = 0.02 }, { dt = 10 })
  local same = #ra.stress == #rb.stress
  for k = 1, #ra.stress do same = same and ra.stress[k] == rb.stress[k] and ra.strain[k] == rb.strain[k] end
  T.ok(same, ("t:run(steady) is bitwise t:shear (%d samples)"):format(#ra.stress))
  local c = base:clone()
  local ag = c:age{ time = 200, every = 50 }
  T.ok(#ag.samples.stress == 5 and ag.samples.stress[1] == -base:stress().xy, "t:age samples the stress (5 samples)")
end

-- the oscillate hook: r.segments[k].moduli from tsim.analysis.oscillatory, if present
do
  local saved = tsim.analysis.oscillatory
  local seen
  tsim.analysis.oscillatory = function(a) seen = a; return { storage = 1 } end
  local t = dilute()
  local r = t:run(P.oscillate{ amplitude = 0.01, period = 640, cycles = 1 }, { noise = false })
  T.ok(r.segments[1].moduli and r.segments[1].moduli.storage == 1 and seen.period == 640 and #seen.time == 65,
       "oscillate: r.segments[k].moduli is tsim.analysis.oscillatory of the step's series (64 samples per cycle)")
  tsim.analysis.oscillatory = saved
end

-- log-spaced samples
do
  local t = dilute()
  local r = t:run(P.rest{ time = 1e4, log_samples = 5 }, { noise = false })
  local steps = {}
  for k = 1, #r.step do steps[k] = r.step[k] - r.step[1] end
  T.ok(table.concat(steps, ",") == "0,1,10,100,1000", "rest{log_samples = 5}: samples at 0, 1, 10, 100, 1000 steps (" .. table.concat(steps, ",") .. ")")
end

-- ---------------------------------------------------------------- errors
local function raises_here(fn, patterns, name)
  local ok, msg = pcall(fn)
  msg = tostring(msg)
  local okp = not ok
  for _, p in ipairs(patterns) do okp = okp and msg:find(p, 1, true) ~= nil end
  T.ok(okp and msg:find(here, 1, true), name, msg)
end
local bad = {
  { function() P.steady{ rate = 1e-4 } end, { "tsim.protocol.steady", "'strain'", "'time'" } },
  { function() P.steady{ rate = 1e-4, strain = -1 } end, { "tsim.protocol.steady: field 'strain' must be > 0" } },
  { function() P.steady{ rat = 1e-4, strain = 1 } end, { "unknown field 'rat'", "did you mean 'rate'" } },
  { function() P.rest{} end, { "tsim.protocol.rest: field 'time' is required" } },
  { function() P.rest{ time = 10, log_samples = 1 } end, { "tsim.protocol.rest: field 'log_samples'" } },
  { function() P.oscillate{ amplitude = 0.1, period = -1, cycles = 1 } end, { "tsim.protocol.oscillate: field 'period' must be > 0 (s), got -1" } },
  { function() P.oscillate{ amplitude = 0.1, period = 10 } end, { "tsim.protocol.oscillate: field 'cycles' is required" } },
  { function() P.oscillate{ amplitude = 0.1, period = 10, cycles = 1, phase = "x" } end, { "tsim.protocol.oscillate: field 'phase' must be a number" } },
  { function() P.step{ strain = 0.1 } end, { "tsim.protocol.step: field 'time' is required" } },
  { function() P.step{ strain = 0.1, time = 10, ramp = -1 } end, { "tsim.protocol.step: field 'ramp' must be >= 0" } },
  { function() P.step{ strain = 0.1, time = 10, ramp = 20 } end, { "tsim.protocol.step: field 'ramp' must be < 'time'" } },
  { function() P.creep{ time = 10 } end, { "tsim.protocol.creep: field 'stress' is required" } },
  { function() P.creep{ stress = 1, time = 0 } end, { "tsim.protocol.creep: field 'time' must be > 0" } },
  { function() P.creep{ stress = 0 / 0, time = 10 } end, { "tsim.protocol.creep: field 'stress' must be in [-1e+09, 1e+09] (Pa) and finite" } },
  { function() P.path{ time = 10 } end, { "tsim.protocol.path", "'strain'", "'points'" } },
  { function() P.path{ strain = function() return 0 end } end, { "tsim.protocol.path: field 'time' is required" } },
  { function() P.path{ points = { { 0, 0 }, { 0, 1 } } } end, { "tsim.protocol.path: field 'points'", "times must increase" } },
  { function() P.path{ points = { { 0, "a" } } } end, { "tsim.protocol.path: field 'points': point 1" } },
  { function() P.aqs{ strain = 0.1 } end, { "tsim.protocol.aqs: field 'step' is required" } },
  { function() P.aqs{ step = 1e-3 } end, { "tsim.protocol.aqs", "'strain'", "'amplitude'" } },
  { function() P.aqs{ step = 1e-3, strain = 0.1, ftol = -1 } end, { "tsim.protocol.aqs: field 'ftol' must be > 0" } },
  { function() P.aqs{ step = 1e-3, strain = 0.1, cycles = 2 } end, { "tsim.protocol.aqs: field 'cycles' needs 'amplitude'" } },
  { function() P.cyclic{ amplitude = 0.1, rate = 0, cycles = 1 } end, { "tsim.protocol.cyclic: field 'rate' must be in (0" } },
  { function() P.cyclic{ amplitude = 0.1, rate = 1e-3 } end, { "tsim.protocol.cyclic: field 'cycles' is required" } },
  { function() P.sequence{} end, { "tsim.protocol.sequence: needs at least one protocol" } },
  { function() P.sequence{ P.rest{ time = 1 }, 3 } end, { "tsim.protocol.sequence: item 2 must be a protocol" } },
  { function() P.rest{ time = 1 }:rep(0) end, { "protocol:rep: the count must be an integer" } },
}
for k, b in ipairs(bad) do raises_here(b[1], b[2], ("constructor error %d at the caller's line: %s"):format(k, b[2][1])) end

local t = dilute()
raises_here(function() t:run(P.rest{ time = 10 }, { dtt = 1 }) end, { "tissue:run: unknown field 'dtt'", "did you mean 'dt'" }, "t:run: unknown field at the caller's line")
raises_here(function() t:run({}, {}) end, { "tissue:run: argument 1 must be a protocol" }, "t:run: not a protocol")
raises_here(function() t:shear{ rate = 1e-3, strain = 1e-9 } end, { "tissue:shear: strain 1e-09" }, "t:shear: less than one step, at the caller's line")
raises_here(function() t:age{ time = 1, steps = 1 } end, { "tissue:age: give exactly one of" }, "t:age: error at the caller's line")
raises_here(function() t:shear{ rate = 1e-3, strain = 0.1, xyz = "/tmp/x.xyz" } end, { "field 'xyz' needs 'frames'" }, "t:shear: xyz without frames")
raises_here(function() tsim.resumable(1) end, { "tsim.resumable: argument 1" }, "tsim.resumable: error at the caller's line")
raises_here(function() tsim.observe.d2min{ strains = {} } end, { "tsim.observe.d2min: field 'strains' must not be empty" }, "observe.d2min: error at the caller's line")
raises_here(function() tsim.observe.frames{} end, { "tsim.observe.frames: give exactly one of" }, "observe.frames: error at the caller's line")
raises_here(function() t:run(P.oscillate{ amplitude = 0.01, period = 100, cycles = 1 }, { observers = { tsim.observe.frames{ every = 0.01 } } }) end,
            { "strain-keyed observers need a constant-rate run" }, "strain-keyed observer refused on an oscillation, at the caller's line")
raises_here(function() dilute():run(P.path{ strain = function(s) return s > 50 and "x" or 0 end, time = 100 }, { noise = false }) end,
            { "tsim.protocol.path: field 'strain' must return a finite number, got x at t = 60 s" }, "path: a function returning a non-number")
-- N1, N2 in the continuum sign on a known tensor: two cells overlapping along x push
-- apart, a compression along x: virial s.xx > 0, continuum σxx = −s.xx < 0, σyy = σzz = 0,
-- so N1 = σxx − σyy < 0 and N2 = 0
do
  local t2 = tsim.tissue{ box = 88.0, cells = { { x = 10, y = 20, z = 30, R = 5 }, { x = 18, y = 20, z = 30, R = 5 } }, seed = 1 }
  local s = t2:stress()
  local r2 = t2:run(P.rest{ time = 1 }, { dt = 1, noise = false, progress = false })
  T.ok(s.xx > 0 and s.yy == 0 and r2.N1[1] == -s.xx and r2.N1[1] < 0 and r2.N2[1] == 0 and r2.units.N1 == "Pa",
       "N1 = sigma_xx - sigma_yy < 0 for a compression along x (tension positive), N2 = 0", r2.N1[1])
end
-- stress-controlled oscillation: -sigma_xy follows 0.3 sin(2 pi t / T); G', G'' from the
-- strain response agree with a strain-controlled oscillation at the strain amplitude
-- reached (measured: 40.0 vs 41.4 Pa and 9.6 vs 8.8 Pa at N = 150; the stress-controlled
-- tissue also creeps, 8e-4 strain per cycle, a slightly different state)
do
  local Tp = 2000
  local ts = base:clone()
  local rs = ts:run(P.oscillate{ stress_amplitude = 0.3, period = Tp, cycles = 4 }, { noise = false, dt = 10 })
  local sg = rs.segments[1]
  local amp = 0
  for i = 1, #sg.stress do if sg.time[i] > Tp then amp = math.max(amp, math.abs(sg.stress[i])) end end
  T.ok(math.abs(amp - 0.3) < 0.03 and sg.control.saturated == 0, "stress oscillation: the stress amplitude reached is 0.3 Pa (10 %)", amp)
  local m = sg.moduli
  local tg = base:clone()
  local m2 = tg:run(P.oscillate{ amplitude = m.amplitude, period = Tp, cycles = 4 }, { noise = false, dt = 10 }).segments[1].moduli
  T.ok(math.abs(m.storage / m2.storage - 1) < 0.1 and math.abs(m.loss / m2.loss - 1) < 0.2,
       ("stress oscillation: G' %.3g, G'' %.3g Pa against strain control %.3g, %.3g"):format(m.storage, m.loss, m2.storage, m2.loss))
  local g2 = m.storage ^ 2 + m.loss ^ 2
  T.ok(sg.compliance.storage == m.storage / g2 and sg.compliance.loss == m.loss / g2, "stress oscillation: J' = G'/|G*|^2, J'' = G''/|G*|^2")
end
-- the strain per step of a steady run: above 1e-3 (the accuracy report's range) it warns
T.ok(P.check_strain_step(0.01, 10) == true and P.check_strain_step(1e-5, 10) == false and P.max_strain_step == 1e-3,
     "steady: rate*dt = 0.1 is beyond the measured accuracy (warns), 1e-4 is within")
do -- creep without contacts: no stress to hold, the rate goes to its bound (0.01/dt)
  local tt = dilute()
  local r = tt:run(P.creep{ stress = 1, time = 1000 }, { noise = false })
  T.near(r.strain[#r.strain], 1e-3 * 1000, 1e-12, "creep without contacts: strain at rate_max = 0.01/dt")
  T.ok(r.segments[1].control.saturated == 1, "creep without contacts: control.saturated = 1 (the rate at rate_max throughout)",
       r.segments[1].control.saturated)
end
do -- time-keyed observers work on any protocol
  local fr = tsim.observe.frames{ times = { 0, 50, 100 } }
  local d = tsim.observe.d2min{ times = { 100 }, lag = 50, cutoff = 16 }
  local tt = dilute()
  tt:run(P.oscillate{ amplitude = 0.2, period = 100, cycles = 1 }, { noise = false, observers = { fr, d } })
  T.ok(#fr.frames == 3 and d.results[1] and d.results[1].mean < 1e-10 and d.results[1].time == 100,
       "time-keyed observers (frames, d2min) on an oscillation: 3 frames, affine D²min = 0")
end

-- outputs are checked when the call starts (before any work), and by tsim.check_output
do
  local dir = os.tmpname()
  os.remove(dir)
  os.execute("mkdir -p " .. dir)
  local path = dir .. "/a.h5"
  local f = io.open(path, "w"); f:write("x"); f:close()
  local before = t:step()
  raises_here(function() t:run(P.rest{ time = 1e6 }, { output = path }) end, { "tissue:run: output '" .. path .. "' exists", "overwrite = true" },
              "t:run: an existing output is refused at the call")
  T.ok(t:step() == before, "the refused run took no step")
  raises_here(function() t:shear{ rate = 1e-3, strain = 1, output = dir .. "/no/such/dir/x.h5" } end, { "does not exist" }, "t:shear: a missing directory is refused at the call")
  raises_here(function() t:age{ steps = 1, output = path } end, { "tissue:age: output", "exists" }, "t:age: an existing output is refused at the call")
  raises_here(function() tsim.check_output(path) end, { "tsim.check_output: output '" .. path .. "' exists" }, "tsim.check_output: existing file")
  T.ok(tsim.check_output(path, true) == path and tsim.check_output(dir .. "/new.h5") == dir .. "/new.h5", "tsim.check_output accepts overwrite and new files")
  os.execute("chmod 555 " .. dir)
  local probe = io.open(dir .. "/probe", "w")
  if probe then -- running as root: permissions do not bind
    probe:close(); os.remove(dir .. "/probe")
    T.ok(true, "not-writable directory: skipped (permissions do not apply to this user)")
  else
    raises_here(function() tsim.check_output(dir .. "/new.h5") end, { "is not writable" }, "tsim.check_output: not-writable directory")
  end
  os.execute("chmod 755 " .. dir)
  os.execute("rm -rf " .. dir)
end

T.done()
