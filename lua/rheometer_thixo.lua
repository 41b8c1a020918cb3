-- tsim.rheometer_thixo — the thixotropy programmes of tsim.rheometer (docs/rheometer.md):
-- three_interval (3ITT: rest, high shear, rest; the recovery in % at given times) and
-- loop (a stepped rate ramp up and down; the up and down curves and the hysteresis
-- area).  Installed by lua/rheometer.lua with its shared helpers.
local T = {}
local M, R, H, raise, check, P -- set by T.install
local tit_spec, loop_spec -- the option specs, made by T.install (with rheometer.lua's shared fields)

-- mean of a segment's stress over the times in [a, b] (s from the segment's start)
local function seg_mean(seg, a, b)
  local m, c = 0, 0
  for i = 1, #seg.time do
    if seg.time[i] >= a and seg.time[i] <= b then m, c = m + seg.stress[i], c + 1 end
  end
  return c > 0 and m / c or 0 / 0
end

-- 100 · mean(num)/mean(den) over the replicas with its delta-method se (NaN below 2)
local function ratio_of_means(num, den)
  local n, a, b = #num, 0, 0
  for i = 1, n do a, b = a + num[i] / n, b + den[i] / n end
  if n < 2 then return 100 * a / b, 0 / 0 end
  local v = 0
  for i = 1, n do v = v + ((num[i] - a) / b - a * (den[i] - b) / (b * b)) ^ 2 end
  return 100 * a / b, 100 * math.sqrt(v / (n - 1) / n)
end

-- the 3ITT's probe of intervals 1 and 3: a low steady rate, or a small oscillation
local function probe(o, time)
  if o.rest_rate then return P.steady{ rate = o.rest_rate, time = time } end
  return P.oscillate{ amplitude = o.amplitude, period = o.period, cycles = time / o.period }
