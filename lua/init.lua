-- tsim.init — the Lua layer: protocols (age, shear) composed from the C
-- primitives (t:advance, t:stress, ...), sampling, output and progress.
-- Run by luaopen_tsim with the C module table; adds its functions to it.
local M = ...
local options = require "tsim.options"
local serialize = require "tsim.serialize"
local output = require "tsim.output"
local specs = require "tsim.specs"
local T = M._Tissue
local layer = {}
M._layer = layer

M.options = options
M.serialize = serialize

-- ---------------------------------------------------------------- errors
-- Errors raised by the Lua layer name the caller's file and line: the first frame
-- outside tsim's own Lua files (the chunks "@lua/<name>.lua" embedded as
-- package.preload["tsim.<name>"]) and outside C.
local function internal(info)
  if info.what == "C" then return true end
  local base = info.source:match("^@lua/([%w_%-]+)%.lua$")
  return base ~= nil and package.preload["tsim." .. base] ~= nil
end

-- the level, as error() counts from the function calling user_level's caller
-- (skip = how many frames above that caller to start from), of the user's frame
local function user_level(skip)
  local k = 2 + (skip or 0)
  while true do
    local info = debug.getinfo(k + 1, "S")
    if not info then return 0 end -- no user frame (called from C): no position
    if not internal(info) then return k end
    k = k + 1
  end
end

--- raise(msg): error(msg) at the line of the script that called into tsim.
local function raise(msg)
  if type(msg) == "string" then msg = msg:gsub("%-nan", "nan") end -- a NaN has no sign
  error(msg, user_level())
end

--- check(fn, opts, spec): options.check with its errors at the user's line.
local function check(fn, opts, spec)
  local o = options.check(fn, opts, spec, user_level()) -- not a tail call: the level counts this frame
  return o
end

--- tsim.check_output(path[, overwrite]): raise now (at the caller's line) if the
-- output `path` exists and overwrite is not true, or if its directory is missing
-- or not writable.  Every protocol checks its outputs this way when it is called
-- (the rule: lua/output.lua, output.check_new_file).
local function check_output(path, overwrite, fn, field)
  return output.check_new_file(M, path, overwrite, fn or "tsim.check_output", field)
end
--- tsim.check_output(path[, overwrite]) -> path
--- tsim.check_output{ output =, xyz =, dump =, checkpoint =, log =, frames =, overwrite =, "other.h5", ... }
-- The second form takes a run's own options (the files that run will write, the XDMF
-- sidecar with `frames` included) and any further paths in its array part, all
-- checked with its `overwrite`: a script that prepares for hours checks first.
local out_fields = { output = true, xyz = true, dump = true, checkpoint = true, log = true, frames = true,
                     overwrite = true }
function M.check_output(path, overwrite)
  local fn = "tsim.check_output"
  if overwrite ~= nil and type(overwrite) ~= "boolean" then
    raise(fn .. ": argument 2 (overwrite) must be a boolean, got " .. type(overwrite))
  end
  if type(path) ~= "table" then return check_output(path, overwrite) end
  local o = {}
  for k, v in pairs(path) do
    if math.type(k) ~= "integer" then
      if not out_fields[k] then
        raise(("%s: unknown field '%s' (the outputs of a run: output, xyz, dump, checkpoint, log, frames, overwrite)"):format(fn, tostring(k)))
      end
      if k == "overwrite" and type(v) ~= "boolean" then raise(fn .. ": field 'overwrite' must be a boolean, got " .. type(v)) end
      if k ~= "overwrite" and k ~= "frames" and (type(v) ~= "string" or v == "") then
        raise(("%s: field '%s' must be a non-empty string (a path), got %s"):format(fn, k, type(v)))
      end
      o[k] = v
    end
  end
  if overwrite ~= nil then o.overwrite = overwrite end
  output.check_run(M, o, fn)
  for i, p in ipairs(path) do check_output(p, o.overwrite, fn, "[" .. i .. "]") end
  return path
end

