-- tsim.observe — analysis observers attached to a protocol: they ask for the steps
-- they need (plan) and are called there (at), so a run stores only the reference
-- frames its analyses need.  They are keyed by time (s since the start of the run)
-- or step, so they work when the strain is not monotonic (t:run of any protocol);
-- keys by strain need a constant-rate run (t:shear, or t:run of one steady step).
--
--   local d = tsim.observe.d2min{ strains = {0.1, 0.2}, lag = 100 }      -- Δt = 100 s
--   local r = t:shear{ rate = 1e-5, strain = 0.3, observers = { d } }
--   d.results[1].d2min[i], d.results[1].mean, d.results[1].strain
--
-- An observer object is a table with plan(info) -> array of run steps (offsets from
-- the start of the run, 0 … info.steps) and at(t, ev), called after each planned
-- step with ev = { offset, strain, time, step, segment }.  info = { dt, steps, box,
-- n, rate (constant-rate runs only), segments = { {kind, first, steps, dt, period,
-- cycles}, ... } (t:run) }.
--
-- The module is a table of small functions (install puts the public ones into tsim);
-- each observer's private state (its plan, the reference frames it keeps) lives in
-- a table keyed weakly by the observer, not in the observer.
local tsim = require "tsim"
local L = tsim._layer
local raise, check = L.raise, L.check

local M = {}
local state = setmetatable({}, { __mode = "k" }) -- observer -> its private state

-- the run step (offset) of a strain since the start of a constant-rate run
local function step_of_strain(strain, info, fn)
  if not info.rate or info.rate == 0 then
    raise(fn .. ": strain-keyed observers need a constant-rate run (t:shear, or t:run of one steady step); " ..
          "key it by 'times' (s since the start of the run)")
  end
  return math.floor(strain / (math.abs(info.rate) * info.dt) + 0.5)
end
local function step_of_time(time, info) return math.floor(time / info.dt + 0.5) end

-- a non-empty list of finite numbers >= 0
local function check_list(fn, field, list)
  for i, g in ipairs(list) do
    if type(g) ~= "number" or g < 0 or g ~= g or g == math.huge then
      raise(("%s: %s[%d] must be a finite number >= 0, got %s"):format(fn, field, i, tostring(g)))
    end
  end
  if #list == 0 then raise(("%s: field '%s' must not be empty"):format(fn, field)) end
end

-- ---------------------------------------------------------------- d2min
local d2min_spec = {
  strains = { kind = "table" },
  times = { kind = "table" },
  lag = { kind = "number", min = 0, min_open = true, unit = "s" },
  cutoff = { kind = "number", min = 0, min_open = true, unit = "um" },
  select = { kind = "any" },
  keep = { kind = "boolean", default = true },
}

-- the current and reference steps of key g (a strain or a time), checked to be in the run
local function d2min_steps(st, g, info)
  local o, fn = st.o, st.fn
  local cur = o.strains and step_of_strain(g, info, fn) or step_of_time(g, info)
  local what = o.strains and "strain" or "time"
  if cur > info.steps then
    if o.strains then
      raise(("%s: strain %g is beyond the shear's end (%g)"):format(fn, g, info.steps * math.abs(info.rate) * info.dt))
    end
    raise(("%s: time %g s is beyond the run's end (%g s)"):format(fn, g, info.steps * info.dt))
  end
  local ref = o.lag and (cur - math.floor(o.lag / info.dt + 0.5)) or 0
  if ref < 0 then
    raise(("%s: %s %g minus lag %g s is before the start of the run"):format(fn, what, g, o.lag))
  end
  return cur, ref
end

