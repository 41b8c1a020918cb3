-- scripts/paper/common.lua — shared pieces of the paper's figure-family scripts.
--
--   local here = (arg and arg[0] or ""):match("^(.*)/[^/]*$") or "."
--   package.path = here .. "/?.lua;" .. package.path
--   local C = require "common"
--   local opt = C.args(arg, "yielding")      -- --quick | --medium | --full, --out DIR, ...
--   local t = C.prepare{ phi = 0.75, seed = 3 }   -- relaxed + aged tissue (cached)
--   local runs = C.ensemble{ replicas = 4, seed = 1, run = function(seed, i) ... end }
--   local R = C.results("yielding", opt)  R:put("a/b/stress", values, "Pa")  R:write()
--
-- Scene defaults are the paper's (Methods; docs/model.md): N = 1000, φ = 0.77,
-- Σ = 8.5 %, R̄ = 8.5 µm, E0 = 1e-3 MPa, ν = 0.5, µ = 0.045 µm/√s, η = 0.005 µN·s/µm²
-- with a ±10 % uniform per-cell spread (R̄ and the spread are the group's own values,
-- Das et al., eLife 2024; docs/model.md; `--radius 4.5 --eta-spread 0` gives the
-- earlier scene), dt = 10 s, and a
-- preparation of FIRE relaxation + ageing for `age_time` = 1e5 s (1e4 steps) of the
-- active dynamics without shear (the paper's "glass-like" initial states; it does not
-- state the ageing time).
--
-- Everything here is plain Lua over the public API (docs/api.md, docs/analysis.md);
-- other figure-family scripts (heterogeneous*.lua) may use it too.
local C = {}

C.defaults = {
  n = 1000, phi = 0.77, polydispersity = 0.085, radius = 8.5,
  E = 1e-3, nu = 0.5, mu = 0.045, eta = 0.005, eta_spread = 0.1, v0 = 0, Dr = 0,
  dt = 10, age_time = 1e5, relax_iter = 20000,
}
C.E0 = 1e-3

-- ---------------------------------------------------------------- arguments
--- C.args(arg, name) -> { mode = "quick"|"medium"|"full", out = DIR, workers = k, cache = bool, name = name }
-- --quick: CI-sized (seconds); --medium: reduced full (minutes); --full: the paper's
-- sizes (default).  --out DIR (default out/paper), --workers K (ensemble workers, 1),
-- --no-cache (do not reuse prepared tissues from DIR/cache), --no-plot, --only a,b (run
-- only those parts of a script that has parts; see C.want), --radius R (mean cell
-- radius, µm; default 8.5) and --eta-spread S (default 0.1): the scene's R̄ and η spread
-- (C.defaults), for the sensitivity runs (docs/results.md); --n N and --replicas R override
-- the mode's cell count and replicas (C.pick; the hetero families read their own).
function C.args(argv, name)
  local o = { mode = "full", out = "out/paper", workers = 1, cache = true, plot = true, name = name }
  local i = 1
  while argv and argv[i] do
    local a = argv[i]
    if a == "--quick" then o.mode = "quick"
    elseif a == "--medium" then o.mode = "medium"
    elseif a == "--full" then o.mode = "full"
    elseif a == "--out" then i = i + 1; o.out = assert(argv[i], "--out needs a directory")
    elseif a == "--workers" then i = i + 1; o.workers = assert(math.tointeger(tonumber(argv[i])), "--workers needs an integer")
    elseif a == "--no-cache" then o.cache = false
    elseif a == "--radius" or a == "--eta-spread" then
      local v = tonumber(argv[i + 1])
      local ok = v and (a == "--radius" and v > 0 or a ~= "--radius" and v >= 0 and v < 1)
      if not ok then
        error(("%s.lua: %s needs a number %s, got '%s'"):format(name, a, a == "--radius" and "> 0 (µm)" or "in [0, 1)",
                                                              tostring(argv[i + 1])), 0)
      end
      i = i + 1
      C.defaults[a == "--radius" and "radius" or "eta_spread"] = v
    elseif a == "--no-plot" then o.plot = false
    elseif a == "--n" or a == "--replicas" then
      local v = math.tointeger(tonumber(argv[i + 1]))
      if not v or v < 1 then error(("%s.lua: %s needs a positive integer, got '%s'"):format(name, a, tostring(argv[i + 1])), 0) end
      i = i + 1
      o[a:sub(3)] = v
    elseif a == "--only" then
      i = i + 1
      o.only = {}
      for w in assert(argv[i], "--only needs a comma-separated list of parts"):gmatch("[^,]+") do o.only[w] = true end
    else
      error(("%s.lua: unknown argument '%s' (use --quick | --medium | --full, --out DIR, --workers K, --no-cache, --no-plot, --only PARTS, --radius R, --eta-spread S, --n N, --replicas R)"):format(name, a), 0)
    end
    i = i + 1
  end
  os.execute("mkdir -p '" .. o.out .. "'")
  o.wall0 = tsim.clock()
  io.stdout:setvbuf("line")
  o.radius, o.eta_spread = C.defaults.radius, C.defaults.eta_spread
  print(("== %s (%s mode) -> %s, tsim %s, R̄ = %g µm, η spread %g"):format(name, o.mode, o.out, tostring(tsim.version),
                                                                       o.radius, o.eta_spread))
  C.opt = o
  return o
