-- hetero_common.lua — shared code of the heterogeneous-tissue figure families of the
-- paper (issue 7, families 4–6): scripts/paper/random_subset.lua, stiff_sphere.lua,
-- slow_sphere.lua.  Builds on scripts/paper/common.lua (read-only: arguments, the
-- prepared-tissue cache, ensembles via tsim.ensemble, σ_P with bootstrap errors, the
-- HDF5 + JSON results writer).
--
--   local here = (arg and arg[0] or ""):match("^(.*)/[^/]*$") or "."
--   package.path = here .. "/?.lua;" .. package.path
--   local H = require "hetero_common"
--   local opt = H.args(arg, "random_subset")
--
-- What every family does (a *condition* = a set of cell types on a geometry):
--   1. replica i prepares one tissue of uniform normal cells (E = E0, µ = 0.045):
--      random placement at φ, FIRE relax, ageing without shear for `age_time`
--      (common.lua: 1e5 s in full mode; the paper does not state it), cached in
--      OUT/cache and shared with every script that asks for the same scene and seed;
--   2. every condition of the family runs on a clone of that tissue (common random
--      numbers: conditions differ only by their types): assign the condition's types,
--      age `reage` seconds more *with the final types* (forces relax to the new
--      stiffnesses and the activities act), then shear at γ̇ with a D²min observer at
--      γ = 0.2 with lag Δt = 100 s (tsim.observe.d2min);
--   3. D²min is split by cell *type* (the class a cell was given before the shear),
--      not by re-evaluating the geometry at γ = 0.2 (sheared cells drift across a
--      sphere's surface; the observer's `select` would re-evaluate it).
-- Sub-stepping (docs/model.md) stays on (stability = "substep"); the extra sub-steps
-- of every run are recorded and reported.
--
-- Error bars: σ_P — peak of the ensemble-mean stress–strain curve after a centred
-- moving average over Δγ = 0.03, bootstrap over replicas (common.lua C.peak);
-- peak of P(D²min) — histogram of the D²min of all replicas pooled, jackknife over
-- replicas; ⟨D²min⟩ — mean over all cells of all replicas, error = sem of the
-- replica means.
local here = (arg and arg[0] or ""):match("^(.*)/[^/]*$") or "scripts/paper"
package.path = here .. "/?.lua;" .. package.path
local C = require "common"

local E = require "estimators"
local H = { C = C }
H.E0 = C.E0 -- 1e-3 MPa
H.scene = {
  phi = 0.77, polydispersity = 0.085, radius = C.defaults.radius, rate = 1e-5, dt = 10,
  d2min_strain = 0.2, lag = 100,
  -- D²min neighbour cutoff (µm), fixed for every condition so that it does not vary
  -- with the scene: the first minimum of g(r) of these tissues, 11.8 µm at R̄ = 4.5 µm
  -- (default rule of tsim.analysis.d2min on an N = 1000 tissue at φ = 0.77), i.e.
  -- 2.67 R̄; set from R̄ in H.args (22.7 µm at the default 8.5 µm).
  cutoff = 12.0 / 4.5 * C.defaults.radius,
}
-- R_s values of the sphere families are stated for the paper's box (N = n_full cells of
-- mean radius H.rs_radius); at other N or R̄ they scale with the box edge L ∝ N^{1/3} R̄
H.rs_radius = 8.5
function H.rs_scale(n, n_full) return (n / n_full) ^ (1 / 3) * H.scene.radius / H.rs_radius end
H.window = 0.03 -- strain window of the moving average before taking σ_P
H.stress_window = { 0.15, 0.25 } -- strain range of the mean stress σ_w (no peak taken)

local function nan() return 0 / 0 end
H.nan = nan
H.finite = C.finite