-- ---------------------------------------------------------------- restart
-- tsim.restore(path) returns the tissue and the protocol state saved with it (if
-- any); a protocol called next with the same options continues from that state.
local c_restore = M.restore
local pending = setmetatable({}, { __mode = "k" })
function M.restore(path)
  local t, blob = c_restore(path)
  local state = blob and serialize.load(blob, "=" .. path) or nil
  if state then pending[t] = state end
  return t, state
end

--- tsim.resumable(path, build) -> tissue, resumed
-- If the checkpoint `path` exists, restore it (a protocol run with the same
-- options then continues where the checkpoint was written); else call build().
function M.resumable(path, build)
  if type(path) ~= "string" then raise("tsim.resumable: argument 1 must be a checkpoint path") end
  if type(build) ~= "function" then raise("tsim.resumable: argument 2 must be a function that builds the tissue") end
  local f = io.open(path, "rb")
  if f then
    f:close()
    return M.restore(path), true
  end
  return build(), false
end

-- ---------------------------------------------------------------- helpers
local function progress_line(enabled)
  if not enabled then return function() end, function() end end
  local t0, last = M.clock(), -1
  local function show(frac, text)
    local now = M.clock()
    if now - last < 0.2 and frac < 1 then return end
    last = now
    local el = now - t0
    local eta = frac > 0 and el * (1 - frac) / frac or 0
    io.stderr:write(("\r%s %5.1f%%  %s  elapsed %.1fs  left %.1fs   "):format(
      ("#"):rep(math.floor(20 * frac)) .. ("."):rep(20 - math.floor(20 * frac)),
      100 * frac, text or "", el, eta))
    io.stderr:flush()
  end
  local function done() io.stderr:write("\n"); io.stderr:flush() end
  return show, done
end

-- A progress line is shown when asked, or by default on a terminal for runs of
-- more than ~1e7 cell-steps (about a second).
local function want_progress(asked, cell_steps)
  if asked ~= nil then return asked end
  return M.isatty(2) and cell_steps > 1e7
end

-- Output files (lua/output.lua): H5MD with provenance, XYZ and LAMMPS dump frames.
local function open_output(t, o, protocol, extra) return output.open(M, t, o, protocol, extra) end
local write_frame = output.frame
local function write_xyz_frame(path, t, append, o) output.xyz(M, path, t, append, o) end

-- sample k of r to the series; time: the tissue's time of the sample (s)
local function write_sample(f, r, k, time)
  local s = r.sigma[k]
  f:series("stress", "Pa", r.step[k], time, { s.xx, s.yy, s.zz, s.xy, s.xz, s.yz })
  f:series("shear_stress", "Pa", r.step[k], time, r.stress[k])
  f:series("strain", "1", r.step[k], time, r.strain[k])
  if r.energy and r.energy[k] then
    f:series("energy", "pJ", r.step[k], time, r.energy[k])
    f:series("contacts", "1", r.step[k], time, r.contacts[k])
  end
end

