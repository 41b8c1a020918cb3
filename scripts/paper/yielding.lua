-- Figure family 1 — yielding of the uniform tissue (paper Fig. YieldingTrans a–j).
--
--   (a)   ensemble-mean stress–strain at φ = 0.77 for γ̇ = 1e-4 … 1e-7 s⁻¹
--   (b)   σ_P(φ, γ̇) for φ = 0.70 … 0.77 with Herschel–Bulkley fits (n = 0.4 fixed and n free);
--         inset σ_P⁰(φ) with a line
--   (c)   collapse σ_P/σ_P⁰ vs τ_c γ̇ against 1 + x^0.4
--   (d–f) σ_P linear in φ at fixed γ̇: P(γ̇), Q(γ̇), the collapse (σ_P − P)/Q vs φ
--   (g,h) stress–strain and σ_P for five+ µ at γ̇ = 8e-5; and (not in the paper) σ_P(γ̇) with
--         HB fits at φ = 0.77 for lower µ, to see whether σ_P⁰ > 0 appears with weaker noise
--   (i,j) stress–strain and σ_P for several E at several φ, fits a·E^β (β free and 3/4), at
--         γ̇ = 1e-5 (the figure) and 1e-4 (how β depends on the rate)
--
-- σ_P is the peak of the ensemble-mean curve after a centred moving average over
-- Δγ = 0.03 (C.peak); error bars are bootstrap standard deviations over replicas.
-- Usage: tsim scripts/paper/yielding.lua [--quick|--medium|--full] [--out DIR] [--workers K]
-- Writes DIR/yielding.h5, DIR/yielding.json and DIR/yielding_*.png.
local here = (arg and arg[0] or ""):match("^(.*)/[^/]*$") or "."
package.path = here .. "/?.lua;" .. package.path
local C = require "common"
local opt = C.args(arg, "yielding")
local R = C.results("yielding", opt)
local S = R.summary

-- ------------------------------------------------------------------ sizes per mode
local M = C.pick(opt, {
  quick = {
    scene = { n = 200, age_time = 5e3 }, replicas = 2, window = 0.03,
    rates = { 1e-4, 3e-5, 1e-5 }, strains = { 0.4, 0.3, 0.25 },
    slow = {}, phis = { 0.72, 0.77 },
    mus = { 0.02, 0.045, 0.08 }, mu_rate = 8e-5, mu_strain = 0.4, hb_mus = { 0.02 },
    Es = { 0.5, 1, 2 }, E_phis = { 0.77 }, E_rates = { 1e-4 }, E_strains = { 0.4 }, E_replicas = 2,
  },
  medium = {
    scene = {}, replicas = 2, window = 0.03,
    rates = { 1e-4, 3e-5, 1e-5, 3e-6, 1e-6 }, strains = { 0.6, 0.5, 0.5, 0.4, 0.3 },
    slow = { { rate = 1e-7, strain = 0.05 } }, phis = { 0.70, 0.73, 0.75, 0.77 },
    mus = { 0.01, 0.02, 0.03, 0.045, 0.06, 0.08 }, mu_rate = 8e-5, mu_strain = 0.5, hb_mus = { 0.02 },
    Es = { 0.25, 0.5, 1, 2, 4 }, E_phis = { 0.72, 0.77 }, E_rates = { 1e-5, 1e-4 }, E_strains = { 0.4, 0.5 }, E_replicas = 2,
  },
  full = {
    scene = {}, replicas = 8, window = 0.03,
    rates = { 1e-4, 3e-5, 1e-5, 3e-6, 1e-6 }, strains = { 0.6, 0.5, 0.5, 0.4, 0.3 },
    slow = { { rate = 1e-7, strain = 0.2 } }, phis = { 0.70, 0.72, 0.74, 0.75, 0.76, 0.77 },
    mus = { 0.01, 0.02, 0.03, 0.045, 0.06, 0.08 }, mu_rate = 8e-5, mu_strain = 0.5, hb_mus = { 0.01, 0.02 },
    Es = { 0.25, 0.5, 1, 2, 4 }, E_phis = { 0.72, 0.75, 0.77 }, E_rates = { 1e-5, 1e-4 }, E_strains = { 0.4, 0.5 }, E_replicas = 6,
  },
})
local function every_for(rate) return rate >= 1e-5 and 0.005 or 0.002 end
S.settings = { replicas = M.replicas, window = M.window, rates = M.rates, strains = M.strains,
               slow = M.slow, phis = M.phis, n = M.scene.n or C.defaults.n,
               age_time = M.scene.age_time or C.defaults.age_time,
               smoothing = "centred moving average over the given strain window of the ensemble-mean curve",
               error_bars = "bootstrap over replicas (200 resamples)" }