-- ----------------------------------------------------------------- arguments
--- H.args(arg, name) -> common.lua's options plus `replicas` (--replicas R), `n` (--n N),
-- --lag S (the D²min lag Δt in s, H.scene.lag; default the paper's 100 s) and `reanalyse` (--reanalyse: redo the analysis from OUT/<name>_runs.dat, no simulation)
function H.args(argv, name)
  local rest, extra = {}, {}
  local i = 1
  while argv and argv[i] do
    local a = argv[i]
    if a == "--reanalyse" then
      extra.reanalyse = true
      i = i + 1
    elseif a == "--lag" then
      local v = tonumber(argv[i + 1])
      if not v or v <= 0 then error(("%s.lua: --lag needs a time > 0 (s), got '%s'"):format(name, tostring(argv[i + 1])), 0) end
      H.scene.lag = v
      i = i + 2
    elseif a == "--replicas" or a == "--n" then
      local v = math.tointeger(tonumber(argv[i + 1]))
      if not v or v < 1 then error(("%s.lua: %s needs a positive integer"):format(name, a), 0) end
      extra[a:sub(3)] = v
      i = i + 2
    else
      rest[#rest + 1] = a
      i = i + 1
    end
  end
  local o = C.args(rest, name)
  o.replicas, o.n, o.reanalyse = extra.replicas, extra.n, extra.reanalyse
  H.scene.radius = C.defaults.radius
  H.scene.cutoff = 12.0 / 4.5 * C.defaults.radius
  return o
end

-- ----------------------------------------------------------------- small stats
H.mean = function(x) return (C.mean(x)) end
function H.sem(x) local _, _, se = C.stats(x) return se end

--- pooled values of one class over runs (runs[i].d2[class] arrays)
function H.pool(runs, class)
  local v = {}
  for _, r in ipairs(runs) do for _, x in ipairs(r.d2[class] or {}) do v[#v + 1] = x end end
  return v
end

--- jackknife: est = f(all), se = sqrt((R-1)/R Σ (f(-i) − mean)²)
function H.jackknife(items, f)
  local est = f(items)
  local R = #items
  if R < 2 then return est, nan() end
  local th = {}
  for i = 1, R do
    local sub = {}
    for j = 1, R do if j ~= i then sub[#sub + 1] = items[j] end end
    th[i] = f(sub)
  end
  local m = H.mean(th)
  local s = 0
  for _, v in ipairs(th) do s = s + (v - m) ^ 2 end
  return est, math.sqrt((R - 1) / R * s)
end

-- P(D²min): linear bins of fixed width (0.05 µm²) on [0, H.hist_max] µm², the same for every
-- condition of every family, so peak heights compare; density = counts/(n·width)
-- with n all values (values beyond the range count in n): a pdf in µm⁻².
H.hist_max, H.hist_bins = 8.0, 160
function H.histogram(values)
  if #values == 0 then return nil end
  return tsim.analysis.histogram{ data = values, bins = H.hist_bins, min = 0, max = H.hist_max }
end
function H.hist_centres()
  local c = {}
  for k = 1, H.hist_bins do c[k] = H.hist_max * (k - 0.5) / H.hist_bins end
  return c
end

--- peak of P(D²min) of the pooled values, jackknife over replicas
function H.hist_peak(runs, class)
  return H.jackknife(runs, function(sub)
    local h = H.histogram(H.pool(sub, class))
    return h and h.peak or nan()
  end)
end

--- ⟨D²min⟩ over all cells of a class in all replicas; error: sem of the replica means
function H.d2_mean(runs, class)
  local per = {}
  for i, r in ipairs(runs) do per[i] = H.mean(r.d2[class] or {}) end
  return H.mean(H.pool(runs, class)), H.sem(per)
end

--- slope of y against x with its se (tsim.fit.line), weighted by 1/se² when every se is
-- finite and not negligible (an error bar below 1e-6 of |y| — e.g. a jackknife over
-- replicas that agree to rounding — would make the weights singular: then unweighted).
-- A fit that fails returns NaN, NaN (a summary line must not end a finished run).
function H.slope(x, y, se)
  local ok = se ~= nil
  for k = 1, #x do
    if not (se and C.finite(se[k]) and se[k] > 1e-6 * math.max(math.abs(y[k]), 1e-300)) then ok = false end
    if not C.finite(y[k]) then return nan(), nan() end
  end
  if #x < 2 then return nan(), nan() end
  if #x == 2 then
    local b = (y[2] - y[1]) / (x[2] - x[1])
    local e = ok and math.sqrt(se[1] ^ 2 + se[2] ^ 2) / math.abs(x[2] - x[1]) or nan()
    return b, e
  end
  local good, f = pcall(tsim.fit.line, { x = x, y = y, sigma = ok and se or nil })
  if not good then
    io.stderr:write("hetero_common: line fit failed: " .. tostring(f) .. "\n")
    return nan(), nan()
  end
  return f.b, f.se.b
end

function H.pm(v, e, fmt)
  fmt = fmt or "%.3g"
  if not C.finite(v) then return tostring(v) end
  if not C.finite(e) then return (fmt .. " ± ?"):format(v) end
  return (fmt .. " ± %.2g"):format(v, e)
end

-- ----------------------------------------------------------------- scenes
--- H.prepare{ n, seed, age_time } -> a relaxed and aged tissue of uniform normal cells
-- (common.lua C.prepare: cached in OUT/cache), info (numbers only)
function H.prepare(o)
  local t, info = C.prepare{ n = o.n, phi = H.scene.phi, polydispersity = H.scene.polydispersity,
                             radius = H.scene.radius, seed = o.seed, age_time = o.age_time }
  return t, { cached = info.cached and 1 or 0, wall = info.wall or 0,
              relax_iterations = info.relax and info.relax.iterations or -1,
              relax_converged = info.relax and (info.relax.converged and 1 or 0) or -1 }
end

--- H.run_condition(base, setup, o) -> run record (numbers, arrays and tables only:
-- results cross tsim.ensemble's worker processes).
-- base: a prepared tissue (not modified); setup(t): assigns the condition's types;
-- o = { reage (s), strain, classes = {"name1", "name2"}, keep_config }.
function H.run_condition(base, setup, o)
  local sc = H.scene
  local c0 = tsim.clock()
  local t <close> = base:clone()
  setup(t)
  local a = t:age{ time = o.reage, dt = sc.dt }
  local sp, types = t:species(), t:types()
  local code = {}
  for k, ct in ipairs(types) do
    code[k] = 0
    for j, name in ipairs(o.classes) do if ct.name == name then code[k] = j end end
  end
  local config
  if o.keep_config then
    local x, y, z, cls = {}, {}, {}, {}
    for i, q in ipairs(t:positions()) do x[i], y[i], z[i], cls[i] = q.x, q.y, q.z, code[sp[i]] end
    config = { x = x, y = y, z = z, radius = t:radii(), class = cls, box = t:box() }
  end
  local obs = tsim.observe.d2min{ strains = { sc.d2min_strain }, lag = sc.lag, cutoff = sc.cutoff, keep = false }
  local t2 = sc.d2min_strain / sc.rate
  local fr = tsim.observe.frames{ times = { t2 - sc.lag, t2 } }
  local g0 = t:strain()
  local r = t:shear{ rate = sc.rate, strain = o.strain, dt = sc.dt, observers = { obs, fr } }
  local corr = H.displacement_corr(fr, t:box(), g0 + sc.d2min_strain, sc.rate * sc.lag)
  local res = obs.results[1]
  local d2, counts = { all = {} }, { all = #sp }
  for _, name in ipairs(o.classes) do d2[name], counts[name] = {}, 0 end
  for i = 1, #sp do
    local name = o.classes[code[sp[i]]]
    if name then counts[name] = counts[name] + 1 end
    if res.valid[i] then
      local v = res.d2min[i]
      d2.all[#d2.all + 1] = v
      if name then table.insert(d2[name], v) end
    end
  end
  return {
    strain = r.strain, stress = r.stress, peak_stress = r.peak.stress, peak_strain = r.peak.strain,
    counts = counts, d2 = d2, n_valid = res.n_valid, cutoff = res.cutoff,
    steps = r.stats.steps, substeps = r.stats.substeps, max_stability = r.stats.max_stability,
    reage_steps = a.stats.steps, reage_substeps = a.stats.substeps,
    shear_wall = r.wall, wall = tsim.clock() - c0, box = t:box(),
    config = config, xi = corr and C.finite(corr.xi) and corr.xi or nil,
    c_nn = corr and C.finite(corr.C_nn) and corr.C_nn or nil, corr_r = corr and corr.r, corr_C = corr and corr.C,
  }
end

--- H.displacement_corr(frames, L, strain, dgamma) -> estimators.corr_length of the
-- displacements over the D²min lag with the affine shear Δγ y x̂ removed (and the mean
-- drift), in shells of width R̄ up to min(L/2, 8 R̄); the pair separations are those of
-- the later frame (Lees–Edwards offset of the total strain). xi: the length where the
-- correlation falls below 1/e — a collective-motion measure (issue 20).
function H.displacement_corr(fr, L, strain, dgamma)
  local a, b = fr.frames[1], fr.frames[2]
  if not (a and b) then return nil end
  local pos, u = {}, {}
  for i = 1, #a do
    pos[i] = { b[i].x, b[i].y, b[i].z }
    u[i] = { b[i].x - a[i].x - dgamma * a[i].y, b[i].y - a[i].y, b[i].z - a[i].z }
  end
  local R = H.scene.radius
  local c = E.corr_length(pos, u, L, { dr = R / 2, rmax = math.min(L / 2, 8 * R), offset = (strain * L) % L })
  -- the nearest-neighbour correlation: pair-weighted C over r < 2.5 R̄ (contacts sit near 2 R̄)
  local s, n = 0, 0
  for k, r in ipairs(c.r) do if r < 2.5 * R then s, n = s + c.C[k] * c.npairs[k], n + c.npairs[k] end end
  c.C_nn = n > 0 and s / n or 0 / 0
  return c
end

--- H.run_all{ n, age_time, reage, seed, name, out, reanalyse, conditions = { {key,
---            setup(t, i), strain, replicas, classes, keep_config | alias = key}, ... },
---            log = fn } -> runs[key] = {run, ...}, preps
-- Replica i prepares (or reads from the cache) one tissue and runs on clones of it
-- every condition that asks for at least i replicas.  Replicas are tsim.ensemble tasks
-- (common.lua C.ensemble: --workers K processes).
-- A condition with `alias = key` is the same scene as condition `key` (same types on the
-- same cells of the same prepared tissue, same seeds) sheared less far: it is not run;
-- its runs are the first `replicas` runs of `key` cut at its strain (the trajectory up
-- to there is the same bit for bit, D²min at γ = 0.2 included).
-- The raw runs are saved to OUT/<name>_runs.dat (tsim.serialize) with the settings they
-- belong to; with `reanalyse` they are read back instead of simulated (same settings
-- required), so the analysis can be redone without the simulations.
local function cut(r, strain)
  local c = {}
  for k, v in pairs(r) do c[k] = v end
  c.strain, c.stress = {}, {}
  for k, g in ipairs(r.strain) do
    if g <= strain + 1e-9 then c.strain[k], c.stress[k] = g, r.stress[k] end
  end
  local best, at = -math.huge, 1
  for k, v in ipairs(c.stress) do if v > best then best, at = v, k end end
  c.peak_stress, c.peak_strain = best, c.strain[at]
  c.config = nil
  c.aliased = 1 -- steps, sub-steps and wall are those of the longer run it was cut from
  return c
end

function H.run_all(o)
  local byname = {}
  for _, c in ipairs(o.conditions) do byname[c.key] = c end
  for _, c in ipairs(o.conditions) do
    if c.alias then
      local a = byname[c.alias]
      assert(a and not a.alias and a.replicas >= c.replicas and a.strain >= c.strain,
             "H.run_all: alias " .. c.key .. " -> " .. tostring(c.alias) .. " needs a longer run with as many replicas")
    end
  end
  local rmax = 0
  for _, c in ipairs(o.conditions) do rmax = math.max(rmax, c.replicas) end
  local log = o.log or print
  local sig = {}
  for _, c in ipairs(o.conditions) do
    sig[#sig + 1] = ("%s:%g:%d:%s"):format(c.key, c.strain, c.replicas, c.alias or "")
  end
  local signature = ("n=%d age=%g reage=%g seed=%d rate=%g dt=%g lag=%g cutoff=%g d2=%g v=%s | %s"):format(
    o.n, o.age_time, o.reage, o.seed, H.scene.rate, H.scene.dt, H.scene.lag, H.scene.cutoff, H.scene.d2min_strain,
    tostring(tsim.version), table.concat(sig, ","))
  local path = o.out and o.name and (o.out .. "/" .. o.name .. "_runs.dat")
  local per
  if o.reanalyse then
    local f = path and io.open(path, "rb")
    if not f then error(("%s: --reanalyse: no saved runs at %s"):format(o.name or "?", tostring(path)), 0) end
    local saved = tsim.serialize.load(f:read("a"), "=" .. path)
    f:close()
    if saved.signature ~= signature then
      error(("%s: --reanalyse: %s holds runs of other settings:\n  saved: %s\n  asked: %s"):format(
        o.name, path, saved.signature, signature), 0)
    end
    per = saved.per
    log(("read %d replicas of saved runs from %s"):format(#per, path))
  else
    per = C.ensemble{ replicas = rmax, seed = o.seed, run = function(seed, i)
      local base, info = H.prepare{ n = o.n, seed = seed, age_time = o.age_time }
      log(("replica %d (seed %d): N = %d, box %.2f um, %s in %.1f s"):format(i, seed, base:n(), base:box(),
          info.cached == 1 and "prepared tissue read from the cache"
            or ("prepared (FIRE %d iterations%s, aged %g s)"):format(info.relax_iterations,
                 info.relax_converged == 0 and ", NOT converged" or "", o.age_time), info.wall))
      local out = { prep = info, seed = seed }
      for _, c in ipairs(o.conditions) do
        if i <= c.replicas and not c.alias then
          local r = H.run_condition(base, function(t) c.setup(t, i) end,
                                    { reage = o.reage, strain = c.strain, classes = c.classes,
                                      keep_config = c.keep_config and i == 1 })
          log(("  %-10s replica %d: sigma_P(run) %6.3f Pa at %.3f, <D2min> %.3f um^2, %d steps + %d sub-steps (max s %.2f), %.1f s")
              :format(c.key, i, r.peak_stress, r.peak_strain, H.mean(r.d2.all), r.steps, r.substeps,
                      r.max_stability, r.wall))
          out[c.key] = r
        end
      end
      base:close()
      return out
    end }
    if path then
      local f = io.open(path .. ".tmp", "wb")
      if f then
        f:write(tsim.serialize.dump{ signature = signature, per = per })
        f:close()
        os.rename(path .. ".tmp", path)
        log("raw runs saved to " .. path .. " (rerun the analysis with --reanalyse)")
      end
    end
  end
  local runs, preps = {}, {}
  for _, c in ipairs(o.conditions) do runs[c.key] = {} end
  for i, rep in ipairs(per) do
    preps[i] = rep.prep
    for _, c in ipairs(o.conditions) do
      if c.alias then
        if i <= c.replicas and rep[c.alias] then table.insert(runs[c.key], cut(rep[c.alias], c.strain)) end
      elseif rep[c.key] then
        table.insert(runs[c.key], rep[c.key])
      end
    end
  end
  return runs, preps
end

-- ----------------------------------------------------------------- results
--- H.condition(R, path, runs, classes) -> summary table S; puts under `path`: the mean
-- stress curve (sem, smoothed), σ_P, the pooled D²min and replica index per class,
-- P(D²min) per class, its peak and ⟨D²min⟩ with errors, the sub-step counts.
function H.condition(R, path, runs, classes)
  local curves = {}
  for i, r in ipairs(runs) do curves[i] = { strain = r.strain, stress = r.stress } end
  local pk = C.peak(curves, { window = H.window, seed = 4242 })
  C.put_curve(R, path, pk)
  local rows = {}
  for i, r in ipairs(runs) do rows[i] = r.stress end
  R:put(path .. "/stress_runs", rows, "Pa") -- one row per replica, at `strain`
  local S = { sigma_p = pk.sigma_p, sigma_p_se = pk.se, strain_p = pk.strain_p, strain_p_se = pk.strain_se,
              replicas = #runs, classes = {} }
  -- a second, peak-free measure: the mean stress over γ in H.stress_window (each
  -- replica's mean, then mean ± sem over replicas) — for curves without an overshoot
  local wm = {}
  for i, r in ipairs(runs) do
    local s, n = 0, 0
    for k, g in ipairs(r.strain) do
      if g >= H.stress_window[1] - 1e-9 and g <= H.stress_window[2] + 1e-9 then s, n = s + r.stress[k], n + 1 end
    end
    wm[i] = n > 0 and s / n or nan()
  end
  S.sigma_w, S.sigma_w_se = H.mean(wm), H.sem(wm)
  R:put(path .. "/sigma_window", { S.sigma_w, C.finite(S.sigma_w_se) and S.sigma_w_se or 0 }, "Pa")
  local sub, steps, mx, wall, shear_wall = 0, 0, 0, 0, 0
  for _, r in ipairs(runs) do
    sub, steps = sub + r.substeps, steps + r.steps
    mx = math.max(mx, r.max_stability)
    wall, shear_wall = wall + r.wall, shear_wall + r.shear_wall
  end
  S.substeps, S.steps, S.substeps_per_step, S.max_stability = sub, steps, sub / steps, mx
  S.wall, S.shear_wall, S.cutoff = wall, shear_wall, runs[1].cutoff
  -- collective motion (issue 20): correlation length of the displacements, mean ± sem over replicas
  local xis, cnn = {}, {}
  for _, r in ipairs(runs) do
    if C.finite(r.xi) then xis[#xis + 1] = r.xi end
    if C.finite(r.c_nn) then cnn[#cnn + 1] = r.c_nn end
  end
  S.xi, S.xi_se, S.xi_n = H.mean(xis), H.sem(xis), #xis
  S.c_nn, S.c_nn_se = H.mean(cnn), H.sem(cnn)
  if #xis > 0 then R:put(path .. "/xi", xis, "um") end
  if #cnn > 0 then R:put(path .. "/corr_nn", cnn, "1") end
  if runs[1].corr_C then R:put(path .. "/corr_r", runs[1].corr_r, "um"); R:put(path .. "/corr_C", runs[1].corr_C, "1") end
  R:put(path .. "/substeps", sub, "1")
  R:put(path .. "/steps", steps, "1")
  R:put(path .. "/max_stability", mx, "1")
  R:put(path .. "/wall", wall, "s")
  for _, c in ipairs(classes) do
    local vals = H.pool(runs, c)
    if #vals > 0 then
      local idx = {}
      for i, r in ipairs(runs) do for _ = 1, #(r.d2[c] or {}) do idx[#idx + 1] = i end end
      R:put(path .. "/d2min/" .. c, vals, "um^2")
      R:put(path .. "/d2min_replica/" .. c, idx, "1")
      local h = H.histogram(vals)
      R:put(path .. "/pdf/" .. c, h.density, "1/um^2")
      local p, pe = H.hist_peak(runs, c)
      local m, me = H.d2_mean(runs, c)
      R:put(path .. "/pdf_peak/" .. c, p, "1/um^2")
      R:put(path .. "/pdf_peak_se/" .. c, C.finite(pe) and pe or 0, "1/um^2")
      R:put(path .. "/d2min_mean/" .. c, m, "um^2")
      R:put(path .. "/d2min_mean_se/" .. c, C.finite(me) and me or 0, "um^2")
      -- issue 20: the peak as the height of a kernel density at its mode (reflected at 0),
      -- jackknifed over replicas like the histogram's maximum bin
      local kp, kpe = H.jackknife(runs, function(sub)
        local v = H.pool(sub, c)
        if #v < 2 then return nan() end
        local ok, k = pcall(E.kde_mode, v, { reflect0 = true })
        return ok and k.height or nan()
      end)
      R:put(path .. "/pdf_peak_kde/" .. c, C.finite(kp) and kp or 0, "1/um^2")
      S.classes[c] = { peak = p, peak_se = pe, peak_at = h.peak_at, mean = m, mean_se = me, n = #vals,
                       cells = runs[1].counts[c], peak_kde = kp, peak_kde_se = kpe }
    end
  end
  return S
end

--- H.config(R, path, cfg, names): a configuration for a cross-section panel
function H.config(R, path, cfg, names)
  R:put(path .. "/x", cfg.x, "um"); R:put(path .. "/y", cfg.y, "um"); R:put(path .. "/z", cfg.z, "um")
  R:put(path .. "/radius", cfg.radius, "um")
  R:put(path .. "/class", cfg.class, "1")
  R:put(path .. "/box", cfg.box, "um")
  R.summary.config_classes = names
end

--- for the JSON summary: NaN -> nil (JSON null)
function H.clean(v) if C.finite(v) then return v end return nil end

--- R:put of a list with NaN written as 0 (error bars: 0 = unknown)
function H.put_list(R, name, v, unit)
  local o = {}
  for k, x in ipairs(v) do o[k] = C.finite(x) and x or 0 end
  R:put(name, o, unit)
end

--- the sphere families' R_s series: conditions rs_1 … rs_K (classes core, surr);
-- prints the table, puts rs/* and the per-condition data, fills R.summary.rs and
-- R.summary.trend_rs.  rs: R_s as stated (full box), act: as used (scaled).
function H.rs_series(R, say, runs, rs, act, strain, what)
  local S = R.summary
  say("\n## over R_s (%s), shear to %g", what, strain)
  say("%6s %7s %6s %16s %14s %16s %18s %18s %18s %18s %9s %6s", "R_s", "actual", "N_core", "sigma_P (Pa)", "gamma_P",
      "sigma_w (Pa)", "<D2min> all um^2", "<D2min> core", "<D2min> surr", "peak P all 1/um^2", "subst/st", "max s")
  local sp, sps, dm, dms, pk, pks, sw, sws = {}, {}, {}, {}, {}, {}, {}, {}
  local pkk, pkks, xis, xiss = {}, {}, {}, {}
  S.rs = {}
  for k, r_s in ipairs(rs) do
    local key = ("rs_%d"):format(k)
    local Sc = H.condition(R, key, runs[key], { "all", "core", "surr" })
    local a, c_, s_ = Sc.classes.all, Sc.classes.core, Sc.classes.surr
    local ncore = runs[key][1].counts.core or 0
    say("%6.1f %7.2f %6d %16s %14s %16s %18s %18s %18s %18s %9.2f %6.2f", r_s, act[k], ncore,
        H.pm(Sc.sigma_p, Sc.sigma_p_se), H.pm(Sc.strain_p, Sc.strain_p_se), H.pm(Sc.sigma_w, Sc.sigma_w_se),
        H.pm(a.mean, a.mean_se),
        c_ and H.pm(c_.mean, c_.mean_se) or "-", s_ and H.pm(s_.mean, s_.mean_se) or "-", H.pm(a.peak, a.peak_se),
        Sc.substeps_per_step, Sc.max_stability)
    sp[k], sps[k], dm[k], dms[k], pk[k], pks[k] = Sc.sigma_p, Sc.sigma_p_se, a.mean, a.mean_se, a.peak, a.peak_se
    sw[k], sws[k] = Sc.sigma_w, Sc.sigma_w_se
    S.rs[k] = { rs = r_s, rs_actual = act[k], n_core = ncore, sigma_p = H.clean(Sc.sigma_p),
                sigma_p_se = H.clean(Sc.sigma_p_se), strain_p = Sc.strain_p,
                sigma_w = H.clean(Sc.sigma_w), sigma_w_se = H.clean(Sc.sigma_w_se), d2min_mean = H.clean(a.mean),
                d2min_mean_se = H.clean(a.mean_se), d2min_mean_core = c_ and H.clean(c_.mean),
                d2min_mean_core_se = c_ and H.clean(c_.mean_se),
                d2min_mean_surr = s_ and H.clean(s_.mean), d2min_mean_surr_se = s_ and H.clean(s_.mean_se),
                pdf_peak = H.clean(a.peak), pdf_peak_se = H.clean(a.peak_se),
                pdf_peak_core = c_ and H.clean(c_.peak), pdf_peak_core_se = c_ and H.clean(c_.peak_se),
                pdf_peak_surr = s_ and H.clean(s_.peak), pdf_peak_surr_se = s_ and H.clean(s_.peak_se),
                replicas = Sc.replicas, substeps = Sc.substeps, steps = Sc.steps, max_stability = Sc.max_stability,
                wall = Sc.wall, pdf_peak_kde = H.clean(a.peak_kde), pdf_peak_kde_se = H.clean(a.peak_kde_se),
                inv_d2min_mean = H.clean(1 / a.mean), xi = H.clean(Sc.xi), xi_se = H.clean(Sc.xi_se), xi_n = Sc.xi_n,
                corr_nn = H.clean(Sc.c_nn), corr_nn_se = H.clean(Sc.c_nn_se) }
    pkk[k], pkks[k], xis[k], xiss[k] = a.peak_kde, a.peak_kde_se, Sc.c_nn, Sc.c_nn_se
    say("   R_s %g: KDE peak %s /um^2, 1/<D2min> %s /um^2; displacement correlation of neighbours %s, 1/e length %s um (%d of %d replicas reach 1/e)",
        r_s, H.pm(a.peak_kde, a.peak_kde_se), C.fmt(1 / a.mean, 3), H.pm(Sc.c_nn, Sc.c_nn_se), H.pm(Sc.xi, Sc.xi_se),
        Sc.xi_n, Sc.replicas)
  end
  -- slopes against R_s of the KDE peak and ξ (issue 20), with their se and significance
  S.trend_rs_extra = {}
  for _, q in ipairs{ { "pdf_peak_kde", pkk, pkks }, { "corr_nn", xis, xiss } } do
    local b, bse = H.slope(rs, q[2], q[3])
    S.trend_rs_extra[q[1]] = { slope = H.clean(b), slope_se = H.clean(bse), sigmas = H.clean(b / bse) }
    say("   d %s / dR_s = %s (%s sigma)", q[1], H.pm(b, bse), C.fmt(b / bse, 2))
  end
  H.series_trend(R, say, { group = "rs", key = "trend_rs", label = "R_s", xunit = "um", x = rs, sp = sp, sps = sps,
                           sw = sw, sws = sws, dm = dm, dms = dms, pk = pk, pks = pks })
  local last, first = S.rs[#S.rs], S.rs[1]
  local function v(x) return x or 0 / 0 end
  say("largest R_s: peak P core %s, surr %s, all %s; R_s = 0 all %s (1/um^2)",
      H.pm(v(last.pdf_peak_core), v(last.pdf_peak_core_se)), H.pm(v(last.pdf_peak_surr), v(last.pdf_peak_surr_se)),
      H.pm(v(last.pdf_peak), v(last.pdf_peak_se)), H.pm(v(first.pdf_peak), v(first.pdf_peak_se)))
  say("largest R_s: <D2min> core %s, surr %s; R_s = 0 all %s (um^2)",
      H.pm(v(last.d2min_mean_core), v(last.d2min_mean_core_se)), H.pm(v(last.d2min_mean_surr), v(last.d2min_mean_surr_se)),
      H.pm(v(first.d2min_mean), v(first.d2min_mean_se)))
end

--- H.series_trend(R, say, o): the weighted straight lines of a series (N_p or R_s) —
-- σ_P, σ_w, ⟨D²min⟩ and the peak of P(D²min) against o.x — written under
-- <o.group>/ (the values) and into R.summary[o.key] (the slopes ± se), and printed.
-- o = { group, key, label, xunit, x, sp, sps, sw, sws, dm, dms, pk, pks }
function H.series_trend(R, say, o)
  local g = o.group
  H.put_list(R, g .. "/sigma_p", o.sp, "Pa"); H.put_list(R, g .. "/sigma_p_se", o.sps, "Pa")
  H.put_list(R, g .. "/d2min_mean", o.dm, "um^2"); H.put_list(R, g .. "/d2min_mean_se", o.dms, "um^2")
  H.put_list(R, g .. "/pdf_peak", o.pk, "1/um^2"); H.put_list(R, g .. "/pdf_peak_se", o.pks, "1/um^2")
  local b1, e1 = H.slope(o.x, o.sp, o.sps)
  local b2, e2 = H.slope(o.x, o.dm, o.dms)
  local b3, e3 = H.slope(o.x, o.pk, o.pks)
  local b4, e4 = H.slope(o.x, o.sw, o.sws)
  local u, l = o.xunit, o.label
  say("trend, weighted line over %s: d sigma_w/d%s = %s Pa/%s (sigma_w: mean stress over gamma %g-%g)", l, l, H.pm(b4, e4), u,
      H.stress_window[1], H.stress_window[2])
  R.summary[o.key] = { dsigma_w = H.clean(b4), dsigma_w_se = H.clean(e4), dsigma_p = H.clean(b1), dsigma_p_se = H.clean(e1),
                       dd2min = H.clean(b2), dd2min_se = H.clean(e2), dpeak = H.clean(b3), dpeak_se = H.clean(e3) }
  say("trend, weighted line over %s: d sigma_P/d%s = %s Pa/%s; d<D2min>/d%s = %s um^2/%s; d peak/d%s = %s um^-2/%s",
      l, l, H.pm(b1, e1), u, l, H.pm(b2, e2), u, l, H.pm(b3, e3), u)
end

--- H.phase_section(R, say, runs, o): a phase diagram over two activities (families 4
-- and 5, Figs. e–h): σ_P and the peak of P(D²min) of every grid point, as matrices
-- [j = y][i = x] under phase/ (mask 0: not run), in tsim.phase_diagram's layout in
-- o.file, per point in R.summary.phase, and the slopes along x at fixed y in
-- R.summary.trend_phase (rows with at least two points).
-- o = { grid = { {key, i, j, [xkey] =, [ykey] =}, ... }, mu = the grid values, xkey, ykey
--       (summary names, e.g. "mu_np", "mu_rest"), xname, yname (printed and file axis
--       names), classes = { a, b } (besides "all"), mask = mask[j][i], file, replicas }
function H.phase_section(R, say, runs, o)
  local S = R.summary
  local ca, cb = o.classes[1], o.classes[2]
  say("%8s %8s %16s %18s %18s %18s %18s", o.xname, o.yname, "sigma_P (Pa)", "peak P all", "peak P " .. ca,
      "peak P " .. cb, "<D2min> all")
  local k = #o.mu
  local Ms, Mse, Mp, Mpe = {}, {}, {}, {}
  for j = 1, k do
    Ms[j], Mse[j], Mp[j], Mpe[j] = {}, {}, {}, {}
    for i = 1, k do Ms[j][i], Mse[j][i], Mp[j][i], Mpe[j][i] = 0, 0, 0, 0 end
  end
  S.phase = {}
  for _, g in ipairs(o.grid) do
    local Sc = H.condition(R, g.key, runs[g.key], { "all", ca, cb })
    local a, c1, c2 = Sc.classes.all, Sc.classes[ca], Sc.classes[cb]
    say("%8.4f %8.4f %16s %18s %18s %18s %18s", g[o.xkey], g[o.ykey], H.pm(Sc.sigma_p, Sc.sigma_p_se),
        H.pm(a.peak, a.peak_se), H.pm(c1.peak, c1.peak_se), H.pm(c2.peak, c2.peak_se), H.pm(a.mean, a.mean_se))
    g.S = Sc
    Ms[g.j][g.i], Mse[g.j][g.i] = Sc.sigma_p, C.finite(Sc.sigma_p_se) and Sc.sigma_p_se or 0
    Mp[g.j][g.i], Mpe[g.j][g.i] = a.peak, C.finite(a.peak_se) and a.peak_se or 0
    S.phase[#S.phase + 1] = { [o.xkey] = g[o.xkey], [o.ykey] = g[o.ykey], sigma_p = H.clean(Sc.sigma_p),
                              sigma_w = H.clean(Sc.sigma_w), sigma_w_se = H.clean(Sc.sigma_w_se),
                              sigma_p_se = H.clean(Sc.sigma_p_se), pdf_peak = H.clean(a.peak),
                              pdf_peak_se = H.clean(a.peak_se), ["pdf_peak_" .. ca:lower()] = H.clean(c1.peak),
                              ["pdf_peak_" .. cb:lower()] = H.clean(c2.peak), d2min_mean = H.clean(a.mean),
                              d2min_mean_se = H.clean(a.mean_se), substeps = Sc.substeps, steps = Sc.steps,
                              replicas = Sc.replicas }
  end
  R:put("phase/mu", o.mu, "um/s^0.5")
  R:put("phase/mask", o.mask, "1")
  R:put("phase/sigma_p", Ms, "Pa"); R:put("phase/sigma_p_se", Mse, "Pa")
  R:put("phase/pdf_peak", Mp, "1/um^2"); R:put("phase/pdf_peak_se", Mpe, "1/um^2")
  H.phase_file(o.file, { x = o.mu, y = o.mu, xname = o.xname, yname = o.yname, mask = o.mask, replicas = o.replicas,
    fields = { { name = "sigma_p", mean = Ms, se = Mse, unit = "Pa" }, { name = "pdf_peak", mean = Mp, se = Mpe, unit = "1/um^2" } } })
  S.trend_phase = {}
  for j, yv in ipairs(o.mu) do
    local x, y1, s1, y2, s2 = {}, {}, {}, {}, {}
    for _, g in ipairs(o.grid) do
      if g.j == j then
        x[#x + 1], y1[#y1 + 1], s1[#s1 + 1] = g[o.xkey], g.S.sigma_p, g.S.sigma_p_se
        y2[#y2 + 1], s2[#s2 + 1] = g.S.classes.all.peak, g.S.classes.all.peak_se
      end
    end
    if #x >= 2 then
      local a1, a1e = H.slope(x, y1, s1)
      local a2, a2e = H.slope(x, y2, s2)
      say("fixed %s = %.4f (%d points): d sigma_P/d %s = %s Pa/(um/s^0.5), d peak/d %s = %s", o.yname, yv, #x, o.xname,
          H.pm(a1, a1e), o.xname, H.pm(a2, a2e))
      S.trend_phase[#S.trend_phase + 1] = { [o.ykey] = yv, points = #x, dsigma_p = H.clean(a1), dsigma_p_se = H.clean(a1e),
                                            dpeak = H.clean(a2), dpeak_se = H.clean(a2e) }
    end
  end
end

--- the phase grids also in tsim.phase_diagram's layout (/tsim/phase/<field>/{x, y, mean,
-- se, n}, axis names under /parameters/phase/<field>/), so scripts/plot_phase.py draws
-- them: OUT/<name>_phase.h5.  fields = { {name, mean = M[j][i], se = M[j][i], unit} },
-- mask[j][i] = 0 marks a grid point not run (n = 0: left blank).
function H.phase_file(path, o)
  local f <close> = tsim.h5.create{ path = path, overwrite = true }
  f:param("tsim_version", tostring(tsim.version))
  for _, fd in ipairs(o.fields) do
    local n = {}
    for j, row in ipairs(o.mask) do
      n[j] = {}
      for i, m in ipairs(row) do n[j][i] = m > 0 and o.replicas or 0 end
    end
    local b = "/tsim/phase/" .. fd.name
    f:param("phase/" .. fd.name .. "/field", fd.name)
    f:param("phase/" .. fd.name .. "/x", o.xname)
    f:param("phase/" .. fd.name .. "/y", o.yname)
    f:dataset(b .. "/x", "um/s^0.5", o.x)
    f:dataset(b .. "/y", "um/s^0.5", o.y)
    f:dataset(b .. "/mean", fd.unit, fd.mean)
    f:dataset(b .. "/se", fd.unit, fd.se)
    f:dataset(b .. "/n", "1", n)
  end
  f:close{ complete = true }
  return path
end

--- sub-steps over every run of a family -> R.summary.substeps, printed
function H.substep_report(R, say, runs, preps)
  local tsub, tsteps, smax = 0, 0, 0
  for _, list in pairs(runs) do for _, r in ipairs(list) do
    if not r.aliased then
      tsub, tsteps = tsub + r.substeps, tsteps + r.steps
      smax = math.max(smax, r.max_stability)
    end
  end end
  R.summary.substeps = { extra = tsub, steps = tsteps, per_step = tsub / tsteps, max_stability = smax }
  say("\nshear steps %d, extra sub-steps %d (%.2f per step), largest stability number %.2f (limit 1.8)",
      tsteps, tsub, tsub / tsteps, smax)
  local w, cached = H.prep_report(preps)
  R.summary.prep = { wall = w, cached = cached, replicas = #preps }
  say("preparation: %d replicas, %d read from the cache, %.1f s", #preps, cached, w)
end

--- a plain-text report: printed and written to OUT/<name>_summary.txt
function H.reporter(path)
  local f = assert(io.open(path, "w"))
  local function say(fmt, ...)
    local s = select("#", ...) > 0 and fmt:format(...) or fmt
    print(s); f:write(s, "\n"); f:flush()
  end
  return say, f
end

--- sum of the replicas' preparation walls and how many came from the cache
function H.prep_report(preps)
  local w, cached = 0, 0
  for _, p in ipairs(preps) do w = w + p.wall; cached = cached + p.cached end
  return w, cached
end

return H
