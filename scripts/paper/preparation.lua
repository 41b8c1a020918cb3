-- The glass preparation, measured (issue 11, item 2; docs/results/uniform.md,
-- "Preparation").  The paper's initial states are "equilibrated configurations close to
-- the glass state" (Methods), made by relaxing and then ageing the tissue without shear
-- (tsim.prepare; lua/prepare.lua).  A glass ages, so the waiting time t_w may matter.
-- This script measures its effect on the uniform scene (N = 1000, φ = 0.77, Σ = 8.5 %,
-- the defaults otherwise):
--   shear   σ_P, γ_P (C.peak: peak of the ensemble-mean curve, bootstrap errors) and
--           ⟨D²min⟩ at γ = 0.2, Δt = 100 s (mean ± sem over replicas), at γ̇ = 1e-5,
--           for each t_w;
--   noshear MSD and F_s(k = 2π/r_max) of the prepared tissue continuing without shear,
--           measured from t_w, for two t_w: ageing shows as slower dynamics after the
--           longer t_w.
--   tsim scripts/paper/preparation.lua [--quick | --full] [--out DIR] [--workers K]
--        [--radius R] [--eta-spread S] [--only shear,noshear]
-- Writes OUT/preparation.h5 and OUT/preparation.json.  Every t_w of a replica lies on
-- one trajectory: the tissue aged for 1e6 s passes through the states at 1e4 and 1e5 s
-- bitwise (counter-based noise), so t_w is compared with common random numbers.
local here = (arg and arg[0] or ""):match("^(.*)/[^/]*$") or "."
package.path = here .. "/?.lua;" .. package.path
local C = require "common"
local opt = C.args(arg, "preparation")
local R = C.results("preparation", opt)
local S = R.summary

local M = C.pick(opt, {
  quick = { n = 200, tws = { 1e3, 1e4 }, replicas = 2, strain = 0.25, noshear_tws = { 1e3, 1e4 }, tmax = 2e4,
            noshear_replicas = 1 },
  medium = { n = 1000, tws = { 1e4, 1e5, 1e6 }, replicas = 2, strain = 0.3, noshear_tws = { 1e4, 1e6 }, tmax = 2e5,
             noshear_replicas = 1 },
  full = { n = 1000, tws = { 1e4, 1e5, 1e6 }, replicas = 4, strain = 0.3, noshear_tws = { 1e4, 1e6 }, tmax = 1e6,
           noshear_replicas = 3 },
})
local rate, every, lag, d2_strain = 1e-5, 0.005, 100, 0.2
S.settings = { n = M.n, tws = M.tws, replicas = M.replicas, strain = M.strain, rate = rate, lag = lag,
               d2min_strain = d2_strain, noshear_tws = M.noshear_tws, tmax = M.tmax,
               radius = C.defaults.radius, eta_spread = C.defaults.eta_spread, phi = C.defaults.phi,
               polydispersity = C.defaults.polydispersity }
R:put("settings/radius", C.defaults.radius, "um")
R:put("settings/eta_spread", C.defaults.eta_spread, "1")

