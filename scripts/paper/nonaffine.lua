-- Figure family 2 — non-affine displacements of the uniform tissue (paper Fig. D2minProps a–i).
--
--   (a–c) D²min(t, Δt) maps in an xy slab at γ = 0.2 for three Δt (γ̇ = 1e-5)
--   (d)   ⟨D²min(0, Δt)⟩(γ) against the unstrained state for γ̇ = 1e-4 … 1e-6, with line
--         fits after the plateau for the fastest and slowest rate
--   (e,f) Q(γ) (D_c² = 20 µm²) and χ4(γ) = N(⟨Q²⟩ − ⟨Q⟩²) over the ensemble of replicas
--   (g)   the strain at the χ4 maximum and at the stress peak vs γ̇, and against each other
--   (h,i) P(D²min) at five strains (γ̇ = 1e-5) and the collapse of P(D²min/⟨D²min⟩) with a
--         two-component GMM of ln(D²min/⟨D²min⟩)
--
-- Usage: tsim scripts/paper/nonaffine.lua [--quick|--medium|--full] [--out DIR] [--workers K]
-- Writes DIR/nonaffine.h5, DIR/nonaffine.json and DIR/nonaffine_*.png.
local here = (arg and arg[0] or ""):match("^(.*)/[^/]*$") or "."
package.path = here .. "/?.lua;" .. package.path
local C = require "common"
local E = require "estimators"
local opt = C.args(arg, "nonaffine")
local R = C.results("nonaffine", opt)
local S = R.summary

