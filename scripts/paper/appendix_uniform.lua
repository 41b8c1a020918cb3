-- Figure family 7, uniform parts — the paper's Appendix figures for the uniform tissue.
--
--   sizes    Fig. syssize: ⟨σ⟩(γ) at φ = 0.76 and σ_P(φ, γ̇) with HB (n = 0.4) fits and the
--            collapse, for N = 500, 1000, 5000
--   noshear  Fig. woshearDynaprop: MSD and F_s(k, t) without shear over φ and over µ
--   poly     Fig. Polydiseffect: ⟨σ⟩(γ) and P(D²min) over Σ; P(D²min) over the lag Δt
--   steady   Figs. SSrelaxStress, distVisSS: steady shear — MSD (affine part removed),
--            D⁻¹, η = σ_SS/γ̇ and τ_α vs γ̇ with power laws, σ_SS with HB fits and the
--            collapse, distributions of η with Gaussian fits; the global Q6 of each
--            steady state (issue 20)
--   steady_slow  the same at 1e-6, 3e-7 and 1e-7 s⁻¹ (full), where τ_α may saturate
--   abp      Fig. ABPDataPlot: active-Brownian cells (µ = 0) over v0 and D_r, σ_P(γ̇) with HB
--            fits and the collapse
--
-- Each part writes its own DIR/appendix_<part>.h5 and .json (so parts can be rerun alone
-- with --only sizes,steady) and its PNGs DIR/appendix_<part>*.png.
-- Usage: tsim scripts/paper/appendix_uniform.lua [--quick|--medium|--full] [--out DIR]
--        [--workers K] [--only sizes,noshear,poly,steady,steady_slow,abp] [--n N] [--replicas R]
local here = (arg and arg[0] or ""):match("^(.*)/[^/]*$") or "."
package.path = here .. "/?.lua;" .. package.path
local C = require "common"
local opt = C.args(arg, "appendix_uniform")
local quick = opt.mode == "quick"

local function every_for(rate) return rate >= 1e-5 and 0.005 or 0.002 end
local function near(a, b) return math.abs(a - b) <= 1e-9 * math.max(1, math.abs(b)) end
local function se0(v) return C.finite(v) and v or 0 end
local function new_results(part)
  local R = C.results("appendix_" .. part, opt)
  R.summary.part = part
  return R
end
local function finish(R)
  R:write()
  if opt.plot then
    local cmd = ("/usr/bin/python3 '%s/plot_appendix_uniform.py' '%s/%s.h5' --out '%s'"):format(here, opt.out, R.name, opt.out)
    if not os.execute(cmd) then io.stderr:write("appendix_uniform: plotting failed: " .. cmd .. "\n") end
  end
end

-- HB fits (n = 0.4 and free) of a σ_P(γ̇) row, written under g
local function hb_row(R, g, rates, sp, se)
  local f4, e4 = C.hb(rates, sp, se, 0.4)
  local ff, ef = C.hb(rates, sp, se, nil)
  R:put(g .. "rates", rates, "1/s"); R:put(g .. "sigma", sp, "Pa")
  local s = {}
  for k, v in ipairs(se) do s[k] = se0(v) end
  R:put(g .. "sigma_se", s, "Pa")
  if f4 then
    R:put(g .. "hb04/sigma0", f4.sigma0, "Pa"); R:put(g .. "hb04/K", f4.K, "Pa s^0.4")
    if C.finite(f4.tau_c) then R:put(g .. "hb04/tau_c", f4.tau_c, "s") end
  end
  if ff then R:put(g .. "hbfree/sigma0", ff.sigma0, "Pa"); R:put(g .. "hbfree/K", ff.K, "Pa s^n"); R:put(g .. "hbfree/n", ff.n, "1") end
  return { hb_n04 = C.fit_table(f4, { "sigma0", "K", "n" }) or e4, hb_free = C.fit_table(ff, { "sigma0", "K", "n" }) or ef }
end