-- ------------------------------------------------------------------ (a)+(b): rates × φ
local t_b = tsim.clock()
-- issue 20: σ_P by a second definition, the mean (± sem) over replicas of each replica's
-- own peak, raw (no smoothing) and after the same moving average; picking the maximum of a
-- noisy curve is biased upward, and this bias does not fall with the rate
local function replica_peaks(curves, window)
  local raw, sm = {}, {}
  for i, c in ipairs(curves) do
    raw[i] = tsim.analysis.yield{ strain = c.strain, stress = c.stress, smooth = 1 }.sigma_p
    sm[i] = tsim.analysis.yield{ strain = c.strain, stress = c.stress, smooth = C.smooth_samples(c.strain, window) }.sigma_p
  end
  local mr, _, ser = C.stats(raw)
  local ms, _, ses = C.stats(sm)
  return { raw = mr, raw_se = ser, smooth = ms, smooth_se = ses }
end
local sigmaP = {}   -- sigmaP[j] = { phi, rates, sp, se, gp, gse }
for j, phi in ipairs(M.phis) do
  local rates, strains, every = {}, {}, {}
  for k, g in ipairs(M.rates) do rates[k], strains[k], every[k] = g, M.strains[k], every_for(g) end
  if phi == 0.77 then   -- the slowest rates only at φ = 0.77 (panel a), cut short in strain
    for _, s in ipairs(M.slow) do
      rates[#rates + 1], strains[#strains + 1], every[#every + 1] = s.rate, s.strain, 0.001
    end
  end
  local per = C.rate_ensemble{ scene = C.merge(M.scene, { phi = phi }), rates = rates, strains = strains,
                               every = every, replicas = M.replicas, seed = 1, window = M.window }
  local row = { phi = phi, rates = {}, sp = {}, se = {}, gp = {}, gse = {}, strain_end = {},
                sp_rep = {}, se_rep = {}, sp_rep_s = {}, se_rep_s = {} }
  for k, e in ipairs(per) do
    local pk = e.peak
    local rp = replica_peaks(e.curves, M.window)
    row.sp_rep[k], row.se_rep[k], row.sp_rep_s[k], row.se_rep_s[k] = rp.raw, rp.raw_se, rp.smooth, rp.smooth_se
    C.log("phi %.2f rate %.0e: mean of per-replica peaks %s ± %s Pa (raw), %s ± %s Pa (smoothed)", phi, e.rate,
          C.fmt(rp.raw), C.fmt(rp.raw_se, 2), C.fmt(rp.smooth), C.fmt(rp.smooth_se, 2))
    row.rates[k], row.sp[k], row.se[k], row.gp[k], row.gse[k] = e.rate, pk.sigma_p, pk.se, pk.strain_p, pk.strain_se
    row.strain_end[k] = strains[k]
    C.put_curve(R, ("phi/%d/rate/%d"):format(j, k), pk)
    R:put(("phi/%d/rate/%d/rate"):format(j, k), e.rate, "1/s")
    C.log("phi %.2f rate %.0e: sigma_P = %s ± %s Pa at strain %s ± %s (%d replicas, to strain %g)", phi, e.rate,
          C.fmt(pk.sigma_p), C.fmt(pk.se, 2), C.fmt(pk.strain_p, 3), C.fmt(pk.strain_se, 2), pk.n, strains[k])
  end
  R:put(("phi/%d/phi"):format(j), phi, "1")
  sigmaP[j] = row
end
S.time_rates_phi_s = tsim.clock() - t_b

-- HB fits per φ over the main rates (the cut-short 1e-7 point is shown, not fitted)
local hb04, hbfree = {}, {}
S.sigma_p = {}
for j, row in ipairs(sigmaP) do
  local nr = #M.rates
  local rates, sp, se = {}, {}, {}
  for k = 1, nr do rates[k], sp[k], se[k] = row.rates[k], row.sp[k], row.se[k] end
  local f4, e4 = C.hb(rates, sp, se, 0.4)
  local ff, ef = C.hb(rates, sp, se, nil)
  hb04[j], hbfree[j] = f4, ff
  -- the same fits on the mean of per-replica raw peaks (issue 20)
  local spr, ser = {}, {}
  for k = 1, nr do spr[k], ser[k] = row.sp_rep[k], row.se_rep[k] end
  local r4, re4 = C.hb(rates, spr, ser, 0.4)
  local rf, ref = C.hb(rates, spr, ser, nil)
  local gr = ("phi/%d/replica_peaks/"):format(j)
  R:put(gr .. "sigma_p", spr, "Pa"); R:put(gr .. "sigma_p_smoothed", row.sp_rep_s, "Pa")
  if r4 then R:put(gr .. "hb04/sigma0", r4.sigma0, "Pa"); R:put(gr .. "hb04/sigma0_se", r4.se.sigma0, "Pa") end
  if rf then R:put(gr .. "hbfree/n", rf.n, "1"); R:put(gr .. "hbfree/sigma0", rf.sigma0, "Pa") end
  C.log("phi %.2f per-replica peaks: HB n=0.4 sigma0 = %s ± %s Pa; n free: n = %s ± %s, sigma0 = %s ± %s Pa", row.phi,
        r4 and C.fmt(r4.sigma0) or tostring(re4), r4 and C.fmt(r4.se.sigma0, 2) or "-",
        rf and C.fmt(rf.n) or tostring(ref), rf and C.fmt(rf.se.n, 2) or "-", rf and C.fmt(rf.sigma0) or "-",
        rf and C.fmt(rf.se.sigma0, 2) or "-")
  S.sigma_p[#S.sigma_p + 1] = { phi = row.phi, rate = row.rates, sigma_p = row.sp, se = row.se,
                                strain_p = row.gp, strain_p_se = row.gse, strain_end = row.strain_end,
                                hb_n04 = C.fit_table(f4, { "sigma0", "K", "n" }) or e4,
                                hb_free = C.fit_table(ff, { "sigma0", "K", "n" }) or ef,
                                replica_peaks = { sigma_p_raw = row.sp_rep, se_raw = row.se_rep,
                                                  sigma_p_smoothed = row.sp_rep_s, se_smoothed = row.se_rep_s,
                                                  hb_n04 = C.fit_table(r4, { "sigma0", "K", "n" }) or re4,
                                                  hb_free = C.fit_table(rf, { "sigma0", "K", "n" }) or ref } }
  local g = ("phi/%d/"):format(j)
  R:put(g .. "rates", row.rates, "1/s")
  R:put(g .. "sigma_p", row.sp, "Pa")
  local se0 = {}
  for k, v in ipairs(row.se) do se0[k] = C.finite(v) and v or 0 end
  R:put(g .. "sigma_p_se", se0, "Pa")
  R:put(g .. "strain_p", row.gp, "1")
  if f4 then
    R:put(g .. "hb04/sigma0", f4.sigma0, "Pa"); R:put(g .. "hb04/K", f4.K, "Pa s^0.4")
    R:put(g .. "hb04/sigma0_se", f4.se.sigma0, "Pa"); R:put(g .. "hb04/K_se", f4.se.K, "Pa s^0.4")
    if C.finite(f4.tau_c) then R:put(g .. "hb04/tau_c", f4.tau_c, "s") end
    C.log("phi %.2f HB n=0.4: sigma0 = %s ± %s Pa, K = %s ± %s, tau_c = %s s, chi2/dof = %s", row.phi,
          C.fmt(f4.sigma0), C.fmt(f4.se.sigma0, 2), C.fmt(f4.K), C.fmt(f4.se.K, 2), C.fmt(f4.tau_c), C.fmt(f4.chi2_dof, 3))
  else
    C.log("phi %.2f HB n=0.4 failed: %s", row.phi, tostring(e4))
  end
  if ff then
    R:put(g .. "hbfree/sigma0", ff.sigma0, "Pa"); R:put(g .. "hbfree/K", ff.K, "Pa s^n")
    R:put(g .. "hbfree/n", ff.n, "1"); R:put(g .. "hbfree/n_se", ff.se.n, "1")
    C.log("phi %.2f HB n free: sigma0 = %s ± %s Pa, n = %s ± %s", row.phi, C.fmt(ff.sigma0), C.fmt(ff.se.sigma0, 2),
          C.fmt(ff.n), C.fmt(ff.se.n, 2))
  else
    C.log("phi %.2f HB n free failed: %s", row.phi, tostring(ef))
  end
end
R:put("nphi", #M.phis, "1")

-- inset (b): σ_P⁰(φ) with a line; (c): the collapse
do
  local xs, ys, ss = {}, {}, {}
  for j, row in ipairs(sigmaP) do
    if hb04[j] then xs[#xs + 1], ys[#ys + 1], ss[#ss + 1] = row.phi, hb04[j].sigma0, hb04[j].se.sigma0 end
  end
  if #xs >= 3 then
    local lf = C.put_line(R, "sigma0_line", xs, ys, "Pa")
    if lf then
      S.sigma0_line = C.fit_table(lf, { "a", "b" })
      C.log("sigma0(phi) = %s + %s phi Pa (r2 %s)", C.fmt(lf.a), C.fmt(lf.b), C.fmt(lf.r2, 3))
    end
  end
  -- collapse quality: rms of σ_P/σ0 − (1 + (τ_c γ̇)^0.4) over φ with σ0 > 0
  local dev, nd, used = 0, 0, 0
  for j, row in ipairs(sigmaP) do
    local f = hb04[j]
    if f and f.sigma0 > 0 and f.K > 0 then
      used = used + 1
      for k = 1, #M.rates do
        local x = f.tau_c * row.rates[k]
        dev = dev + (row.sp[k] / f.sigma0 - (1 + x ^ 0.4)) ^ 2; nd = nd + 1
      end
    end
  end
  S.collapse_hb = { rms_deviation = nd > 0 and math.sqrt(dev / nd) or nil, phis_with_positive_sigma0 = used,
                    phis = #sigmaP }
end

-- (d–f): σ_P = P(γ̇) + φ Q(γ̇)
S.linear_phi = {}
do
  local Ps, Qs, Pse, Qse, rr = {}, {}, {}, {}, {}
  for k, rate in ipairs(M.rates) do
    local xs, ys, ss = {}, {}, {}
    for j, row in ipairs(sigmaP) do xs[j], ys[j], ss[j] = row.phi, row.sp[k], row.se[k] end
    if #xs >= 2 then
      local ok, lf = pcall(tsim.fit.line, { x = xs, y = ys })
      if ok then
        rr[#rr + 1], Ps[#Ps + 1], Qs[#Qs + 1] = rate, lf.a, lf.b
        Pse[#Pse + 1], Qse[#Qse + 1] = C.finite(lf.se.a) and lf.se.a or 0, C.finite(lf.se.b) and lf.se.b or 0
        S.linear_phi[#S.linear_phi + 1] = { rate = rate, P = lf.a, P_se = lf.se.a, Q = lf.b, Q_se = lf.se.b, r2 = lf.r2 }
        C.log("rate %.0e: sigma_P = %s + %s phi (r2 %s)", rate, C.fmt(lf.a), C.fmt(lf.b), C.fmt(lf.r2, 3))
      end
    end
  end
  if #rr > 0 then
    R:put("linear_phi/rate", rr, "1/s"); R:put("linear_phi/P", Ps, "Pa"); R:put("linear_phi/Q", Qs, "Pa")
    R:put("linear_phi/P_se", Pse, "Pa"); R:put("linear_phi/Q_se", Qse, "Pa")
  end
end

-- ------------------------------------------------------------------ (g,h): µ
local t_mu = tsim.clock()
S.mu = { rate = M.mu_rate, mu = {}, sigma_p = {}, se = {}, strain_p = {} }
for j, mu in ipairs(M.mus) do
  local per = C.rate_ensemble{ scene = C.merge(M.scene, { mu = mu }), rates = { M.mu_rate }, strains = { M.mu_strain },
                               every = 0.005, replicas = M.replicas, seed = 1, window = M.window }
  local pk = per[1].peak
  C.put_curve(R, ("mu/%d"):format(j), pk)
  R:put(("mu/%d/mu"):format(j), mu, "um/s^0.5")
  S.mu.mu[j], S.mu.sigma_p[j], S.mu.se[j], S.mu.strain_p[j] = mu, pk.sigma_p, pk.se, pk.strain_p
  C.log("mu %.3f rate %.0e: sigma_P = %s ± %s Pa", mu, M.mu_rate, C.fmt(pk.sigma_p), C.fmt(pk.se, 2))
end
R:put("nmu", #M.mus, "1")
S.time_mu_s = tsim.clock() - t_mu

-- (b′) not in the paper: σ_P(γ̇) at φ = 0.77 for lower activities, with the same HB fits —
-- does a positive dynamic yield stress σ_P⁰ appear when the active noise is weaker?
local t_hbmu = tsim.clock()
S.hb_mu = {}
for j, mu in ipairs(M.hb_mus or {}) do
  local rates, strains, every = {}, {}, {}
  for k, g in ipairs(M.rates) do rates[k], strains[k], every[k] = g, M.strains[k], every_for(g) end
  local per = C.rate_ensemble{ scene = C.merge(M.scene, { mu = mu }), rates = rates, strains = strains,
                               every = every, replicas = M.replicas, seed = 1, window = M.window }
  local sp, se = {}, {}
  for k, e in ipairs(per) do
    sp[k], se[k] = e.peak.sigma_p, e.peak.se
    C.put_curve(R, ("hbmu/%d/rate/%d"):format(j, k), e.peak)
    R:put(("hbmu/%d/rate/%d/rate"):format(j, k), e.rate, "1/s")
    C.log("mu %.3f phi 0.77 rate %.0e: sigma_P = %s ± %s Pa", mu, e.rate, C.fmt(sp[k]), C.fmt(se[k], 2))
  end
  local f4 = C.hb(rates, sp, se, 0.4)
  local ff = C.hb(rates, sp, se, nil)
  local g = ("hbmu/%d/"):format(j)
  R:put(g .. "mu", mu, "um/s^0.5"); R:put(g .. "rates", rates, "1/s"); R:put(g .. "sigma_p", sp, "Pa")
  local s0 = {}
  for k, v in ipairs(se) do s0[k] = C.finite(v) and v or 0 end
  R:put(g .. "sigma_p_se", s0, "Pa")
  if f4 then R:put(g .. "hb04/sigma0", f4.sigma0, "Pa"); R:put(g .. "hb04/K", f4.K, "Pa s^0.4") end
  if ff then R:put(g .. "hbfree/sigma0", ff.sigma0, "Pa"); R:put(g .. "hbfree/K", ff.K, "Pa s^n"); R:put(g .. "hbfree/n", ff.n, "1") end
  S.hb_mu[j] = { mu = mu, rates = rates, sigma_p = sp, se = se, hb_n04 = C.fit_table(f4, { "sigma0", "K", "n" }),
                 hb_free = C.fit_table(ff, { "sigma0", "K", "n" }) }
  if f4 then C.log("mu %.3f: HB n=0.4 sigma0 = %s ± %s Pa (chi2/dof %s)", mu, C.fmt(f4.sigma0), C.fmt(f4.se.sigma0, 2), C.fmt(f4.chi2_dof, 3)) end
  if ff then C.log("mu %.3f: HB n free sigma0 = %s ± %s Pa, n = %s ± %s", mu, C.fmt(ff.sigma0), C.fmt(ff.se.sigma0, 2), C.fmt(ff.n), C.fmt(ff.se.n, 2)) end
end
R:put("nhbmu", #(M.hb_mus or {}), "1")
S.time_hb_mu_s = tsim.clock() - t_hbmu

-- ------------------------------------------------------------------ (i,j): E
-- every (φ, E) scene is prepared once per replica and sheared at each of E_rates (the
-- paper's figure: the first rate; the others show how β depends on γ̇)
local t_E = tsim.clock()
S.E = { rates = M.E_rates, by_rate = {} }
local rows = {}   -- rows[k][jp]
for k = 1, #M.E_rates do rows[k] = {} end
for jp, phi in ipairs(M.E_phis) do
  for k = 1, #M.E_rates do rows[k][jp] = { phi = phi, E = {}, sigma_p = {}, se = {} } end
  for je, Ef in ipairs(M.Es) do
    local E = Ef * C.E0
    local every = {}
    for k, g in ipairs(M.E_rates) do every[k] = every_for(g) end
    local per = C.rate_ensemble{ scene = C.merge(M.scene, { phi = phi, E = E }), rates = M.E_rates,
                                 strains = M.E_strains, every = every, replicas = M.E_replicas, seed = 1,
                                 window = M.window }
    for k, e in ipairs(per) do
      local pk = e.peak
      C.put_curve(R, ("E/%d/%d/%d"):format(k, jp, je), pk)
      R:put(("E/%d/%d/%d/E"):format(k, jp, je), E, "MPa")
      local row = rows[k][jp]
      row.E[je], row.sigma_p[je], row.se[je] = E, pk.sigma_p, pk.se
      C.log("phi %.2f E %.2g MPa rate %.0e: sigma_P = %s ± %s Pa (substeps %d)", phi, E, e.rate,
            C.fmt(pk.sigma_p), C.fmt(pk.se, 2), e.curves[1].substeps)
    end
  end
end
for k, rate in ipairs(M.E_rates) do
  S.E.by_rate[k] = { rate = rate, phis = {} }
  R:put(("E/%d/rate"):format(k), rate, "1/s")
  for jp, row in ipairs(rows[k]) do
    local okf, pf = pcall(tsim.fit.power_law, { x = row.E, y = row.sigma_p })
    local ok4, p4 = pcall(tsim.fit.power_law, { x = row.E, y = row.sigma_p, beta = 0.75 })
    row.power_free = okf and C.fit_table(pf, { "a", "beta" }) or tostring(pf)
    row.power_075 = ok4 and C.fit_table(p4, { "a", "beta" }) or tostring(p4)
    local g = ("E/%d/%d/"):format(k, jp)
    R:put(g .. "phi", row.phi, "1"); R:put(g .. "E", row.E, "MPa"); R:put(g .. "sigma_p", row.sigma_p, "Pa")
    local se0 = {}
    for q, v in ipairs(row.se) do se0[q] = C.finite(v) and v or 0 end
    R:put(g .. "sigma_p_se", se0, "Pa")
    if okf then
      R:put(g .. "fit_free/a", pf.a, "Pa MPa^-beta"); R:put(g .. "fit_free/beta", pf.beta, "1")
      R:put(g .. "fit_free/beta_se", pf.se.beta, "1")
      C.log("rate %.0e phi %.2f: sigma_P = a E^beta, beta = %s ± %s (r2 %s)", rate, row.phi, C.fmt(pf.beta),
            C.fmt(pf.se.beta, 2), C.fmt(pf.r2, 3))
    end
    if ok4 then R:put(g .. "fit_075/a", p4.a, "Pa MPa^-0.75"); R:put(g .. "fit_075/r2", p4.r2, "1") end
    S.E.by_rate[k].phis[jp] = row
  end
end
R:put("nErate", #M.E_rates, "1")
R:put("nEphi", #M.E_phis, "1")
R:put("nE", #M.Es, "1")
S.time_E_s = tsim.clock() - t_E

R:write()
C.plot(opt, "plot_yielding.py")
C.log("yielding done")
