-- tsim.output — the output files of the protocols (H5MD, extended XYZ, LAMMPS dump) and
-- the provenance record a tissue carries (docs/output.md).  Used by lua/init.lua:
--   local output = require "tsim.output"
--   output.install(M)                 -- once, after the protocols are defined
--   local f = output.open(M, t, o, protocol, extra)   -- o.output, o.overwrite, o.author
--   output.frame(f, t); output.xyz(path, t, append); output.dump(path, t, append)
--   output.check_new_file(M, path, overwrite, fn)  -- THE rule of every output file
--   output.check_run(M, o, fn)        -- every output of a run's options, before any work
-- The provenance record: tsim.provenance(t) -> the list of preparation steps of t
-- (tissue creation with its radii, relax with settings and result, age with protocol
-- and time, ...), each a flat table; every H5MD file a protocol writes stores it under
-- /tsim/provenance with the script, the version, the commit, threads and host.
local serialize = require "tsim.serialize"
local O = {}

-- tissue -> { steps = { {kind = ..., ...}, ... } } (weak keys: dies with the tissue)
local records = setmetatable({}, { __mode = "k" })

function O.note(t, step)
  local r = records[t]
  if not r then r = { steps = {} }; records[t] = r end
  r.steps[#r.steps + 1] = step
  return step
end

function O.steps(t)
  local r = records[t]
  return r and r.steps or {}
end

-- ---------------------------------------------------------------- the one rule
-- Every file tsim writes for a user (H5MD `output`, its XDMF sidecar, `xyz`, `dump`,
-- `checkpoint`, `tables`, `log`, ...) follows one rule (docs/output.md, "No file is
-- lost"): it is refused when it exists unless the call says overwrite = true, and all
-- of a call's outputs are checked when it is called, before any work.

--- output.check_new_file(M, path, overwrite, fn[, field]) -> path
-- Raise (at the user's line, naming fn and the field) if `path` exists and overwrite
-- is not true, if it exists and cannot be written, or if its directory is missing or
-- not writable.  For any new kind of output (e.g. a run log): call it with the call's
-- own `overwrite` when the call starts.
local probes = 0
function O.check_new_file(M, path, overwrite, fn, field)
  local raise = M._layer.raise
  local of = field and (" (field '%s')"):format(field) or ""
  if type(path) ~= "string" or path == "" then
    raise(("%s: the output path%s must be a non-empty string, got %s"):format(fn, of, type(path)))
  end
  local f = io.open(path, "rb")
  if f then
    f:close()
    if not overwrite then
      raise(("%s: output '%s' exists (%sgive overwrite = true to replace it)"):format(fn, path,
            field and ("field '%s'; "):format(field) or ""))
    end
    local w, err = io.open(path, "ab")
    if not w then raise(("%s: output '%s'%s is not writable: %s"):format(fn, path, of, err)) end
    w:close()
    return path
  end
  local dir = path:match("^(.*)/[^/]*$") or "."
  if dir == "" then dir = "/" end
  probes = probes + 1 -- a name unique to this process and call; the user's math.random is not touched
  local pid = M.proc and M.proc.pid and M.proc.pid() or 0
  local probe = ("%s/.tsim-check-%d-%d-%d"):format(dir, pid, math.floor(M.clock() * 1e6) % 1000000000, probes)
  local w = io.open(probe, "wb")
  if not w then
    local d = io.open(dir, "rb")
    if d then d:close() end
    raise(("%s: cannot write output '%s'%s: %s"):format(fn, path, of,
          d and ("directory '" .. dir .. "' is not writable") or ("directory '" .. dir .. "' does not exist")))
  end
  w:close()
  os.remove(probe)
  return path
end

--- output.xdmf_path(path): the XDMF sidecar beside an H5MD file (run.h5 -> run.xdmf),
-- as src/io/h5md_xdmf.c names it.
function O.xdmf_path(path)
  for _, ext in ipairs{ ".h5", ".hdf5", ".hdf", ".h5md" } do
    if #path > #ext + 0 and path:sub(-#ext) == ext and path:sub(-#ext - 1, -#ext - 1) ~= "/" then
      return path:sub(1, -#ext - 1) .. ".xdmf"
    end
  end
  return path .. ".xdmf"
end

--- output.run_outputs(o[, resume]) -> { {field, path}, ... }: the files a run with the
-- checked options o writes: output, its XDMF sidecar (with frames), xyz, dump, log
-- and, on a fresh start (not resuming from it), checkpoint.
function O.run_outputs(o, resume)
  local list = {}
  local function add(field, path) if path then list[#list + 1] = { field, path } end end
  add("output", o.output)
  if o.output and o.frames then add("output (its XDMF sidecar)", O.xdmf_path(o.output)) end
  add("xyz", o.xyz)
  add("dump", o.dump)
  add("log", o.log)
  if not resume then add("checkpoint", o.checkpoint) end
  return list
end

--- output.check_run(M, o, fn[, resume]): check_new_file for every output of a run
-- (o.overwrite), and no two of them the same file (resuming: only the latter; the
-- files are the run's own, continued).
function O.check_run(M, o, fn, resume)
  local seen = {}
  for _, it in ipairs(O.run_outputs(o, resume)) do
    local field, path = it[1], it[2]
    if seen[path] then
      M._layer.raise(("%s: fields '%s' and '%s' name the same file '%s'"):format(fn, seen[path], field, path))
    end
    seen[path] = field
    if not resume then O.check_new_file(M, path, o.overwrite, fn, field) end
  end
end

local function radii_stats(t)
  local rad = t:radii()
  local n, s, s2 = #rad, 0, 0
  for i = 1, n do s = s + rad[i]; s2 = s2 + rad[i] * rad[i] end
  local mean = n > 0 and s / n or 0
  local var = n > 0 and math.max(0, s2 / n - mean * mean) or 0
  return mean, (mean > 0) and math.sqrt(var) / mean or 0
end

-- Type names in species order (species k + 1 -> names[k + 1]).
local function type_names(t)
  local names = {}
  for k, ct in ipairs(t:types()) do names[k] = ct.name end
  return names
end

local function species0(t)
  local sp = t:species()
  for i = 1, #sp do sp[i] = sp[i] - 1 end
  return sp
end

local function copy_scalars(src, dst, prefix)
  for k, v in pairs(src or {}) do
    local tv = type(v)
    if (tv == "number" or tv == "string" or tv == "boolean") and type(k) == "string" then
      dst[(prefix or "") .. k] = v
    end
  end
  return dst
end

-- The script that runs (arg[0] of the tsim command line), its path and text.
local function script_info()
  local path = rawget(_G, "arg") and arg[0]
  if type(path) ~= "string" then return nil, nil end
  local f = io.open(path, "rb")
  if not f then return path, nil end
  local text = f:read("a")
  f:close()
  return path, text
end

-- The provenance as one line (for the XYZ comment line and the dump's TIMESTEP line).
function O.summary(M, t)
  local path = script_info()
  local parts = { ("tsim %s commit %s host %s threads %s script %s"):format(M.version or "unknown",
    M.h5.git_commit or "unknown", M.h5.hostname and M.h5.hostname() or "unknown",
    M.threads and M.threads() or "?", path or "?") }
  for _, st in ipairs(O.steps(t)) do
    local keys = {}
    for k, v in pairs(st) do if k ~= "kind" and k ~= "units" then keys[#keys + 1] = k end end
    table.sort(keys)
    local s = { st.kind }
    for _, k in ipairs(keys) do
      local v = st[k]
      s[#s + 1] = ("%s=%s"):format(k, type(v) == "number" and ("%.6g"):format(v) or tostring(v))
    end
    parts[#parts + 1] = table.concat(s, " ")
  end
  return table.concat(parts, " | ")
end

local function key_ok(s) return (tostring(s):gsub("[^A-Za-z0-9_.+-]", "_")) end

-- Write the provenance of t into the open file f under /tsim/provenance.
function O.write_provenance(M, f, t, protocol, o)
  local P = "provenance/"
  f:meta(P .. "tsim_version", M.version or "unknown")
  f:meta(P .. "git_commit", M.h5.git_commit or "unknown")
  f:meta(P .. "host", M.h5.hostname())
  if M.threads then f:meta(P .. "threads", M.threads(), "1") end
  if M.build_info then -- the vector kernel that ran and what the CPU offered (docs/architecture.md)
    local b = M.build_info()
    f:meta(P .. "simd", b.simd)
    f:meta(P .. "cpu_features", b.cpu_features)
  end
  f:meta(P .. "protocol", protocol)
  local path, text = script_info()
  if path then f:meta(P .. "script/path", path) end
  if text then f:meta(P .. "script/text", text) end
  local mean, pd = radii_stats(t)
  f:meta(P .. "now/n", t:n(), "1")
  f:meta(P .. "now/phi", t:phi(), "1")
  f:meta(P .. "now/mean_radius", mean, "um")
  f:meta(P .. "now/polydispersity", pd, "1")
  f:meta(P .. "now/time", t:time(), "s")
  local steps = O.steps(t)
  f:meta(P .. "nsteps", #steps, "1")
  for k, st in ipairs(steps) do
    local base = P .. "steps/" .. k .. "/"
    for name, v in pairs(st) do
      local unit = type(v) == "number" and (st.units and st.units[name] or "1") or nil
      if name ~= "units" then f:meta(base .. key_ok(name), v, unit) end
    end
  end
  f:meta(P .. "record", serialize.dump(steps)) -- the same, as one Lua table (tsim.serialize.load)
end

-- Open an H5MD output for a protocol; returns the file (to-be-closed by the caller) or nil.
function O.open(M, t, o, protocol, extra)
  if not o.output then return nil end
  local f = M.h5.create{ path = o.output, overwrite = o.overwrite, author = o.author }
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
  O.write_provenance(M, f, t, protocol, o)
  f:particles{ species = species0(t), radius = t:radii(), box = t:box(), names = type_names(t) }
  return f
end

function O.frame(f, t)
  f:frame{ step = t:step(), time = t:time(), positions = t:positions(), image = t:images(),
           box = t:box(), offset = t:offset(), strain = t:strain() }
end

-- The first frame of an XYZ file (append = false) carries the provenance summary (the
-- dump has none: docs/output.md).  o: the run's options (wrap, dump_time).
local function text_frame(M, writer, path, t, append, o, dump)
  local a = { path = path, positions = t:positions(), species = species0(t), radius = t:radii(),
              names = type_names(t), box = t:box(), offset = t:offset(), step = t:step(), time = t:time(),
              append = append, info = not append and not dump and O.summary(M, t) or nil, wrap = o and o.wrap }
  if dump and o then a.dump_time = o.dump_time end
  writer(a)
end

-- Extended-XYZ frame (OVITO, ASE, VMD) and LAMMPS dump frame, appended to path.
function O.xyz(M, path, t, append, o) text_frame(M, M.write_xyz, path, t, append, o, false) end
function O.dump(M, path, t, append, o) text_frame(M, M.write_dump, path, t, append, o, true) end

-- The lines of the first `nframes` frames of a dump of n cells (resume).
function O.dump_lines(nframes, n, dump_time)
  if nframes == 0 then return 0 end
  if dump_time == false then return nframes * (n + 9) end
  return nframes * (n + 11) + 2
end

-- Keep the first `keep` lines of a text file (resume: the frames written by the checkpoint).
function O.truncate(path, keep)
  local lines = {}
  local fin = io.open(path, "r")
  if fin then
    for line in fin:lines() do
      if #lines >= keep then break end
      lines[#lines + 1] = line
    end
    fin:close()
  end
  local fout, err = io.open(path, "w")
  if not fout then require("tsim")._layer.raise(("cannot rewrite '%s': %s"):format(path, err)) end
  if #lines > 0 then fout:write(table.concat(lines, "\n"), "\n") end
  fout:close()
end

-- Wrap the preparation calls so that the tissue records them (tsim.tissue, t:relax,
-- t:age, t:assign, tsim.restore), and add tsim.provenance(t).
function O.install(M)
  local T = M._Tissue
  local c_tissue = M.tissue
  M.tissue = function(opts, ...)
    local t = c_tissue(opts, ...)
    local mean, pd = radii_stats(t)
    local st = copy_scalars(type(opts) == "table" and opts or nil, { kind = "tissue" }, "asked_")
    st.asked_type = nil
    st.n, st.phi, st.seed, st.box = t:n(), t:phi(), t:seed(), t:box()
    st.mean_radius, st.polydispersity = mean, pd
    st.units = { mean_radius = "um", box = "um", asked_radius = "um" }
    O.note(t, st)
    return t
  end
  local c_relax = T.relax
  T.relax = function(self, opts, ...)
    local r = c_relax(self, opts, ...)
    local st = copy_scalars(type(opts) == "table" and opts or nil, { kind = "relax" }, "asked_")
    copy_scalars(type(r) == "table" and r or nil, st)
    st.phi = self:phi()
    O.note(self, st)
    return r
  end
  local lua_age = T.age
  T.age = function(self, opts, ...)
    local t0 = self:time()
    local r = lua_age(self, opts, ...)
    local st = copy_scalars(type(opts) == "table" and opts or nil, { kind = "age" }, "asked_")
    st.duration = self:time() - t0
    st.time = self:time()
    st.units = { duration = "s", time = "s", asked_time = "s", asked_dt = "s", asked_every = "s" }
    O.note(self, st)
    return r
  end
  if T.assign then
    local c_assign = T.assign
    T.assign = function(self, ct, ...)
      local r = c_assign(self, ct, ...)
      local ok, name = pcall(function() return ct.name end)
      O.note(self, { kind = "assign", type = ok and type(name) == "string" and name or tostring(ct) })
      return r
    end
  end
  local restore = M.restore
  M.restore = function(path, ...)
    local t, state = restore(path, ...)
    O.note(t, { kind = "restore", path = tostring(path) })
    return t, state
  end
  M.provenance = function(t) return O.steps(t) end
end

return O
