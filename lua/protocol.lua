-- tsim.protocol — rheometer protocols as values, and the one driver that runs any
-- protocol or sequence of them (t:run).  t:shear and t:age (lua/init.lua) are thin
-- calls of the same driver.  Equations, conventions, the creep control law,
-- sampling, observers and checkpoints: docs/protocols.md.
--
--   local P = tsim.protocol
--   local prog = P.sequence{ P.steady{ rate = 1e-4, strain = 0.5 }, P.rest{ time = 1e4 },
--                            P.oscillate{ amplitude = 0.02, period = 1e4, cycles = 3 } }
--   local r = t:run(prog, { dt = 10, output = "run.h5" })
--   r.time, r.strain, r.stress, r.sigma, r.segment, r.segments[k]
--
-- The driver advances the tissue in chunks between samples and observer events:
-- steady with t:advance{ rate } (the constant-rate integrator, bitwise that of
-- t:shear), the prescribed paths with t:advance_path{ path } (the core moves the
-- offset and the affine velocity by the exact increment of each (sub-)step),
-- creep with t:advance_path{ control } (a PI controller in the core), AQS with
-- t:affine and t:relax.
--
-- The module is a table of small functions: install(tsim) puts tsim.protocol (P
-- below), t:run and the driver (tsim._layer.drive, used by t:shear and t:age) in place.
local thermo = require "tsim.thermo"
local Mod = {}
local M, L, serialize, raise, ucheck -- set by install: the module table, lua/init.lua's helpers
local run_spec -- t:run's options: the shared run fields (lua/init.lua) and the sampling, made by install
local P = {}

local Proto = {}
Proto.__index = Proto
local function is_proto(v) return getmetatable(v) == Proto end
P.is_protocol = is_proto

local function make(kind, o) return setmetatable({ kind = kind, o = o }, Proto) end

-- ------------------------------------------------------------ constructors
local sampling = {
  every = { kind = "number", min = 0, min_open = true, unit = "s" },
  log_samples = { kind = "integer", min = 2, max = 1e6 },
}
local function with_sampling(spec, log)
  local s = {}
  for k, v in pairs(spec) do s[k] = v end
  s.every = sampling.every
  if log then s.log_samples = sampling.log_samples end
  return s
end

local steady_spec = with_sampling({
  rate = { kind = "number", required = true, min = -1e3, max = 1e3, unit = "1/s" },
  strain = { kind = "number", min = 0, min_open = true, unit = "1" },
  time = { kind = "number", min = 0, min_open = true, unit = "s" },
})
--- tsim.protocol.steady{ rate, strain | time }: constant rate (may be negative);
-- `strain` (> 0) is the amount applied, in the direction of sign(rate).
function P.steady(opts)
  local o = ucheck("tsim.protocol.steady", opts, steady_spec)
  if (o.strain == nil) == (o.time == nil) then
    raise("tsim.protocol.steady: give exactly one of 'strain' (> 0, the amount applied) or 'time' (s)")
  end
  if o.rate == 0 and o.strain then raise("tsim.protocol.steady: field 'rate' must be nonzero with 'strain' (use rest{} or 'time')") end
  return make("steady", o)
end

local rest_spec = with_sampling({ time = { kind = "number", required = true, min = 0, min_open = true, unit = "s" } }, true)
--- tsim.protocol.rest{ time }: no imposed strain; the stress relaxes.
function P.rest(opts) return make("rest", ucheck("tsim.protocol.rest", opts, rest_spec)) end

local osc_spec = with_sampling({
  amplitude = { kind = "number", required = true, min = 0, min_open = true, max = 1e3, unit = "1" },
  period = { kind = "number", required = true, min = 0, min_open = true, unit = "s" },
  cycles = { kind = "number", required = true, min = 0, min_open = true, max = 1e9, unit = "cycles" },
  phase = { kind = "number", default = 0, min = -1e3, max = 1e3, unit = "rad" },
})
local sosc_spec -- stress control: the creep controller's fields and stress_amplitude
--- tsim.protocol.oscillate{ amplitude, period, cycles, phase = 0 }:
-- γ(t) = γ0 sin(2πt/T + phase) about the strain at its start; with stress_amplitude
-- instead, −σxy follows σ0 sin(2πt/T + phase) by the creep controller (docs/protocols.md).
function P.oscillate(opts)
  if type(opts) == "table" and opts.stress_amplitude ~= nil then
    local o = ucheck("tsim.protocol.oscillate", opts, sosc_spec)
    o.stress, o.time, o.oscillate = 0, o.cycles * o.period, true
    return make("creep", o)
  end
  return make("oscillate", ucheck("tsim.protocol.oscillate", opts, osc_spec))
end

local step_spec = with_sampling({
  strain = { kind = "number", required = true, min = -1e3, max = 1e3, unit = "1" },
  time = { kind = "number", required = true, min = 0, min_open = true, unit = "s" },
  ramp = { kind = "number", default = 0, min = 0, unit = "s" },
}, true)
--- tsim.protocol.step{ strain, time, ramp = 0 }: an affine jump (or a linear ramp
-- of `ramp` s), then hold; `time` is the whole step, ramp included.
function P.step(opts)
  local o = ucheck("tsim.protocol.step", opts, step_spec)
  if o.strain == 0 then raise("tsim.protocol.step: field 'strain' must be nonzero, got 0") end
  if o.ramp >= o.time then
    raise(("tsim.protocol.step: field 'ramp' must be < 'time' (%g s), got %g"):format(o.time, o.ramp))
  end
  return make("step", o)
end

local creep_spec = with_sampling({
  stress = { kind = "number", required = true, min = -1e9, max = 1e9, unit = "Pa" },
  time = { kind = "number", required = true, min = 0, min_open = true, unit = "s" },
  control_every = { kind = "integer", default = 5, min = 1, max = 1e6, unit = "steps" },
  gain = { kind = "number", default = 0.5, min = 0, min_open = true, max = 2, unit = "1" },
  integral_time = { kind = "number", min = 0, min_open = true, unit = "s" },
  rate_max = { kind = "number", min = 0, min_open = true, max = 1e3, unit = "1/s" },
}, true)
sosc_spec = with_sampling({
  stress_amplitude = { kind = "number", required = true, min = 0, min_open = true, max = 1e9, unit = "Pa" },
  period = osc_spec.period, cycles = osc_spec.cycles, phase = osc_spec.phase,
  control_every = creep_spec.control_every, gain = creep_spec.gain, integral_time = creep_spec.integral_time,
  rate_max = creep_spec.rate_max,
})
--- tsim.protocol.creep{ stress, time }: −σxy held at `stress` (Pa; 0 = recovery)
-- by a PI controller on the rate (docs/protocols.md).
function P.creep(opts) return make("creep", ucheck("tsim.protocol.creep", opts, creep_spec)) end