if C.want(opt, "shear") then
  local w0 = tsim.clock()
  local res = C.ensemble{ replicas = M.replicas, seed = 1, run = function(seed)
    local out = {}
    for k, tw in ipairs(M.tws) do
      local t = C.prepare{ n = M.n, seed = seed, age_time = tw }
      local e0, p0 = t:energy(), t:stress()
      local d = tsim.observe.d2min{ strains = { d2_strain }, lag = lag, keep = false }
      local r = t:shear{ rate = rate, strain = M.strain, dt = C.defaults.dt, every = every, observers = { d } }
      out[k] = { strain = r.strain, stress = r.stress, d2 = d.results[1].mean, energy = e0,
                 pressure = (p0.xx + p0.yy + p0.zz) / 3, substeps = r.stats.substeps }
      t:close()
    end
    return out
  end }
  S.shear = {}
  for k, tw in ipairs(M.tws) do
    local curves, d2, en, pr = {}, {}, {}, {}
    for i, rr in ipairs(res) do curves[i], d2[i], en[i], pr[i] = rr[k], rr[k].d2, rr[k].energy, rr[k].pressure end
    local pk = C.peak(curves, { window = 0.03, seed = 100 + k })
    local dm, _, dse = C.stats(d2)
    local em, _, ese = C.stats(en)
    local pm, _, pse = C.stats(pr)
    local g = ("shear/tw_%s/"):format(C.label(tw))
    C.put_curve(R, g .. "curve", pk)
    R:put(g .. "tw", tw, "s")
    R:put(g .. "d2min_mean", dm, "um^2"); R:put(g .. "d2min_sem", C.finite(dse) and dse or 0, "um^2")
    R:put(g .. "energy", em, "uN*um"); R:put(g .. "pressure", pm, "Pa")
    S.shear[k] = { tw = tw, sigma_p = pk.sigma_p, sigma_p_se = pk.se, strain_p = pk.strain_p, strain_p_se = pk.strain_se,
                   d2min = dm, d2min_se = dse, energy = em, energy_se = ese, pressure = pm, pressure_se = pse,
                   replicas = #res }
    C.log("t_w = %g s: sigma_P = %s ± %s Pa at strain %s ± %s; <D2min>(0.2, 100 s) = %s ± %s µm²; energy %s ± %s µN·µm; pressure %s Pa (%d replicas)",
          tw, C.fmt(pk.sigma_p), C.fmt(pk.se, 2), C.fmt(pk.strain_p, 3), C.fmt(pk.strain_se, 2), C.fmt(dm), C.fmt(dse, 2),
          C.fmt(em), C.fmt(ese, 2), C.fmt(pm), #res)
  end
  S.shear_wall = tsim.clock() - w0
end

-- MSD and F_s from t_w on, frames log-spaced in time (10 per decade)
local function noshear_run(tw, seed)
  local t = C.prepare{ n = M.n, seed = seed, age_time = tw }
  local dt = C.defaults.dt
  local rdf = tsim.analysis.rdf{ pos = t:positions(), box = t:box() }
  local frames, times = { t:unwrapped() }, { 0 }
  local nmax, done, k, last = math.floor(M.tmax / dt + 0.5), 0, 0, 0
  while true do
    local s = math.floor(10 ^ (k / 10) + 0.5)
    if s > nmax then break end
    if s > last then
      t:age{ steps = s - done, dt = dt }
      done, last = s, s
      frames[#frames + 1], times[#times + 1] = t:unwrapped(), s * dt
    end
    k = k + 1
  end
  if done < nmax then
    t:age{ steps = nmax - done, dt = dt }
    frames[#frames + 1], times[#times + 1] = t:unwrapped(), nmax * dt
  end
  local m = tsim.analysis.msd{ frames = frames, times = times }
  local f = tsim.analysis.isf{ frames = frames, times = times, r_max = rdf.r_max }
  t:close()
  return { t = m.t, msd = m.msd, fs = f.fs, k = f.k }
end

if C.want(opt, "noshear") then
  local w0 = tsim.clock()
  S.noshear = {}
  for j, tw in ipairs(M.noshear_tws) do
    local rs = C.ensemble{ replicas = M.noshear_replicas, seed = 1, run = function(seed) return noshear_run(tw, seed) end }
    local msd, fs = {}, {}
    for _, x in ipairs(rs) do
      for q, v in ipairs(x.msd) do msd[q] = (msd[q] or 0) + v / #rs end
      for q, v in ipairs(x.fs) do fs[q] = (fs[q] or 0) + v / #rs end
    end
    local ts = rs[1].t
    local tau = tsim.analysis.tau_alpha{ t = ts, fs = fs }
    local g = ("noshear/tw_%s/"):format(C.label(tw))
    R:put(g .. "t", ts, "s"); R:put(g .. "msd", msd, "um^2"); R:put(g .. "fs", fs, "1"); R:put(g .. "k", rs[1].k, "1/um")
    if tau then R:put(g .. "tau_alpha", tau, "s") end
    -- values at a few lag times (the nearest frame)
    local function at(tq)
      local best = 1
      for q = 1, #ts do if math.abs(math.log(ts[q] + 1e-9) - math.log(tq)) < math.abs(math.log(ts[best] + 1e-9) - math.log(tq)) then best = q end end
      return { t = ts[best], msd = msd[best], fs = fs[best] }
    end
    local marks = {}
    for _, tq in ipairs{ 1e3, 1e4, 1e5, 1e6 } do if tq <= M.tmax then marks[#marks + 1] = at(tq) end end
    S.noshear[j] = { tw = tw, tau_alpha = tau, k = rs[1].k, msd_end = msd[#msd], fs_end = fs[#fs], t_end = ts[#ts],
                     marks = marks, replicas = #rs }
    local txt = {}
    for _, mk in ipairs(marks) do txt[#txt + 1] = ("t = %g s: MSD %s µm², F_s %.3f"):format(mk.t, C.fmt(mk.msd, 3), mk.fs) end
    C.log("no shear from t_w = %g s (k = %.3f /µm, %d replicas): %s; tau_alpha = %s s",
          tw, rs[1].k, #rs, table.concat(txt, "; "), tau and C.fmt(tau, 3) or ("> " .. C.fmt(ts[#ts], 3)))
  end
  S.noshear_wall = tsim.clock() - w0
end

R:write()