end
-- the probe's level at time t of a segment: the stress (rotational; over a window of
-- w around t) or G′ of the cycle that ends nearest after t (oscillatory)
local function level(o, seg, t, w)
  if o.rest_rate then return seg_mean(seg, math.max(0, t - w / 2), t + w / 2) end
  local m = M.analysis.oscillatory{ time = seg.time, strain = seg.strain, stress = seg.stress, period = o.period, skip = 0,
                                    detrend = true } -- the stress still relaxing from the interval before
  local k = math.max(1, math.min(#m.per_cycle, math.ceil(t / o.period - 1e-9)))
  return m.per_cycle[k].storage
end

local tit_fields = {
  rest_rate = { kind = "number", min = 0, min_open = true, unit = "1/s" },
  amplitude = { kind = "number", min = 0, min_open = true, unit = "1" },
  period = { kind = "number", min = 0, min_open = true, unit = "s" },
  high_rate = { kind = "number", required = true, min = 0, min_open = true, unit = "1/s" },
  times = { kind = "table", required = true },
  recovery_at = { kind = "table" },
  window = { kind = "number", min = 0, min_open = true, unit = "s" },
}
local function tit_check(fn, opts)
  local o = check(fn, opts, tit_spec)
  if (o.rest_rate == nil) == (o.amplitude == nil) then
    raise(fn .. ": give exactly one of 'rest_rate' (rotational 3ITT, 1/s) or 'amplitude' (oscillatory, with 'period')")
  end
  if o.amplitude and not o.period then raise(fn .. ": field 'period' (s) is required with 'amplitude'") end
  H.check_list(fn, "times", o.times, true)
  if #o.times ~= 3 then raise(("%s: field 'times' must hold the 3 intervals' durations (s), got %d"):format(fn, #o.times)) end
  o.recovery_at = o.recovery_at or { 0.25 * o.times[3], 0.5 * o.times[3], o.times[3] }
  H.check_list(fn, "recovery_at", o.recovery_at, true)
  for i, t in ipairs(o.recovery_at) do
    if t > o.times[3] then raise(("%s: field 'recovery_at'[%d] = %g s is beyond interval 3 (%g s)"):format(fn, i, t, o.times[3])) end
  end
  o.window = o.window or 0.1 * o.times[3]
  return o
end

--- tsim.rheometer.three_interval{ build, rest_rate | amplitude, period, high_rate, times, recovery_at, window, replicas, ... }
local function three_interval(opts)
  local fn = "tsim.rheometer.three_interval"
  local o = tit_check(fn, opts)
  H.preflight(fn, o)
  local s = H.sweep(o, { test = { 1 } }, function(_, seed)
    local t = H.prepared(fn, o.build, seed)
    local r = t:run(P.sequence{ probe(o, o.times[1]), P.steady{ rate = o.high_rate, time = o.times[2] }, probe(o, o.times[3]) },
                    H.run_opts(o))
    local s1, s2, s3 = r.segments[1], r.segments[2], r.segments[3]
    local res = { ref = level(o, s1, o.times[1], o.times[1]), high = seg_mean(s2, 0.5 * o.times[2], o.times[2]), at = {} }
    for k, tk in ipairs(o.recovery_at) do res.at[k] = level(o, s3, tk, o.window) end
    res.curve = { time = r.time, stress = r.stress }
    return res
  end, { ref = "Pa", high = "Pa", at = "Pa", ["curve/time"] = "s",
         ["curve/stress"] = "Pa" })
  local pt = s.points[1]
  local tab = { kind = "three_interval", sweep = s, n = { pt.n }, time = o.recovery_at, recovery = {}, recovery_se = {},
                level = {}, level_se = {}, curve = pt.mean.curve, mode = o.rest_rate and "rotational" or "oscillatory" }
  local den = {}
  for i, rep in ipairs(pt.replicas) do den[i] = rep.ref end
  for k = 1, #o.recovery_at do
    local num = {}
    for i, rep in ipairs(pt.replicas) do num[i] = rep.at[k] end
    tab.recovery[k], tab.recovery_se[k] = ratio_of_means(num, den)
    tab.level[k], tab.level_se[k] = pt.mean.at[k], pt.n > 1 and pt.se.at[k] or 0 / 0
  end
  tab.ref, tab.ref_se = pt.mean.ref, pt.n > 1 and pt.se.ref or 0 / 0
  tab.high, tab.high_se = pt.mean.high, pt.n > 1 and pt.se.high or 0 / 0
  H.write_all(fn, o, "three_interval", tab, { "time", "recovery", "recovery_se", "level", "level_se" },
              { time = "s", recovery = "%", level = "Pa" })
  return tab
end

local loop_fields = {
  rate_max = { kind = "number", required = true, min = 0, min_open = true, unit = "1/s" },
  time = { kind = "number", required = true, min = 0, min_open = true, unit = "s" },
  loops = { kind = "integer", default = 1, min = 1, max = 1e4 },
  steps = { kind = "integer", default = 10, min = 2, max = 1e4 },
}
-- the rates of one loop: rate_max·j/steps up (j = 1 … steps), then back down
local function loop_rates(o)
  local up = {}
  for j = 1, o.steps do up[j] = o.rate_max * j / o.steps end
  return up
end
-- trapezoid ∫ σ dγ̇ over the rates
local function area(rates, s)
  local a = 0
  for j = 2, #rates do a = a + 0.5 * (s[j] + s[j - 1]) * (rates[j] - rates[j - 1]) end
  return a
end
local function loop_task(fn, o, seed)
  local t = H.prepared(fn, o.build, seed)
  local up, dt_step = loop_rates(o), o.time / (2 * o.steps)
  local seq = {}
  for _ = 1, o.loops do
    for j = 1, o.steps do seq[#seq + 1] = P.steady{ rate = up[j], time = dt_step } end
    for j = o.steps, 1, -1 do seq[#seq + 1] = P.steady{ rate = up[j], time = dt_step } end
  end
  local r = t:run(P.sequence(seq), H.run_opts(o))
  local res = { area = {} }
  for l = 1, o.loops do
    local su, sd, base = {}, {}, (l - 1) * 2 * o.steps
    for j = 1, o.steps do
      su[j] = seg_mean(r.segments[base + j], 0, dt_step)
      sd[j] = seg_mean(r.segments[base + 2 * o.steps + 1 - j], 0, dt_step)
    end
    res.area[l] = area(up, su) - area(up, sd)
    if l == o.loops then res.up, res.down = su, sd end
  end
  return res
end

--- tsim.rheometer.loop{ build, rate_max, time, loops = 1, steps = 10, replicas, ... }
local function loop(opts)
  local fn = "tsim.rheometer.loop"
  local o = check(fn, opts, loop_spec)
  H.preflight(fn, o)
  local s = H.sweep(o, { test = { 1 } }, function(_, seed) return loop_task(fn, o, seed) end,
                    { area = "Pa/s", up = "Pa", down = "Pa" })
  local pt = s.points[1]
  local se = function(v) return pt.n > 1 and v or 0 / 0 end
  local tab = { kind = "loop", sweep = s, n = { pt.n }, rate = loop_rates(o), up = pt.mean.up, down = pt.mean.down,
                up_se = {}, down_se = {}, area = pt.mean.area, area_se = {}, loop = {} }
  for j = 1, o.steps do tab.up_se[j], tab.down_se[j] = se(pt.se.up[j]), se(pt.se.down[j]) end
  for l = 1, o.loops do tab.area_se[l], tab.loop[l] = se(pt.se.area[l]), l end
  H.write_all(fn, o, "loop", tab, { "rate", "up", "up_se", "down", "down_se", "loop", "area", "area_se" },
              { rate = "1/s", up = "Pa", down = "Pa", loop = "1", area = "Pa/s" })
  return tab
end

-- T.install(M, R, H): tsim.rheometer.three_interval and .loop (H: rheometer.lua's helpers)
function T.install(M_, R_, H_)
  M, R, H = M_, R_, H_
  raise, check, P = M._layer.raise, M._layer.check, M.protocol
  tit_spec, loop_spec = H.spec_with(tit_fields), H.spec_with(loop_fields)
  R.three_interval = three_interval
  R.loop = loop
end

return T