-- plan: the reference and current step of every key; a job at each current step
local function d2min_plan(obs, info)
  local st = state[obs]
  local o, steps = st.o, {}
  st.refs, st.jobs = {}, {}
  for k, g in ipairs(st.keys) do
    local cur, ref = d2min_steps(st, g, info)
    st.refs[ref] = true
    st.jobs[cur] = st.jobs[cur] or {}
    table.insert(st.jobs[cur], { index = k, ref = ref, strain = o.strains and g or nil, time = o.times and g or nil })
    steps[#steps + 1] = ref
    steps[#steps + 1] = cur
  end
  return steps
end

-- the D²min of one job: the current configuration against its stored reference
local function d2min_result(o, job, ref, t, ev)
  local d = tsim.analysis.d2min{ ref = ref.pos, cur = t:unwrapped(), cutoff = o.cutoff, box = t:box(),
                                 offset = ref.offset, strain = t:strain() - ref.strain }
  if o.select then
    local sel = t:select(o.select)
    local vals, sum = {}, 0
    for _, i in ipairs(sel) do
      if d.valid[i] then vals[#vals + 1] = d.d2min[i]; sum = sum + d.d2min[i] end
    end
    d.values, d.selected = vals, sel
    d.mean = #vals > 0 and sum / #vals or 0 / 0
  else
    local sum = 0
    for _, v in ipairs(d.values) do sum = sum + v end
    d.mean = #d.values > 0 and sum / #d.values or 0 / 0
  end
  d.strain, d.time, d.lag = job.strain or ev.strain, job.time or ev.time, o.lag
  if not o.keep then d.J = nil end
  return d
end

-- drop the references no job after step `offset` needs
local function drop_references(stored, jobs, offset)
  for step in pairs(stored) do
    local needed = false
    for cur, js in pairs(jobs) do
      if cur > offset then for _, j in ipairs(js) do if j.ref == step then needed = true end end end
    end
    if not needed then stored[step] = nil end
  end
end

-- at: store a reference, compute the jobs due at this step
local function d2min_at(obs, t, ev)
  local st = state[obs]
  if st.refs[ev.offset] then
    st.stored[ev.offset] = { pos = t:unwrapped(), offset = t:offset(), strain = t:strain() }
  end
  for _, job in ipairs(st.jobs[ev.offset] or {}) do
    obs.results[job.index] = d2min_result(st.o, job, st.stored[job.ref], t, ev)
  end
  drop_references(st.stored, st.jobs, ev.offset)
end

--- tsim.observe.d2min{ strains = {γ1, ...} | times = {t1, ...}, lag = Δt (s) | nil, cutoff = µm, select = geometry }
-- D²min of every cell at each strain γk (since the start of the shear), between
-- the configuration at γk and the one Δt earlier (lag), or the unstrained one
-- at the start of the shear (no lag) — the paper's D²min(t, Δt) and D²min(0, Δt).
-- Positions are unwrapped; the Lees–Edwards images are carried consistently.
-- results[k] = { strain, lag, d2min (per cell, NaN if invalid), valid, nonaffine,
--                values (valid cells), na_x, na_y, na_z, mean, cutoff, n_valid,
--                selected (cell indices if select was given) }
function M.d2min(opts)
  local fn = "tsim.observe.d2min"
  local o = check(fn, opts, d2min_spec)
  if (o.strains == nil) == (o.times == nil) then raise(fn .. ": give exactly one of 'strains' or 'times' (s)") end
  local keys = o.strains or o.times
  check_list(fn, o.strains and "strains" or "times", keys)
  local obs = { kind = "d2min", results = {}, options = o, plan = d2min_plan, at = d2min_at }
  state[obs] = { fn = fn, o = o, keys = keys, refs = {}, jobs = {}, stored = {} }
  return obs
end

-- ---------------------------------------------------------------- frames
local frames_spec = {
  strains = { kind = "table" },
  every = { kind = "number", min = 0, min_open = true, unit = "strain" },
  times = { kind = "table" },
  interval = { kind = "number", min = 0, min_open = true, unit = "s" },
}

local function frames_plan(obs, info)
  local st = state[obs]
  local o, fn, steps = st.o, st.fn, {}
  if o.every or o.interval then
    local per = math.max(1, o.every and step_of_strain(o.every, info, fn) or step_of_time(o.interval, info))
    for k = 0, info.steps, per do steps[#steps + 1] = k end
  elseif o.strains then
    for _, g in ipairs(o.strains) do steps[#steps + 1] = step_of_strain(g, info, fn) end
  else
    for _, g in ipairs(o.times) do steps[#steps + 1] = step_of_time(g, info) end
  end
  return steps
end

local function frames_at(obs, t, ev)
  local k = #obs.frames + 1
  obs.frames[k], obs.times[k], obs.strain[k] = t:unwrapped(), t:time(), ev.strain
end

--- tsim.observe.frames{ every = Δγ | strains = {...} | interval = Δt (s) | times = {...} }:
-- keeps unwrapped positions at those strains or times, for MSD/F_s after the run.
-- frames[k] = positions, times[k] (the tissue's time), strain[k]
function M.frames(opts)
  local fn = "tsim.observe.frames"
  local o = check(fn, opts, frames_spec)
  local given = (o.every and 1 or 0) + (o.strains and 1 or 0) + (o.times and 1 or 0) + (o.interval and 1 or 0)
  if given ~= 1 then raise(fn .. ": give exactly one of 'every' (strain), 'strains', 'interval' (s) or 'times' (s)") end
  if o.strains then check_list(fn, "strains", o.strains) end
  if o.times then check_list(fn, "times", o.times) end
  local obs = { kind = "frames", frames = {}, times = {}, strain = {}, plan = frames_plan, at = frames_at }
  state[obs] = { fn = fn, o = o }
  return obs
end

--- install(tsim): tsim.observe = { d2min, frames } (lua/observe_cyclic.lua adds stroboscopic)
function M.install(t)
  t.observe = { d2min = M.d2min, frames = M.frames }
end

return M