local M = C.pick(opt, {
  quick = { scene = { n = 200, age_time = 5e3 }, replicas = 4, rates = { 1e-4, 3e-5, 1e-5 },
            strain = 0.3, strain_fast = { 0.4, 0.3, 0.3 }, dstrain = 0.02, lags = { 100, 1000, 5000 }, map_rate = 1e-5, map_strain = 0.2 },
  medium = { scene = {}, replicas = 4, rates = { 1e-4, 3e-5, 1e-5, 3e-6, 1e-6 },
             strain = 0.5, strain_fast = { 1.0, 1.0, 0.5, 0.5, 0.5 }, dstrain = 0.01, lags = { 100, 1000, 10000 }, map_rate = 1e-5, map_strain = 0.2 },
  full = { scene = {}, replicas = 16, rates = { 1e-4, 3e-5, 1e-5, 3e-6, 1e-6 },
           strain = 0.5, strain_fast = { 1.0, 1.0, 0.5, 0.5, 0.5 }, dstrain = 0.01, lags = { 100, 1000, 10000 }, map_rate = 1e-5, map_strain = 0.2 },
})
local DC2 = 20          -- µm², the paper's D_c²
-- issue 20: χ4 also at other cut-offs; P(D²min) over rates at γ = 0.2 with a fixed lag
-- (the paper's Δt = 500 s) and with a fixed strain window Δγ (lag = Δγ/γ̇), beside the
-- γ = 0 reference
local DC2S = { 10, 20, 40 }
local RATE_STRAIN, RATE_LAG, RATE_DGAMMA = 0.2, 500, 0.005
local PD_STRAINS = { 0.05, 0.1, 0.2, 0.3, 0.5 }
local PD_RATE = 1e-5
for i = #PD_STRAINS, 1, -1 do if PD_STRAINS[i] > M.strain + 1e-9 then table.remove(PD_STRAINS, i) end end
-- strain grid of rate k: every dstrain up to strain_fast[k] (the fast rates run further,
-- to reach their χ4 maximum), plus the P(D²min) strains
local function grid(smax)
  local g = C.range(M.dstrain, smax, M.dstrain)
  for _, x0 in ipairs(PD_STRAINS) do
    local have = false
    for _, x in ipairs(g) do if math.abs(x - x0) < 1e-9 then have = true end end
    if not have and x0 <= smax + 1e-9 then g[#g + 1] = x0 end
  end
  table.sort(g)
  return g
end
local grids = {}
for k = 1, #M.rates do grids[k] = grid(M.strain_fast[k] or M.strain) end
S.settings = { replicas = M.replicas, rates = M.rates, strain = M.strain_fast, dstrain = M.dstrain, lags = M.lags,
               Dc2 = DC2, pd_strains = PD_STRAINS, pd_rate = PD_RATE, n = M.scene.n or C.defaults.n,
               reference = "D2min(0, dt): against the unstrained configuration at the start of the shear" }

local function every_for(rate) return rate >= 1e-5 and 0.005 or 0.002 end
local function near(a, b) return math.abs(a - b) < 1e-9 end

-- χ4(γ) of rate k and cut-off c over the replicas in pick (population variance, as above)
local function chi4_curve(res, k, c, pick, nm)
  local out = {}
  for m = 1, nm do
    local q1, q2, nn = 0, 0, 0
    for _, i in ipairs(pick) do
      local q = res[i].rates[k].Qd[c][m]
      q1, q2, nn = q1 + q, q2 + q * q, nn + res[i].rates[k].nd[c][m]
    end
    q1, q2, nn = q1 / #pick, q2 / #pick, nn / #pick
    out[m] = nn * (q2 - q1 * q1)
  end
  return out
end

-- the χ4 peak of rate k at every cut-off, two estimators with bootstrap errors over
-- replicas (200 resamples): the raw maximum, and the vertex of a least-squares parabola
-- through the maximum and two points either side (estimators.local_peak; it falls back to
-- the raw maximum when the maximum sits at the end of the strain grid). A resample with
-- repeated replicas has a smaller spread, so the bootstrap is read for errors, not bias.
local function chi4_peaks(res, k, strains)
  local rows = {}
  local all = {}
  for i = 1, #res do all[i] = i end
  for c, dc in ipairs(DC2S) do
    local function est(pick)
      local y = chi4_curve(res, k, c, pick, #strains)
      local lp = E.local_peak(strains, y, { half = 2 })
      return { lp.raw_y, lp.raw_x, lp.y, lp.x, lp.fallback }
    end
    local e0 = est(all)
    local bs = E.bootstrap(#res, 200, 900 + 10 * k + c, est)
    local col = function(j) local v = {} for b, r in ipairs(bs) do v[b] = r[j] end return v end
    rows[c] = { Dc2 = dc, raw = e0[1], raw_se = E.sd(col(1)), raw_strain = e0[2], raw_strain_se = E.sd(col(2)),
                fit = e0[3], fit_se = E.sd(col(3)), fit_strain = e0[4], fit_strain_se = E.sd(col(4)),
                parabola_fallback = e0[5],
                curve = chi4_curve(res, k, c, all, #strains) }
  end
  return rows
end

-- P(D²min) of one rate at γ = 0.2 under one window: mean, histogram and KDE peak, p99/median
local function pd_stats(v)
  local w = {}
  for _, x in ipairs(v) do if x > 0 then w[#w + 1] = x end end
  table.sort(w)
  local q = function(f) return w[math.max(1, math.min(#w, math.floor(f * #w + 0.5)))] end
  local h = C.hist(w, { bins = 40, min = 0, max = q(0.995) })
  local kd = E.kde_mode(w, { reflect0 = true, hi = q(0.995) })
  return { n = #w, mean = C.mean(w), median = q(0.5), p99_over_median = q(0.99) / q(0.5), peak_hist = h.peak,
           peak_kde = kd.height, mode_kde = kd.mode, values = w }
end

-- ------------------------------------------------------------------ (d–i): ensemble over rates
local t0 = tsim.clock()
local res = C.ensemble{ replicas = M.replicas, seed = 1, run = function(seed, i)
  local t = C.prepare(C.merge(M.scene, { seed = seed }))
  local out = { rates = {} }
  for k, rate in ipairs(M.rates) do
    local u = t:clone()
    local obs = tsim.observe.d2min{ strains = grids[k], keep = false }
    local ofix = tsim.observe.d2min{ strains = { RATE_STRAIN }, lag = RATE_LAG, keep = false }
    local ostr = tsim.observe.d2min{ strains = { RATE_STRAIN }, lag = RATE_DGAMMA / rate, keep = false }
    local r = u:shear{ rate = rate, strain = M.strain_fast[k] or M.strain, every = every_for(rate),
                       observers = { obs, ofix, ostr } }
    local e = { strain = r.strain, stress = r.stress, mean = {}, Q = {}, nvalid = {}, cutoff = obs.results[1].cutoff,
                Qd = {}, nd = {} }
    for m, d in ipairs(obs.results) do
      e.mean[m] = d.mean
      local q, nu = tsim.analysis.overlap{ d2min = d.d2min, cutoff = DC2 }
      e.Q[m], e.nvalid[m] = q, nu
      for c, dc in ipairs(DC2S) do
        e.Qd[c] = e.Qd[c] or {}; e.nd[c] = e.nd[c] or {}
        e.Qd[c][m], e.nd[c][m] = tsim.analysis.overlap{ d2min = d.d2min, cutoff = dc }
      end
      if near(d.strain, RATE_STRAIN) then e.d2_ref = d.values end
    end
    e.d2_fix, e.d2_str = ofix.results[1].values, ostr.results[1].values
    if near(rate, PD_RATE) then
      e.pd = {}
      for m, d in ipairs(obs.results) do
        for j, g in ipairs(PD_STRAINS) do if near(d.strain, g) then e.pd[j] = d.values end end
      end
    end
    out.rates[k] = e
    u:close()
  end
  t:close()
  return out
end }
S.time_rates_s = tsim.clock() - t0
C.log("rate ensemble: %d replicas in %.1f s", #res, S.time_rates_s)

R:put("nrates", #M.rates, "1")
S.rates = {}
local pd_scaled = {}
local gchi, gsig, rr = {}, {}, {}
for k, rate in ipairs(M.rates) do
  local g = ("rate/%d/"):format(k)
  local strains = grids[k]
  local smax = strains[#strains]
  R:put(g .. "strains", strains, "1")
  -- ⟨D²min⟩(γ): mean over replicas of the per-replica mean, with its standard error
  local md, mse, Qm, chi = {}, {}, {}, {}
  for m = 1, #strains do
    local xs, qs, ns = {}, {}, {}
    for i, rep in ipairs(res) do
      xs[i] = rep.rates[k].mean[m]; qs[i] = rep.rates[k].Q[m]; ns[i] = rep.rates[k].nvalid[m]
    end
    local mu, _, se = C.stats(xs)
    md[m], mse[m] = mu, C.finite(se) and se or 0
    -- χ4 = N̄ (⟨Q²⟩ − ⟨Q⟩²), population variance over the M replicas (docs/analysis.md)
    local q1, q2 = 0, 0
    for _, q in ipairs(qs) do q1, q2 = q1 + q, q2 + q * q end
    q1, q2 = q1 / #qs, q2 / #qs
    Qm[m], chi[m] = q1, C.mean(ns) * (q2 - q1 * q1)
  end
  -- stress peak (for g)
  local curves = {}
  for i, rep in ipairs(res) do curves[i] = { strain = rep.rates[k].strain, stress = rep.rates[k].stress } end
  local pk = C.peak(curves, { window = 0.03, seed = 77 + k })
  -- χ4 maximum, with a bootstrap over replicas
  local function chi_peak(pick)
    local best, at = -math.huge, nil
    for m = 1, #strains do
      local q1, q2, nn = 0, 0, 0
      for _, i in ipairs(pick) do
        local q = res[i].rates[k].Q[m]
        q1, q2, nn = q1 + q, q2 + q * q, nn + res[i].rates[k].nvalid[m]
      end
      q1, q2, nn = q1 / #pick, q2 / #pick, nn / #pick
      local c = nn * (q2 - q1 * q1)
      if c > best then best, at = c, strains[m] end
    end
    return at, best
  end
  local all = {}
  for i = 1, #res do all[i] = i end
  local gmax, cmax = chi_peak(all)
  math.randomseed(500 + k)
  local bs = {}
  for b = 1, 200 do
    local pick = {}
    for i = 1, #res do pick[i] = math.random(#res) end
    bs[b] = chi_peak(pick)
  end
  local _, gmax_se = C.stats(bs)
  local c4 = chi4_peaks(res, k, strains)
  for c, row in ipairs(c4) do
    local gc = ("%schi4_dc/%d/"):format(g, c)
    R:put(gc .. "Dc2", row.Dc2, "um^2"); R:put(gc .. "chi4", row.curve, "1")
    R:put(gc .. "peak_raw", row.raw, "1"); R:put(gc .. "peak_fit", row.fit, "1")
    R:put(gc .. "strain_raw", row.raw_strain, "1"); R:put(gc .. "strain_fit", row.fit_strain, "1")
    if C.finite(row.raw_se) then
      R:put(gc .. "peak_raw_se", row.raw_se, "1"); R:put(gc .. "peak_fit_se", row.fit_se, "1")
    end
    row.curve = nil
    C.log("rate %.0e, Dc2 = %g: chi4 peak raw %s ± %s at γ = %s ± %s; parabola %s ± %s at γ = %s ± %s%s",
          rate, row.Dc2, C.fmt(row.raw, 3), C.fmt(row.raw_se, 2), C.fmt(row.raw_strain, 3), C.fmt(row.raw_strain_se, 2),
          C.fmt(row.fit, 3), C.fmt(row.fit_se, 2), C.fmt(row.fit_strain, 3), C.fmt(row.fit_strain_se, 2),
          row.parabola_fallback and " (maximum at the grid's end: no parabola)" or "")
  end
  -- P(D²min) at γ = 0.2: fixed lag, fixed strain window, γ = 0 reference (pooled over replicas)
  local pdw = {}
  for _, win in ipairs{ { "lag500", "d2_fix" }, { "dgamma", "d2_str" }, { "ref0", "d2_ref" } } do
    local lists = {}
    for i, rep in ipairs(res) do lists[i] = rep.rates[k][win[2]] end
    if #lists == #res then
      local st = pd_stats(C.pool(lists))
      local gw = ("%spd_window/%s/"):format(g, win[1])
      R:put(gw .. "mean", st.mean, "um^2"); R:put(gw .. "peak_hist", st.peak_hist, "um^-2")
      R:put(gw .. "peak_kde", st.peak_kde, "um^-2"); R:put(gw .. "p99_over_median", st.p99_over_median, "1")
      pdw[win[1]] = st
      C.log("rate %.0e, P(D2min) at γ = %.2f, %s: <D2min> %s µm², peak hist %s, KDE %s /µm², p99/median %s",
            rate, RATE_STRAIN, win[1], C.fmt(st.mean, 3), C.fmt(st.peak_hist, 3), C.fmt(st.peak_kde, 3),
            C.fmt(st.p99_over_median, 3))
    end
  end
  C.put_curve(R, g .. "stress", pk)
  R:put(g .. "rate", rate, "1/s")
  R:put(g .. "d2min_mean", md, "um^2"); R:put(g .. "d2min_se", mse, "um^2")
  R:put(g .. "Q", Qm, "1"); R:put(g .. "chi4", chi, "1")
  R:put(g .. "chi4_max", cmax, "1"); R:put(g .. "strain_chi4_max", gmax, "1")
  R:put(g .. "strain_chi4_max_se", C.finite(gmax_se) and gmax_se or 0, "1")
  -- linear growth after the plateau: line over γ ≥ 0.5 γ_max
  local lx, ly = {}, {}
  for m, gam in ipairs(strains) do if gam >= 0.5 * smax - 1e-9 then lx[#lx + 1], ly[#ly + 1] = gam, md[m] end end
  local lf = C.put_line(R, g .. "line", lx, ly, "um^2")
  S.rates[k] = { rate = rate, d2min_end = md[#md], d2min_end_se = mse[#mse],
                 strain_end = smax, chi4_max_at_end = near(gmax, smax),
                 Q_end = Qm[#Qm], chi4_max = cmax, strain_chi4_max = gmax, strain_chi4_max_se = gmax_se,
                 sigma_p = pk.sigma_p, sigma_p_se = pk.se, strain_p = pk.strain_p, strain_p_se = pk.strain_se,
                 line_slope = lf and lf.b or nil, d2min_cutoff_um = res[1].rates[k].cutoff, chi4_peaks = c4,
                 pd_window = {} }
  for key, st in pairs(pdw) do
    S.rates[k].pd_window[key] = { n = st.n, mean = st.mean, median = st.median, p99_over_median = st.p99_over_median,
                                  peak_hist = st.peak_hist, peak_kde = st.peak_kde, mode_kde = st.mode_kde }
    pd_scaled[key] = pd_scaled[key] or {}
    pd_scaled[key][k] = st
  end
  gchi[k], gsig[k], rr[k] = gmax, pk.strain_p, rate
  C.log("rate %.0e: <D2min>(γ=%.2f) = %s ± %s µm², Q = %.3f, chi4 max %.3g at γ = %s ± %s; stress peak %s Pa at γ = %s",
        rate, smax, C.fmt(md[#md]), C.fmt(mse[#mse], 2), Qm[#Qm], cmax, C.fmt(gmax, 3), C.fmt(gmax_se, 2),
        C.fmt(pk.sigma_p), C.fmt(pk.strain_p, 3))
end
-- (g) inset: γ at χ4 max against γ at the stress peak
R:put("peaks/rate", rr, "1/s"); R:put("peaks/strain_chi4", gchi, "1"); R:put("peaks/strain_sigma", gsig, "1")
do
  local lf = C.put_line(R, "peaks/line", gsig, gchi, "1")
  if lf then
    S.chi4_vs_sigma_line = C.fit_table(lf, { "a", "b" })
    C.log("strain(chi4 max) = %s + %s strain(sigma peak), r2 = %s", C.fmt(lf.a), C.fmt(lf.b), C.fmt(lf.r2, 3))
  end
  -- the same over the rates whose stress curve has a resolved overshoot (γ̇ ≥ 1e-5): at the
  -- slower rates the curve is flat within its noise and the peak strain is not defined
  local xs, ys = {}, {}
  for k, rate in ipairs(M.rates) do if rate >= 1e-5 * (1 - 1e-9) then xs[#xs + 1], ys[#ys + 1] = gsig[k], gchi[k] end end
  if #xs >= 3 then
    local lf2 = C.put_line(R, "peaks/line_fast", xs, ys, "1")
    if lf2 then
      S.chi4_vs_sigma_line_fast = C.fit_table(lf2, { "a", "b" })
      C.log("rates >= 1e-5: strain(chi4 max) = %s + %s strain(sigma peak), r2 = %s", C.fmt(lf2.a), C.fmt(lf2.b), C.fmt(lf2.r2, 3))
    end
  end
end

-- the collapse of P(D²min/⟨D²min⟩) over rates (issue 20), for each window at γ = 0.2:
-- the largest |CDF_rate − CDF_all| of the scaled values (a two-sample KS distance; for
-- scale the 95 % critical value of a sample of n against a much larger one is ~1.36/√n)
do
  S.collapse_rates = {}
  for key, per in pairs(pd_scaled) do
    local all, sc = {}, {}
    for k in ipairs(M.rates) do
      local st = per[k]
      if st then
        sc[k] = {}
        for i, x in ipairs(st.values) do sc[k][i] = x / st.mean; all[#all + 1] = x / st.mean end
        table.sort(sc[k])
      end
    end
    table.sort(all)
    local ks, crit = {}, {}
    for k in ipairs(M.rates) do
      local v = sc[k]
      local dmax, ia = 0, 1
      for i, x in ipairs(v or {}) do
        while ia <= #all and all[ia] <= x do ia = ia + 1 end
        dmax = math.max(dmax, math.abs(i / #v - (ia - 1) / #all))
      end
      ks[k], crit[k] = dmax, v and 1.36 / math.sqrt(#v) or 0 / 0
    end
    S.collapse_rates[key] = { ks = ks, ks_crit95_iid = crit,
                              note = "cells are correlated: the iid critical value is a lower bound" }
    R:put("collapse_rates/" .. key .. "/ks", ks, "1")
    C.log("collapse over rates (%s): KS %s (iid 95 %% level %s)", key, C.json(ks), C.json(crit))
  end
end

-- (h,i) P(D²min) at five strains and the scaled collapse with a GMM
do
  local kpd
  for k, rate in ipairs(M.rates) do if near(rate, PD_RATE) then kpd = k end end
  S.pd = { strains = PD_STRAINS, mean = {}, peak = {}, width_log = {} }
  local scaled = {}
  local lo, hi = math.huge, -math.huge
  local pooled = {}
  for j, gam in ipairs(PD_STRAINS) do
    local lists = {}
    for i, rep in ipairs(res) do lists[i] = rep.rates[kpd].pd[j] end
    pooled[j] = C.pool(lists)
    for _, v in ipairs(pooled[j]) do if v > 0 then lo, hi = math.min(lo, v), math.max(hi, v) end end
  end
  for j, gam in ipairs(PD_STRAINS) do
    local v = {}
    for _, x in ipairs(pooled[j]) do if x > 0 then v[#v + 1] = x end end
    local mu = C.mean(v)
    local h = C.hist(v, { bins = 40, log = true, min = lo, max = hi })
    local sc = {}
    for i, x in ipairs(v) do sc[i] = x / mu; scaled[#scaled + 1] = x / mu end
    local hs = C.hist(sc, { bins = 40, log = true })
    -- spread of ln D²min (a scale-free width)
    local lv = {}
    for i, x in ipairs(v) do lv[i] = math.log(x) end
    local _, sdl = C.stats(lv)
    local g = ("pd/%d/"):format(j)
    R:put(g .. "strain", gam, "1"); R:put(g .. "mean", mu, "um^2")
    R:put(g .. "x", h.x, "um^2"); R:put(g .. "p", h.p, "um^-2")
    R:put(g .. "xs", hs.x, "1"); R:put(g .. "ps", hs.p, "1")
    S.pd.mean[j], S.pd.peak[j], S.pd.width_log[j] = mu, h.peak, sdl
    C.log("P(D2min) at γ = %.2f: <D2min> = %s µm², peak density %s /µm², sd(ln D2min) = %.3f (%d values)",
          gam, C.fmt(mu), C.fmt(h.peak), sdl, #v)
  end
  R:put("npd", #PD_STRAINS, "1")
  local ok, gm = pcall(tsim.fit.gmm, { data = scaled, k = 2, log = true, seed = 1 })
  if ok then
    local xs = C.logspace(1e-3, 1e2, 200)
    local dens = {}
    for i, x in ipairs(xs) do dens[i] = gm.density(x) end
    R:put("gmm/x", xs, "1"); R:put("gmm/p", dens, "1")
    R:put("gmm/weights", gm.weights, "1"); R:put("gmm/means", gm.means, "1"); R:put("gmm/sds", gm.sds, "1")
    S.gmm_scaled = { weights = gm.weights, means_ln = gm.means, sds_ln = gm.sds, bic = gm.bic, n = gm.n }
    C.log("GMM of ln(D2min/<D2min>): weights %s, means %s, sds %s", C.json(gm.weights), C.json(gm.means), C.json(gm.sds))
    -- collapse quality: KS-like max |CDF_j − CDF_all| of the scaled data
    local ks = {}
    local allsorted = {}
    for i, x in ipairs(scaled) do allsorted[i] = x end
    table.sort(allsorted)
    for j = 1, #PD_STRAINS do
      local v = {}
      for _, x in ipairs(pooled[j]) do if x > 0 then v[#v + 1] = x end end
      local mu = C.mean(v)
      for i = 1, #v do v[i] = v[i] / mu end
      table.sort(v)
      local dmax, ia = 0, 1
      for i, x in ipairs(v) do
        while ia <= #allsorted and allsorted[ia] <= x do ia = ia + 1 end
        dmax = math.max(dmax, math.abs(i / #v - (ia - 1) / #allsorted))
      end
      ks[j] = dmax
    end
    S.collapse_ks = ks
    R:put("collapse_ks", ks, "1")
  else
    C.log("GMM failed: %s", tostring(gm))
  end
end

-- ------------------------------------------------------------------ (a–c): maps at γ = 0.2 for three Δt
local t1 = tsim.clock()
do
  local t = C.prepare(C.merge(M.scene, { seed = tsim.task_seed and tsim.task_seed(1, 1) or 1 }))
  local obs = {}
  for k, lag in ipairs(M.lags) do obs[k] = tsim.observe.d2min{ strains = { M.map_strain }, lag = lag, keep = false } end
  local pos
  local function grab(tt, s) if near(s.strain, M.map_strain) then pos = tt:positions() end end
  local r = t:shear{ rate = M.map_rate, strain = M.map_strain, every = 0.005, observers = { grab, table.unpack(obs) } }
  local L = t:box()
  local rad = t:radii()
  R:put("map/box", L, "um"); R:put("map/nlag", #M.lags, "1")
  S.maps = { strain = M.map_strain, rate = M.map_rate, lags = M.lags, mean = {} }
  for k, lag in ipairs(M.lags) do
    local d = obs[k].results[1]
    local x, y, z, rr2, dv = {}, {}, {}, {}, {}
    for i = 1, #pos do
      if d.valid[i] then
        x[#x + 1], y[#y + 1], z[#z + 1], rr2[#rr2 + 1], dv[#dv + 1] = pos[i].x, pos[i].y, pos[i].z, rad[i], d.d2min[i]
      end
    end
    local g = ("map/%d/"):format(k)
    R:put(g .. "lag", lag, "s"); R:put(g .. "x", x, "um"); R:put(g .. "y", y, "um"); R:put(g .. "z", z, "um")
    R:put(g .. "R", rr2, "um"); R:put(g .. "d2min", dv, "um^2")
    S.maps.mean[k] = d.mean
    C.log("map: γ = %.2f, Δt = %g s: <D2min> = %s µm² (cutoff %.2f µm)", M.map_strain, lag, C.fmt(d.mean), d.cutoff)
  end
  t:close()
end
S.time_maps_s = tsim.clock() - t1

R:write()
C.plot(opt, "plot_nonaffine.py")
C.log("nonaffine done")