-- ======================================================================= sizes
if C.want(opt, "sizes") then
  local R = new_results("sizes")
  local S = R.summary
  local P = C.pick(opt, {
    quick = { sizes = { { n = 100, phis = { 0.76 }, replicas = 2 }, { n = 200, phis = { 0.72, 0.76 }, replicas = 2 } },
              rates = { 1e-4, 3e-5, 1e-5 }, strains = { 0.4, 0.3, 0.25 }, scene = { age_time = 5e3 } },
    medium = { sizes = { { n = 500, phis = { 0.72, 0.76 }, replicas = 2 }, { n = 1000, phis = { 0.72, 0.76 }, replicas = 2 },
                         { n = 5000, phis = { 0.76 }, replicas = 1 } },
               rates = { 1e-4, 3e-5, 1e-5, 1e-6 }, strains = { 0.6, 0.5, 0.5, 0.2 }, scene = {} },
    full = { sizes = { { n = 500, phis = { 0.72, 0.74, 0.76 }, replicas = 6 }, { n = 1000, phis = { 0.72, 0.74, 0.76 }, replicas = 6 },
                       { n = 5000, phis = { 0.72, 0.74, 0.76 }, replicas = 3 } },
             rates = { 1e-4, 3e-5, 1e-5, 1e-6 }, strains = { 0.6, 0.5, 0.5, 0.2 }, scene = {} },
  })
  S.settings = P
  S.sizes = {}
  local t0 = tsim.clock()
  for js, sz in ipairs(P.sizes) do
    local ts = tsim.clock()
    local entry = { n = sz.n, phis = {} }
    for jp, phi in ipairs(sz.phis) do
      local every = {}
      for k, g in ipairs(P.rates) do every[k] = every_for(g) end
      local per = C.rate_ensemble{ scene = C.merge(P.scene, { n = sz.n, phi = phi }), rates = P.rates, strains = P.strains,
                                   every = every, replicas = sz.replicas, seed = 1, window = 0.03 }
      local sp, se = {}, {}
      for k, e in ipairs(per) do
        sp[k], se[k] = e.peak.sigma_p, e.peak.se
        C.put_curve(R, ("size/%d/phi/%d/rate/%d"):format(js, jp, k), e.peak)
        R:put(("size/%d/phi/%d/rate/%d/rate"):format(js, jp, k), e.rate, "1/s")
        C.log("N %d phi %.2f rate %.0e: sigma_P = %s ± %s Pa", sz.n, phi, e.rate, C.fmt(sp[k]), C.fmt(se[k], 2))
      end
      local g = ("size/%d/phi/%d/"):format(js, jp)
      R:put(g .. "phi", phi, "1")
      local fits = hb_row(R, g, P.rates, sp, se)
      entry.phis[jp] = { phi = phi, sigma_p = sp, se = se, fits = fits }
      local f = fits.hb_n04
      if type(f) == "table" then C.log("N %d phi %.2f: HB n=0.4 sigma0 = %s ± %s Pa, tau_c = %s s", sz.n, phi, C.fmt(f.sigma0), C.fmt(f.se.sigma0, 2), C.fmt(f.tau_c)) end
    end
    R:put(("size/%d/n"):format(js), sz.n, "1"); R:put(("size/%d/nphi"):format(js), #sz.phis, "1")
    entry.wall_s = tsim.clock() - ts
    S.sizes[js] = entry
  end
  R:put("nsize", #P.sizes, "1")
  S.time_s = tsim.clock() - t0
  finish(R)
end

-- ======================================================================= noshear
-- MSD and F_s of the prepared tissue continuing without shear, from its first frame
-- (origins = "first"), frames log-spaced in time.
local function noshear_run(scene, tmax, seed)
  local t = C.prepare(C.merge(scene, { seed = seed }))
  local dt = C.merge(C.defaults, scene).dt
  local rdf = tsim.analysis.rdf{ pos = t:positions(), box = t:box() }
  local frames, times = { t:unwrapped() }, { 0 }
  local steps, nmax = {}, math.floor(tmax / dt + 0.5)
  local k, last = 0, 0
  while true do
    local s = math.floor(10 ^ (k / 10) + 0.5)
    if s > nmax then break end
    if s > last then steps[#steps + 1] = s; last = s end
    k = k + 1
  end
  if steps[#steps] ~= nmax then steps[#steps + 1] = nmax end
  local done = 0
  for _, s in ipairs(steps) do
    t:age{ steps = s - done, dt = dt }
    done = s
    frames[#frames + 1] = t:unwrapped()
    times[#times + 1] = s * dt
  end
  local m = tsim.analysis.msd{ frames = frames, times = times }
  local f = tsim.analysis.isf{ frames = frames, times = times, r_max = rdf.r_max }
  local tau = tsim.analysis.tau_alpha(f)
  local D = tsim.analysis.diffusion(m)
  t:close()
  return { t = m.t, msd = m.msd, fs = f.fs, k = f.k, r_max = rdf.r_max, tau = tau or -1, D = D.D }
end

if C.want(opt, "noshear") then
  local R = new_results("noshear")
  local S = R.summary
  local P = C.pick(opt, {
    quick = { scene = { n = 200, age_time = 5e3 }, phis = { 0.72, 0.77 }, mus = { 0.02, 0.045, 0.08 }, tmax = 2e4, replicas = 1 },
    medium = { scene = {}, phis = { 0.70, 0.72, 0.74, 0.76, 0.77 }, mus = { 0.02, 0.03, 0.045, 0.06, 0.08 }, tmax = 2e5, replicas = 2 },
    full = { scene = {}, phis = { 0.70, 0.72, 0.74, 0.76, 0.77 }, mus = { 0.02, 0.03, 0.045, 0.06, 0.08 }, tmax = 2e5, replicas = 3 },
  })
  S.settings = P
  local t0 = tsim.clock()
  local NR = P.replicas
  for _, ser in ipairs{ { "phi", P.phis }, { "mu", P.mus } } do
    local name, vals = ser[1], ser[2]
    S[name] = {}
    -- task i: value (i − 1) // NR + 1, replica (i − 1) % NR + 1 with the seed of that replica
    -- in every other script (tsim.task_seed(1, r)), so the prepared tissues are shared
    local runs = C.ensemble{ replicas = #vals * NR, seed = 1, run = function(_, i)
      local j, r = (i - 1) // NR + 1, (i - 1) % NR + 1
      return noshear_run(C.merge(P.scene, { [name] = vals[j] }), P.tmax, tsim.task_seed and tsim.task_seed(1, r) or r)
    end }
    for j = 1, #vals do
      local rs = {}
      for r = 1, NR do rs[r] = runs[(j - 1) * NR + r] end
      local m, fs, taus, Ds = {}, {}, {}, {}
      for _, x in ipairs(rs) do
        for q, v in ipairs(x.msd) do m[q] = (m[q] or 0) + v / #rs end
        for q, v in ipairs(x.fs) do fs[q] = (fs[q] or 0) + v / #rs end
        Ds[#Ds + 1] = x.D
      end
      local f = { t = rs[1].t, fs = fs }
      local tau = tsim.analysis.tau_alpha{ t = f.t, fs = f.fs }
      local D, _, Dse = C.stats(Ds)
      local g = ("%s/%d/"):format(name, j)
      R:put(g .. "value", vals[j], name == "phi" and "1" or "um/s^0.5")
      R:put(g .. "t", f.t, "s"); R:put(g .. "msd", m, "um^2"); R:put(g .. "fs", fs, "1"); R:put(g .. "k", rs[1].k, "1/um")
      if tau then R:put(g .. "tau_alpha", tau, "s") end
      S[name][j] = { value = vals[j], msd_end = m[#m], fs_end = fs[#fs], tau_alpha = tau, D = D, D_se = Dse, k = rs[1].k,
                     replicas = #rs }
      C.log("no shear, %s = %g: MSD(%g s) = %s µm², F_s = %.3f, tau_alpha = %s s, D = %s ± %s µm²/s (k = %.3f /µm, %d replicas)",
            name, vals[j], P.tmax, C.fmt(m[#m]), fs[#fs], tau and C.fmt(tau) or "> tmax", C.fmt(D), C.fmt(Dse, 2), rs[1].k, #rs)
    end
    R:put("n" .. name, #vals, "1")
  end
  S.note = "MSD/F_s from the first frame, averaged over the cells and the replicas; tau_alpha from the averaged F_s"
  S.time_s = tsim.clock() - t0
  finish(R)
end

-- ======================================================================= poly
if C.want(opt, "poly") then
  local R = new_results("poly")
  local S = R.summary
  local P = C.pick(opt, {
    quick = { scene = { n = 200, age_time = 5e3 }, sigmas = { 0.05, 0.085, 0.12 }, replicas = 2, lags = { 10, 100, 1000 }, strain = 0.25 },
    medium = { scene = {}, sigmas = { 0.05, 0.085, 0.12, 0.15 }, replicas = 2, lags = { 10, 50, 100, 500, 1000, 5000 }, strain = 0.4 },
    full = { scene = {}, sigmas = { 0.05, 0.085, 0.12, 0.15 }, replicas = 6, lags = { 10, 50, 100, 500, 1000, 5000 }, strain = 0.4 },
  })
  S.settings = P
  local t0 = tsim.clock()
  local RATE, G, LAG = 1e-5, 0.2, 100
  S.sigma = {}
  local lagdata
  for j, sg in ipairs(P.sigmas) do
    local isbase = near(sg, 0.085)
    local res = C.ensemble{ replicas = P.replicas, seed = 1, run = function(seed, i)
      local t = C.prepare(C.merge(P.scene, { polydispersity = sg, seed = seed }))
      local obs = {}
      local lags = isbase and P.lags or { LAG }
      for k, lag in ipairs(lags) do obs[k] = tsim.observe.d2min{ strains = { G }, lag = lag, keep = false } end
      local r = t:shear{ rate = RATE, strain = P.strain, every = 0.005, observers = obs }
      local out = { strain = r.strain, stress = r.stress, d2 = {} }
      for k in ipairs(lags) do out.d2[k] = obs[k].results[1].values end
      t:close()
      return out
    end }
    local curves = {}
    for i, r in ipairs(res) do curves[i] = { strain = r.strain, stress = r.stress } end
    local pk = C.peak(curves, { window = 0.03 })
    local g = ("sigma/%d/"):format(j)
    C.put_curve(R, g .. "stress", pk)
    R:put(g .. "value", sg, "1")
    local k100 = 1
    if isbase then for k, lag in ipairs(P.lags) do if lag == LAG then k100 = k end end end
    local lists = {}
    for i, r in ipairs(res) do lists[i] = r.d2[k100] end
    local v = C.pool(lists)
    local h = C.hist(v, { bins = 40, log = true })
    R:put(g .. "d2/x", h.x, "um^2"); R:put(g .. "d2/p", h.p, "um^-2")
    S.sigma[j] = { polydispersity = sg, sigma_p = pk.sigma_p, se = pk.se, strain_p = pk.strain_p, d2_mean = C.mean(v), d2_peak = h.peak }
    C.log("Sigma %.3f: sigma_P = %s ± %s Pa at γ = %s, <D2min>(γ=0.2, Δt=100 s) = %s µm²", sg, C.fmt(pk.sigma_p),
          C.fmt(pk.se, 2), C.fmt(pk.strain_p, 3), C.fmt((C.mean(v))))
    if isbase then lagdata = res end
  end
  R:put("nsigma", #P.sigmas, "1")
  S.lag = {}
  if lagdata then
    for k, lag in ipairs(P.lags) do
      local lists = {}
      for i, r in ipairs(lagdata) do lists[i] = r.d2[k] end
      local v = C.pool(lists)
      local h = C.hist(v, { bins = 40, log = true })
      local g = ("lag/%d/"):format(k)
      R:put(g .. "value", lag, "s"); R:put(g .. "d2/x", h.x, "um^2"); R:put(g .. "d2/p", h.p, "um^-2")
      S.lag[k] = { lag = lag, d2_mean = C.mean(v), peak = h.peak, peak_at = h.peak_at }
      C.log("lag %g s: <D2min> = %s µm², peak P = %s /µm² at %s µm²", lag, C.fmt((C.mean(v))), C.fmt(h.peak), C.fmt(h.peak_at, 3))
    end
    R:put("nlag", #P.lags, "1")
  end
  S.time_s = tsim.clock() - t0
  finish(R)
end

-- ======================================================================= steady
-- one replica of the steady part: per rate, pre-shear, then the measuring window; Q6 (the
-- global Steinhardt order, tsim.analysis.bond_order) before the pre-shear, after it and
-- at the end of the window, so an ordered steady state is seen (issue 20)
local function steady_replica(P, phi, seed)
  local t = C.prepare(C.merge(P.scene, { phi = phi, seed = seed }))
  local rdf = tsim.analysis.rdf{ pos = t:positions(), box = t:box() }
  local q0 = tsim.analysis.bond_order(t)
  local out = {}
  for k, rate in ipairs(P.rates) do
    local u = t:clone()
    u:shear{ rate = rate, strain = P.pre, every = 0.05 }
    local q1 = tsim.analysis.bond_order(u)
    local fr = tsim.observe.frames{ every = P.window[k] / P.nframes }
    local r = u:shear{ rate = rate, strain = P.window[k], every = 0.002, observers = { fr } }
    local q2 = tsim.analysis.bond_order(u)
    local m = tsim.analysis.msd{ frames = fr.frames, times = fr.times, rate = rate, origins = "all" }
    local f = tsim.analysis.isf{ frames = fr.frames, times = fr.times, rate = rate, origins = "all", r_max = rdf.r_max }
    local tau = tsim.analysis.tau_alpha(f)
    local D = tsim.analysis.diffusion(m)
    local ss = tsim.analysis.steady_state{ strain = r.strain, stress = r.stress, from = 0, to = P.window[k] }
    out[k] = { t = m.t, msd = m.msd, fs = f.fs, tau = tau or -1, D = D.D, sss = ss.mean, sss_se = se0(ss.sem_block),
               stress = r.stress, k = f.k, Q6_0 = q0.Q6, Q6_pre = q1.Q6, Q6_end = q2.Q6, q6_end = q2.q6 }
    u:close()
  end
  t:close()
  return out
end

local function steady_part(part, P)
  local R = new_results(part)
  local S = R.summary
  S.settings = P
  S.settings.note = "pre-shear to strain `pre`, then measure over `window` of strain: sigma_SS = mean stress, " ..
                    "eta = sigma/rate per sample, MSD/F_s (affine part removed) from frames over the window"
  local t0 = tsim.clock()
  S.phi = {}
  for jp, phi in ipairs(P.phis) do
    local res = C.ensemble{ replicas = P.replicas, seed = 1, run = function(seed) return steady_replica(P, phi, seed) end }
    local row = { phi = phi, rates = P.rates, D = {}, Dinv = {}, tau = {}, sss = {}, sss_se = {}, eta = {}, eta_sd = {} }
    for k, rate in ipairs(P.rates) do
      local g = ("phi/%d/rate/%d/"):format(jp, k)
      -- averages over replicas; curves of replica 1 plus the mean MSD/F_s
      local Ds, taus, sss, etas = {}, {}, {}, {}
      local msd, fs = {}, {}
      local q6p, q6e = {}, {}
      for i, r in ipairs(res) do
        local e = r[k]
        Ds[i], sss[i] = e.D, e.sss
        q6p[i], q6e[i] = e.Q6_pre, e.Q6_end
        if e.tau > 0 then taus[#taus + 1] = e.tau end
        for q, v in ipairs(e.msd) do msd[q] = (msd[q] or 0) + v / #res end
        for q, v in ipairs(e.fs) do fs[q] = (fs[q] or 0) + v / #res end
        for _, s in ipairs(e.stress) do etas[#etas + 1] = s / rate end
      end
      local Dm, _, Dse = C.stats(Ds)
      local taum, _, tause = C.stats(taus)
      local sm, _, sse = C.stats(sss)
      if #res == 1 then sse = res[1][k].sss_se end
      local em, esd = C.stats(etas)
      row.D[k], row.Dinv[k], row.tau[k], row.sss[k], row.sss_se[k], row.eta[k], row.eta_sd[k] = Dm, 1 / Dm, taum, sm, se0(sse), sm / rate, esd
      R:put(g .. "rate", rate, "1/s"); R:put(g .. "t", res[1][k].t, "s"); R:put(g .. "msd", msd, "um^2"); R:put(g .. "fs", fs, "1")
      R:put(g .. "eta_samples", etas, "Pa s")
      R:put(g .. "Q6_pre", q6p, "1"); R:put(g .. "Q6_end", q6e, "1"); R:put(g .. "Q6_unsheared", res[1][k].Q6_0, "1")
      row.Q6_pre, row.Q6_end = row.Q6_pre or {}, row.Q6_end or {}
      row.Q6_pre[k], row.Q6_end[k] = C.mean(q6p), C.mean(q6e)
      C.log("steady phi %.2f rate %.0e: global Q6 unsheared %.3f, after pre-shear %.3f, end of window %.3f (mean of %d)",
            phi, rate, res[1][k].Q6_0, row.Q6_pre[k], row.Q6_end[k], #res)
      -- η distribution with a Gaussian fit
      local h = C.hist(etas, { bins = 30 })
      R:put(g .. "eta_hist/x", h.x, "Pa s"); R:put(g .. "eta_hist/p", h.p, "1/(Pa s)")
      local okg, gf = pcall(tsim.fit.gaussian, { x = h.x, y = h.p })
      if okg then R:put(g .. "eta_hist/A", gf.A, "1/(Pa s)"); R:put(g .. "eta_hist/mean", gf.mean, "Pa s"); R:put(g .. "eta_hist/sd", gf.sd, "Pa s") end
      row.gauss = row.gauss or {}
      row.gauss[k] = okg and { mean = gf.mean, sd = gf.sd, r2 = gf.r2, sample_mean = em, sample_sd = esd } or tostring(gf)
      C.log("steady phi %.2f rate %.0e: sigma_SS = %s ± %s Pa, eta = %s Pa s (sd of samples %s), D = %s µm²/s, tau_alpha = %s s",
            phi, rate, C.fmt(sm), C.fmt(se0(sse), 2), C.fmt(sm / rate), C.fmt(esd, 3), C.fmt(Dm), C.finite(taum) and C.fmt(taum) or "> window")
    end
    local g = ("phi/%d/"):format(jp)
    R:put(g .. "phi", phi, "1"); R:put(g .. "nrate", #P.rates, "1")
    R:put(g .. "D", row.D, "um^2/s"); R:put(g .. "eta", row.eta, "Pa s")
    local tt = {}
    for k, v in ipairs(row.tau) do tt[k] = C.finite(v) and v or -1 end
    R:put(g .. "tau_alpha", tt, "s")
    row.fits = hb_row(R, g .. "sss/", P.rates, row.sss, row.sss_se)
    -- power laws: D⁻¹ over all rates; η and τ_α over the three largest rates
    local function pl(x, y, key, nfast)
      local xs, ys = {}, {}
      for k = 1, #x do if (not nfast or k <= nfast) and C.finite(y[k]) and y[k] > 0 then xs[#xs + 1], ys[#ys + 1] = x[k], y[k] end end
      if #xs < 2 then return nil end
      local ok, f = pcall(tsim.fit.power_law, { x = xs, y = ys, log = true })
      if not ok then return nil end
      R:put(g .. key .. "/a", f.a, "1"); R:put(g .. key .. "/beta", f.beta, "1"); R:put(g .. key .. "/beta_se", se0(f.se.beta), "1")
      return { a = f.a, beta = f.beta, beta_se = f.se.beta, r2 = f.r2, points = #xs }
    end
    row.pl_Dinv = pl(P.rates, row.Dinv, "pl_Dinv")
    row.pl_eta = pl(P.rates, row.eta, "pl_eta", 3)
    row.pl_tau = pl(P.rates, row.tau, "pl_tau", 3)
    C.log("steady phi %.2f: D^-1 ~ rate^%s, eta ~ rate^%s (3 fastest), tau_alpha ~ rate^%s (3 fastest)", phi,
          row.pl_Dinv and C.fmt(row.pl_Dinv.beta, 3) or "-", row.pl_eta and C.fmt(row.pl_eta.beta, 3) or "-",
          row.pl_tau and C.fmt(row.pl_tau.beta, 3) or "-")
    S.phi[jp] = row
  end
  R:put("nphi", #P.phis, "1")
  S.time_s = tsim.clock() - t0
  finish(R)
end

if C.want(opt, "steady") then
  steady_part("steady", C.pick(opt, {
    quick = { scene = { n = 200, age_time = 5e3 }, phis = { 0.72, 0.77 }, rates = { 1e-4, 3e-5, 1e-5 }, replicas = 1,
              pre = 0.3, window = { 0.4, 0.3, 0.2 }, nframes = 60 },
    medium = { scene = {}, phis = { 0.70, 0.73, 0.75, 0.77 }, rates = { 1e-4, 3e-5, 1e-5, 3e-6, 1e-6 }, replicas = 1,
               pre = 0.4, window = { 1.0, 1.0, 1.0, 0.6, 0.4 }, nframes = 100 },
    full = { scene = {}, phis = { 0.70, 0.72, 0.74, 0.76, 0.77 }, rates = { 1e-4, 3e-5, 1e-5, 3e-6, 1e-6 }, replicas = 4,
             pre = 0.4, window = { 1.0, 1.0, 1.0, 0.6, 0.5 }, nframes = 120 },
  }))
end
-- issue 20: the slowest steady rates, where the paper looks for τ_α to saturate (3e-7 and
-- 1e-7 s⁻¹; γ̇ τ_α < 1 needs windows of several 1e6 s). Full: ~50 h of one core at N = 1000
-- per φ (docs/results/uniform.md); quick: one tiny rate only, to keep the path tested.
if C.want(opt, "steady_slow") then
  steady_part("steady_slow", C.pick(opt, {
    quick = { scene = { n = 200, age_time = 5e3 }, phis = { 0.77 }, rates = { 3e-5 }, replicas = 1,
              pre = 0.1, window = { 0.1 }, nframes = 20 },
    full = { scene = {}, phis = { 0.72, 0.77 }, rates = { 1e-6, 3e-7, 1e-7 }, replicas = 2,
             pre = 0.3, window = { 0.5, 0.3, 0.2 }, nframes = 100 },
  }))
end

-- ======================================================================= abp
if C.want(opt, "abp") then
  local R = new_results("abp")
  local S = R.summary
  local P = C.pick(opt, {
    quick = { scene = { n = 200, age_time = 5e3, phi = 0.75, mu = 0 }, v0s = { 0.001, 0.01 }, Drs = { 1e-3, 1e-2 },
              rates = { 1e-4, 5e-5, 1e-5 }, strains = { 0.4, 0.4, 0.25 }, replicas = 2 },
    medium = { scene = { phi = 0.75, mu = 0 }, v0s = { 0.001, 0.003, 0.01 }, Drs = { 1e-4, 1e-3, 1e-2 },
               rates = { 1e-4, 5e-5, 1e-5, 3e-6 }, strains = { 0.5, 0.5, 0.4, 0.3 }, replicas = 2 },
    full = { scene = { phi = 0.75, mu = 0 }, v0s = { 0.001, 0.002, 0.005, 0.01 }, Drs = { 1e-4, 1e-3, 1e-2 },
             rates = { 1e-4, 5e-5, 1e-5, 3e-6 }, strains = { 0.5, 0.5, 0.4, 0.3 }, replicas = 4 },
  })
  S.settings = P
  local t0 = tsim.clock()
  local every = {}
  for k, g in ipairs(P.rates) do every[k] = every_for(g) end
  local function block(name, list, scene_of)
    S[name] = {}
    for j, v in ipairs(list) do
      local per = C.rate_ensemble{ scene = C.merge(P.scene, scene_of(v)), rates = P.rates, strains = P.strains, every = every,
                                   replicas = P.replicas, seed = 1, window = 0.03 }
      local sp, se = {}, {}
      for k, e in ipairs(per) do
        sp[k], se[k] = e.peak.sigma_p, e.peak.se
        C.put_curve(R, ("%s/%d/rate/%d"):format(name, j, k), e.peak)
        R:put(("%s/%d/rate/%d/rate"):format(name, j, k), e.rate, "1/s")
        C.log("ABP %s = %g rate %.0e: sigma_P = %s ± %s Pa", name, v, e.rate, C.fmt(sp[k]), C.fmt(se[k], 2))
      end
      local g = ("%s/%d/"):format(name, j)
      R:put(g .. "value", v, name == "v0" and "um/s" or "1/s")
      local fits = hb_row(R, g, P.rates, sp, se)
      S[name][j] = { value = v, sigma_p = sp, se = se, fits = fits }
    end
    R:put("n" .. name, #list, "1")
  end
  block("v0", P.v0s, function(v) return { v0 = v, Dr = 1e-3 } end)
  block("Dr", P.Drs, function(v) return { v0 = 0.001, Dr = v } end)
  S.time_s = tsim.clock() - t0
  finish(R)
end
C.log("appendix_uniform done")
