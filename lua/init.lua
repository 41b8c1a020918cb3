-- tsim.init — the Lua layer: protocols (age, shear) composed from the C
-- primitives (t:advance, t:stress, ...), sampling, output and progress.
-- Run by luaopen_tsim with the C module table; adds its functions to it.
local M = ...
local options = require "tsim.options"
local serialize = require "tsim.serialize"
local T = M._Tissue

M.options = options
M.serialize = serialize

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
  if type(path) ~= "string" then error("tsim.resumable: argument 1 must be a checkpoint path", 2) end
  if type(build) ~= "function" then error("tsim.resumable: argument 2 must be a function that builds the tissue", 2) end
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

local integrators = { "euler", "heun", "adaptive" }
local policies = { "substep", "error", "ignore" }

local function types_to_params(f, t)
  for k, ct in ipairs(t:types()) do
    local p = "types/" .. k .. "/"
    f:param(p .. "name", ct.name)
    f:param(p .. "E", ct.E, "MPa")
    f:param(p .. "nu", ct.nu, "1")
    f:param(p .. "mu", ct.mu, "um/s^0.5")
    f:param(p .. "eta", ct.eta, "uN s/um^2")
    f:param(p .. "eta_spread", ct.eta_spread, "1")
    f:param(p .. "v0", ct.v0, "um/s")
    f:param(p .. "Dr", ct.Dr, "1/s")
  end
end

-- Open an H5MD output for a protocol; returns the file (to-be-closed by caller).
local function open_output(t, o, protocol, extra)
  if not o.output then return nil end
  if not M.h5 then error("tsim: HDF5 output is not available in this build", 3) end
  local f = M.h5.create{ path = o.output, overwrite = o.overwrite }
  f:param("protocol", protocol)
  f:param("n", t:n(), "1")
  f:param("box", t:box(), "um")
  f:param("phi", t:phi(), "1")
  f:param("seed", t:seed(), "1")
  f:param("dt", o.dt, "s")
  f:param("integrator", o.integrator)
  f:param("stability", o.stability)
  f:param("tsim_version", M.version or "?")
  for k, v in pairs(extra or {}) do f:param(k, v[1], v[2]) end
  types_to_params(f, t)
  local sp = t:species()
  for i = 1, #sp do sp[i] = sp[i] - 1 end
  f:particles{ species = sp, radius = t:radii(), box = t:box() }
  return f
end

local function write_frame(f, t)
  f:frame{ step = t:step(), time = t:time(), positions = t:positions(), image = t:images(),
           box = t:box(), offset = t:offset(), strain = t:strain() }
end

-- Extended-XYZ frame (OVITO, VMD, ASE): appended to path; species are 0-based.
local function write_xyz_frame(path, t, append)
  local sp = t:species()
  for i = 1, #sp do sp[i] = sp[i] - 1 end
  M.write_xyz{ path = path, positions = t:positions(), species = sp, radius = t:radii(), box = t:box(),
               offset = t:offset(), step = t:step(), time = t:time(), append = append }
end

local function write_sample(f, r, k)
  local s = r.sigma[k]
  f:series("stress", "Pa", r.step[k], r.time[k], { s.xx, s.yy, s.zz, s.xy, s.xz, s.yz })
  f:series("shear_stress", "Pa", r.step[k], r.time[k], r.stress[k])
  f:series("strain", "1", r.step[k], r.time[k], r.strain[k])
end

-- On resume, the output is written anew: the series of every sample up to the
-- checkpoint (from the saved results) and the frames written by then, copied from
-- the interrupted file (flushed at every sample, so it holds them).
local function resume_output(t, o, protocol, extra, r, nframes)
  local old = o.output .. ".interrupted"
  local had = os.rename(o.output, old)
  local f = open_output(t, setmetatable({ overwrite = true }, { __index = o }), protocol, extra)
  for k = 1, #r.strain do write_sample(f, r, k) end
  if nframes > 0 then
    if not had then error(("tissue:shear: cannot resume the frames of '%s': the file is gone"):format(o.output), 3) end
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