local path_spec = with_sampling({
  strain = { kind = "function" },
  points = { kind = "table" },
  time = { kind = "number", min = 0, min_open = true, unit = "s" },
})
--- tsim.protocol.path{ strain = function(t) | points = {{t, γ}, ...}, time }
function P.path(opts)
  local fn = "tsim.protocol.path"
  local o = ucheck(fn, opts, path_spec)
  if (o.strain == nil) == (o.points == nil) then
    raise(fn .. ": give exactly one of 'strain' (a function of t, s) or 'points' ({{t, strain}, ...})")
  end
  if o.points then
    local ts, gs = {}, {}
    for k, pt in ipairs(o.points) do
      local a, b = type(pt) == "table" and pt[1], type(pt) == "table" and pt[2]
      if type(a) ~= "number" or type(b) ~= "number" or a ~= a or b ~= b or math.abs(a) == math.huge or math.abs(b) == math.huge then
        raise(("%s: field 'points': point %d must be {t, strain} with finite numbers"):format(fn, k))
      end
      if a < 0 then raise(("%s: field 'points': point %d has t = %g < 0"):format(fn, k, a)) end
      if k > 1 and not (a > ts[k - 1]) then
        raise(("%s: field 'points': times must increase (point %d: %g after %g)"):format(fn, k, a, ts[k - 1]))
      end
      ts[k], gs[k] = a, b
    end
    if #ts < 1 then raise(fn .. ": field 'points' must hold at least one point {t, strain}") end
    o.t, o.g = ts, gs
    o.time = o.time or ts[#ts]
    if not (o.time > 0) then raise(fn .. ": field 'time' is required (s, > 0) when the points end at t = 0") end
  elseif not o.time then
    raise(fn .. ": field 'time' is required (a number > 0 (s)) with 'strain'")
  end
  return make("path", o)
end

local aqs_spec = {
  step = { kind = "number", required = true, min = 0, min_open = true, max = 1, unit = "1" },
  strain = { kind = "number", min = -1e3, max = 1e3, unit = "1" },
  amplitude = { kind = "number", min = 0, min_open = true, max = 1e3, unit = "1" },
  cycles = { kind = "integer", min = 1, max = 1e6 },
  ftol = { kind = "number", min = 0, min_open = true, unit = "uN" },
  max_iter = { kind = "integer", min = 1, max = 1e9 },
  method = { kind = "string", choices = { "fire", "cg", "fire1" } },
  warm = { kind = "boolean" },
  predict = { kind = "boolean" },
}
--- tsim.protocol.aqs{ step, strain | amplitude, cycles, ftol, max_iter, method, warm, predict }:
-- athermal quasistatic shear: minimise, then affine increments of `step`, each
-- followed by a minimisation (t:relax{ method }) to max|F| <= ftol (µN).
-- `amplitude` + `cycles`: cyclic AQS.  warm (default true): each minimisation
-- starts from the adaptive step the previous one ended with (FIRE: dt; CG: the
-- step length), not from a cold start; velocities and directions start at zero.
-- predict (default true): each step starts from the affine state plus the last
-- step's non-affine displacement (scaled by the ratio of the increments), kept
-- only when it lowers the energy (r.segments[k].predicted).
function P.aqs(opts)
  local fn = "tsim.protocol.aqs"
  local o = ucheck(fn, opts, aqs_spec)
  if (o.strain == nil) == (o.amplitude == nil) then
    raise(fn .. ": give exactly one of 'strain' (signed total) or 'amplitude' (with 'cycles')")
  end
  if o.strain == 0 then raise(fn .. ": field 'strain' must be nonzero, got 0") end
  if o.cycles and not o.amplitude then raise(fn .. ": field 'cycles' needs 'amplitude'") end
  if o.amplitude then o.cycles = o.cycles or 1 end
  local span = o.amplitude or math.abs(o.strain)
  if o.step > span then raise(("%s: field 'step' (%g) must not exceed the %s (%g)"):format(fn, o.step, o.amplitude and "amplitude" or "strain", span)) end
  return make("aqs", o)
end

local cyclic_spec = with_sampling({
  amplitude = { kind = "number", required = true, min = 0, min_open = true, max = 1e3, unit = "1" },
  rate = { kind = "number", required = true, min = 0, min_open = true, max = 1e3, unit = "1/s" },
  cycles = { kind = "number", required = true, min = 0, min_open = true, max = 1e9, unit = "cycles" },
})
--- tsim.protocol.cyclic{ amplitude, rate, cycles }: triangular strain
-- 0 → γ0 → −γ0 → 0 at constant |rate| (period 4γ0/rate).
function P.cyclic(opts) return make("cyclic", ucheck("tsim.protocol.cyclic", opts, cyclic_spec)) end

--- tsim.protocol.sequence{ p1, p2, ... }: the steps one after the other.
function P.sequence(list)
  local fn = "tsim.protocol.sequence"
  if type(list) ~= "table" or is_proto(list) then
    raise(fn .. ": expected an array of protocols {p1, p2, ...}, got " .. (is_proto(list) and "a protocol" or type(list)))
  end
  for k in pairs(list) do
    if math.type(k) ~= "integer" or k < 1 or k > #list then raise(("%s: unknown field '%s' (give an array of protocols)"):format(fn, tostring(k))) end
  end
  if #list == 0 then raise(fn .. ": needs at least one protocol") end
  local items = {}
  for k, p in ipairs(list) do
    if not is_proto(p) then raise(("%s: item %d must be a protocol (tsim.protocol.*), got %s"):format(fn, k, type(p))) end
    items[k] = p
  end
  return setmetatable({ kind = "sequence", items = items }, Proto)
end

--- p:rep(k): the protocol k times in a row.
function Proto:rep(k)
  if math.type(k) ~= "integer" and not (type(k) == "number" and k == math.floor(k)) or k < 1 or k > 1e6 then
    raise(("protocol:rep: the count must be an integer in [1, 1e6], got %s"):format(tostring(k)))
  end
  local items = {}
  for i = 1, math.tointeger(k) do items[i] = self end
  return setmetatable({ kind = "sequence", items = items }, Proto)
end

-- the leaf steps of a protocol, in order
local function flatten(p, out)
  out = out or {}
  if p.kind == "sequence" then
    for _, q in ipairs(p.items) do flatten(q, out) end
  else
    out[#out + 1] = p
  end
  return out
end
P.flatten = flatten

-- a plain description (no functions): for the signature, the output and tostring
local function describe(p)
  if p.kind == "sequence" then
    local d = { kind = "sequence" }
    for k, q in ipairs(p.items) do d[k] = describe(q) end
    return d
  end
  local d = { kind = p.kind }
  for k, v in pairs(p.o) do
    if type(v) == "function" then d[k] = "function"
    elseif k ~= "t" and k ~= "g" then d[k] = v end
  end
  return d
end
P.describe = describe
-- tostring(p): the call that makes it, e.g. tsim.protocol.oscillate{amplitude = 0.01, cycles = 2, ...}
local function show(p)
  if p.kind == "sequence" then
    local items = {}
    for k, q in ipairs(p.items) do items[k] = show(q) end
    return "tsim.protocol.sequence{ " .. table.concat(items, ", ") .. " }"
  end
  local d, keys, parts = describe(p), {}, {}
  for k in pairs(d) do if k ~= "kind" then keys[#keys + 1] = k end end
  table.sort(keys)
  for _, k in ipairs(keys) do
    local v = d[k]
    if math.type(v) == "float" then v = ("%.6g"):format(v)
    elseif type(v) == "table" then v = ("{… %d entries}"):format(#v)
    elseif type(v) == "string" and v ~= "function" then v = ("%q"):format(v) end
    parts[#parts + 1] = k .. " = " .. tostring(v)
  end
  return ("tsim.protocol.%s{%s}"):format(p.kind, table.concat(parts, ", "))
end
Proto.__tostring = show

-- ------------------------------------------------------------ compiling
-- A segment (one leaf step) is a list of phases, each `steps` steps of `dt` in one
-- mode, and a sampling plan: the steps of the segment (counted from its start,
-- over its phases) after which a sample is taken; 0 is the start sample.
local function round(x) return math.floor(x + 0.5) end
local function nsteps_of(time, dt) return math.max(1, round(time / dt)) end

local function plan_every(nsteps, per)
  return { per = math.max(1, per) }
end
-- log_samples = k: k times log-spaced from dt to the end, as whole steps (unique)
local function plan_log(nsteps, k)
  local set, list = { [0] = true, [nsteps] = true }, { 0, nsteps }
  for i = 0, k - 3 do -- the start, then k − 1 times from one step to the end
    local s = round(math.exp(math.log(nsteps) * i / (k - 2)))
    s = math.max(1, math.min(nsteps, s))
    if not set[s] then set[s] = true; list[#list + 1] = s end
  end
  table.sort(list)
  return { set = set, list = list }
end
local function due(plan, k, nsteps)
  if k == nsteps or k == 0 then return true end
  if plan.set then return plan.set[k] == true end
  return k % plan.per == 0
end
local function next_due(plan, k, nsteps)
  if plan.set then
    for _, s in ipairs(plan.list) do if s > k then return s end end
    return nsteps
  end
  return math.min((k // plan.per + 1) * plan.per, nsteps)
end

-- the sampling of a segment: its own `every` (s) or `log_samples`, else the run's
-- (log_samples only for the kinds that take it), else the kind's default
local function sample_plan(o, ro, nsteps, dt, default_per, logok)
  if o.every then return plan_every(nsteps, round(o.every / dt)) end
  if o.log_samples then return plan_log(nsteps, o.log_samples) end
  if ro.every then return plan_every(nsteps, round(ro.every / dt)) end
  if ro.log_samples and logok then return plan_log(nsteps, ro.log_samples) end
  return plan_every(nsteps, default_per)
end

-- compile(leaf, run options, tissue) -> segment
-- the largest strain per step the accuracy report measured (docs/accuracy.md (i):
-- 1e-5 1/s × 100 s, error <= 1.5e-3 of the stress); above it a steady run warns once
-- per (rate, dt) with the dt to use (docs/rheometer.md measures the error above it)
P.max_strain_step = 1e-3
local warned_step = {}
function P.check_strain_step(rate, dt)
  local g = math.abs(rate) * dt
  local key = rate .. "@" .. dt
  if g > P.max_strain_step and not warned_step[key] then
    warned_step[key] = true
    io.stderr:write(("tsim.protocol.steady: warning: strain per step rate·dt = %.3g exceeds %g, beyond what "
                     .. "docs/accuracy.md measured; use dt <= %.3g s for rate %g 1/s\n"):format(
                     g, P.max_strain_step, P.max_strain_step / math.abs(rate), rate))
  end
  return g > P.max_strain_step
end

local function compile(p, ro, t)
  local o, dt = p.o, ro.dt
  local seg = { kind = p.kind, o = o, dt = dt, phases = {} }
  local function phase(ph) seg.phases[#seg.phases + 1] = ph; return ph end
  if p.kind == "steady" then
    local n = o.strain and round(o.strain / (math.abs(o.rate) * dt)) or round(o.time / dt)
    if n < 1 then raise(("tsim.protocol.steady: strain %g at rate %g 1/s and dt %g s is less than one step"):format(o.strain or 0, o.rate, dt)) end
    phase{ mode = "rate", rate = o.rate, steps = n, dt = dt }
    seg.plan = sample_plan(o, ro, n, dt, o.rate ~= 0 and round(0.005 / (math.abs(o.rate) * dt)) or round(n / 100))
    P.check_strain_step(o.rate, dt)
  elseif p.kind == "rest" then
    local n = nsteps_of(o.time, dt)
    phase{ mode = "rate", rate = 0, steps = n, dt = dt }
    seg.plan = sample_plan(o, ro, n, dt, round(n / 100), true)
  elseif p.kind == "oscillate" then
    local n = nsteps_of(o.cycles * o.period, dt)
    local path = { kind = "sine", amplitude = o.amplitude, period = o.period, phase = o.phase }
    phase{ mode = "path", path = path, steps = n, dt = dt, jump = o.amplitude * math.sin(o.phase) }
    seg.plan = sample_plan(o, ro, n, dt, round(o.period / 64 / dt))
  elseif p.kind == "cyclic" then
    local T4 = o.amplitude / o.rate -- a quarter period
    local ts, gs = { 0 }, { 0 }
    local q = math.ceil(o.cycles * 4)
    for k = 1, q do
      ts[k + 1] = k * T4
      local m = k % 4
      gs[k + 1] = (m == 1 and o.amplitude) or (m == 3 and -o.amplitude) or 0
    end
    local total = o.cycles * 4 * T4
    local n = nsteps_of(total, dt)
    phase{ mode = "path", path = { kind = "points", t = ts, strain = gs }, steps = n, dt = dt, jump = 0 }
    seg.plan = sample_plan(o, ro, n, dt, round(4 * T4 / 64 / dt))
    seg.period = 4 * T4
  elseif p.kind == "path" then
    local n = nsteps_of(o.time, dt)
    if o.points then
      local path = { kind = "points", t = o.t, strain = o.g }
      phase{ mode = "path", path = path, steps = n, dt = dt, jump = t:path_strain(path, 0) }
    else
      local g0 = o.strain(0)
      if type(g0) ~= "number" or g0 ~= g0 or math.abs(g0) == math.huge then
        raise(("tsim.protocol.path: field 'strain' must return a finite number, got %s at t = 0"):format(tostring(g0)))
      end
      phase{ mode = "function", fn = o.strain, steps = n, dt = dt, jump = g0 }
    end
    seg.plan = sample_plan(o, ro, n, dt, round(n / 100))
  elseif p.kind == "step" then
    local hold_dt = dt
    if o.ramp > 0 then
      -- the ramp in whole steps of at most dt (so a ramp shorter than dt is one
      -- short step: ramp -> 0 converges to the jump)
      local nr = math.max(1, math.ceil(o.ramp / dt - 1e-9))
      local rdt = o.ramp / nr
      phase{ mode = "path", path = { kind = "points", t = { 0, o.ramp }, strain = { 0, o.strain } }, steps = nr, dt = rdt, jump = 0 }
    end
    local nh = math.max(1, round((o.time - o.ramp) / hold_dt))
    phase{ mode = "rate", rate = 0, steps = nh, dt = hold_dt, jump = o.ramp == 0 and o.strain or 0, hold = o.strain }
    local n = 0
    for _, ph in ipairs(seg.phases) do n = n + ph.steps end
    seg.plan = sample_plan(o, ro, n, dt, round(n / 100), true)
  elseif p.kind == "creep" then
    local n = nsteps_of(o.time, dt)
    phase{ mode = "control", steps = n, dt = dt }
    seg.plan = sample_plan(o, ro, n, dt, o.oscillate and round(o.period / 64 / dt) or round(n / 100), not o.oscillate)
  elseif p.kind == "aqs" then
    -- increments: monotonic to `strain`, or cycles of 0 → A → −A → 0
    local incs = {}
    if o.amplitude then
      local q = math.max(1, round(o.amplitude / o.step))
      local d = o.amplitude / q
      for _ = 1, o.cycles do
        for _ = 1, q do incs[#incs + 1] = d end
        for _ = 1, 2 * q do incs[#incs + 1] = -d end
        for _ = 1, q do incs[#incs + 1] = d end
      end
    else
      local q = math.max(1, round(math.abs(o.strain) / o.step))
      local d = o.strain / q
      for _ = 1, q do incs[#incs + 1] = d end
    end
    phase{ mode = "aqs", steps = #incs, incs = incs, dt = dt }
    seg.plan = plan_every(#incs, 1)
  end
  seg.steps = 0
  for _, ph in ipairs(seg.phases) do seg.steps = seg.steps + ph.steps end
  return seg
end

-- ------------------------------------------------------------ the driver
local run_fields = {
  every = { kind = "number", min = 0, min_open = true, unit = "s" },
  log_samples = { kind = "integer", min = 2, max = 1e6 },
  thermo = { kind = "number", min = 0, min_open = true, unit = "s" },
}

local function new_stats() return { steps = 0, substeps = 0, rebuilds = 0, max_stability = 0 } end

-- creep controller gains from the affine modulus G (Pa) of the current state:
-- kp = gain/(G·Δt_c), ki = kp/τ_i (docs/protocols.md)
local function creep_control(t, o, dt)
  local c = t:clone()
  local s0 = c:stress()
  local dg = 1e-4
  c:affine(dg)
  local s1 = c:stress()
  c:close()
  local G = (s0.xy - s1.xy) / dg
  local G_used = (G > 1e-12) and G or 1.0
  local every = o.control_every
  local dtc = every * dt
  local kp = o.gain / (G_used * dtc)
  local ti = o.integral_time or 20 * dtc
  return { target = o.stress, kp = kp, ki = kp / ti, rate_max = o.rate_max or 0.01 / dt, every = every,
           rate = 0, integral = 0, count = 0, last = 0, samples = 0, sum_e = 0, sum_e2 = 0 }, G
end

-- ------------------------------------------------------------ the driver's phases
-- The driver's state is one table D: the tissue t, the compiled segments segs, the
-- checked options o, the caller's ctx and fn; the run's total steps; the observers
-- (functions called at every sample), the observer objects' events (offset -> list)
-- and their sorted offsets ev_steps with the next one's index ei; the progress line
-- (show, done), the run log th and the H5MD file f; the result r and the resumable
-- state st (both checkpointed); adv, the t:advance arguments reused between calls.

-- the run's total steps, within the engine's bound on a call's steps
local function count_steps(D)
  local total = 0
  for _, s in ipairs(D.segs) do total = total + s.steps end
  if total > 1e12 then -- the engine's bound on a call's steps, said in the user's terms
    raise(("%s: dt = %s s is below the smallest step this run allows (%.3g s: at most 1e12 steps, got %.3g)")
          :format(D.fn, thermo.num(D.o.dt), D.o.dt * total / 1e12, total))
  end
  D.total = total
end

-- observers: functions at every sample; objects plan the steps they need (events)
local function plan_observers(D)
  local o, fn = D.o, D.fn
  local observers, ev_obs, events = {}, {}, {}
  for i, ob in ipairs(o.observers or {}) do
    if type(ob) == "function" then observers[#observers + 1] = ob
    elseif type(ob) == "table" and type(ob.plan) == "function" and type(ob.at) == "function" then
      ev_obs[#ev_obs + 1] = ob
    else
      raise(("%s: observers[%d] must be a function(t, sample) or an observer (tsim.observe.*), got %s"):format(fn, i, type(ob)))
    end
  end
  if o.observe then observers[#observers + 1] = o.observe end
  for _, ob in ipairs(ev_obs) do
    for _, k in ipairs(ob:plan(D.ctx.info)) do
      if math.type(k) ~= "integer" then raise(fn .. ": an observer planned a non-integer step") end
      if k >= 0 and k <= D.total then
        events[k] = events[k] or {}
        table.insert(events[k], ob)
      end
    end
  end
  local ev_steps = {}
  for k in pairs(events) do ev_steps[#ev_steps + 1] = k end
  table.sort(ev_steps)
  D.observers, D.ev_obs, D.events, D.ev_steps, D.ei = observers, ev_obs, events, ev_steps, 1
end

-- the checkpoint this tissue was restored from, if it continues this run (else nil)
local function take_resume(D)
  local t, o, ctx, fn = D.t, D.o, D.ctx, D.fn
  if o.xyz and not o.frames then raise(fn .. ": field 'xyz' needs 'frames' (write a frame every that many samples)") end
  if o.dump and not o.frames then raise(fn .. ": field 'dump' needs 'frames' (write a frame every that many samples)") end
  local resume = L.pending[t]
  L.pending[t] = nil
  if resume and resume.protocol == ctx.protocol and resume.signature ~= ctx.signature then
    raise(("%s: this tissue was restored from a checkpoint of a %s with other options; " ..
           "call it with the same protocol and options to continue it, or use a fresh tissue"):format(fn, ctx.kind or ctx.protocol))
  end
  if resume and resume.protocol ~= ctx.protocol then resume = nil end
  if resume and #D.ev_obs > 0 then
    raise(fn .. ": observer objects cannot be resumed from a checkpoint (their stored frames are not saved); " ..
          "resume without them or rerun from the start")
  end
  return resume
end

-- every output checked before any work (lua/output.lua: the one rule), then the
-- progress line, the run log and the H5MD file opened (or reopened to continue)
local function prepare_outputs(D, resume)
  local t, o, ctx = D.t, D.o, D.ctx
  L.check_run_outputs(o, D.fn, resume ~= nil)
  local progress = o.progress
  if progress == nil and o.thermo then progress = false end -- the table instead of the bar
  D.show, D.done = L.progress_line(L.want_progress(progress, D.total * t:n()))
  D.th = thermo.open{ fn = D.fn, thermo = o.thermo, log = o.log, overwrite = o.overwrite, append = resume ~= nil,
                      n = t:n(), clock = M.clock, raise = raise }
  local ok_out, f = pcall(function()
    return (resume and o.output) and L.resume_output(t, o, ctx.protocol, ctx.extra, resume.r, resume.nframes, resume.st.tabs)
           or L.open_output(t, o, ctx.protocol, ctx.extra)
  end)
  if not ok_out then thermo.close(D.th, nil, true); error(f, 0) end
  D.f = f
end

-- the result and the state: new, or those of the checkpoint (the frame files cut
-- back to the frames it had written)
local function start_state(D, resume)
  local t, o, ctx = D.t, D.o, D.ctx
  local r = { strain = {}, stress = {}, sigma = {}, time = {}, step = {}, dt = o.dt, N1 = {}, N2 = {},
              units = { strain = "1", stress = "Pa", time = "s", N1 = "Pa", N2 = "Pa" } }
  if ctx.segment_series then r.segment = {} end
  if o.output then r.energy, r.contacts = {}, {} end -- H5MD observables energy, contacts
  for k, v in pairs(ctx.r_extra or {}) do r[k] = v end
  local st = { stats = new_stats(), seg = 1, phase = 1, k = 0, kseg = 0, offset = 0, nsample = 0, nframes = 0,
               time0 = t:time(), gseg0 = 0, gnow = 0, tstrain0 = t:strain(), started = false, extras = {}, tabs = {},
               ctl = nil }
  D.wall0 = M.clock()
  if resume then
    r, st = resume.r, resume.st
    if o.xyz then L.truncate_xyz(o.xyz, st.nframes, t:n()) end
    if o.dump then L.truncate_dump(o.dump, L.dump_lines(st.nframes, t:n(), o.dump_time)) end
  end
  D.r, D.st = r, st
  D.adv = { dt = o.dt, integrator = o.integrator, stability = o.stability, stability_limit = o.stability_limit,
            noise = o.noise, tolerance = o.tolerance, noise_grid = o.noise_grid }
end

-- ------------------------------------------------------------ sampling
local function strip_position(err) return (tostring(err):gsub("^[^\n]-:%d+: ", "")) end

local function save_checkpoint(D)
  local t, st = D.t, D.st
  local ok, err = pcall(t.checkpoint, t, D.o.checkpoint, serialize.dump{ protocol = D.ctx.protocol, signature = D.ctx.signature,
                                                                        r = D.r, st = st, nframes = st.nframes })
  if not ok then raise(D.fn .. ": " .. strip_position(err)) end
end
-- a checkpoint every checkpoint_every samples (default 10), if asked for
local function maybe_checkpoint(D)
  if D.o.checkpoint and (D.st.nsample - 1) % (D.o.checkpoint_every or 10) == 0 then save_checkpoint(D) end
end

-- the frames (every `frames` samples) and the sample in the H5MD file; a failed write
-- (a full disk) is raised naming the user's call first
local function write_outputs(D, k)
  local t, o, r, st, f = D.t, D.o, D.r, D.st, D.f
  local ok, err = pcall(function()
    if o.frames and (st.nsample - 1) % o.frames == 0 then
      if f then L.write_frame(f, t) end
      if o.xyz then L.write_xyz_frame(o.xyz, t, st.nframes > 0, o) end
      if o.dump then L.write_dump_frame(o.dump, t, st.nframes > 0, o) end
      st.nframes = st.nframes + 1
    end
    if f then
      L.write_sample(f, r, k, t:time())
      if r.segment then f:series("segment", "1", r.step[k], t:time(), st.seg) end
      f:flush()
    end
  end)
  if not ok then raise(D.fn .. ": " .. strip_position(err)) end
end

-- one sample: the stress into r, the run log, the observers, the outputs
local function sample(D)
  local t, r, st, ctx = D.t, D.r, D.st, D.ctx
  local s = t:stress()
  local k = #r.strain + 1
  r.strain[k] = st.gnow
  r.time[k] = ctx.abs_time and t:time() or t:time() - st.time0
  r.step[k] = t:step()
  st.tabs[k] = t:time()
  r.stress[k] = -s.xy
  r.sigma[k] = s
  -- normal stress differences in the continuum sign (tension positive): σ = −(the
  -- virial-sign tensor of t:stress()), N1 = σxx − σyy, N2 = σyy − σzz
  r.N1[k], r.N2[k] = s.yy - s.xx, s.zz - s.yy
  if r.segment then r.segment[k] = st.seg end
  st.nsample = st.nsample + 1
  local smp = { index = st.nsample, strain = st.gnow, time = r.time[k], stress = -s.xy, sigma = s, segment = st.seg, step = t:step() }
  if ctx.sample_hook then ctx.sample_hook(r, k, s) end
  if r.energy then r.energy[k], r.contacts[k] = t:energy(), t:contacts() end
  thermo.sample(D.th, t, { coord = ctx.protocol == "shear" and st.gnow or t:time() - st.time0, strain = st.gnow,
                           time = t:time(), sigma = s, stats = st.stats,
                           energy = r.energy and r.energy[k], contacts = r.contacts and r.contacts[k] })
  for _, obs in ipairs(D.observers) do obs(t, smp) end
  write_outputs(D, k)
end

-- the observer objects' events at run step `offset`
local function fire(D, offset)
  local t, st, ctx = D.t, D.st, D.ctx
  for _, ob in ipairs(D.events[offset] or {}) do
    ob:at(t, { offset = offset, strain = ctx.ev_strain and ctx.ev_strain(offset) or st.gnow,
               time = ctx.abs_time and t:time() or t:time() - st.time0, step = t:step(), segment = st.seg })
  end
end

-- ------------------------------------------------------------ advancing
-- a failure of the engine (an unstable step, an interruption) is raised again at
-- the caller's line
local function call(D, method, arg)
  local ok, res = pcall(method, D.t, arg)
  if not ok then raise(tostring(res)) end
  return res
end

-- the path of n steps of a phase given by a function of t, from step k0, as points
local function function_path(ph, k0, n)
  local ts, gs = {}, {}
  for j = 0, n do
    local tau = (k0 + j) * ph.dt
    local g = ph.fn(tau)
    if type(g) ~= "number" or g ~= g or math.abs(g) == math.huge then
      raise(("tsim.protocol.path: field 'strain' must return a finite number, got %s at t = %g s"):format(tostring(g), tau))
    end
    ts[j + 1], gs[j + 1] = tau, g
  end
  ph.last_g = gs[n + 1]
  return { kind = "points", t = ts, strain = gs }
end

-- n steps of phase ph from its step k0: t:advance at a rate, else t:advance_path
-- (a path, a function's points, the creep controller); returns the step statistics
local function advance(D, ph, k0, n)
  local o, st, adv = D.o, D.st, D.adv
  adv.steps, adv.dt = n, ph.dt
  if ph.mode == "rate" then
    adv.rate = ph.rate
    local s = call(D, D.t.advance, adv)
    adv.rate = nil
    return s
  end
  local a = { steps = n, dt = ph.dt, integrator = o.integrator, stability = o.stability, stability_limit = o.stability_limit,
              noise = o.noise, tolerance = o.tolerance, noise_grid = o.noise_grid }
  if ph.mode == "path" then
    a.path, a.path_time = ph.path, k0 * ph.dt
  elseif ph.mode == "function" then
    a.path, a.path_time = function_path(ph, k0, n), k0 * ph.dt
  elseif ph.mode == "control" then
    a.control = st.ctl
    local so = D.segs[st.seg].o
    if so.oscillate then -- the target at the middle of this advance (a staircase, 64 levels per cycle or finer)
      st.ctl.target = so.stress_amplitude * math.sin(2 * math.pi * (k0 + 0.5 * n) * ph.dt / so.period + so.phase)
    end
  end
  local s = call(D, D.t.advance_path, a)
  if s.control then
    st.ctl = s.control
    -- saturation: the controller's rate at ±rate_max when this advance ends
    local sat = math.abs(st.ctl.rate) >= st.ctl.rate_max * (1 - 1e-9)
    st.sat_n, st.sat_m = (st.sat_n or 0) + (sat and 1 or 0), (st.sat_m or 0) + 1
  end
  return s
end

-- the nominal strain after k steps of phase ph (relative to the segment start)
local function nominal(D, ph, k)
  local t = D.t
  if ph.mode == "rate" then return (ph.hold or 0) + (ph.rate ~= 0 and k * ph.rate * ph.dt or 0) end
  if ph.mode == "path" then return t:path_strain(ph.path, k * ph.dt) end
  if ph.mode == "function" then return k == 0 and ph.jump or ph.last_g end
  return t:strain() - D.st.tstrain0seg
end

-- one AQS minimisation; the warm start's step is kept in ex (checkpointed)
local function aqs_relax(D, seg, ex, inc)
  local so, st = seg.o, D.st
  local pr = inc and so.predict ~= false -- the predictor's last displacement is kept in ex (checkpointed)
  local rr = call(D, D.t.relax, { ftol = so.ftol, max_iter = so.max_iter, method = so.method,
                                  dt = so.warm ~= false and ex.warm_dt or nil, moved = pr,
                                  guess = pr and ex.moved or nil, guess_scale = pr and ex.moved and inc / ex.inc or nil })
  ex.warm_dt, ex.moved, ex.inc = rr.dt, rr.moved, inc
  if not rr.converged then
    ex.unconverged = (ex.unconverged or 0) + 1
    if ex.unconverged <= 3 then
      io.stderr:write(("tsim.protocol.aqs: minimisation %d of segment %d stopped at max_iter = %d with max|F| = %.3g uN > ftol = %.3g uN (r.segments[%d].converged)\n")
        :format(#(ex.energy or {}) + 1, st.seg, rr.max_iter, rr.max_force, rr.ftol, st.seg))
    end
  end
  return rr
end

-- ------------------------------------------------------------ segment bookkeeping
-- a segment's start: its origins, its record in st.extras (the creep controller, the
-- AQS start minimisation)
local function seg_start(D, seg)
  local t, st = D.t, D.st
  st.gseg0 = st.gnow
  st.tseg0 = t:time()
  st.tstrain0seg = t:strain()
  st.extras[st.seg] = st.extras[st.seg] or { kind = seg.kind, first = #D.r.strain + 1 }
  local ex = st.extras[st.seg]
  if seg.kind == "creep" then
    local ctl, G = creep_control(t, seg.o, D.o.dt)
    st.ctl = ctl
    ex.control = { target = seg.o.stress, G_affine = G, kp = ctl.kp, ki = ctl.ki, every = ctl.every, rate_max = ctl.rate_max }
    ex.settle = math.max(1, round(0.1 * seg.steps))
  elseif seg.kind == "aqs" then
    local e_pre = t:energy()
    local rr = aqs_relax(D, seg, ex)
    ex.energy, ex.energy_before, ex.iterations, ex.converged, ex.ftol = { rr.energy }, { e_pre }, { rr.iterations }, { rr.converged }, rr.ftol
    ex.max_force, ex.evaluations, ex.method, ex.predicted = { rr.max_force }, { rr.evaluations }, rr.method, { false }
  end
end
local function phase_start(D, ph)
  if ph.jump and ph.jump ~= 0 then D.t:affine(ph.jump) end
end

-- the first time a segment is entered (not again on resuming it): its start, its
-- first phase's jump, the start's events and sample
local function enter_segment(D, seg)
  local st = D.st
  seg_start(D, seg)
  phase_start(D, seg.phases[1])
  st.gnow = st.gseg0 + nominal(D, seg.phases[1], 0)
  st.started = true
  if D.ctx.fire_start ~= false then fire(D, st.offset) end
  if D.ctx.sampling ~= false then sample(D) end
end

-- the controller's summary at a creep segment's end: the mean and sd of −σxy − target
-- after the settling time, and how often the rate saturated
local function creep_summary(D, ex)
  local st, c = D.st, D.st.ctl
  local s0 = ex.settled or { samples = 0, sum_e = 0, sum_e2 = 0 }
  local n = c.samples - s0.samples
  local m = n > 0 and (c.sum_e - s0.sum_e) / n or 0 / 0
  local v = n > 1 and ((c.sum_e2 - s0.sum_e2) - n * m * m) / (n - 1) or 0 / 0
  -- e = target − (−σxy); the result reports −σxy − target
  ex.control.mean, ex.control.sd, ex.control.samples = -m, math.sqrt(math.max(v, 0)), n
  ex.control.settle_time = (ex.settle or 0) * D.o.dt
  ex.control.saturated = (st.sat_m or 0) > 0 and st.sat_n / st.sat_m or 0
  if ex.control.saturated > 0 then
    io.stderr:write(("tsim.protocol.creep: warning: the controller's rate sat at ±rate_max = %g 1/s at %.0f %% of "
                     .. "the control checks: the stress %g Pa was not held (mean −σxy − target %.3g Pa); raise "
                     .. "rate_max or lower the stress\n"):format(c.rate_max, 100 * ex.control.saturated, c.target,
                     ex.control.mean))
  end
  st.ctl, st.sat_n, st.sat_m = nil, 0, 0
end

-- ------------------------------------------------------------ the step loop
-- an AQS phase: each increment an affine step, a minimisation and a sample
local function aqs_steps(D, seg, ph, ex)
  local t, st = D.t, D.st
  while st.k < ph.steps do
    st.k = st.k + 1
    t:affine(ph.incs[st.k])
    local eb = t:energy()
    local rr = aqs_relax(D, seg, ex, ph.incs[st.k])
    local j = #ex.energy + 1
    ex.predicted[j] = rr.guess_kept or false
    ex.energy[j], ex.energy_before[j], ex.iterations[j], ex.converged[j] = rr.energy, eb, rr.iterations, rr.converged
    ex.max_force[j], ex.evaluations[j] = rr.max_force, rr.evaluations
    st.kseg = st.kseg + 1
    st.gnow = st.gnow + ph.incs[st.k]
    sample(D)
    maybe_checkpoint(D)
    D.show((st.offset + st.kseg) / math.max(1, D.total), ("segment %d/%d (aqs %d/%d)"):format(st.seg, #D.segs, st.k, ph.steps))
  end
end

-- the phase step of the next stop: a sample of the segment's plan, an observer
-- event, the phase end
local function next_stop(D, seg, ph)
  local st, ev_steps = D.st, D.ev_steps
  local base = st.kseg - st.k -- segment steps before this phase
  local target = next_due(seg.plan, st.kseg, seg.steps) - base
  if target > ph.steps then target = ph.steps end
  while ev_steps[D.ei] and ev_steps[D.ei] <= st.offset do D.ei = D.ei + 1 end
  local e = ev_steps[D.ei]
  if e and e - st.offset + st.k < target then target = e - st.offset + st.k end
  return target
end

-- a timed phase: advance to each stop, then its events, sample and checkpoint
local function time_steps(D, seg, ph, ex)
  local st, ctx = D.st, D.ctx
  while st.k < ph.steps do
    local target = next_stop(D, seg, ph)
    local n = target - st.k
    L.merge_stats(st.stats, advance(D, ph, st.k, n))
    st.k, st.kseg, st.offset = target, st.kseg + n, st.offset + n
    st.gnow = st.gseg0 + nominal(D, ph, st.k)
    if ex and ex.settle and not ex.settled and st.kseg >= ex.settle and st.ctl then
      ex.settled = { samples = st.ctl.samples, sum_e = st.ctl.sum_e, sum_e2 = st.ctl.sum_e2 }
    end
    fire(D, st.offset)
    if ctx.sampling ~= false and due(seg.plan, st.kseg, seg.steps) then
      sample(D)
      maybe_checkpoint(D)
    end
    D.show(D.total > 0 and st.offset / D.total or 1, ctx.progress_text and ctx.progress_text(st) or
           ("segment %d/%d (%s)  strain %.4f"):format(st.seg, #D.segs, seg.kind, st.gnow))
  end
end

-- the segment st.seg from where st says (its start, or a resumed point) to its end
local function run_segment(D)
  local st = D.st
  local seg = D.segs[st.seg]
  if not st.started then enter_segment(D, seg) end
  local ex = st.extras[st.seg]
  while st.phase <= #seg.phases do
    local ph = seg.phases[st.phase]
    if ph.mode == "aqs" then aqs_steps(D, seg, ph, ex) else time_steps(D, seg, ph, ex) end
    st.phase, st.k = st.phase + 1, 0
    if st.phase <= #seg.phases then phase_start(D, seg.phases[st.phase]) end
  end
  if ex then ex.last = #D.r.strain end
  if seg.kind == "creep" and st.ctl then creep_summary(D, ex) end
  st.seg, st.phase, st.k, st.kseg, st.started = st.seg + 1, 1, 0, 0, false
end

-- drive(t, segs, o, ctx): run the compiled segments.  o: checked run options;
-- ctx: { fn, protocol, extra (output params), signature, abs_time (r.time is the
-- tissue's time, as t:shear), segment_series, info (observer plan info), kind }
-- Returns r, the H5MD file (open: the caller adds its parameters and closes it) and st.
local function drive(t, segs, o, ctx)
  local D = { t = t, segs = segs, o = o, ctx = ctx, fn = ctx.fn }
  count_steps(D)
  plan_observers(D)
  local resume = take_resume(D)
  prepare_outputs(D, resume)
  -- on an error (or an interruption) the output is closed, marked incomplete; on
  -- success the caller adds its parameters and closes it complete
  local guard <close> = setmetatable({}, { __close = function(_, err)
    if err ~= nil then thermo.close(D.th, nil, true) end
    if err ~= nil and D.f then D.f:close() end
  end })
  start_state(D, resume)
  while D.st.seg <= #segs do run_segment(D) end
  -- finish
  D.done()
  thermo.close(D.th, D.st.stats)
  D.r.stats = D.st.stats
  D.r.wall = M.clock() - D.wall0
  return D.r, D.f, D.st
end

-- ------------------------------------------------------------ t:run
-- the segments' own results, from the run's samples
local function segment_results(r, st, segs, t)
  r.segments = {}
  for k, seg in ipairs(segs) do
    local ex = st.extras[k] or { first = 1, last = 0 }
    local s = { kind = seg.kind, index = k, options = describe({ kind = seg.kind, o = seg.o }), first = ex.first, last = ex.last,
                time = {}, strain = {}, stress = {}, sigma = {}, step = {} }
    local t0, g0 = r.time[ex.first], r.strain[ex.first]
    if seg.kind == "step" then g0 = g0 - seg.o.strain * (seg.o.ramp == 0 and 1 or 0) end
    for i = ex.first, ex.last do
      local j = #s.time + 1
      s.time[j], s.strain[j], s.stress[j], s.sigma[j], s.step[j] = r.time[i] - t0, r.strain[i] - g0, r.stress[i], r.sigma[i], r.step[i]
    end
    if seg.kind == "oscillate" then s.period = seg.o.period end
    if seg.kind == "cyclic" then s.period = seg.period end
    if seg.kind == "creep" then s.control = ex.control end
    if seg.kind == "aqs" then
      s.energy, s.energy_before, s.iterations, s.converged, s.ftol = ex.energy, ex.energy_before, ex.iterations, ex.converged, ex.ftol
      s.max_force, s.evaluations, s.method, s.unconverged = ex.max_force, ex.evaluations, ex.method, ex.unconverged or 0
      s.predicted = ex.predicted
      s.drops = {}
      for i = 2, #s.stress do
        local dir = (s.strain[i] - s.strain[i - 1]) >= 0 and 1 or -1
        local d = dir * (s.stress[i - 1] - s.stress[i])
        if d > 0 then
          s.drops[#s.drops + 1] = { strain = s.strain[i], size = d, energy = (s.energy[i - 1] or 0) - (s.energy[i] or 0), index = i }
        end
      end
    end
    if (seg.kind == "oscillate" or seg.o.oscillate) and M.analysis and M.analysis.oscillatory then
      local ok, res = pcall(M.analysis.oscillatory, { time = s.time, strain = s.strain, stress = s.stress, period = seg.o.period,
                                                      detrend = seg.o.oscillate })
      if ok then s.moduli = res else s.moduli_error = tostring(res) end
      if ok and seg.o.oscillate then -- stress control: the compliance J* = 1/G*
        local g2 = res.storage ^ 2 + res.loss ^ 2
        s.period, s.compliance = seg.o.period, { storage = res.storage / g2, loss = res.loss / g2 }
      end
    end
    r.segments[k] = s
  end
end

--- r = t:run(protocol, { dt = 10, output, overwrite, observers, noise, integrator,
--                        stability, checkpoint, progress, every, log_samples, ... })
local function tissue_run(self, protocol, opts)
  local fn = "tissue:run"
  if not is_proto(protocol) then
    raise(("%s: argument 1 must be a protocol (tsim.protocol.*), got %s"):format(fn, type(protocol)))
  end
  local o = ucheck(fn, opts, run_spec)
  local leaves = flatten(protocol)
  local segs = {}
  for k, p in ipairs(leaves) do segs[k] = compile(p, o, self) end
  local total, first = 0, {}
  local info_segs = {}
  for k, s in ipairs(segs) do
    local steps = s.kind == "aqs" and 0 or s.steps -- AQS increments take no time steps
    first[k] = total
    info_segs[k] = { kind = s.kind, first = total, steps = steps, dt = s.phases[1].dt,
                     period = (s.kind == "oscillate" and s.o.period) or s.period, cycles = s.o.cycles }
    total = total + steps
  end
  local info = { dt = o.dt, steps = total, box = self:box(), n = self:n(), segments = info_segs }
  if #segs == 1 and segs[1].kind == "steady" then info.rate = segs[1].o.rate end
  function info.step_of_time(tm) return round(tm / o.dt) end
  local desc = describe(protocol)
  local signature = serialize.dump{ desc, o.dt, o.every or -1, o.log_samples or -1, o.integrator, o.stability,
                                    o.stability_limit, o.tolerance or -1, o.noise_grid or -1, o.noise, o.frames or 0,
                                    o.output or "", o.xyz or "", o.dump }
  local ctx = { fn = fn, protocol = "run", kind = "run", signature = signature, segment_series = true, info = info,
                extra = { program = { serialize.dump(desc) } } }
  local r, f, st = drive(self, segs, o, ctx)
  segment_results(r, st, segs, self)
  if f then
    f:param("substeps", r.stats.substeps, "1")
    f:param("max_stability", r.stats.max_stability, "1")
    f:close{ complete = true }
  end
  return r
end

--- install(tsim): tsim.protocol, t:run, and the driver in tsim._layer (drive)
function Mod.install(t)
  M, L = t, t._layer
  serialize, raise, ucheck = t.serialize, L.raise, L.check
  run_spec = L.run_spec_with(run_fields)
  P.run_spec = run_spec
  t.protocol = P
  t._Tissue.run = tissue_run
  L.drive = drive
end

return Mod
