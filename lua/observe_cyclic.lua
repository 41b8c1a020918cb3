-- tsim.observe.stroboscopic — positions once per cycle at the same phase of an
-- oscillatory (or cyclic) step of t:run, and between those snapshots the MSD and D²min:
-- the standard measure of absorbing states and memory under cyclic shear.
--
--   local s = tsim.observe.stroboscopic{ phase = 0 }
--   local r = t:run(tsim.protocol.oscillate{ amplitude = 0.05, period = 1e4, cycles = 10 },
--                   { observers = { s } })
--   s.cycle[c], s.time[c], s.strain[c], s.msd[c] (µm², snapshot c−1 → c),
--   s.msd_first[c] (1 → c), s.d2min_mean[c], s.d2min[c] (the d2min results)
-- docs/rheometer.md.
--
-- A table of small functions, like lua/observe.lua; install adds the constructor to
-- tsim.observe (made by lua/observe.lua, installed before this one).
local tsim = require "tsim"
local L = tsim._layer
local raise, check = L.raise, L.check

local M = {}
local state = setmetatable({}, { __mode = "k" }) -- observer -> its private state

local spec = {
  phase = { kind = "number", default = 0, min = 0, max = 2 * math.pi, max_open = true, unit = "rad" },
  segment = { kind = "integer", min = 1 },
  cutoff = { kind = "number", min = 0, min_open = true, unit = "um" },
  d2min = { kind = "boolean", default = true },
  keep = { kind = "boolean", default = false },
}

-- MSD between two unwrapped snapshots with the affine part of the strain between
-- them removed (x_u moves by Δγ·y under simple shear)
local function msd(a, b, dg)
  local s = 0
  for i = 1, #a do
    local dx = b[i].x - a[i].x - dg * a[i].y
    local dy, dz = b[i].y - a[i].y, b[i].z - a[i].z
    s = s + dx * dx + dy * dy + dz * dz
  end
  return s / #a
end

-- plan: the steps at the chosen phase of every cycle of the oscillatory steps
local function plan(obs, info)
  local st = state[obs]
  local o, steps = st.o, {}
  st.at_step = {}
  for k, sg in ipairs(info.segments or {}) do
    if sg.period and (not o.segment or o.segment == k) then
      local per = sg.period / sg.dt
      for c = 0, math.huge do
        local s = sg.first + math.floor((c + o.phase / (2 * math.pi)) * per + 0.5)
        if s > sg.first + sg.steps then break end
        steps[#steps + 1] = s
        st.at_step[s] = { segment = k, cycle = c }
      end
    end
  end
  if #steps == 0 then
    raise(st.fn .. ": the run has no oscillate or cyclic step" .. (o.segment and (" at segment " .. o.segment) or ""))
  end
  return steps
end

-- the mean D²min between the previous snapshot and this one (and the result, if kept)
local function d2min_between(obs, o, c, prev, snap, t)
  local d = tsim.analysis.d2min{ ref = prev.pos, cur = snap.pos, cutoff = o.cutoff, box = t:box(),
                                 offset = prev.offset, strain = snap.strain - prev.strain }
  local s = 0
  for _, v in ipairs(d.values) do s = s + v end
  obs.d2min_mean[c] = #d.values > 0 and s / #d.values or 0 / 0
  if o.keep then obs.d2min[c] = d end
end

-- at: a snapshot at a planned step, and its MSD and D²min since the previous one
local function at(obs, t, ev)
  local st = state[obs]
  local w = st.at_step[ev.offset]
  if not w then return end
  local o = st.o
  local snap = { pos = t:unwrapped(), offset = t:offset(), strain = t:strain() }
  local c = #obs.time + 1
  obs.cycle[c], obs.segment[c], obs.time[c], obs.strain[c] = w.cycle, w.segment, t:time(), ev.strain
  if o.keep then obs.positions[c] = snap.pos end
  local prev, first = st.prev, st.first
  if prev then
    obs.msd[c] = msd(prev.pos, snap.pos, snap.strain - prev.strain)
    obs.msd_first[c] = msd(first.pos, snap.pos, snap.strain - first.strain)
    if o.d2min then d2min_between(obs, o, c, prev, snap, t) end
  else
    st.first = snap
    obs.msd[c], obs.msd_first[c] = 0, 0
  end
  st.prev = snap
end

--- tsim.observe.stroboscopic{ phase = 0, segment, cutoff, d2min = true, keep = false }
-- Snapshots at t = (c + phase/2π)·T after the start of each oscillate/cyclic step
-- (c = 0 … cycles, while inside the step), T its period; `segment` restricts to one
-- step of a sequence.  Keyed by time steps, so it works whatever the strain does.
function M.stroboscopic(opts)
  local fn = "tsim.observe.stroboscopic"
  local o = check(fn, opts or {}, spec)
  local obs = { kind = "stroboscopic", cycle = {}, time = {}, strain = {}, segment = {}, msd = {}, msd_first = {},
                d2min_mean = {}, d2min = {}, positions = {}, options = o, plan = plan, at = at }
  state[obs] = { fn = fn, o = o, at_step = {} }
  return obs
end

--- install(tsim): tsim.observe.stroboscopic
function M.install(t)
  t.observe.stroboscopic = M.stroboscopic
end

return M