local function merge_stats(acc, s)
  acc.steps = acc.steps + s.steps
  acc.substeps = acc.substeps + s.substeps
  acc.rebuilds = acc.rebuilds + s.rebuilds
  if s.max_stability > acc.max_stability then
    acc.max_stability, acc.worst_cell, acc.worst_partner = s.max_stability, s.worst_cell, s.worst_partner
  end
end

local function sample_record(r, t, gamma, s)
  local k = #r.strain + 1
  r.strain[k] = gamma
  r.time[k] = t:time()
  r.step[k] = t:step()
  r.stress[k] = -s.xy
  r.sigma[k] = s
end

local function find_peak(r)
  local best, at = -math.huge, 1
  for k, v in ipairs(r.stress) do if v > best then best, at = v, k end end
  return { stress = best, strain = r.strain[at], index = at, time = r.time[at] }
end

-- ---------------------------------------------------------------- age
local age_spec = {
  time = { kind = "number", min = 0, unit = "s" },
  steps = { kind = "integer", min = 0 },
  dt = { kind = "number", default = 10, min = 0, min_open = true, unit = "s" },
  integrator = { kind = "string", default = "euler", choices = integrators },
  stability = { kind = "string", default = "substep", choices = policies },
  stability_limit = { kind = "number", default = 1.8, min = 0, min_open = true },
  tolerance = { kind = "number", min = 0, unit = "um" },
  every = { kind = "number", min = 0, min_open = true, unit = "s" },
  observe = { kind = "function" },
  output = { kind = "string" },
  overwrite = { kind = "boolean", default = false },
  frames = { kind = "integer", min = 1 },
  progress = { kind = "boolean" },
  noise = { kind = "boolean", default = true },
}

