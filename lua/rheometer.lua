-- tsim.rheometer — a rheometer's programmes as sweeps over replicas (tsim.sweep:
-- every core, resumable from its journal): amplitude and frequency sweeps (G′, G″,
-- harmonics, Chebyshev coefficients, Lissajous–Bowditch cycles) and flow curves
-- (steady state detected, Herschel–Bulkley fit with errors).  build(seed) returns a
-- prepared tissue; each task runs one protocol on it (t:run) and analyses its series
-- with tsim.analysis.oscillatory / steady_state.  docs/rheometer.md.
--
--   local a = tsim.rheometer.amplitude_sweep{ build = build, period = 1e4,
--              amplitudes = { 0.01, 0.02, 0.05 }, cycles = 4, replicas = 8, output = "amp.h5" }
--   a.amplitude[k], a.storage[k], a.storage_se[k], a.loss[k], a.lissajous[k].strain, ...
--
-- The module is a table of small functions: install(tsim) puts tsim.rheometer (R
-- below, with lua/rheometer_thixo.lua's programmes) in place.
local Mod = {}
local M, L, raise, check -- set by install: the module table, lua/init.lua's helpers
local R = {}
local Red = require "tsim.rheometer_reduce"
local function warn(fn, msg) io.stderr:write(fn, ": warning: ", msg, "\n"); io.stderr:flush() end
-- a result holds finite numbers only: NaN (no error) fields are left out
local function finite_fields(t)
  for k, v in pairs(t) do if v ~= v or v == math.huge or v == -math.huge then t[k] = nil end end
  return t
end

local common = {
  build = { kind = "function", required = true },
  replicas = { kind = "integer", default = 4, min = 1, max = 1e6 },
  seed = { kind = "integer", default = 1, min = 0 },
  workers = { kind = "integer", min = 0, max = 4096 },
  output = { kind = "string" },         -- the sweep's HDF5 file (and its journal)
  tables = { kind = "string" },         -- the programme's tables as HDF5
  tables_csv = { kind = "string" },     -- ... and as CSV (names, units, rows)
  resume = { kind = "boolean", default = true },
  overwrite = { kind = "boolean", default = false },
  progress = { kind = "boolean" },
  quiet = { kind = "boolean", default = false },
  dt = { kind = "number", default = 10, min = 0, min_open = true, unit = "s" },
  noise = { kind = "boolean", default = true },
  integrator = { kind = "string" },
}
local function spec_with(...)
  local s = {}
  for k, v in pairs(common) do s[k] = v end
  for _, extra in ipairs{ ... } do
    for k, v in pairs(extra) do s[k] = v end
  end
  return s
end
local function check_list(fn, field, v, positive)
  if type(v) ~= "table" or #v == 0 then raise(("%s: field '%s' must be a non-empty array of numbers"):format(fn, field)) end
  for i, x in ipairs(v) do
    if type(x) ~= "number" or x ~= x or x == math.huge or x == -math.huge or (positive and not (x > 0)) then
      raise(("%s: field '%s'[%d] must be a finite number%s, got %s"):format(fn, field, i, positive and " > 0" or "", tostring(x)))
    end
  end
end
local function prepared(fn, build, seed)
  local t = build(seed)
  if type(t) ~= "userdata" and type(t) ~= "table" or not t.run then
    error(("%s: build(seed) must return a tissue (tsim.tissue), got %s"):format(fn, type(t)), 0)
  end
  return t
end
-- the programme's files, before any work (the rule of lua/output.lua)
local function check_files(fn, o)
  if o.tables and o.tables == o.output then
    raise(("%s: fields 'output' and 'tables' name the same file '%s'"):format(fn, o.tables))
  end
  if o.tables then L.check_output(o.tables, o.overwrite, fn, "tables") end
end
local function run_opts(o)
  return { dt = o.dt, noise = o.noise, integrator = o.integrator, progress = false }
end
-- before any run: the table files must not exist unless overwrite
local function preflight(fn, o)
  for _, field in ipairs{ "tables", "tables_csv" } do
    local e = o[field] and not o.overwrite and io.open(o[field], "r")
    if e then e:close(); raise(("%s: field '%s': '%s' exists (overwrite = true replaces it)"):format(fn, field, o[field])) end
  end
end
local function sweep(o, params, run, units)
  return M.sweep{ params = params, replicas = o.replicas, seed = o.seed, workers = o.workers, output = o.output,
                  resume = o.resume, overwrite = o.overwrite, progress = o.progress, quiet = o.quiet,
                  units = units, run = run }
end

-- ------------------------------------------------------------ oscillatory
-- the quantities of one oscillatory run kept per replica (all numbers or arrays)
local osc_fields = { "storage", "loss", "modulus", "tan_delta", "GM", "GL", "etaM", "etaL" }
-- the time step of an oscillatory point: dt, or less so that a cycle has at least
-- steps_per_cycle steps (the table's dt column says which was used)
local function osc_dt(o, period) return math.min(o.dt, period / o.steps_per_cycle) end
local osc_run
local function osc_task(fn, o, amplitude, period, seed)
  return osc_run(fn, o, prepared(fn, o.build, seed), amplitude, period)
end
-- one oscillatory point on the tissue t (fresh, or the ramp's tissue after the points before)
function osc_run(fn, o, t, amplitude, period)
  local ro = run_opts(o)
  ro.dt = osc_dt(o, period)
  local r = t:run(M.protocol.oscillate{ amplitude = amplitude, period = period, cycles = o.cycles }, ro)
  local m = M.analysis.oscillatory{ time = r.time, strain = r.strain, stress = r.stress, period = period, skip = o.skip }
  local res = {}
  for _, k in ipairs(osc_fields) do res[k] = m[k] end
  res.gamma0 = m.amplitude -- the measured strain amplitude (the column `amplitude` is the one set)
  res.dt = ro.dt
  for _, n in ipairs{ 3, 5, 7 } do
    if m.harmonics[n] then res["I" .. n] = m.harmonics[n] end
  end
  for _, n in ipairs{ 1, 3 } do
    if m.e[n] then res["e" .. n], res["v" .. n] = m.e[n], m.v[n] end
  end
  -- the complex harmonics (for ratios of means over the replicas), the run's own
  -- errors over its cycles (batch means: used when there is one replica), the floor
  res.parts = { storage_n = m.storage_n, loss_n = m.loss_n, storage_even = m.storage_even, loss_even = m.loss_even }
  res.own_se = {}
  for _, k in ipairs(osc_fields) do res.own_se[k] = m.se[k] end
  for _, n in ipairs{ 3, 5, 7 } do res.own_se["I" .. n] = m.se.harmonics[n] end
  for _, n in ipairs{ 1, 3 } do
    if m.e[n] then res.own_se["e" .. n], res.own_se["v" .. n] = m.se.e[n], m.se.v[n] end
  end
  res.own_se.gamma0 = m.se.amplitude
  res.drifting = m.trend.drifting and 1 or 0
  if m.floor == m.floor then res.floor = m.floor end
  finite_fields(res.own_se)
  -- the last whole cycle, for Lissajous–Bowditch figures (strain about its mean)
  local tend, ls, lt, lg = r.time[#r.time], {}, {}, {}
  local t0 = r.time[1] + (o.cycles - 1) * period
  local gm, cnt = 0, 0
  for i = 1, #r.time do
    if r.time[i] >= t0 - 1e-9 * period and r.time[i] <= tend then
      lt[#lt + 1], lg[#lg + 1], ls[#ls + 1] = r.time[i] - t0, r.strain[i], r.stress[i]
      gm, cnt = gm + r.strain[i], cnt + 1
    end
  end
  for i = 1, #lg do lg[i] = lg[i] - gm / cnt end
  res.lissajous = { time = lt, strain = lg, stress = ls }
  return res
end

local osc_units = { storage = "Pa", loss = "Pa", modulus = "Pa", tan_delta = "1", GM = "Pa", GL = "Pa",
                    etaM = "Pa s", etaL = "Pa s", amplitude = "1", dt = "s", gamma0 = "1", I3 = "1", I5 = "1", I7 = "1", e1 = "Pa",
                    e3 = "Pa", v1 = "Pa s", v3 = "Pa s", period = "s", ["lissajous/time"] = "s",
                    ["lissajous/strain"] = "1", ["lissajous/stress"] = "Pa", floor = "1", drifting = "1",
                    I3_resolved = "1", I5_resolved = "1", I7_resolved = "1" }

-- columns of a programme's table from the sweep's points
local function columns(s, xname, order, extra)
  local tab = { [xname] = {}, n = {}, lissajous = {}, sweep = s }
  for _, f in ipairs(order) do tab[f], tab[f .. "_se"] = {}, {} end
  for k, pt in ipairs(s.points) do
    tab[xname][k] = pt.params[xname]
    tab.n[k] = pt.n
    for _, f in ipairs(order) do
      tab[f][k] = pt.mean and pt.mean[f] or 0 / 0
      tab[f .. "_se"][k] = pt.se and pt.se[f] or 0 / 0
    end
    if pt.mean and pt.mean.lissajous then tab.lissajous[k] = pt.mean.lissajous end
    if extra then extra(tab, k, pt) end
  end
  return tab
end

-- the writer's datasets hold finite numbers only: a column with a NaN (an error that
-- cannot be given) is left out of the file and named in rheometer/omitted
local function finite(v)
  for i = 1, #v do if v[i] ~= v[i] or v[i] == math.huge or v[i] == -math.huge then return false end end
  return true
end
local function write_tables(fn, path, group, tab, cols, units, overwrite)
  if not M.h5 then raise(fn .. ": HDF5 output is not available in this build") end
  local tmp = path .. ".tmp"
  local f <close> = M.h5.create{ path = tmp, overwrite = true }
  f:param("rheometer/programme", group)
  local omitted = {}
  for _, c in ipairs(cols) do
    local u = units[c] or units[(c:gsub("_se$", ""))] or "1"
    if tab[c] and #tab[c] > 0 and finite(tab[c]) then f:dataset("/tsim/rheometer/" .. group .. "/" .. c, u, tab[c])
    elseif tab[c] and #tab[c] > 0 then omitted[#omitted + 1] = c end
  end
  f:param("rheometer/omitted", table.concat(omitted, ","))
  for k, lj in pairs(tab.lissajous or {}) do
    for _, q in ipairs{ "time", "strain", "stress" } do
      if lj[q] then f:dataset(("/tsim/rheometer/%s/lissajous/%d/%s"):format(group, k, q), units["lissajous/" .. q] or "1", lj[q]) end
    end
  end
  if tab.fit then
    for _, q in ipairs{ "rate", "stress" } do
      f:dataset("/tsim/rheometer/" .. group .. "/fit/" .. q, q == "rate" and "1/s" or "Pa", tab.fit_curve[q])
    end
    for _, p in ipairs{ "sigma0", "K", "n" } do
      f:dataset("/tsim/rheometer/" .. group .. "/fit/" .. p, p == "n" and "1" or (p == "K" and "Pa s^n" or "Pa"), { tab.fit[p] })
      f:dataset("/tsim/rheometer/" .. group .. "/fit/" .. p .. "_se", p == "n" and "1" or (p == "K" and "Pa s^n" or "Pa"),
                { tab.fit.se[p] })
    end
  end
  f:close{ complete = true }
  if not overwrite then
    local e = io.open(path, "r")
    if e then e:close(); raise(("%s: field 'tables': '%s' exists (overwrite = true replaces it)"):format(fn, path)) end
  end
  local ok, err = os.rename(tmp, path)
  if not ok then raise(("%s: cannot write '%s': %s"):format(fn, path, tostring(err))) end
end

-- mean over the replicas of parts[key][n], and the deviations of each replica
local function part_mean(reps, key, n)
  local m, d = 0, {}
  for i, r in ipairs(reps) do m = m + (r.parts[key][n] or 0 / 0) / #reps end
  for i, r in ipairs(reps) do d[i] = (r.parts[key][n] or 0 / 0) - m end
  return m, d
end
-- delta-method se of f(means): the gradient g against the deviations dev[j][i]
local function delta_se(g, dev, n)
  if n < 2 then return 0 / 0 end
  local v = 0
  for i = 1, n do
    local x = 0
    for j = 1, #g do x = x + g[j] * dev[j][i] end
    v = v + x * x
  end
  return math.sqrt(v / (n - 1) / n)
end
-- ratios of the means over the replicas (tan δ, |G*|, I_n/I_1, the even floor); with
-- one replica the run's own ratios and its errors over its cycles (batch means)
local function osc_ratios(tab, k, pt)
  local reps = pt.replicas or {}
  if #reps == 1 then
    for f, col in pairs(tab) do
      if type(f) == "string" and f:match("_se$") then col[k] = reps[1].own_se[f:sub(1, -4)] or 0 / 0 end
    end
  end
  if #reps < 2 then return end
  local a, da = part_mean(reps, "storage_n", 1)
  local b, db = part_mean(reps, "loss_n", 1)
  local r1 = math.sqrt(a * a + b * b)
  tab.tan_delta[k], tab.tan_delta_se[k] = b / a, delta_se({ -b / (a * a), 1 / a }, { da, db }, #reps)
  tab.modulus[k], tab.modulus_se[k] = r1, delta_se({ a / r1, b / r1 }, { da, db }, #reps)
  for _, n in ipairs{ 3, 5, 7 } do
    local c, dc = part_mean(reps, "storage_n", n)
    local d, dd = part_mean(reps, "loss_n", n)
    local rn = math.sqrt(c * c + d * d)
    if rn == rn then
      tab["I" .. n][k] = rn / r1
      tab["I" .. n .. "_se"][k] = delta_se({ -rn * a / r1 ^ 3, -rn * b / r1 ^ 3, c / (rn * r1), d / (rn * r1) },
                                           { da, db, dc, dd }, #reps)
    end
  end
  local s2, ne = 0, 0
  for _, n in ipairs{ 2, 4 } do
    local c = part_mean(reps, "storage_even", n)
    local d = part_mean(reps, "loss_even", n)
    if c == c and d == d then s2, ne = s2 + (c * c + d * d) / (r1 * r1), ne + 1 end
  end
  tab.floor[k] = ne > 0 and math.sqrt(s2 / ne) or 0 / 0
end
-- the floor of one replica, the resolved flags and the warnings of every point
local function osc_flags(tab, k, pt, fn)
  local reps = pt.replicas or {}
  if #reps == 1 then tab.floor[k] = reps[1].floor end
  for _, n in ipairs{ 3, 5, 7 } do
    local I, fl = tab["I" .. n][k], tab.floor[k]
    tab["I" .. n .. "_resolved"][k] = (I == I and fl == fl and I >= 2 * fl) and 1 or 0
  end
  if tab.drifting[k] > 0 and not tab.quiet then
    warn(fn, ("point %d: the cycles drift in %.0f %% of the replicas (per-cycle trend test): "
              .. "G', G'' are not stationary"):format(k, 100 * tab.drifting[k]))
  end
end

-- the programme's table as HDF5 (tables) and CSV (tables_csv)
local function write_all(fn, o, group, tab, cols, units)
  if o.tables then write_tables(fn, o.tables, group, tab, cols, units, o.overwrite) end
  if o.tables_csv then Red.write_csv(fn, o.tables_csv, tab, cols, units, o.overwrite) end
end

local osc_order = { "storage", "loss", "modulus", "tan_delta", "I3", "I5", "I7", "e1", "e3", "v1", "v3", "GM", "GL",
                    "etaM", "etaL", "gamma0" }

local cycles_fields = {
  cycles = { kind = "integer", default = 4, min = 2, max = 1e6 },
  steps_per_cycle = { kind = "integer", default = 64, min = 8, max = 1e7 },
  skip = { kind = "number", default = 1, min = 0, unit = "cycles" },
}
-- the oscillatory programmes: one sweep over `axis` (the list o[list]) of
-- oscillate steps; task(o, value, seed) runs one replica
-- ramp = true: one task per replica runs every point in order on one tissue, as a
-- rheometer does; the points' statistics are then taken over the replicas' steps
local function ramp_sweep(fn, o, axis, list)
  local S = require "tsim.sweep_stats"
  local s = sweep(o, { ramp = { 1 } }, function(_, seed)
    local t, steps = prepared(fn, o.build, seed), {}
    for k, v in ipairs(o[list]) do
      steps[k] = osc_run(fn, o, t, axis == "amplitude" and v or o.amplitude, axis == "period" and v or o.period)
    end
    return { steps = steps }
  end, {})
  local points = {}
  for k, v in ipairs(o[list]) do
    local reps = {}
    for i, rep in ipairs(s.points[1].replicas) do reps[i] = rep.steps[k] end
    local st = S.point_stats(reps)
    points[k] = { params = { [axis] = v }, n = #reps, mean = st.mean, se = st.se, replicas = reps }
  end
  return s, { points = points }
end
local function osc_sweep(kind, fn, opts, spec, axis, list, task)
  local o = check(fn, opts, spec)
  check_files(fn, o)
  check_list(fn, list, o[list], true)
  preflight(fn, o)
  if o.skip >= o.cycles then raise(("%s: field 'skip' (%g) must be below 'cycles' (%d)"):format(fn, o.skip, o.cycles)) end
  local s, pts
  if o.ramp then
    s, pts = ramp_sweep(fn, o, axis, list)
  else
    s = sweep(o, { [axis] = o[list] }, function(p, seed) return task(o, p[axis], seed) end, osc_units)
  end
  local tab = columns(pts or s, axis, osc_order, function(tab, k, pt)
    tab.floor = tab.floor or {}
    tab.drifting = tab.drifting or {}
    tab.dt = tab.dt or {}
    tab.dt[k] = osc_dt(o, axis == "period" and pt.params.period or o.period)
    for _, n in ipairs{ 3, 5, 7 } do tab["I" .. n .. "_resolved"] = tab["I" .. n .. "_resolved"] or {} end
    tab.drifting[k] = pt.mean and pt.mean.drifting or 0 / 0
    tab.quiet = o.quiet
    osc_ratios(tab, k, pt)
    osc_flags(tab, k, pt, fn)
  end)
  tab.quiet, tab.sweep, tab.ramp = nil, s, o.ramp or false
  tab.cycles, tab.replicas, tab.kind = o.cycles, o.replicas, kind
  return o, tab
end
local function osc_columns(first)
  local cols = first
  for _, f in ipairs(osc_order) do cols[#cols + 1] = f; cols[#cols + 1] = f .. "_se" end
  for _, f in ipairs{ "floor", "I3_resolved", "I5_resolved", "I7_resolved", "drifting", "dt" } do cols[#cols + 1] = f end
  return cols
end

local amp_spec = spec_with({
  period = { kind = "number", required = true, min = 0, min_open = true, unit = "s" },
  amplitudes = { kind = "table", required = true },
  ramp = { kind = "boolean", default = false },
}, cycles_fields)
--- tsim.rheometer.amplitude_sweep{ build, period, amplitudes, cycles = 4, replicas = 4, skip = 1, ramp = false, ... }
function R.amplitude_sweep(opts)
  local fn = "tsim.rheometer.amplitude_sweep"
  local o, tab = osc_sweep("amplitude_sweep", fn, opts, amp_spec, "amplitude", "amplitudes",
                           function(o, amplitude, seed) return osc_task(fn, o, amplitude, o.period, seed) end)
  tab.period = o.period
  tab.storage_rel_se = {}
  for k = 1, #tab.amplitude do tab.storage_rel_se[k] = tab.storage_se[k] / math.abs(tab.storage[k]) end
  tab.linear_limit, tab.crossover = Red.linear_limit(tab), Red.crossover(tab)
  write_all(fn, o, "amplitude_sweep", tab, osc_columns{ "amplitude", "n", "storage_rel_se" }, osc_units)
  return tab
end

local freq_spec = spec_with({
  amplitude = { kind = "number", required = true, min = 0, min_open = true, unit = "1" },
  periods = { kind = "table", required = true },
}, cycles_fields)
--- tsim.rheometer.frequency_sweep{ build, amplitude, periods, cycles = 4, replicas = 4, skip = 1, ... }
function R.frequency_sweep(opts)
  local fn = "tsim.rheometer.frequency_sweep"
  local o, tab = osc_sweep("frequency_sweep", fn, opts, freq_spec, "period", "periods",
                           function(o, period, seed) return osc_task(fn, o, o.amplitude, period, seed) end)
  tab.omega = {}
  for k = 1, #tab.period do tab.omega[k] = 2 * math.pi / tab.period[k] end
  tab.amplitude_set = o.amplitude
  write_all(fn, o, "frequency_sweep", tab, osc_columns{ "period", "omega", "n" },
            setmetatable({ omega = "rad/s" }, { __index = osc_units }))
  return tab
end

-- ------------------------------------------------------------ flow curve
-- Steady state (docs/rheometer.md): a trend test over the whole averaging window.
-- The window [lo, γ_end] is cut into 10 equal strain blocks (fewer when it holds fewer
-- than 20 samples; below 4 blocks there is no test: not steady, no error); the block means m_j
-- against the block centres x_j are fitted by a line, slope ± se from the residuals
-- (8 degrees of freedom: block means of blocks longer than the correlation strain are
-- close to independent, so the error holds for a correlated series, where one over the
-- samples would not).  drift = slope · (γ_end − lo) / mean: the relative change of the
-- stress across the window, drift_se likewise.  Steady when the drift is not
-- significant (|slope| <= t·se, t the 5 % two-sided quantile of Student's t with
-- blocks − 2 degrees of freedom: 2.306 for 10) or below `tolerance` (relative,
-- default 0.02), and the same for the difference of the means of the second and the
-- first half of the blocks (a step near the window's start, which a line fits badly),
-- its se from the second half's blocks alone.
local function block_means(g, s, lo, hi)
  local sum, cnt, x, m, ns = {}, {}, {}, {}, 0
  for i = 1, #g do if g[i] >= lo and g[i] <= hi then ns = ns + 1 end end
  local NBLK = math.max(1, math.min(10, ns // 2))
  for j = 1, NBLK do sum[j], cnt[j] = 0, 0 end
  for i = 1, #g do
    if g[i] >= lo and g[i] <= hi then
      local j = math.min(NBLK, math.floor((g[i] - lo) / (hi - lo) * NBLK) + 1)
      sum[j], cnt[j] = sum[j] + s[i], cnt[j] + 1
    end
  end
  for j = 1, NBLK do
    if cnt[j] > 0 then x[#x + 1], m[#m + 1] = lo + (j - 0.5) * (hi - lo) / NBLK, sum[j] / cnt[j] end
  end
  return x, m
end
-- two-sided 5 % quantiles of Student's t, 1 … 8 degrees of freedom
local T95 = { 12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306 }
-- the second half's block mean minus the first's, se from the scatter of the second
-- half's blocks alone (n − h − 1 dof: a transient in the first half would inflate a
-- pooled one and hide itself)
local function halves(m)
  local n, h = #m, #m // 2
  local a, b, q = 0, 0, 0
  for j = 1, h do a = a + m[j] / h end
  for j = h + 1, n do b = b + m[j] / (n - h) end
  for j = h + 1, n do q = q + (m[j] - b) ^ 2 end
  return b - a, math.sqrt(q / (n - h - 1) * (1 / h + 1 / (n - h))), n - h - 1
end
--- tsim.rheometer.stationarity(strain, stress, from, to, tolerance) -> { steady, drift, drift_se, slope, slope_se, mean, mean_se }
function R.stationarity(g, s, lo, hi, tol)
  lo, hi, tol = lo or g[1], hi or g[#g], tol or 0.02
  local x, m = block_means(g, s, lo, hi)
  local n = #x
  if n < 4 then -- too few samples for a test: the mean of what there is, no error, not steady
    local a, c = 0, 0
    for i = 1, #g do if g[i] >= lo and g[i] <= hi then a, c = a + s[i], c + 1 end end
    return { steady = false, drift = 0 / 0, drift_se = 0 / 0, mean = c > 0 and a / c or 0 / 0, mean_se = 0 / 0, blocks = n }
  end
  local mx, my, sxx, sxy, ssr, v = 0, 0, 0, 0, 0, 0
  for j = 1, n do mx, my = mx + x[j] / n, my + m[j] / n end
  for j = 1, n do sxx, sxy = sxx + (x[j] - mx) ^ 2, sxy + (x[j] - mx) * (m[j] - my) end
  local b = sxy / sxx
  for j = 1, n do ssr, v = ssr + (m[j] - my - b * (x[j] - mx)) ^ 2, v + (m[j] - my) ^ 2 end
  local bse = math.sqrt(ssr / (n - 2) / sxx)
  local L, tq = hi - lo, T95[n - 2]
  local r = { slope = b, slope_se = bse, mean = my, mean_se = math.sqrt(v / (n - 1) / n), blocks = n,
              drift = b * L / math.abs(my), drift_se = bse * L / math.abs(my) }
  local dh, dh_se, dof = halves(m)
  r.halves, r.halves_se = dh / math.abs(my), dh_se / math.abs(my)
  r.steady = (math.abs(b) <= tq * bse or math.abs(r.drift) <= tol)
             and (math.abs(dh) <= T95[dof] * dh_se or math.abs(r.halves) <= tol)
  return r
end
-- the first start f·γ_end (f = 0.1 … 0.5: the window is at least the last half) whose
-- whole window passes; else the last half, not steady
function R.steady_start(strain, stress, tol)
  local gend = strain[#strain]
  for f = 0.1, 0.50001, 0.1 do
    local st = R.stationarity(strain, stress, f * gend, gend, tol)
    if st.steady then return f * gend, true, st end
  end
  return 0.5 * gend, false, R.stationarity(strain, stress, 0.5 * gend, gend, tol)
end

local flow_spec = spec_with{
  rates = { kind = "table", required = true },
  strain = { kind = "number", required = true, min = 0, min_open = true, unit = "1" },
  nonnegative = { kind = "boolean", default = false },
  n = { kind = "number", min = 0, min_open = true, unit = "1" },
  every = { kind = "number", min = 0, min_open = true, unit = "s" },
  tolerance = { kind = "number", default = 0.02, min = 0, unit = "1" },
}
--- tsim.rheometer.flow_curve{ build, rates, strain, replicas = 4, nonnegative = false, n, ... }
function R.flow_curve(opts)
  local fn = "tsim.rheometer.flow_curve"
  local o = check(fn, opts, flow_spec)
  check_files(fn, o)
  check_list(fn, "rates", o.rates, true)
  preflight(fn, o)
  local s = sweep(o, { rate = o.rates }, function(p, seed)
    local t = prepared(fn, o.build, seed)
    local ro = run_opts(o)
    ro.every = o.every
    local ok0, b0 = pcall(M.analysis.bond_order, t)
    local r = t:run(M.protocol.steady{ rate = p.rate, strain = o.strain }, ro)
    local from, steady, st = R.steady_start(r.strain, r.stress, o.tolerance)
    local res = { stress = st.mean, from = from, steady = steady and 1 or 0 }
    local ok1, b1 = pcall(M.analysis.bond_order, t) -- 3D tissues: shear-induced order
    if ok0 and ok1 then res.Q6_start, res.Q6 = b0.Q6, b1.Q6 end
    local n1 = R.stationarity(r.strain, r.N1, from, r.strain[#r.strain])
    local n2 = R.stationarity(r.strain, r.N2, from, r.strain[#r.strain])
    res.N1, res.N2 = n1.mean, n2.mean -- over the steady window, continuum sign
    res.own_se = finite_fields{ stress = st.mean_se, drift = st.drift_se, N1 = n1.mean_se, N2 = n2.mean_se }
    if st.drift == st.drift then res.drift = st.drift end
    return res
  end, { stress = "Pa", from = "1", steady = "1", rate = "1/s", drift = "1", Q6 = "1", Q6_start = "1", N1 = "Pa", N2 = "Pa" })
  local tab = columns(s, "rate", { "stress", "from", "steady", "drift", "N1", "N2", "Q6", "Q6_start" }, function(tab, k, pt)
    -- one replica: the run's own errors (block means), NaN where it has none
    if pt.n == 1 and pt.mean then
      for _, q in ipairs{ "stress", "drift", "N1", "N2" } do tab[q .. "_se"][k] = pt.mean.own_se[q] or 0 / 0 end
    end
    if pt.n > 0 and pt.mean.steady < 1 and not o.quiet then
      warn(fn, ("rate %g 1/s: steady in %d of %d replicas (drift %.3g ± %.2g across the window): "
                         .. "the stress is a transient's, not a flow curve's; run to a larger strain"):format(
                         pt.params.rate, math.floor(pt.mean.steady * pt.n + 0.5), pt.n, pt.mean.drift or 0 / 0,
                         tab.drift_se[k]))
    end
  end)
  tab.kind, tab.strain, tab.replicas, tab.lissajous = "flow_curve", o.strain, o.replicas, nil
  local weights = true
  for k = 1, #tab.rate do if not (tab.stress_se[k] > 0) then weights = false end end
  local ok, fit = pcall(M.fit.herschel_bulkley, { rate = tab.rate, stress = tab.stress, sigma = weights and tab.stress_se or nil,
                                                    nonnegative = o.nonnegative, n = o.n })
  if ok then
    tab.fit = fit
    if fit.warning and not o.quiet then warn(fn, "Herschel-Bulkley fit: " .. fit.warning) end
    local fr, fs = {}, {}
    local lo, hi = math.log(math.min(table.unpack(tab.rate))), math.log(math.max(table.unpack(tab.rate)))
    for i = 0, 60 do fr[i + 1] = math.exp(lo + (hi - lo) * i / 60); fs[i + 1] = fit.eval(fr[i + 1]) end
    tab.fit_curve = { rate = fr, stress = fs }
  else
    tab.fit_error = tostring(fit)
  end
  do
    write_all(fn, o, "flow_curve", tab, { "rate", "n", "stress", "stress_se", "from", "steady", "drift", "drift_se",
                                                       "N1", "N1_se", "N2", "N2_se", "Q6", "Q6_se", "Q6_start", "Q6_start_se" },
                 { rate = "1/s", stress = "Pa", from = "1", steady = "1", drift = "1", Q6 = "1", Q6_start = "1",
                   N1 = "Pa", N2 = "Pa" })
  end
  return tab
end

-- ------------------------------------------------------------ saving
-- units of the keys of tsim's results (an _se key has its value's unit); others "1"
-- unless units[name][key] says otherwise
local known_units = { t = "s", time = "s", G = "Pa", G0 = "Pa", stress = "Pa", stress_pre = "Pa", J = "1/Pa",
                      rate = "1/s", viscosity = "Pa s", strain = "1", tau_e = "s", from = "s", to = "s",
                      size = "Pa", sigma = "Pa", N1 = "Pa", N2 = "Pa" }
local function save_unit(units, name, key)
  local base = key:gsub("_se$", "")
  local u = units and units[name] and (units[name][key] or units[name][base])
  return u or known_units[key] or known_units[base] or "1"
end
--- tsim.rheometer.save{ path, overwrite = false, units, relaxation =, creep =, aqs =, avalanches =, ... }
-- Write results as HDF5 tables for scripts/plot_rheology.py: each named field is a
-- table whose numeric arrays (and numbers) become /tsim/rheometer/<name>/<key>
-- (e.g. relaxation = tsim.analysis.relaxation{...} gives .../relaxation/t and /G).
function R.save(opts)
  local fn = "tsim.rheometer.save"
  if type(opts) ~= "table" or type(opts.path) ~= "string" then raise(fn .. ": field 'path' (a string) is required") end
  if not M.h5 then raise(fn .. ": HDF5 output is not available in this build") end
  local tmp = opts.path .. ".tmp"
  local f <close> = M.h5.create{ path = tmp, overwrite = true }
  local names = {}
  for name, v in pairs(opts) do
    if name ~= "path" and name ~= "overwrite" and name ~= "units" then
      if type(v) ~= "table" or not name:match("^[%w_]+$") then
        raise(("%s: field '%s' must be a table of arrays (a result), got %s"):format(fn, name, type(v)))
      end
      names[#names + 1] = name
    end
  end
  table.sort(names)
  for _, name in ipairs(names) do
    local keys = {}
    for k in pairs(opts[name]) do if type(k) == "string" and k:match("^[%w_]+$") then keys[#keys + 1] = k end end
    table.sort(keys)
    for _, k in ipairs(keys) do
      local v = opts[name][k]
      if type(v) == "number" and v == v then v = { v } end
      if type(v) == "table" and #v > 0 and type(v[1]) == "number" then
        local ok = true
        for i = 1, #v do if type(v[i]) ~= "number" or v[i] ~= v[i] then ok = false end end
        if ok then f:dataset("/tsim/rheometer/" .. name .. "/" .. k, save_unit(opts.units, name, k), v) end
      end
    end
  end
  f:close{ complete = true }
  if not opts.overwrite then
    local e = io.open(opts.path, "r")
    if e then e:close(); raise(("%s: '%s' exists (overwrite = true replaces it)"):format(fn, opts.path)) end
  end
  local ok, err = os.rename(tmp, opts.path)
  if not ok then raise(("%s: cannot write '%s': %s"):format(fn, opts.path, tostring(err))) end
  return opts.path
end

--- install(tsim): tsim.rheometer, with the thixotropy programmes (lua/rheometer_thixo.lua)
function Mod.install(t)
  M, L = t, t._layer
  raise, check = L.raise, L.check
  t.rheometer = R
  require "tsim.rheometer_thixo".install(M, R, { spec_with = spec_with, check_list = check_list, preflight = preflight,
                                        sweep = sweep, prepared = prepared, run_opts = run_opts, write_all = write_all })
end

return Mod
