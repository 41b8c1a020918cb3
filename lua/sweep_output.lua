-- tsim.sweep_output — the table a sweep returns and its HDF5 file (docs/sweeps.md:
-- "The output file"), and merging slices.
--
--   assemble(ctx, records by task, slice) -> the returned table (points with their
--     statistics, tasks, failed)
--   write_output(fn, path, ctx, s, units, phases): written to <path>.tmp, then
--     renamed, so a complete-looking file is a complete one
--   write_phase(f, ph): a phase diagram into an open file
--   merge(output, slice1, slice2, ...) or merge{ output =, inputs =, partial = }
local tsim = require "tsim"
local options = require "tsim.options"
local U = require "tsim.sweep_util"
local S = require "tsim.sweep_stats"
local G = require "tsim.sweep_grid"
local J = require "tsim.sweep_journal"
local copy, sorted_keys, warn, raise = U.copy, U.sorted_keys, U.warn, U.raise
local flatten, point_stats = S.flatten, S.point_stats
local task_of, ctx_from_signature = G.task_of, G.ctx_from_signature
local read_journal, open_journal = J.read_journal, J.open_journal

local function unit_of(units, name) return (units and units[name]) or "1" end

local function record_map(records)
  local byk = {}
  for _, r in ipairs(records) do byk[r.k] = r end
  return byk
end