--- t:age{ time = s | steps = n, dt = 10, every = s, observe = fn(t, sample), output = path }
-- Active dynamics without shear (the paper's ageing before shear).
function T:age(opts)
  local o = options.check("tissue:age", opts, age_spec)
  if (o.time == nil) == (o.steps == nil) then
    error("tissue:age: give exactly one of 'time' (s) or 'steps'", 2)
  end
  local nsteps = o.steps or math.floor(o.time / o.dt + 0.5)
  local chunk = o.every and math.max(1, math.floor(o.every / o.dt + 0.5)) or math.max(1, nsteps // 100)
  local show, done = progress_line(want_progress(o.progress, nsteps * self:n()))
  local f <close> = open_output(self, o, "age")
  local stats = { steps = 0, substeps = 0, rebuilds = 0, max_stability = 0 }
  local taken, frames = 0, 0
  local samples = { time = {}, step = {} }
  local function sample()
    local k = #samples.time + 1
    samples.time[k], samples.step[k] = self:time(), self:step()
    if o.observe then o.observe(self, { index = k, time = self:time(), step = self:step() }) end
    if f then
      if o.frames and (k - 1) % o.frames == 0 then write_frame(f, self); frames = frames + 1 end
      f:flush()
    end
  end
  if o.every then sample() end
  while taken < nsteps do
    local n = math.min(chunk, nsteps - taken)
    merge_stats(stats, self:advance{ steps = n, dt = o.dt, integrator = o.integrator,
                                     stability = o.stability, stability_limit = o.stability_limit,
                                     noise = o.noise, tolerance = o.tolerance })
    taken = taken + n
    if o.every then sample() end
    show(taken / nsteps, ("step %d/%d"):format(taken, nsteps))
  end
  done()
  if f then f:close{ complete = true } end
  return { steps = taken, time = self:time(), stats = stats, samples = samples }
end


-- ---------------------------------------------------------------- shear
local shear_spec = {
  rate = { kind = "number", required = true, min = 0, min_open = true, max = 1e3, unit = "1/s" },
  strain = { kind = "number", required = true, min = 0, min_open = true, unit = "1" },
  dt = { kind = "number", default = 10, min = 0, min_open = true, unit = "s" },
  every = { kind = "number", default = 0.005, min = 0, min_open = true, unit = "strain" },
  integrator = { kind = "string", default = "euler", choices = integrators },
  stability = { kind = "string", default = "substep", choices = policies },
  stability_limit = { kind = "number", default = 1.8, min = 0, min_open = true },
  tolerance = { kind = "number", min = 0, unit = "um" },
  noise_grid = { kind = "number", min = 0, unit = "s" },
  observe = { kind = "function" },
  observers = { kind = "table" },
  output = { kind = "string" },
  overwrite = { kind = "boolean", default = false },
  frames = { kind = "integer", min = 1 },
  xyz = { kind = "string" },
  progress = { kind = "boolean" },
  noise = { kind = "boolean", default = true },
  checkpoint = { kind = "string" },
  checkpoint_every = { kind = "integer", min = 1 },
}

--- r = t:shear{ rate = 1/s, strain = γ, dt = 10, every = 0.005, output = "run.h5", ... }
-- Simple shear at constant rate with Lees–Edwards boundaries.  The stress is
-- sampled every `every` of strain (and at γ = 0).  r.strain[k] is the strain since
-- the start of this call, r.stress[k] the shear stress −σxy in Pa, r.sigma[k] the
-- whole tensor, r.peak = {stress, strain}.
function T:shear(opts)
  local o = options.check("tissue:shear", opts, shear_spec)
  local nsteps = math.floor(o.strain / (o.rate * o.dt) + 0.5)
  if nsteps < 1 then
    error(("tissue:shear: strain %g at rate %g 1/s and dt %g s is less than one step"):format(o.strain, o.rate, o.dt), 2)
  end
  local per = math.max(1, math.floor(o.every / (o.rate * o.dt) + 0.5))
  -- observers: functions are called at every sample; observer objects
  -- (tsim.observe.*) plan the steps they need (plan) and are called there (at)
  local observers, events = {}, {}
  local ev_obs = {}
  for i, ob in ipairs(o.observers or {}) do
    if type(ob) == "function" then observers[#observers + 1] = ob
    elseif type(ob) == "table" and type(ob.plan) == "function" and type(ob.at) == "function" then
      ev_obs[#ev_obs + 1] = ob
    else
      error(("tissue:shear: observers[%d] must be a function(t, sample) or an observer (tsim.observe.*), got %s"):format(i, type(ob)), 2)
    end
  end
  if o.observe then observers[#observers + 1] = o.observe end
  local plan_info = { rate = o.rate, dt = o.dt, steps = nsteps, every = o.every, box = self:box(), n = self:n() }
  for _, ob in ipairs(ev_obs) do
    for _, k in ipairs(ob:plan(plan_info)) do
      if math.type(k) ~= "integer" then error("tissue:shear: an observer planned a non-integer step", 2) end
      if k >= 0 and k <= nsteps then
        events[k] = events[k] or {}
        table.insert(events[k], ob)
      end
    end
  end
  local ev_steps = {}
  for k in pairs(events) do ev_steps[#ev_steps + 1] = k end
  table.sort(ev_steps)
  local show, done = progress_line(want_progress(o.progress, nsteps * self:n()))
  local extra = { rate = { o.rate, "1/s" }, strain_target = { o.strain, "1" }, every = { o.every, "1" } }
  -- resuming from a checkpoint written by this protocol with the same options
  local signature = serialize.dump{ o.rate, o.strain, o.dt, o.every, o.integrator, o.stability,
                                    o.stability_limit, o.tolerance or -1, o.noise_grid or -1, o.noise, o.frames or 0, o.output or "", o.xyz or "" }
  if o.xyz and not o.frames then error("tissue:shear: field 'xyz' needs 'frames' (write a frame every that many samples)", 2) end
  local resume = pending[self]
  pending[self] = nil
  if resume and resume.protocol == "shear" and resume.signature ~= signature then
    error("tissue:shear: this tissue was restored from a checkpoint of a shear with other options; " ..
          "call shear with the same options to continue it, or use a fresh tissue", 2)
  end
  if resume and resume.protocol ~= "shear" then resume = nil end
  if resume and #ev_obs > 0 then
    error("tissue:shear: observer objects cannot be resumed from a checkpoint (their stored frames are not saved); " ..
          "resume without them or rerun from the start", 2)
  end
  local f <close> = (resume and o.output) and resume_output(self, o, "shear", extra, resume.r, resume.nframes)
                    or open_output(self, o, "shear", extra)
  local gamma0 = self:strain()
  local r = { strain = {}, stress = {}, sigma = {}, time = {}, step = {}, rate = o.rate, dt = o.dt,
              units = { strain = "1", stress = "Pa", time = "s" } }
  local stats = { steps = 0, substeps = 0, rebuilds = 0, max_stability = 0 }
  local wall0 = M.clock()
  local nsample, taken, nframes = 0, 0, 0
  if resume then
    r, stats, gamma0 = resume.r, resume.stats, resume.gamma0
    nsample, taken, nframes = resume.nsample, resume.taken, resume.nframes
    if o.xyz then -- keep only the frames written by the checkpoint
      local keep, lines = nframes * (self:n() + 2), {}
      local fin = io.open(o.xyz, "r")
      if fin then
        for line in fin:lines() do
          if #lines >= keep then break end
          lines[#lines + 1] = line
        end
        fin:close()
      end
      local fout = assert(io.open(o.xyz, "w"))
      if #lines > 0 then fout:write(table.concat(lines, "\n"), "\n") end
      fout:close()
    end
  end
  local function save_checkpoint()
    self:checkpoint(o.checkpoint, serialize.dump{ protocol = "shear", signature = signature, r = r,
      stats = stats, gamma0 = gamma0, nsample = nsample, taken = taken, nframes = nframes })
  end
  local function sample()
    local s = self:stress()
    local g = taken * o.rate * o.dt -- nominal strain since the start (no rounding drift)
    sample_record(r, self, g, s)
    nsample = nsample + 1
    for _, obs in ipairs(observers) do obs(self, { index = nsample, strain = g, time = self:time(), stress = -s.xy, sigma = s }) end
    if o.frames and (nsample - 1) % o.frames == 0 then
      if f then write_frame(f, self) end
      if o.xyz then write_xyz_frame(o.xyz, self, nframes > 0) end
      nframes = nframes + 1
    end
    if f then
      write_sample(f, r, #r.strain)
      f:flush()
    end
  end
  local function fire(k)
    for _, ob in ipairs(events[k] or {}) do
      ob:at(self, { offset = k, strain = k * o.rate * o.dt, time = self:time(), step = self:step() })
    end
  end
  if nsample == 0 then
    fire(0)
    sample()
  end
  local ei = 1
  while taken < nsteps do
    local target = math.min((taken // per + 1) * per, nsteps)
    while ev_steps[ei] and ev_steps[ei] <= taken do ei = ei + 1 end
    if ev_steps[ei] and ev_steps[ei] < target then target = ev_steps[ei] end
    merge_stats(stats, self:advance{ steps = target - taken, dt = o.dt, rate = o.rate, integrator = o.integrator,
                                     stability = o.stability, stability_limit = o.stability_limit,
                                     noise = o.noise, tolerance = o.tolerance, noise_grid = o.noise_grid })
    taken = target
    fire(taken)
    if taken % per == 0 or taken == nsteps then
      sample()
      if o.checkpoint and (nsample - 1) % (o.checkpoint_every or 10) == 0 then save_checkpoint() end
    end
    show(taken / nsteps, ("strain %.4f/%g"):format(self:strain() - gamma0, o.strain))
  end
  done()
  r.peak = find_peak(r)
  r.stats = stats
  r.wall = M.clock() - wall0
  if f then
    f:param("peak_stress", r.peak.stress, "Pa")
    f:param("peak_strain", r.peak.strain, "1")
    f:param("substeps", stats.substeps, "1")
    f:param("max_stability", stats.max_stability, "1")
    f:close{ complete = true }
  end
  return r
end

-- ---------------------------------------------------------------- extensions
-- Modules of the Lua layer that add functions to the module table: each returns a
-- function taking the table (lua/sweep.lua: ensembles, sweeps, phase diagrams;
-- lua/observe.lua: analysis observers; lua/prepare.lua: the shared glass preparation).
for _, name in ipairs{ "tsim.sweep", "tsim.ensemble", "tsim.observe", "tsim.prepare" } do
  if package.preload[name] then
    local install = require(name)
    if type(install) == "function" then install(M) end
  end
end

return M