end

--- C.want(opt, part) -> whether to run that part (all parts unless --only was given)
function C.want(opt, part) return opt.only == nil or opt.only[part] == true end

--- C.pick(opt, {quick = a, medium = b, full = c}) -> the value for the mode (medium falls back to full)
function C.pick(opt, t)
  local v = t[opt.mode]
  if v == nil and opt.mode == "medium" then v = t.full end
  -- --n N and --replicas R (issue 20's small runs): override the mode's scene size and replicas
  if type(v) == "table" then
    if opt.n and type(v.scene) == "table" then v.scene.n = opt.n end
    if opt.replicas and v.replicas then v.replicas = opt.replicas end
  end
  return v
end

-- ---------------------------------------------------------------- small helpers
function C.merge(a, b)
  local r = {}
  for k, v in pairs(a or {}) do r[k] = v end
  for k, v in pairs(b or {}) do r[k] = v end
  return r
end

function C.finite(x) return type(x) == "number" and x == x and x ~= math.huge and x ~= -math.huge end

function C.mean(xs)
  local s, n = 0, 0
  for _, x in ipairs(xs) do if C.finite(x) then s, n = s + x, n + 1 end end
  return n > 0 and s / n or 0 / 0, n
end

--- C.stats(xs) -> mean, sd (n-1), sem, n (non-finite entries skipped)
function C.stats(xs)
  local m, n = C.mean(xs)
  if n < 2 then return m, 0 / 0, 0 / 0, n end
  local s = 0
  for _, x in ipairs(xs) do if C.finite(x) then s = s + (x - m) ^ 2 end end
  local sd = math.sqrt(s / (n - 1))
  return m, sd, sd / math.sqrt(n), n
end

function C.logspace(a, b, k)
  local r = {}
  for i = 0, k - 1 do r[#r + 1] = 10 ^ (math.log(a, 10) + (math.log(b, 10) - math.log(a, 10)) * i / (k - 1)) end
  return r
end

function C.range(a, b, step)
  local r = {}
  local k = 0
  while a + k * step <= b + 1e-12 * math.abs(step) do r[#r + 1] = a + k * step; k = k + 1 end
  return r
end

function C.fmt(x, p) if not C.finite(x) then return tostring(x) end return ("%." .. (p or 4) .. "g"):format(x) end

--- C.label(x) -> a string safe for group names: 1e-05 -> "1e-05", 0.77 -> "0.77"
function C.label(x) return (("%.3g"):format(x):gsub("%+", "")) end

-- ---------------------------------------------------------------- scenes
--- C.celltype(p) -> tsim.celltype from the scene parameters p (defaults filled)
function C.celltype(p)
  p = C.merge(C.defaults, p)
  return tsim.celltype{ name = p.name or "normal", E = p.E, nu = p.nu, mu = p.mu, eta = p.eta,
                        eta_spread = p.eta_spread, v0 = p.v0, Dr = p.Dr }
end

--- C.prepare(p) -> tissue, info
-- p: scene parameters (C.defaults for missing ones) and `seed`.  The preparation is
-- tsim.prepare (lua/prepare.lua; docs/api.md): the tissue is built, relaxed (FIRE) and
-- aged for p.age_time s without shear.  With the cache on (C.args, default) the
-- prepared state is kept as a checkpoint in OUT/cache and reused by any script that
-- asks for the same scene and seed (bitwise the same state).
function C.prepare(p)
  p = C.merge(C.defaults, p)
  local opt = C.opt or { cache = false }
  return tsim.prepare{ n = p.n, phi = p.phi, polydispersity = p.polydispersity, radius = p.radius,
                       type = C.celltype(p), seed = p.seed or 1, age = p.age_time, dt = p.dt,
                       relax_iter = p.relax_iter, cache = (opt.cache and opt.out) and (opt.out .. "/cache") or false }
end

-- ---------------------------------------------------------------- ensembles
--- C.ensemble{ replicas =, seed =, run = function(seed, i) ... return result end, workers = }
-- -> array of the replicas' results, in order: tsim.ensemble (lua/sweep.lua) runs the
-- tasks in forked workers (`--workers K`; K = 0 runs in this process), seeds from
-- splitmix64 (tsim.task_seed(seed, i)).  A replica's result must be plain numbers,
-- arrays and tables of those.  Failed replicas are reported and left out.
function C.ensemble(o)
  local workers = o.workers or (C.opt and C.opt.workers) or 1
  local r = tsim.ensemble{ replicas = o.replicas, seed = o.seed, run = o.run, workers = workers, quiet = false }
  if #r.failed > 0 then
    io.stderr:write(("C.ensemble: %d of %d replicas failed; using the rest\n"):format(#r.failed, o.replicas))
  end
  if #r.replicas == 0 then error("C.ensemble: every replica failed: " .. tostring(r.failed[1] and r.failed[1].error), 0) end
  return r.replicas
end

-- ---------------------------------------------------------------- stress–strain
--- C.shear_curve(r) -> { strain = {...}, stress = {...} } (plain arrays from t:shear's result)
function C.shear_curve(r)
  return { strain = r.strain, stress = r.stress, wall = r.wall, steps = r.stats.steps, substeps = r.stats.substeps }
end

--- C.mean_curve(curves) -> { strain, mean, sd, sem, n } over replicas (same sampling;
-- truncated to the shortest curve)
function C.mean_curve(curves)
  local len = math.huge
  for _, c in ipairs(curves) do len = math.min(len, #c.stress) end
  local out = { strain = {}, mean = {}, sd = {}, sem = {}, n = #curves }
  for k = 1, len do
    local xs = {}
    for m, c in ipairs(curves) do xs[m] = c.stress[k] end
    local mu, sd, se = C.stats(xs)
    out.strain[k] = curves[1].strain[k]
    out.mean[k], out.sd[k], out.sem[k] = mu, (#curves > 1) and sd or 0, (#curves > 1) and se or 0
  end
  return out
end

--- C.smooth_samples(strain, window) -> odd number of samples spanning about `window` of strain
function C.smooth_samples(strain, window)
  if not window or window <= 0 or #strain < 2 then return 1 end
  local ds = strain[2] - strain[1]
  local w = math.floor(window / ds + 0.5)
  if w < 1 then w = 1 end
  if w % 2 == 0 then w = w + 1 end
  return w
end

local function peak_of(strain, stress, w)
  local y = tsim.analysis.yield{ strain = strain, stress = stress, smooth = w }
  return y.sigma_p, y.strain_p, y.smoothed
end

--- C.peak(curves, { window = Δγ, boot = 200, seed = 1 }) ->
--   { sigma_p, strain_p, se, strain_se, smooth, window, n, smoothed, mean = mean curve }
-- σ_P is the peak of the ensemble-mean stress–strain curve after a centred moving
-- average over `window` of strain (tsim.analysis.yield with smooth = that many
-- samples); its error bar is the bootstrap standard deviation over replicas
-- (resampled with replacement, `boot` times; NaN with one replica).
function C.peak(curves, o)
  o = o or {}
  local mc = C.mean_curve(curves)
  local w = C.smooth_samples(mc.strain, o.window or 0.03)
  local sp, gp, smoothed = peak_of(mc.strain, mc.mean, w)
  local res = { sigma_p = sp, strain_p = gp, smooth = w, window = o.window or 0.03, n = #curves,
                mean = mc, smoothed = smoothed }
  if #curves > 1 then
    local nb = o.boot or 200
    math.randomseed(o.seed or 12345)
    local ss, gs = {}, {}
    for b = 1, nb do
      local pick = {}
      for m = 1, #curves do pick[m] = curves[math.random(#curves)] end
      local bc = C.mean_curve(pick)
      ss[b], gs[b] = peak_of(bc.strain, bc.mean, w)
    end
    local _, sd1 = C.stats(ss)
    local _, sd2 = C.stats(gs)
    res.se, res.strain_se = sd1, sd2
  else
    res.se, res.strain_se = 0 / 0, 0 / 0
  end
  return res
end

--- C.hb(rates, sp, se, n) -> tsim.fit.herschel_bulkley result (n fixed if given), or nil, message
-- Weighted by the error bars when every point has a finite positive one.
function C.hb(rates, sp, se, n)
  local weighted = se ~= nil
  for i = 1, #rates do if not (se and C.finite(se[i]) and se[i] > 0) then weighted = false end end
  local ok, f = pcall(tsim.fit.herschel_bulkley, { rate = rates, stress = sp, n = n, sigma = weighted and se or nil })
  if not ok then return nil, tostring(f) end
  return f
end

--- C.put_line(R, path, x, y, unit) -> the fit y = a + b x (tsim.fit.line), also put as
--  <path>/a and <path>/b into R; nil (nothing put) when the fit fails
function C.put_line(R, path, x, y, unit)
  local ok, f = pcall(tsim.fit.line, { x = x, y = y })
  if not ok then return nil end
  R:put(path .. "/a", f.a, unit); R:put(path .. "/b", f.b, unit)
  return f
end

--- C.fit_table(f, names) -> plain table of the fit's numbers (for the summary/HDF5)
function C.fit_table(f, names)
  if not f then return nil end
  local t = { chi2 = f.chi2, dof = f.dof, r2 = f.r2, npoints = f.npoints, se = {} }
  for _, k in ipairs(names) do t[k] = f[k]; t.se[k] = f.se and f.se[k] end
  if f.tau_c then t.tau_c, t.tau_c_se = f.tau_c, f.tau_c_se end
  return t
end

--- C.rate_ensemble{ scene = p, rates = {...}, strains = {...}, every = {...} | number,
--                   replicas =, seed =, window = Δγ } -> per[k] = { rate, curves = {...}, peak = C.peak(...) }
-- One prepared tissue per replica (C.prepare, seed + i − 1), cloned and sheared at
-- every rate; σ_P of each rate from the ensemble-mean curve (C.peak).
function C.rate_ensemble(o)
  local p = C.merge(C.defaults, o.scene)
  local res = C.ensemble{ replicas = o.replicas, seed = o.seed or 1, run = function(seed, i)
    local t = C.prepare(C.merge(p, { seed = seed }))
    local out = {}
    for k, rate in ipairs(o.rates) do
      local u = t:clone()
      local every = type(o.every) == "table" and o.every[k] or o.every or 0.005
      local r = u:shear{ rate = rate, strain = o.strains[k], dt = p.dt, every = every }
      out[k] = { strain = r.strain, stress = r.stress, wall = r.wall, substeps = r.stats.substeps }
      u:close()
    end
    t:close()
    return out
  end }
  local per = {}
  for k, rate in ipairs(o.rates) do
    local curves = {}
    for i, rr in ipairs(res) do curves[i] = rr[k] end
    per[k] = { rate = rate, curves = curves, peak = C.peak(curves, { window = o.window, seed = 1000 + k }) }
  end
  return per
end

--- C.put_curve(R, path, peak) writes a C.peak result (mean curve, sem, smoothed, σ_P) under path
function C.put_curve(R, path, pk)
  R:put(path .. "/strain", pk.mean.strain, "1")
  R:put(path .. "/stress", pk.mean.mean, "Pa")
  R:put(path .. "/sem", pk.mean.sem, "Pa")
  R:put(path .. "/smoothed", pk.smoothed, "Pa")
  R:put(path .. "/sigma_p", pk.sigma_p, "Pa")
  R:put(path .. "/sigma_p_se", C.finite(pk.se) and pk.se or 0, "Pa")
  R:put(path .. "/strain_p", pk.strain_p, "1")
  R:put(path .. "/strain_p_se", C.finite(pk.strain_se) and pk.strain_se or 0, "1")
  R:put(path .. "/replicas", pk.n, "1")
  R:put(path .. "/smooth_samples", pk.smooth, "1")
end

-- ---------------------------------------------------------------- distributions
--- C.pool(list_of_arrays) -> one array
function C.pool(lists)
  local out = {}
  for _, l in ipairs(lists) do for _, v in ipairs(l) do out[#out + 1] = v end end
  return out
end

--- C.hist(values, {bins, log, min, max}) -> { x = centres, p = density, counts, peak, peak_at } (only bins with counts > 0 when nonzero = true)
function C.hist(values, o)
  o = o or {}
  local h = tsim.analysis.histogram{ data = values, bins = o.bins or 40, log = o.log or false, min = o.min, max = o.max }
  return { x = h.centres, p = h.density, counts = h.counts, peak = h.peak, peak_at = h.peak_at, edges = h.edges }
end

-- ---------------------------------------------------------------- output
local function json_encode(v, indent, lvl)
  lvl = lvl or 0
  local t = type(v)
  if t == "nil" then return "null"
  elseif t == "boolean" then return tostring(v)
  elseif t == "number" then
    if v ~= v or v == math.huge or v == -math.huge then return "null" end
    if math.type(v) == "integer" then return tostring(v) end
    return ("%.10g"):format(v)
  elseif t == "string" then
    return '"' .. v:gsub('[%c"\\]', function(c)
      local m = { ['"'] = '\\"', ['\\'] = '\\\\', ['\n'] = '\\n', ['\t'] = '\\t', ['\r'] = '\\r' }
      return m[c] or ("\\u%04x"):format(c:byte())
    end) .. '"'
  elseif t == "table" then
    local n = #v
    local keys = {}
    for k in pairs(v) do keys[#keys + 1] = k end
    local pad = indent and ("\n" .. (" "):rep((lvl + 1) * 2)) or ""
    local close = indent and ("\n" .. (" "):rep(lvl * 2)) or ""
    if #keys == n and n > 0 then
      local parts = {}
      local scalar = true
      for i = 1, n do if type(v[i]) == "table" then scalar = false end end
      for i = 1, n do parts[i] = json_encode(v[i], indent, lvl + 1) end
      if scalar then return "[" .. table.concat(parts, ", ") .. "]" end
      return "[" .. pad .. table.concat(parts, "," .. pad) .. close .. "]"
    end
    if #keys == 0 then return "{}" end
    table.sort(keys, function(a, b) return tostring(a) < tostring(b) end)
    local parts = {}
    for _, k in ipairs(keys) do
      if type(v[k]) ~= "function" and type(v[k]) ~= "userdata" then
        parts[#parts + 1] = json_encode(tostring(k)) .. ": " .. json_encode(v[k], indent, lvl + 1)
      end
    end
    return "{" .. pad .. table.concat(parts, "," .. pad) .. close .. "}"
  end
  return "null"
end
C.json = json_encode

--- R = C.results(name, opt): collects datasets and a summary, then R:write() writes
--   OUT/<name>.h5 (datasets under /tsim/analysis/<path>, every one with its unit;
--   scalars as 1-element datasets; NaN entries dropped from arrays with a warning — never
--   written) and OUT/<name>.json (R.summary, plus mode, wall time, tsim version).
function C.results(name, opt)
  local R = { name = name, opt = opt, data = {}, order = {}, summary = { name = name, mode = opt.mode } }
  function R:put(path, value, unit)
    if type(value) == "number" then value = { value } end
    if self.data[path] == nil then self.order[#self.order + 1] = path end
    self.data[path] = { value = value, unit = unit or "1" }
  end
  function R:write()
    local h5 = self.opt.out .. "/" .. self.name .. ".h5"
    local f <close> = tsim.h5.create{ path = h5, overwrite = true }
    f:param("script", "scripts/paper/" .. (self.opt.name or self.name) .. ".lua")
    f:param("results", self.name)
    f:param("mode", self.opt.mode)
    f:param("tsim_version", tostring(tsim.version))
    for _, path in ipairs(self.order) do
      local d = self.data[path]
      local v = d.value
      local clean, dropped = {}, 0
      if type(v[1]) == "table" then
        for _, row in ipairs(v) do
          local ok = true
          for _, x in ipairs(row) do if not C.finite(x) then ok = false end end
          if ok then clean[#clean + 1] = row else dropped = dropped + 1 end
        end
      else
        for _, x in ipairs(v) do if C.finite(x) then clean[#clean + 1] = x else dropped = dropped + 1 end end
      end
      if dropped > 0 then io.stderr:write(("%s: %s: %d non-finite entries not written\n"):format(self.name, path, dropped)) end
      if #clean > 0 then f:dataset("/tsim/analysis/" .. path, d.unit, clean) end
    end
    self.summary.wall_s = tsim.clock() - self.opt.wall0
    self.summary.tsim_version = tostring(tsim.version)
    f:param("wall", self.summary.wall_s, "s")
    f:close{ complete = true }
    local js = self.opt.out .. "/" .. self.name .. ".json"
    local jf = assert(io.open(js, "w"))
    jf:write(json_encode(self.summary, true), "\n")
    jf:close()
    print(("%s: wrote %s and %s (wall %.1f s)"):format(self.name, h5, js, self.summary.wall_s))
    return h5, js
  end
  return R
end

--- C.plot(opt, script) runs /usr/bin/python3 scripts/paper/<script> OUT/<name>.h5 --out OUT
function C.plot(opt, script)
  if not opt.plot then return true end
  local here = (arg and arg[0] or ""):match("^(.*)/[^/]*$") or "scripts/paper"
  local cmd = ("/usr/bin/python3 '%s/%s' '%s/%s.h5' --out '%s'"):format(here, script, opt.out, opt.name, opt.out)
  local ok = os.execute(cmd)
  if not ok then io.stderr:write(opt.name .. ": plotting failed: " .. cmd .. "\n") end
  return ok
end

--- C.log(fmt, ...) prints a line with the elapsed wall time
function C.log(fmt, ...)
  local t = C.opt and (tsim.clock() - C.opt.wall0) or 0
  print(("[%7.1fs] " .. fmt):format(t, ...))
end

return C