-- On resume, the output is written anew: the series of every sample up to the
-- checkpoint (from the saved results; times[k] the tissue's time of sample k) and
-- the frames written by then, copied from the interrupted file (flushed at every
-- sample, so it holds them).
local function resume_output(t, o, protocol, extra, r, nframes, times)
  local old = o.output .. ".interrupted"
  local had = os.rename(o.output, old)
  local f = open_output(t, setmetatable({ overwrite = true }, { __index = o }), protocol, extra)
  for k = 1, #r.strain do
    write_sample(f, r, k, times[k])
    if r.segment then f:series("segment", "1", r.step[k], times[k], r.segment[k]) end
  end
  if nframes > 0 then
    if not had then raise(("%s: cannot resume the frames of '%s': the file is gone"):format(protocol, o.output)) end
    local rd <close> = M.h5.open(old)
    for k = 1, nframes do
      local fr = rd:frame(k)
      f:frame{ step = fr.step, time = fr.time, positions = fr.positions, image = fr.image,
               box = fr.box, offset = fr.offset, strain = fr.strain }
    end
  end
  f:flush()
  if had then os.remove(old) end
  return f
end

-- keep only the first nframes frames of an extended-XYZ file (on resume)
local function truncate_xyz(path, nframes, n) output.truncate(path, nframes * (n + 2)) end

local function merge_stats(acc, s)
  acc.steps = acc.steps + s.steps
  acc.substeps = acc.substeps + s.substeps
  acc.rebuilds = acc.rebuilds + s.rebuilds
  if s.max_stability > acc.max_stability then
    acc.max_stability, acc.worst_cell, acc.worst_partner = s.max_stability, s.worst_cell, s.worst_partner
  end
end

local function find_peak(r)
  local best, at = -math.huge, 1
  for k, v in ipairs(r.stress) do if v > best then best, at = v, k end end
  return { stress = best, strain = r.strain[at], index = at, time = r.time[at] }
end

-- ---------------------------------------------------------------- age
local age_spec = specs.with(
  specs.pick(specs.run_fields, { "dt", "integrator", "stability", "stability_limit", "tolerance", "observe", "output",
                                 "overwrite", "author", "frames", "xyz", "dump", "wrap", "dump_time", "progress",
                                 "noise", "log" }),
  {
    time = { kind = "number", min = 0, unit = "s" },
    steps = { kind = "integer", min = 0 },
    every = { kind = "number", min = 0, min_open = true, unit = "s" },
    thermo = { kind = "number", min = 0, min_open = true, unit = "s" },
  })

--- t:age{ time = s | steps = n, dt = 10, every = s, observe = fn(t, sample), output = path,
--          frames = k, xyz = path, dump = path }
-- Active dynamics without shear (the paper's ageing before shear): a rest step of
-- the protocol driver (lua/protocol.lua).  With `every`, the stress is sampled
-- every `every` s (samples.stress, samples.sigma); with `frames` (and no `every`)
-- every 1 % of the steps, a frame written every `frames` samples, as in t:shear.
function T:age(opts)
  local o = check("tissue:age", opts, age_spec)
  if (o.time == nil) == (o.steps == nil) then
    raise("tissue:age: give exactly one of 'time' (s) or 'steps'")
  end
  local nsteps = o.steps or math.floor(o.time / o.dt + 0.5)
  local every = o.every or o.thermo -- a run log samples at its own interval
  local chunk = every and math.max(1, math.floor(every / o.dt + 0.5)) or math.max(1, nsteps // 100)
  local seg = { kind = "rest", o = {}, dt = o.dt, steps = nsteps, plan = { per = chunk },
                phases = { { mode = "rate", rate = 0, steps = nsteps, dt = o.dt } } }
  local ctx = { fn = "tissue:age", protocol = "age", abs_time = true, sampling = every ~= nil or o.frames ~= nil,
                info = { dt = o.dt, steps = nsteps, box = self:box(), n = self:n() },
                progress_text = function(st) return ("step %d/%d"):format(st.offset, nsteps) end }
  local r, f = layer.drive(self, { seg }, o, ctx)
  if f then f:close{ complete = true } end
  return { steps = r.stats.steps, time = self:time(), stats = r.stats,
           samples = { time = r.time, step = r.step, stress = r.stress, sigma = r.sigma } }
end


-- ---------------------------------------------------------------- shear
-- the run options shared by t:shear and t:run (lua/specs.lua; lua/protocol.lua adds its own)
local run_spec_with = specs.run_spec_with

local shear_spec = run_spec_with{
  rate = { kind = "number", required = true, min = 0, min_open = true, max = 1e3, unit = "1/s" },
  strain = { kind = "number", required = true, min = 0, min_open = true, unit = "1" },
  every = { kind = "number", default = 0.005, min = 0, min_open = true, unit = "strain" },
  thermo = { kind = "number", min = 0, min_open = true, unit = "strain" },
}

--- r = t:shear{ rate = 1/s, strain = γ, dt = 10, every = 0.005, output = "run.h5", ... }
-- Simple shear at constant rate with Lees–Edwards boundaries: a steady step of the
-- protocol driver (lua/protocol.lua).  The stress is sampled every `every` of
-- strain (and at γ = 0).  r.strain[k] is the strain since the start of this call,
-- r.stress[k] the shear stress −σxy in Pa, r.sigma[k] the whole tensor,
-- r.peak = {stress, strain}.
function T:shear(opts)
  local o = check("tissue:shear", opts, shear_spec)
  local nsteps = math.floor(o.strain / (o.rate * o.dt) + 0.5)
  if nsteps < 1 then
    raise(("tissue:shear: strain %g at rate %g 1/s and dt %g s is less than one step"):format(o.strain, o.rate, o.dt))
  end
  local per = math.max(1, math.floor(o.every / (o.rate * o.dt) + 0.5))
  local seg = { kind = "steady", o = { rate = o.rate, strain = o.strain }, dt = o.dt, steps = nsteps, plan = { per = per },
                phases = { { mode = "rate", rate = o.rate, steps = nsteps, dt = o.dt } } }
  local gamma0 = self:strain()
  local ctx = {
    fn = "tissue:shear", protocol = "shear", kind = "shear", abs_time = true,
    info = { rate = o.rate, dt = o.dt, steps = nsteps, every = o.every, box = self:box(), n = self:n() },
    extra = { rate = { o.rate, "1/s" }, strain_target = { o.strain, "1" }, every = { o.every, "1" } },
    -- resuming from a checkpoint written by this protocol with the same options
    signature = serialize.dump{ o.rate, o.strain, o.dt, o.every, o.integrator, o.stability,
                                o.stability_limit, o.tolerance or -1, o.noise_grid or -1, o.noise, o.frames or 0,
                                o.output or "", o.xyz or "", o.dump },
    ev_strain = function(k) return k * o.rate * o.dt end,
    r_extra = { rate = o.rate },
    progress_text = function() return ("strain %.4f/%g"):format(self:strain() - gamma0, o.strain) end,
  }
  local r, f = layer.drive(self, { seg }, o, ctx)
  r.peak = find_peak(r)
  if f then
    f:param("peak_stress", r.peak.stress, "Pa")
    f:param("peak_strain", r.peak.strain, "1")
    f:param("substeps", r.stats.substeps, "1")
    f:param("max_stability", r.stats.max_stability, "1")
    f:close{ complete = true }
  end
  return r
end

-- ---------------------------------------------------------------- layer
-- The helpers the driver (lua/protocol.lua) and the observers share; internal.
layer.raise, layer.check, layer.user_level, layer.check_output = raise, check, user_level, check_output
layer.internal = internal -- the rule of lua/sweep_util.lua's raise and the prompt's message handler
layer.pending = pending
layer.progress_line, layer.want_progress = progress_line, want_progress
layer.open_output, layer.resume_output, layer.truncate_xyz = open_output, resume_output, truncate_xyz
layer.write_frame, layer.write_xyz_frame, layer.write_sample = write_frame, write_xyz_frame, write_sample
layer.truncate_dump = output.truncate
layer.write_dump_frame = function(path, t, append, o) output.dump(M, path, t, append, o) end
layer.check_run_outputs = function(o, fn, resume) output.check_run(M, o, fn, resume) end
layer.dump_lines = output.dump_lines
layer.merge_stats = merge_stats
layer.run_spec_with = run_spec_with

-- ---------------------------------------------------------------- extensions
-- Modules of the Lua layer that add functions to the module table (lua/sweep.lua:
-- ensembles, sweeps, phase diagrams; lua/observe.lua: analysis observers;
-- lua/prepare.lua: the shared glass preparation).  A module is a table of small
-- functions whose install(tsim) puts the public ones into the table (the way liolib
-- registers a luaL_Reg table); a module not yet in that form returns a function
-- taking the table.
output.install(M) -- provenance: tsim.tissue, t:relax, t:age, ... record themselves
for _, name in ipairs{ "tsim.protocol", "tsim.sweep", "tsim.observe", "tsim.observe_cyclic", "tsim.rheometer",
                       "tsim.prepare" } do
  local mod = require(name)
  if type(mod) == "table" then mod.install(M) else mod(M) end
end
M.help = require "tsim.help" -- tsim.help(name) in scripts and -e (the prompt's global help too)

return M
