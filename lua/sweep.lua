-- tsim.sweep — ensembles, parameter sweeps and phase diagrams (docs/sweeps.md).
--
--   tsim.ensemble{ replicas =, seed =, run = function(seed, i) return result end, ... }
--   tsim.sweep{ params = { phi = {...}, rate = {...} }, replicas =, seed =,
--               run = function(p, seed, i) return result end, output = "sweep.h5", ... }
--   tsim.phase_diagram{ sweep = s, x = "mu_np", y = "mu_rest", field = "sigma_P" }
--   tsim.merge("out.h5", "slice1.h5", "slice2.h5", ...)        (tsim --merge ...)
--   tsim.task_seed(seed, k)
--
-- Tasks (point p, replica r) are numbered k = (p - 1) * replicas + r.  Each task's seed
-- is the k-th output of splitmix64 seeded with the sweep seed, shifted right by 12 bits
-- (task_seed below), so results do not depend on the number of workers or the order
-- they finish in.  Tasks run in worker processes forked from the caller (tsim.proc, in
-- src/lua/l_proc.c), or over MPI ranks in an MPI=1 build under mpirun (tsim.mpi,
-- src/lua/l_mpi.c).  Every finished task is appended to `<output>.journal` (one
-- serialized record with its length and checksum, fsync'ed), so a killed sweep started
-- again skips what is done; the HDF5 output is written from the journal's records, in
-- task order, at the end.
--
-- The pieces, each a module of its own (and testable alone, tests/unit/test_sweep_*.lua):
--   tsim.sweep_util     names, copies, messages; raise() (errors at the user's line)
--   tsim.sweep_stats    task seeds, checking results, mean and standard error
--   tsim.sweep_grid     the points of a grid or list, the numbering of tasks
--   tsim.sweep_journal  the journal: records, reading, resuming
--   tsim.sweep_pool     running tasks here or in forked workers; the progress line
--   tsim.sweep_mpi      running tasks over MPI ranks
--   tsim.sweep_output   the returned table, the HDF5 file, merging slices
-- This file is the front: the option checks, the driver, tsim.sweep, tsim.ensemble,
-- tsim.phase_diagram, and the slice flags of the command line.
--
-- A table of small functions (M below); install(tsim) puts the public ones into the
-- module table (lua/init.lua calls it).
local tsim = require "tsim"
local serialize = require "tsim.serialize"
local options = require "tsim.options"
local U = require "tsim.sweep_util"
local S = require "tsim.sweep_stats"
local G = require "tsim.sweep_grid"
local J = require "tsim.sweep_journal"
local pool = require "tsim.sweep_pool"
local MP = require "tsim.sweep_mpi"
local O = require "tsim.sweep_output"
local copy, file_exists, warn, params_text, name_ok, raise =
  U.copy, U.file_exists, U.warn, U.params_text, U.name_ok, U.raise
local make_ctx, task_of, grid_points, explicit_points = G.make_ctx, G.task_of, G.grid_points, G.explicit_points
local open_journal = J.open_journal
local run_local, progress_meter = pool.run_local, pool.progress_meter
local run_mpi, mpi_context = MP.run_mpi, MP.mpi_context
local unit_of, record_map, assemble, write_phase, write_output =
  O.unit_of, O.record_map, O.assemble, O.write_phase, O.write_output

local M = {}

-- ------------------------------------------------------------------ the driver
local common_spec = {
  replicas = { kind = "integer", default = 1, min = 1, max = 1e8 },
  seed = { kind = "integer", default = 1, min = 0, max = 2 ^ 53 - 1 },
  run = { kind = "function", required = true },
  workers = { kind = "integer", min = 0, max = 4096 },
  output = { kind = "string" },
  resume = { kind = "boolean", default = true },
  overwrite = { kind = "boolean", default = false },
  progress = { kind = "boolean" },
  units = { kind = "table" },
  slice = { kind = "table" },
  quiet = { kind = "boolean", default = false },
}
local sweep_spec = copy(common_spec)
sweep_spec.params = { kind = "table" }
sweep_spec.points = { kind = "table" }

-- the output of slice I of N: "<base>.taskIofN.h5"
local function slice_output(path, sl)
  local base, ext = path:match("^(.*)(%.[hH]5)$")
  if base then return ("%s.task%dof%d%s"):format(base, sl.task, sl.tasks, ext) end
  return ("%s.task%dof%d"):format(path, sl.task, sl.tasks)
end

local function check_slice(fn, sl)
  if sl == nil then return nil end
  local I, N = math.tointeger(sl.task), math.tointeger(sl.tasks)
  if not I or not N or N < 1 or I < 1 or I > N then
    raise(("%s: slice must be { task = I, tasks = N } with 1 <= I <= N, got task = %s, tasks = %s"):format(
      fn, tostring(sl.task), tostring(sl.tasks)))
  end
  if N == 1 then return nil end
  return { task = I, tasks = N }
end

-- the journal's records (on resume), after checking that the output may be written
local function open_records(fn, run, o)
  if not (run.master and run.output) then return {} end
  if not o.overwrite and file_exists(run.output) and not file_exists(run.journal_path) then
    raise(("%s: '%s' exists and has no journal beside it (not this sweep's); pass overwrite = true to replace it"):format(
      fn, run.output))
  end
  local found
  run.journal, found = open_journal(fn, run.journal_path, run.header, o.resume)
  return found
end

-- byk[k]: the journal's record of task k; todo: this slice's tasks not finished
-- (failed tasks are tried again); skipped: how many are finished
local function tasks_to_run(ctx, found, slice)
  local byk = {}
  for _, r in ipairs(found) do
    if type(r.k) == "number" and r.k >= 1 and r.k <= ctx.ntasks then byk[r.k] = r end
  end
  local todo = {}
  for k = 1, ctx.ntasks do
    local mine = not slice or (k - 1) % slice.tasks == slice.task - 1
    if mine and not (byk[k] and byk[k].ok) then todo[#todo + 1] = k end
  end
  local skipped = 0
  for _, r in pairs(byk) do if r.ok then skipped = skipped + 1 end end
  return byk, todo, skipped
end

-- the function called with each finished task's record: journal, count, warn on failure
local function record_handler(fn, ctx, o, run, byk, state, want)
  return function(rec)
    byk[rec.k] = rec
    if run.journal then run.journal:add(rec) end
    state.done = state.done + 1
    if not rec.ok then state.failed = state.failed + 1 end
    if not rec.ok and not o.quiet then
      local t = task_of(ctx, rec.k)
      local where = #ctx.names > 0 and (params_text(ctx.names, t.params) .. ", ") or ""
      if want then io.stderr:write("\n") end
      warn(fn, ("task %d of %d (%sreplica %d, seed %d) failed: %s"):format(rec.k, ctx.ntasks, where, t.replica,
           t.seed, tostring(rec.error)))
    end
  end
end

-- run this slice's unfinished tasks (here, in workers or over MPI ranks); run.records
-- gets every record, finished before or now, in task order
local function run_tasks(fn, o, ctx, run)
  local byk, todo, skipped = tasks_to_run(ctx, open_records(fn, run, o), run.slice)
  if run.master and skipped > 0 and not o.quiet then
    warn(fn, ("resuming '%s': %d finished tasks from the journal, %d to run"):format(run.output, skipped, #todo))
  end
  local want = o.progress
  if want == nil then want = tsim.isatty(2) end
  local state, progress, done = progress_meter(fn, run.master and want, #todo, skipped)
  local on_record = record_handler(fn, ctx, o, run, byk, state, want)
  if run.mpi then
    run_mpi(fn, ctx, o.run, todo, on_record, progress, run.mpi)
  else
    local nw = o.workers
    if nw == nil then nw = tsim.proc.ncpu() end
    run_local(fn, ctx, o.run, todo, math.min(nw, #todo), on_record, progress, o.quiet)
  end
  done()
  if run.journal then run.journal:close() end
  for _, r in pairs(byk) do run.records[#run.records + 1] = r end
  table.sort(run.records, function(a, b) return a.k < b.k end)
end

-- run_tasks under MPI: an error aborts every rank; then every rank has rank 0's records
local function run_tasks_mpi(fn, o, ctx, run)
  local mpi = run.mpi
  local ok, err = pcall(run_tasks, fn, o, ctx, run)
  if not ok then
    io.stderr:write(fn, ": rank ", mpi.rank, ": ", tostring(err), "\n")
    io.stderr:flush()
    mpi.abort(1)
  end
  -- every rank returns the same table
  local text = mpi.bcast(mpi.rank == 0 and serialize.dump(run.records) or nil)
  run.records = serialize.load(text, "=records")
end

local function drive(fn, kind, o, ctx)
  local slice = check_slice(fn, o.slice or tsim.slice)
  local mpi = mpi_context()
  local output = o.output
  if output and slice then output = slice_output(output, slice) end
  local run = { slice = slice, mpi = mpi, master = not mpi or mpi.rank == 0, output = output,
                journal_path = output and (output .. ".journal"), records = {},
                header = { journal = "tsim.sweep", signature = ctx.signature, slice = slice, units = o.units } }
  if mpi then
    run_tasks_mpi(fn, o, ctx, run)
  else
    local ok, err = pcall(run_tasks, fn, o, ctx, run)
    if run.journal then run.journal:close() end
    if not ok then error(err, 0) end -- err has its position already
  end
  local s = assemble(ctx, record_map(run.records), slice)
  s.output = output
  s.journal = run.journal_path
  s._ctx, s._units, s._phases, s._master = ctx, o.units, {}, run.master
  if run.master and output then write_output(fn, output, ctx, s, o.units, s._phases) end
  if run.master and #s.failed > 0 and not o.quiet then
    warn(fn, ("%d of %d tasks failed (listed in the result's .failed%s)"):format(#s.failed, ctx.ntasks,
         output and (" and under /parameters/sweep/failed in " .. output) or ""))
  end
  return s
end

--- tsim.sweep{ params = { name = {values...}, ... } | points = { {name = v, ...}, ... },
--              replicas = 1, seed = 1, run = function(p, seed, i) ... end, workers =,
--              output =, resume = true, overwrite = false, progress =, units = {} }
function M.sweep(opts)
  local fn = "tsim.sweep"
  local o = options.check(fn, opts, sweep_spec)
  if (o.params == nil) == (o.points == nil) then raise(fn .. ": give exactly one of 'params' (a grid) or 'points' (a list)") end
  if o.units ~= nil then
    for k, v in pairs(o.units) do
      if type(k) ~= "string" or type(v) ~= "string" then raise(fn .. ": field 'units' maps names to unit strings") end
    end
  end
  local names, points, grid
  if o.params then names, points, grid = grid_points(fn, o.params)
  else names, points = explicit_points(fn, o.points) end
  local ctx = make_ctx("sweep", o.seed, o.replicas, names, points, grid)
  return drive(fn, "sweep", o, ctx)
end

--- tsim.ensemble{ replicas =, seed = 1, run = function(seed, i) ... end, workers =, output =, ... }
-- -> { replicas = {results}, mean =, se =, count =, n =, seeds =, failed =, tasks =, ... }
function M.ensemble(opts)
  local fn = "tsim.ensemble"
  local o = options.check(fn, opts, common_spec)
  local ctx = make_ctx("ensemble", o.seed, o.replicas, {}, { {} }, nil)
  local s = drive(fn, "ensemble", o, ctx)
  local pt = s.points[1]
  s.mean, s.se, s.count, s.n, s.stats = pt.mean, pt.se, pt.count, pt.n, pt.stats
  s.truncated, s.notes = pt.truncated, pt.notes
  s.replica, s.seeds = pt.replica, pt.seeds
  s.replicas = pt.replicas
  s.nreplicas = ctx.replicas
  return s
end

-- ------------------------------------------------------------------ phase diagrams
local phase_spec = {
  sweep = { kind = "table", required = true },
  x = { kind = "string", required = true },
  y = { kind = "string", required = true },
  field = { kind = "string", required = true },
  fixed = { kind = "table" },
  name = { kind = "string" },
  output = { kind = "string" },
  write = { kind = "boolean", default = true },
}

-- x and y: two different numeric parameters of a grid sweep
local function check_axes(fn, o, ctx)
  if not ctx or ctx.kind ~= "sweep" then raise(fn .. ": field 'sweep' must be the table tsim.sweep returned") end
  if not ctx.grid then raise(fn .. ": the sweep must be a grid (params = {...}), not a list of points") end
  for _, a in ipairs{ "x", "y" } do
    if not ctx.grid[o[a]] then
      raise(("%s: field '%s' = '%s' is not a parameter of the sweep (%s)"):format(fn, a, o[a], table.concat(ctx.names, ", ")))
    end
    for _, v in ipairs(ctx.grid[o[a]]) do
      if type(v) ~= "number" then raise(("%s: parameter '%s' has non-numeric values"):format(fn, o[a])) end
    end
  end
  if o.x == o.y then raise(fn .. ": x and y must be different parameters") end
end

-- the value of every other parameter: fixed = {...}, or its only value
local function fixed_values(fn, o, ctx)
  local fixed = {}
  for _, n in ipairs(ctx.names) do
    if n ~= o.x and n ~= o.y then
      local v = o.fixed and o.fixed[n]
      if v == nil then
        if #ctx.grid[n] == 1 then v = ctx.grid[n][1]
        else raise(("%s: the sweep has a third parameter '%s': choose its value with fixed = { %s = ... }"):format(fn, n, n)) end
      end
      local found = false
      for _, g in ipairs(ctx.grid[n]) do if g == v then found = true end end
      if not found then raise(("%s: fixed.%s = %s is not one of its values in the sweep"):format(fn, n, tostring(v))) end
      fixed[n] = v
    end
  end
  return fixed
end

-- mean[j][i], se[j][i], n[j][i] of the field at (x[i], y[j]) over the points in the slice
local function phase_table(fn, o, s, fixed, xs, ys)
  local mean, se, cnt = {}, {}, {}
  local found_field = false
  for j = 1, #ys do mean[j], se[j], cnt[j] = {}, {}, {} end
  for _, pt in ipairs(s.points) do
    local q = pt.params
    local ok = true
    for n, v in pairs(fixed) do if q[n] ~= v then ok = false end end
    if ok then
      local i, j
      for a, v in ipairs(xs) do if v == q[o.x] then i = a end end
      for b, v in ipairs(ys) do if v == q[o.y] then j = b end end
      local st = pt.stats[o.field]
      if st and st.kind ~= "scalar" then
        raise(("%s: field '%s' is an array; a phase diagram needs a number per replica"):format(fn, o.field))
      end
      if st then found_field = true end
      mean[j][i] = st and st.mean or 0.0
      se[j][i] = st and st.se or 0.0
      cnt[j][i] = st and st.n or 0
    end
  end
  if not found_field then
    raise(("%s: no replica has a result field '%s'"):format(fn, o.field))
  end
  return mean, se, cnt
end

-- write the diagram to `output`, or into the sweep's output with its other diagrams
local function write_diagram(fn, o, s, ph)
  if o.output then
    local f <close> = tsim.h5.create{ path = o.output, overwrite = true }
    f:param("tsim_version", tsim.version)
    write_phase(f, ph)
    f:close{ complete = true }
    ph.output = o.output
  elseif s.output then
    local kept = {}
    for _, q in ipairs(s._phases) do if q.name ~= ph.name then kept[#kept + 1] = q end end
    kept[#kept + 1] = ph
    s._phases = kept
    write_output(fn, s.output, s._ctx, s, s._units, kept)
    ph.output = s.output
  end
end

--- tsim.phase_diagram{ sweep = s, x = "mu_np", y = "mu_rest", field = "sigma_P",
--                      fixed = { rate = 1e-5 }, output = path, name = field }
-- -> { x = {...}, y = {...}, mean = {{...} rows over y}, se =, n =, field, xname, yname }
-- Written to /tsim/phase/<name>/{x, y, mean, se, n} of the sweep's output (rewritten
-- with everything it had), or of `output` if given.
function M.phase_diagram(opts)
  local fn = "tsim.phase_diagram"
  local o = options.check(fn, opts, phase_spec)
  local s = o.sweep
  local ctx = s._ctx
  check_axes(fn, o, ctx)
  local fixed = fixed_values(fn, o, ctx)
  local xs, ys = copy(ctx.grid[o.x]), copy(ctx.grid[o.y])
  local mean, se, cnt = phase_table(fn, o, s, fixed, xs, ys)
  local name = o.name or o.field
  for part in name:gmatch("[^/]+") do
    if not name_ok(part) then raise(("%s: name '%s' must be of [A-Za-z0-9_.+-] (and '/')"):format(fn, name)) end
  end
  local units = s._units or {}
  local ph = { name = name, field = o.field, xname = o.x, yname = o.y, x = xs, y = ys, mean = mean, se = se, n = cnt,
               fixed = next(fixed) and fixed or nil, unit = unit_of(units, o.field), xunit = unit_of(units, o.x),
               yunit = unit_of(units, o.y) }
  if o.write and s._master ~= false then write_diagram(fn, o, s, ph) end
  return ph
end

-- ------------------------------------------------------------------ command line
-- the value of one slice flag at arg[i] (--task I, --task=I, --tasks N, --tasks=N):
-- the flag, its value and the index of the next argument; nil if arg[i] is not one
local function slice_flag(arg, i, n)
  local a = arg[i]
  local which, v
  if a == "--task" or a == "--tasks" then
    which = a
    if i < n then i = i + 1; v = arg[i] end
  elseif type(a) == "string" and (a:sub(1, 7) == "--task=" or a:sub(1, 8) == "--tasks=") then
    which = a:match("^(%-%-tasks?)=")
    v = a:sub(#which + 2)
  end
  if not which then return nil, nil, i + 1 end
  local x = type(v) == "string" and v:match("^%s*[+-]?%d+$") and math.tointeger(tonumber(v))
  if not x or x < 1 or x > 1000000000 then
    error(("%s needs a whole number >= 1, got '%s'"):format(which, v or ""), 0) -- about the command line: no position
  end
  return which, x, i + 1
end

-- The sweep's slice flags among a script's arguments (tsim script.lua ... --task I
-- --tasks N, or --task=I --tasks=N): removed from `arg` (before the script runs,
-- so arg and ... do not see them) and stored as tsim.slice = { task = I, tasks = N }.
-- Called by the runner (tsim_lua_takeargs in src/lua/host.c) with the global arg.
-- Errors have no position: they are about the command line.
function M._take_args(arg)
  local n, out = #arg, 1
  local val, seen = {}, {}
  local i = 1
  while i <= n do
    local a = arg[i]
    local which, x, nxt = slice_flag(arg, i, n)
    if which then
      val[which], seen[which] = x, true
    else
      arg[out] = a
      out = out + 1
    end
    i = nxt
  end
  for k = out, n do arg[k] = nil end
  if not seen["--task"] and not seen["--tasks"] then return end
  if not seen["--task"] or not seen["--tasks"] or val["--task"] > val["--tasks"] then
    error("give --task I and --tasks N together, with 1 <= I <= N", 0) -- about the command line: no position
  end
  tsim.slice = { task = val["--task"], tasks = val["--tasks"] }
end

--- install(tsim): tsim.sweep, ensemble, phase_diagram, merge, task_seed, _take_args
function M.install(t)
  t.sweep, t.ensemble, t.phase_diagram = M.sweep, M.ensemble, M.phase_diagram
  t.merge = O.merge
  t.task_seed = S.task_seed
  t._take_args = M._take_args
end

return M
