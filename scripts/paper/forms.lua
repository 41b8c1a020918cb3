-- Figure family 3 — functional forms of P(D²min) (paper Fig. FunctionalForms a–d and
-- Appendix Fig. D2minDist a–f).
--
--   GMM (K = 2, on ln D²min) fits of P(D²min) over γ (D²min(0, Δt) vs the unstrained state,
--   γ̇ = 1e-5) and over µ (γ = 0.2, Δt = 100 s);
--   P(x_NA) with stretched-exponential fits A exp(−B|x|^α) over E, φ, µ (γ = 0.2,
--   Δt = 100 s, γ̇ = 1e-5) and over γ̇ (Δt = 500 s, as the paper's caption says);
--   the two limiting forms of P(D²min): C1 x^{N_g/2−1} below the peak and
--   C2 exp(−D x^{α/2}) in the tail, with α taken from P(x_NA) of the same run.
--
-- Fit ranges (stated because the paper does not): P(x_NA) from a 41-bin linear histogram
-- over ±(99.9 % quantile of |x_NA|), fitted in log space (empty bins dropped);
-- P(D²min) from a 40-bin linear histogram over [0, 99.5 % quantile]; the small-x form
-- on bins below 0.6 × the histogram peak position, the tail form on bins above 2 × it.
-- N_g is fitted free on the reference scene (φ = 0.77, µ = 0.045, E = E0, γ̇ = 1e-5) and
-- then held at that value for every other scene, as the paper holds it constant.
--
-- Usage: tsim scripts/paper/forms.lua [--quick|--medium|--full] [--out DIR] [--workers K]
-- Writes DIR/forms.h5, DIR/forms.json and DIR/forms_*.png.
local here = (arg and arg[0] or ""):match("^(.*)/[^/]*$") or "."
package.path = here .. "/?.lua;" .. package.path
local C = require "common"
local E = require "estimators"
local opt = C.args(arg, "forms")
local R = C.results("forms", opt)
local S = R.summary

local M = C.pick(opt, {
  quick = { scene = { n = 200, age_time = 5e3 }, replicas = 2, Es = { 0.5, 1, 2 }, phis = { 0.72, 0.77 },
            mus = { 0.02, 0.045, 0.07 }, rates = { 1e-4, 1e-5 }, gstrains = { 0.05, 0.1, 0.2 }, gmax = 0.2,
            alpha_lags = { 100, 500, 1000, 2000 } },
  medium = { scene = {}, replicas = 2, Es = { 0.25, 0.5, 1, 2, 4 }, phis = { 0.70, 0.73, 0.75, 0.77 },
             mus = { 0.02, 0.03, 0.045, 0.06, 0.08 }, rates = { 1e-4, 3e-5, 1e-5, 3e-6, 1e-6 },
             gstrains = { 0.05, 0.1, 0.2, 0.3, 0.5 }, gmax = 0.5 },
  full = { scene = {}, replicas = 6, Es = { 0.25, 0.5, 1, 2, 4 }, phis = { 0.70, 0.73, 0.75, 0.77 },
           mus = { 0.02, 0.03, 0.045, 0.06, 0.08 }, rates = { 1e-4, 3e-5, 1e-5, 3e-6, 1e-6 },
           gstrains = { 0.05, 0.1, 0.2, 0.3, 0.5 }, gmax = 0.5 },
})
-- issue 20: α of P(x_NA) at several lags (the paper's 100 s and 500 s, and 1000, 2000 s),
-- maximum likelihood beside the histogram fit, for the scenes at γ̇ = 1e-5
M.alpha_lags = M.alpha_lags or { 100, 500, 1000, 2000, 10000 }
local G, LAG, LAG_RATE, BASE_RATE = 0.2, 100, 500, 1e-5
S.settings = { replicas = M.replicas, strain = G, lag = LAG, lag_rate_series = LAG_RATE, rate = BASE_RATE,
               n = M.scene.n or C.defaults.n, Es_over_E0 = M.Es, phis = M.phis, mus = M.mus, rates = M.rates,
               gmm_strains = M.gstrains, gmm = "K = 2 on ln D2min (tsim.fit.gmm, 10 starts)", alpha_lags = M.alpha_lags,
               alpha_ml = "generalized normal, maximum likelihood (estimators.gennorm_mle); error = sem over replicas",
               tail_free = "exponent k of C exp(-D x^k) fitted free over D2min >= 2 x peak position (estimators.tail_exponent)" }

local function near(a, b) return math.abs(a - b) <= 1e-9 * math.max(1, math.abs(b)) end

-- ------------------------------------------------------------------ one scene, R replicas
-- returns { xna = pooled x_NA (Δt = lag), d2 = pooled D²min (Δt = lag), d2_500, xna_500,
--           g = { [j] = pooled D²min(0, Δt) at gstrains[j] } (only if with_gamma) }
local function scene_run(scene, rate, with_gamma)
  local gmax = with_gamma and M.gmax or G
  local res = C.ensemble{ replicas = M.replicas, seed = 1, run = function(seed, i)
    local t = C.prepare(C.merge(M.scene, C.merge(scene, { seed = seed })))
    local o100 = tsim.observe.d2min{ strains = { G }, lag = LAG, keep = false }
    local o500 = tsim.observe.d2min{ strains = { G }, lag = LAG_RATE, keep = false }
    local obs = { o100, o500 }
    local olag = {}
    for j, lag in ipairs(M.alpha_lags) do
      if lag * rate <= G + 1e-12 then
        olag[j] = tsim.observe.d2min{ strains = { G }, lag = lag, keep = false }
        obs[#obs + 1] = olag[j]
      end
    end
    local og
    if with_gamma then
      og = tsim.observe.d2min{ strains = M.gstrains, keep = false }
      obs[#obs + 1] = og
    end
    t:shear{ rate = rate, strain = gmax, every = 0.01, observers = obs }
    local a, b = o100.results[1], o500.results[1]
    local out = { xna = a.na_x, d2 = a.values, xna_500 = b.na_x, d2_500 = b.values, nn = {}, lags = {} }
    for j in pairs(olag) do out.lags[j] = olag[j].results[1].na_x end
    local s = 0
    for _, v in ipairs(a.neighbours) do s = s + v end
    out.nn = s / #a.neighbours
    if og then
      out.g = {}
      for j, d in ipairs(og.results) do out.g[j] = d.values end
    end
    t:close()
    return out
  end }
  local pooled = { xna = {}, d2 = {}, xna_500 = {}, d2_500 = {}, g = {}, nn = {} }
  for _, r in ipairs(res) do
    for _, k in ipairs{ "xna", "d2", "xna_500", "d2_500" } do for _, v in ipairs(r[k]) do table.insert(pooled[k], v) end end
    pooled.nn[#pooled.nn + 1] = r.nn
    if r.g then for j, l in ipairs(r.g) do pooled.g[j] = pooled.g[j] or {}; for _, v in ipairs(l) do table.insert(pooled.g[j], v) end end end
  end
  pooled.nn = C.mean(pooled.nn)
  pooled.lags = {}
  for j in ipairs(M.alpha_lags) do
    local per = {}
    for i, r in ipairs(res) do per[i] = r.lags[j] end
    if #per == #res then pooled.lags[j] = per end
  end
  return pooled
end

local function quantile(v, q)
  local s = {}
  for i, x in ipairs(v) do s[i] = x end
  table.sort(s)
  return s[math.max(1, math.min(#s, math.floor(q * #s + 0.5)))]
end

-- P(x_NA) with the stretched exponential
local function fit_xna(xna, g)
  local a = {}
  for i, x in ipairs(xna) do a[i] = math.abs(x) end
  local w = quantile(a, 0.999)
  local h = C.hist(xna, { bins = 41, min = -w, max = w })
  local ok, f = pcall(tsim.fit.stretched_exp, { x = h.x, p = h.p, log = true, drop_zeros = true })
  R:put(g .. "xna/x", h.x, "um"); R:put(g .. "xna/p", h.p, "1/um")
  if ok then
    R:put(g .. "xna/A", f.A, "1/um"); R:put(g .. "xna/B", f.B, "um^-alpha"); R:put(g .. "xna/alpha", f.alpha, "1")
    R:put(g .. "xna/alpha_se", f.se.alpha, "1")
    return { A = f.A, B = f.B, alpha = f.alpha, alpha_se = f.se.alpha, r2 = f.r2 }
  end
  return { error = tostring(f) }
end

-- P(D²min) with the GMM and the two limiting forms (α from P(x_NA); N_g fixed if given)
local function fit_d2(d2, g, alpha, Ng)
  local v = {}
  for _, x in ipairs(d2) do if x > 0 then v[#v + 1] = x end end
  local top = quantile(v, 0.995)
  local h = C.hist(v, { bins = 40, min = 0, max = top })
  local out = { mean = C.mean(v), peak = h.peak, peak_at = h.peak_at, n = #v }
  R:put(g .. "d2/x", h.x, "um^2"); R:put(g .. "d2/p", h.p, "um^-2")
  R:put(g .. "d2/mean", out.mean, "um^2"); R:put(g .. "d2/peak", h.peak, "um^-2")
  local hl = C.hist(v, { bins = 40, log = true })
  R:put(g .. "d2/xl", hl.x, "um^2"); R:put(g .. "d2/pl", hl.p, "um^-2")
  local okg, gm = pcall(tsim.fit.gmm, { data = v, k = 2, log = true, seed = 1 })
  if okg then
    local xs, ds = C.logspace(math.max(quantile(v, 0.001) / 3, 1e-4), top * 3, 150), {}
    for i, x in ipairs(xs) do ds[i] = gm.density(x) end
    R:put(g .. "gmm/x", xs, "um^2"); R:put(g .. "gmm/p", ds, "um^-2")
    out.gmm = { weights = gm.weights, means_ln = gm.means, sds_ln = gm.sds, bic = gm.bic }
  end
  local xp = h.peak_at
  local oks, fs = pcall(tsim.fit.d2min_small, { x = h.x, p = h.p, xmax = 0.6 * xp, Ng = Ng, log = true, drop_zeros = true })
  if oks then
    out.small = { C1 = fs.C1, Ng = fs.Ng, Ng_se = fs.se.Ng, r2 = fs.r2, xmax = 0.6 * xp }
    R:put(g .. "small/C1", fs.C1, "1"); R:put(g .. "small/Ng", fs.Ng, "1"); R:put(g .. "small/xmax", 0.6 * xp, "um^2")
  else
    out.small = { error = tostring(fs) }
  end
  -- the tail exponent fitted free (issue 20), to set against α/2: maximum likelihood of
  -- the truncated form over [2 × peak position, 99.5 % quantile], and the histogram fit
  local okt, ft = pcall(E.tail_exponent_ml, v, 2 * xp, { xmax = top })
  local okh, fh = pcall(E.tail_exponent, v, 2 * xp, { xmax = top, bins = 15 })
  out.tail_free = { xmin = 2 * xp, alpha_half = alpha and alpha / 2 }
  if okt then
    out.tail_free.k, out.tail_free.k_se, out.tail_free.n, out.tail_free.at_bound = ft.k, ft.k_se, ft.n, ft.at_bound
    R:put(g .. "tail_free/k", ft.k, "1"); R:put(g .. "tail_free/k_se", C.finite(ft.k_se) and ft.k_se or 0, "1")
  else
    out.tail_free.error = tostring(ft)
  end
  if okh then out.tail_free.k_hist, out.tail_free.k_hist_se = fh.k, fh.k_se end
  if alpha and C.finite(alpha) then
    local okl, fl = pcall(tsim.fit.d2min_large, { x = h.x, p = h.p, xmin = 2 * xp, alpha = alpha, log = true, drop_zeros = true })
    if okl then
      out.large = { C2 = fl.C2, D = fl.D, alpha = alpha, r2 = fl.r2, xmin = 2 * xp }
      R:put(g .. "large/C2", fl.C2, "um^-2"); R:put(g .. "large/D", fl.D, "1"); R:put(g .. "large/alpha", alpha, "1")
      R:put(g .. "large/xmin", 2 * xp, "um^2")
    else
      out.large = { error = tostring(fl) }
    end
  end
  return out
end

-- α of P(x_NA) at every lag of M.alpha_lags: maximum likelihood (pooled, and the mean ±
-- sem of the per-replica values: the honest error, cells of one replica being correlated)
-- beside the log-space histogram fit of fit_xna
local function alpha_lags(p, g)
  local rows = {}
  for j, lag in ipairs(M.alpha_lags) do
    local per = p.lags and p.lags[j]
    if per then
      local pool = C.pool(per)
      local ml = E.gennorm_mle(pool)
      local reps = {}
      for i, l in ipairs(per) do reps[i] = E.gennorm_mle(l).alpha end
      local rm, _, rse = C.stats(reps)
      local gl = ("%slag/%d/"):format(g, j)
      local fh = fit_xna(pool, gl)
      R:put(gl .. "lag", lag, "s"); R:put(gl .. "alpha_ml", ml.alpha, "1")
      R:put(gl .. "alpha_ml_rep_mean", rm, "1")
      if C.finite(rse) then R:put(gl .. "alpha_ml_rep_se", rse, "1") end
      rows[#rows + 1] = { lag = lag, alpha_ml = ml.alpha, alpha_ml_iid_se = ml.alpha_se, alpha_ml_rep_mean = rm,
                          alpha_ml_rep_se = rse, alpha_hist = fh.alpha, alpha_hist_se = fh.alpha_se, n = #pool }
      C.log("  %s lag %g s: alpha ML %s (replicas %s ± %s), histogram fit %s ± %s", g, lag, C.fmt(ml.alpha, 3),
            C.fmt(rm, 3), C.fmt(rse, 2), C.fmt(fh.alpha, 3), C.fmt(fh.alpha_se, 2))
    end
  end
  return rows
end

-- ------------------------------------------------------------------ the scenes
local t0 = tsim.clock()
S.series = {}
local base = scene_run({}, BASE_RATE, true)
-- N_g from the reference scene (free), then held
local xb = fit_xna(base.xna, "base/")
local fb = fit_d2(base.d2, "base/", xb.alpha, nil)
local NG = fb.small and fb.small.Ng
S.reference = { xna = xb, d2 = fb, mean_neighbours = base.nn, Ng_fixed = NG, alpha_lags = alpha_lags(base, "base/") }
C.log("reference: alpha = %s ± %s, Ng (free) = %s, mean neighbour count %.2f, <D2min> = %s µm²",
      C.fmt(xb.alpha), C.fmt(xb.alpha_se, 2), C.fmt(NG), base.nn, C.fmt(fb.mean))
if not (NG and C.finite(NG) and NG > 0) then NG = nil end

-- GMM over γ (D²min(0, Δt) vs the unstrained state)
S.gamma = {}
for j, gam in ipairs(M.gstrains) do
  local g = ("gamma/%d/"):format(j)
  R:put(g .. "strain", gam, "1")
  local f = fit_d2(base.g[j], g, nil, NG)
  S.gamma[j] = { strain = gam, mean = f.mean, peak = f.peak, gmm = f.gmm }
  C.log("gamma %.2f: <D2min(0,dt)> = %s µm², GMM weights %s", gam, C.fmt(f.mean), f.gmm and C.json(f.gmm.weights) or "-")
end
R:put("ngamma", #M.gstrains, "1")

local function series(name, values, make_scene, rate_of, lagkey)
  local out = {}
  for j, v in ipairs(values) do
    local scene, rate = make_scene(v), rate_of(v)
    local isbase = near(rate, BASE_RATE) and (scene.E == nil or near(scene.E, C.E0)) and
                   (scene.phi == nil or near(scene.phi, 0.77)) and (scene.mu == nil or near(scene.mu, 0.045))
    local p = (isbase and base) or scene_run(scene, rate, false)
    local g = ("%s/%d/"):format(name, j)
    R:put(g .. "value", v, "1")
    local xna = lagkey and p.xna_500 or p.xna
    local d2 = lagkey and p.d2_500 or p.d2
    local fx = fit_xna(xna, g)
    local fd = fit_d2(d2, g, fx.alpha, NG)
    local lags = (not lagkey) and alpha_lags(p, g) or nil
    local ml = E.gennorm_mle(xna)
    out[j] = { value = v, alpha_lags = lags, alpha_ml = ml.alpha, tail_free = fd.tail_free, alpha = fx.alpha, alpha_se = fx.alpha_se, xna_r2 = fx.r2, d2_mean = fd.mean, d2_peak = fd.peak,
               d2_peak_at = fd.peak_at, gmm = fd.gmm, small = fd.small, large = fd.large }
    C.log("%s = %g: alpha ML %s; D2min tail exponent free %s ± %s (alpha/2 = %s)", name, v, C.fmt(ml.alpha, 3),
          fd.tail_free.k and C.fmt(fd.tail_free.k, 3) or "-", fd.tail_free.k_se and C.fmt(fd.tail_free.k_se, 2) or "-",
          C.fmt((fx.alpha or 0 / 0) / 2, 3))
    C.log("%s = %g: alpha = %s ± %s, <D2min> = %s µm², peak P = %s /µm² at %s µm², tail D = %s", name, v,
          C.fmt(fx.alpha, 3), C.fmt(fx.alpha_se, 2), C.fmt(fd.mean), C.fmt(fd.peak), C.fmt(fd.peak_at, 3),
          fd.large and C.fmt(fd.large.D) or "-")
  end
  R:put("n" .. name, #values, "1")
  S.series[name] = out
end

series("E", M.Es, function(v) return { E = v * C.E0 } end, function() return BASE_RATE end)
series("phi", M.phis, function(v) return { phi = v } end, function() return BASE_RATE end)
series("mu", M.mus, function(v) return { mu = v } end, function() return BASE_RATE end)
series("rate", M.rates, function() return {} end, function(v) return v end, true)
S.time_s = tsim.clock() - t0

-- the paper's α range, for the table
local amin, amax = math.huge, -math.huge
for _, name in ipairs{ "E", "phi", "mu", "rate" } do
  local lo, hi = math.huge, -math.huge
  for _, e in ipairs(S.series[name]) do
    if C.finite(e.alpha) then lo, hi = math.min(lo, e.alpha), math.max(hi, e.alpha) end
  end
  S.series[name .. "_alpha_range"] = { lo, hi }
  amin, amax = math.min(amin, lo), math.max(amax, hi)
end
S.alpha_range = { amin, amax }
C.log("alpha over all series: %.3f … %.3f", amin, amax)

R:write()
C.plot(opt, "plot_forms.py")
C.log("forms done")