-- Build the returned table (and what the writer needs) from the records.
local function assemble(ctx, byk, slice)
  local s = { kind = ctx.kind, seed = ctx.seed, replicas = ctx.replicas, names = ctx.names, grid = ctx.grid,
              ntasks = ctx.ntasks, points = {}, tasks = {}, failed = {}, slice = slice }
  for p, params in ipairs(ctx.points) do
    s.points[p] = { index = p, params = copy(params), replicas = {}, replica = {}, seeds = {}, tasks = {}, failed = {} }
  end
  for k = 1, ctx.ntasks do
    local t = task_of(ctx, k)
    local r = byk[k]
    local pt = s.points[t.point]
    pt.tasks[#pt.tasks + 1] = k
    t.params = copy(t.params)
    if r then
      t.ok, t.wall = r.ok, r.wall
      if r.ok then
        t.result = r.result
        pt.replicas[#pt.replicas + 1] = r.result
        pt.replica[#pt.replica + 1] = t.replica
        pt.seeds[#pt.seeds + 1] = t.seed
      else
        t.error, t.signal = r.error, r.signal
        s.failed[#s.failed + 1] = t
        pt.failed[#pt.failed + 1] = t
      end
    else
      t.ok = nil -- not run (another slice)
    end
    s.tasks[k] = t
  end
  for _, pt in ipairs(s.points) do
    local st = point_stats(pt.replicas)
    pt.n = #pt.replicas
    pt.mean, pt.se, pt.count, pt.stats = st.mean, st.se, st.count, st.fields
    if next(st.truncated) then pt.truncated = st.truncated end
    if #st.notes > 0 then pt.notes = st.notes end
  end
  return s
end

local function pad(ctx, k) return ("%0" .. ctx.width .. "d"):format(k) end

-- true when every number in v (a number or nested arrays) is finite: the file's
-- datasets hold finite numbers, so an se of NaN (one replica) is left out of it
local function finite(v)
  if type(v) == "number" then return v == v and v ~= math.huge and v ~= -math.huge end
  for _, x in ipairs(v) do if not finite(x) then return false end end
  return true
end

local function param_column(f, base, name, values, units)
  -- numbers as they are; strings and booleans as 1-based indices into
  -- /parameters/<base>/values/<name>/<j>
  local numeric = true
  for _, v in ipairs(values) do if type(v) ~= "number" then numeric = false end end
  if numeric then return values, unit_of(units, name) end
  local idx, col = {}, {}
  local list = {}
  for _, v in ipairs(values) do
    local key = type(v) .. ":" .. tostring(v)
    if not idx[key] then list[#list + 1] = v; idx[key] = #list end
  end
  for i, v in ipairs(list) do f:param(("sweep/values/%s/%d"):format(name, i), type(v) == "boolean" and v or tostring(v)) end
  for i, v in ipairs(values) do col[i] = idx[type(v) .. ":" .. tostring(v)] end
  return col, "1"
end

local function write_phase(f, ph)
  local base = "/tsim/phase/" .. ph.name
  f:param("phase/" .. ph.name .. "/field", ph.field)
  f:param("phase/" .. ph.name .. "/x", ph.xname)
  f:param("phase/" .. ph.name .. "/y", ph.yname)
  for n, v in pairs(ph.fixed or {}) do f:param("phase/" .. ph.name .. "/fixed/" .. n, v) end
  f:dataset(base .. "/x", ph.xunit, ph.x)
  f:dataset(base .. "/y", ph.yunit, ph.y)
  f:dataset(base .. "/mean", ph.unit, ph.mean)
  if finite(ph.se) then f:dataset(base .. "/se", ph.unit, ph.se) end
  f:dataset(base .. "/n", "1", ph.n)
end

-- the sweep's description under /parameters/sweep
local function write_header(f, ctx, s)
  f:param("sweep/kind", ctx.kind)
  f:param("sweep/seed", ctx.seed, "1")
  f:param("sweep/replicas", ctx.replicas, "1")
  f:param("sweep/points", #ctx.points, "1")
  f:param("sweep/tasks", ctx.ntasks, "1")
  f:param("sweep/names", table.concat(ctx.names, ","))
  f:param("sweep/seed_rule", "task k = (point - 1) * replicas + replica; seed_k = splitmix64 output k of the sweep seed >> 12")
  f:param("sweep/nfailed", #s.failed, "1")
  f:param("tsim_version", tsim.version)
  if s.slice then
    f:param("sweep/slice/task", s.slice.task, "1")
    f:param("sweep/slice/tasks", s.slice.tasks, "1")
  end
end

-- parameters of every point and of every task (and the grid's axes)
local function write_params(f, ctx, s, units)
  for _, n in ipairs(ctx.names) do
    local pv, tv = {}, {}
    for p, q in ipairs(ctx.points) do pv[p] = q[n] end
    for k = 1, ctx.ntasks do tv[k] = ctx.points[s.tasks[k].point][n] end
    local col, u = param_column(f, "sweep", n, pv, units)
    f:dataset("/tsim/sweep/points/params/" .. n, u, col)
    col, u = param_column(f, "sweep", n, tv, units)
    f:dataset("/tsim/sweep/tasks/params/" .. n, u, col)
    if ctx.grid then
      col, u = param_column(f, "sweep", n, ctx.grid[n], units)
      f:dataset("/tsim/sweep/grid/" .. n, u, col)
    end
  end
end

-- one task's result fields (or its error); scalar_fields[path][k] collects the numbers
local function write_task(f, ctx, k, t, units, scalar_fields)
  if t.ok then
    for fpath, fl in pairs(flatten(t.result, {}, {}, "")) do
      local v = fl.value
      f:dataset("/tsim/sweep/task/" .. pad(ctx, k) .. "/" .. fpath, unit_of(units, fpath),
                type(v) == "number" and { v } or v)
      if type(v) == "number" then
        if scalar_fields[fpath] == nil then scalar_fields[fpath] = {} end
        if scalar_fields[fpath] then scalar_fields[fpath][k] = v end
      else
        scalar_fields[fpath] = false
      end
    end
  elseif t.ok == false then
    local b = "sweep/failed/" .. pad(ctx, k) .. "/"
    f:param(b .. "error", t.error or "?")
    if t.signal then f:param(b .. "signal", t.signal, "1") end
  end
end

-- every task: its results, then the columns over tasks; returns the wall times
local function write_tasks(f, ctx, s, units)
  local T = ctx.ntasks
  local tp, tr, ts, tst, wall = {}, {}, {}, {}, {}
  local scalar_fields = {}
  for k = 1, T do
    local t = s.tasks[k]
    tp[k], tr[k], ts[k] = t.point, t.replica, t.seed
    tst[k] = t.ok == true and 1 or t.ok == false and 0 or -1
    wall[k] = t.wall or 0.0
    write_task(f, ctx, k, t, units, scalar_fields)
  end
  f:dataset("/tsim/sweep/tasks/point", "1", tp)
  f:dataset("/tsim/sweep/tasks/replica", "1", tr)
  f:dataset("/tsim/sweep/tasks/seed", "1", ts)
  f:dataset("/tsim/sweep/tasks/status", "1", tst)
  for _, fpath in ipairs(sorted_keys(scalar_fields)) do
    local byk = scalar_fields[fpath]
    if byk then
      local col = {}
      for k = 1, T do col[k] = byk[k] or 0.0 end
      f:dataset("/tsim/sweep/tasks/result/" .. fpath, unit_of(units, fpath), col)
    end
  end
  return wall
end

-- one point's statistics; tables[path][p] collects the scalar ones
local function write_point(f, p, pt, Pn, units, tables)
  local base = "/tsim/sweep/point/" .. pad({ width = #tostring(Pn) }, p) .. "/"
  for _, fpath in ipairs(sorted_keys(pt.stats)) do
    local st = pt.stats[fpath]
    local u = unit_of(units, fpath)
    if st.kind == "scalar" then
      f:dataset(base .. "mean/" .. fpath, u, { st.mean })
      if finite(st.se) then f:dataset(base .. "se/" .. fpath, u, { st.se }) end -- NaN (one replica): left out
      if tables[fpath] == nil then tables[fpath] = {} end
      if tables[fpath] then tables[fpath][p] = st end
    else
      f:dataset(base .. "mean/" .. fpath, u, st.mean)
      if finite(st.se) then f:dataset(base .. "se/" .. fpath, u, st.se) end
      if st.length ~= st.longest then f:dataset(base .. "length/" .. fpath, "1", { st.length, st.longest }) end
      tables[fpath] = false
    end
    f:dataset(base .. "n/" .. fpath, "1", { st.n })
  end
end

-- statistics per point, then the scalar ones as columns over points
local function write_points(f, ctx, s, units)
  local Pn = #ctx.points
  local np, tables = {}, {}
  for p, pt in ipairs(s.points) do
    np[p] = pt.n
    write_point(f, p, pt, Pn, units, tables)
  end
  f:dataset("/tsim/sweep/points/n", "1", np)
  for _, fpath in ipairs(sorted_keys(tables)) do
    local byp = tables[fpath]
    if byp then
      local m, se, n = {}, {}, {}
      for p = 1, Pn do
        local st = byp[p]
        m[p], se[p], n[p] = st and st.mean or 0.0, st and st.se or 0.0, st and st.n or 0
      end
      local u = unit_of(units, fpath)
      f:dataset("/tsim/sweep/points/mean/" .. fpath, u, m)
      if finite(se) then f:dataset("/tsim/sweep/points/se/" .. fpath, u, se) end
      f:dataset("/tsim/sweep/points/count/" .. fpath, "1", n)
    end
  end
end

-- the sweep's HDF5 file, written to path.tmp and moved into place
local function write_output(fn, path, ctx, s, units, phases)
  local tmp = path .. ".tmp"
  local f <close> = tsim.h5.create{ path = tmp, overwrite = true }
  write_header(f, ctx, s)
  write_params(f, ctx, s, units)
  local wall = write_tasks(f, ctx, s, units)
  write_points(f, ctx, s, units)
  for _, ph in ipairs(phases or {}) do write_phase(f, ph) end
  -- timing metadata (differs from run to run; everything else does not)
  f:dataset("/tsim/sweep/timing/wall", "s", wall)
  f:close{ complete = true }
  local ok, err = os.rename(tmp, path)
  if not ok then raise(fn .. ": cannot move the output into place: " .. tostring(err)) end
end

-- ------------------------------------------------------------------ merge
--- tsim.merge(output, input1, input2, ...) or tsim.merge{ output =, inputs = {...}, partial = false }
-- Combines the slices of a sweep (tsim script.lua --task I --tasks N) into the file a
-- full run writes.  Each input is a slice's .h5 (its journal <input>.journal is read)
-- or the journal itself.  The merged journal is written beside the output.
local function merge(a, ...)
  local fn = "tsim.merge"
  local o
  if type(a) == "table" then
    o = options.check(fn, a, { output = { kind = "string", required = true }, inputs = { kind = "table", required = true },
                               partial = { kind = "boolean", default = false }, units = { kind = "table" },
                               quiet = { kind = "boolean", default = false } })
  else
    o = { output = a, inputs = { ... }, partial = false }
    if type(a) ~= "string" then raise("usage: tsim.merge(output, slice1, slice2, ...)") end
  end
  if #o.inputs == 0 then raise(fn .. ": no input files (usage: tsim --merge out.h5 slice1.h5 slice2.h5 ...)") end
  local ctx, sig, byk = nil, nil, {}
  for _, inp in ipairs(o.inputs) do
    if type(inp) ~= "string" then raise(fn .. ": inputs must be file names") end
    local jp = inp:find("%.journal$") and inp or (inp .. ".journal")
    local recs, good, size = read_journal(jp)
    if not recs then
      raise(("%s: cannot read '%s' (merge reads the journal each slice writes beside its .h5)"):format(fn, jp))
    end
    local h = recs[1]
    if not h or h.journal ~= "tsim.sweep" then raise(("%s: '%s' is not a tsim sweep journal"):format(fn, jp)) end
    if good < size and not o.quiet then warn(fn, ("'%s' ends in an unfinished record (ignored)"):format(jp)) end
    if sig and h.signature ~= sig then
      raise(("%s: '%s' is a slice of a different sweep than '%s' (parameters, replicas or seed differ)"):format(
        fn, jp, o.inputs[1]))
    end
    sig = h.signature
    ctx = ctx or ctx_from_signature(sig, jp)
    if o.units == nil then o.units = h.units end
    for i = 2, #recs do
      local r = recs[i]
      if type(r.k) == "number" and r.k >= 1 and r.k <= ctx.ntasks then
        local old = byk[r.k]
        if not old or (r.ok and not old.ok) then byk[r.k] = r end
      end
    end
  end
  local missing = {}
  for k = 1, ctx.ntasks do if not byk[k] then missing[#missing + 1] = k end end
  if #missing > 0 and not o.partial then
    local list = {}
    for i = 1, math.min(#missing, 10) do list[i] = tostring(missing[i]) end
    raise(("%s: %d of %d tasks are in none of the inputs (tasks %s%s); give every slice, or partial = true"):format(
      fn, #missing, ctx.ntasks, table.concat(list, ", "), #missing > 10 and ", ..." or ""))
  end
  local records = {}
  for k = 1, ctx.ntasks do if byk[k] then records[#records + 1] = byk[k] end end
  -- the merged journal: as a full run leaves it (header without slice, records in order)
  local jp = o.output .. ".journal"
  os.remove(jp)
  do
    local j <close> = open_journal(fn, jp, { journal = "tsim.sweep", signature = sig, units = o.units }, false)
    for _, r in ipairs(records) do j:add(r) end
  end
  local s = assemble(ctx, record_map(records), nil)
  s.output, s.journal = o.output, jp
  s._ctx, s._units, s._phases, s._master = ctx, o.units, {}, true
  write_output(fn, o.output, ctx, s, o.units, {})
  if not o.quiet then
    warn(fn, ("%d inputs, %d of %d tasks (%d failed) -> %s"):format(#o.inputs, #records, ctx.ntasks, #s.failed, o.output))
  end
  return s
end

return {
  unit_of = unit_of,
  record_map = record_map,
  assemble = assemble,
  write_phase = write_phase,
  write_output = write_output,
  merge = merge,
}
