-- Paper family 4 (Fig. TestSphereSimRandomNp): a random subset of N_p soft, active
-- cells (E = 0.5 E0, µ = 0.07 µm/√s) among stiff cells (E = 5 E0, µ = 0.045).
--   (a) a cross-section;  (b) ensemble-averaged stress–strain for six N_p;
--   (c) ⟨D²min⟩(N_p);  (d) P(D²min) vs N_p;
--   (e–h) σ_P and the peak of P(D²min) over (µ_Np, µ_rest), µ_Np ≥ µ_rest, heat maps;
--   (i–l) P(D²min) of all / N_p / rest cells at four (µ_Np, µ_rest), N_p = 250.
-- φ = 0.77, Σ = 8.5 %, γ̇ = 1e-5 1/s, dt = 10 s, D²min at γ = 0.2 with Δt = 100 s.
-- Preparation, conditions and error bars: scripts/paper/hetero_common.lua.
-- N_p is given as a fraction of N (0, 0.1, 0.25, 0.5, 0.75, 1 → 0 … 1000 at N = 1000).
-- Usage: tsim scripts/paper/random_subset.lua [--quick|--medium|--full] [--out DIR]
--        [--workers K] [--replicas R] [--n N] [--reanalyse] [--no-cache] [--no-plot]
-- Writes DIR/random_subset.h5, .json, _summary.txt and random_subset_*.png.
local here = (arg and arg[0] or ""):match("^(.*)/[^/]*$") or "."
package.path = here .. "/?.lua;" .. package.path
local H = require "hetero_common"
local C = H.C
local opt = H.args(arg, "random_subset")
local R = C.results("random_subset", opt)
local S = R.summary
local E0 = H.E0

local M = C.pick(opt, {
  quick = { n = 200, age_time = 5e3, reage = 500, strain = 0.25, strain_pd = 0.25,
            fractions = { 0, 0.25, 1.0 }, replicas = 2,
            mu_grid = { 0.045, 0.07 }, pd_replicas = 1 },
  medium = { n = 1000, age_time = 1e5, reage = 5e3, strain = 0.5, strain_pd = 0.3,
             fractions = { 0, 0.1, 0.25, 0.5, 0.75, 1.0 }, replicas = 3,
             mu_grid = { 0.045, 0.05, 0.06, 0.07 }, pd_replicas = 2 },
  full = { n = 1000, age_time = 1e5, reage = 5e3, strain = 0.5, strain_pd = 0.3,
           fractions = { 0, 0.1, 0.25, 0.5, 0.75, 1.0 }, replicas = 8,
           mu_grid = { 0.045, 0.05, 0.06, 0.07 }, pd_replicas = 6 },
})
if opt.n then M.n = opt.n end
if opt.replicas then M.replicas, M.pd_replicas = opt.replicas, math.min(opt.replicas, M.pd_replicas) end
local N = M.n
local pd_fraction = 0.25
local kpd = math.floor(pd_fraction * N + 0.5)
-- the four (µ_Np, µ_rest) of panels i–l (grid points)
local panels = opt.mode == "quick" and { { 0.045, 0.045 }, { 0.07, 0.045 }, { 0.07, 0.07 } }
  or { { 0.045, 0.045 }, { 0.07, 0.045 }, { 0.07, 0.06 }, { 0.07, 0.07 } }
local classes = { "Np", "rest" }

local say, sumfile = H.reporter(opt.out .. "/random_subset_summary.txt")
say("# random_subset (paper family 4), mode %s: N = %d, %d replicas (stress-strain), %d (phase diagram), tsim %s",
    opt.mode, N, M.replicas, M.pd_replicas, tostring(tsim.version))
say("# prepared: uniform E0, mu 0.045, aged %g s; per condition: types assigned, re-aged %g s, sheared at %g 1/s",
    M.age_time, M.reage, H.scene.rate)

local function setup_for(k, mu_np, mu_rest)
  return function(t, i)
    t:assign(tsim.celltype{ name = "rest", E = 5 * E0, mu = mu_rest, eta_spread = C.defaults.eta_spread }, nil)
    -- the subset's seed depends only on the replica: subsets are nested in N_p
    if k > 0 then
      t:assign(tsim.celltype{ name = "Np", E = 0.5 * E0, mu = mu_np, eta_spread = C.defaults.eta_spread }, tsim.geometry.random{ count = k, seed = 1000 + i })
    end
  end
end

local conditions, np_list = {}, {}
for _, fr in ipairs(M.fractions) do
  local k = math.floor(fr * N + 0.5)
  np_list[#np_list + 1] = k
  conditions[#conditions + 1] = { key = ("np_%d"):format(k), setup = setup_for(k, 0.07, 0.045), strain = M.strain,
                                  replicas = M.replicas, classes = classes, keep_config = (fr == pd_fraction) }
end
local grid = {}
for i, mn in ipairs(M.mu_grid) do
  for j, mr in ipairs(M.mu_grid) do
    if mn >= mr then -- µ_Np ≥ µ_rest, as in the paper
      local key = ("pd_%d_%d"):format(i, j)
      grid[#grid + 1] = { key = key, mu_np = mn, mu_rest = mr, i = i, j = j }
      local c = { key = key, setup = setup_for(kpd, mn, mr), strain = M.strain_pd, replicas = M.pd_replicas,
                  classes = classes }
      -- (0.07, 0.045) at N_p = 250 is the N_p series' scene: reuse its runs cut at strain_pd
      local series = ("np_%d"):format(kpd)
      for _, s in ipairs(conditions) do
        if s.key == series and mn == 0.07 and mr == 0.045 and s.replicas >= c.replicas and s.strain >= c.strain then
          c.alias = series
        end
      end
      conditions[#conditions + 1] = c
    end
  end
end

local runs, preps = H.run_all{ n = N, age_time = M.age_time, reage = M.reage, seed = 1, conditions = conditions,
                               name = "random_subset", out = opt.out, reanalyse = opt.reanalyse,
                               log = function(s) say("%s", s) end }

S.settings = { n = N, age_time = M.age_time, reage = M.reage, strain = M.strain, strain_pd = M.strain_pd,
               replicas = M.replicas, pd_replicas = M.pd_replicas, np_pd = kpd, mu_grid = M.mu_grid,
               rate = H.scene.rate, dt = H.scene.dt, d2min_strain = H.scene.d2min_strain, lag = H.scene.lag,
               cutoff = H.scene.cutoff, window = H.window, hist_max = H.hist_max, hist_bins = H.hist_bins,
               types = { Np = { E = 0.5 * E0, mu = 0.07 }, rest = { E = 5 * E0, mu = 0.045 } } }
R:put("hist_centres", H.hist_centres(), "um^2")
R:put("np_list", np_list, "1")
R:put("n", N, "1")
R:put("np_pd", kpd, "1")

-- (b–d) over N_p
say("\n## over N_p (mu_Np = 0.07, mu_rest = 0.045), shear to %g", M.strain)
say("%6s %16s %14s %16s %18s %18s %18s %18s %10s %7s", "N_p", "sigma_P (Pa)", "gamma_P", "sigma_w (Pa)", "<D2min> all um^2",
    "<D2min> Np", "<D2min> rest", "peak P all 1/um^2", "substep/st", "max s")
local xs, sp, sps, dm, dms, pk, pks, sw, sws = {}, {}, {}, {}, {}, {}, {}, {}, {}
S.np = {}
for _, k in ipairs(np_list) do
  local key = ("np_%d"):format(k)
  local Sc = H.condition(R, key, runs[key], { "all", "Np", "rest" })
  local a, n_, r_ = Sc.classes.all, Sc.classes.Np, Sc.classes.rest
  say("%6d %16s %14s %16s %18s %18s %18s %18s %10.2f %7.2f", k, H.pm(Sc.sigma_p, Sc.sigma_p_se),
      H.pm(Sc.strain_p, Sc.strain_p_se), H.pm(Sc.sigma_w, Sc.sigma_w_se), H.pm(a.mean, a.mean_se), n_ and H.pm(n_.mean, n_.mean_se) or "-",
      r_ and H.pm(r_.mean, r_.mean_se) or "-", H.pm(a.peak, a.peak_se), Sc.substeps_per_step, Sc.max_stability)
  xs[#xs + 1], sp[#sp + 1], sps[#sps + 1] = k, Sc.sigma_p, Sc.sigma_p_se
  sw[#sw + 1], sws[#sws + 1] = Sc.sigma_w, Sc.sigma_w_se
  dm[#dm + 1], dms[#dms + 1], pk[#pk + 1], pks[#pks + 1] = a.mean, a.mean_se, a.peak, a.peak_se
  S.np[#S.np + 1] = { np = k, sigma_p = H.clean(Sc.sigma_p), sigma_p_se = H.clean(Sc.sigma_p_se),
                      sigma_w = H.clean(Sc.sigma_w), sigma_w_se = H.clean(Sc.sigma_w_se),
                      strain_p = Sc.strain_p, d2min_mean = H.clean(a.mean), d2min_mean_se = H.clean(a.mean_se),
                      d2min_mean_np = n_ and H.clean(n_.mean), d2min_mean_rest = r_ and H.clean(r_.mean),
                      pdf_peak = H.clean(a.peak), pdf_peak_se = H.clean(a.peak_se), replicas = Sc.replicas,
                      substeps = Sc.substeps, steps = Sc.steps, max_stability = Sc.max_stability, wall = Sc.wall }
end
H.series_trend(R, say, { group = "np", key = "trend_np", label = "N_p", xunit = "cell", x = xs, sp = sp, sps = sps,
                         sw = sw, sws = sws, dm = dm, dms = dms, pk = pk, pks = pks })

-- (a) configuration: replica 1 at N_p/N = 0.25
local kc = ("np_%d"):format(kpd)
if runs[kc] and runs[kc][1] and runs[kc][1].config then H.config(R, "config", runs[kc][1].config, classes) end

-- (e–h) phase diagrams, (i–l) the four panels
say("\n## phase diagram over (mu_Np, mu_rest), N_p = %d, shear to %g", kpd, M.strain_pd)
-- matrices [j = µ_rest][i = µ_Np]; cells with µ_Np < µ_rest are not run (mask: 0)
local k = #M.mu_grid
local mask = {}
for j = 1, k do mask[j] = {} ; for i = 1, k do mask[j][i] = (M.mu_grid[i] >= M.mu_grid[j]) and 1 or 0 end end
H.phase_section(R, say, runs, { grid = grid, mu = M.mu_grid, xkey = "mu_np", ykey = "mu_rest", xname = "mu_Np",
                                yname = "mu_rest", classes = { "Np", "rest" }, mask = mask, replicas = M.pd_replicas,
                                file = opt.out .. "/random_subset_phase.h5" })
local pl = {}
for _, p in ipairs(panels) do
  for _, g in ipairs(grid) do
    if math.abs(g.mu_np - p[1]) < 1e-12 and math.abs(g.mu_rest - p[2]) < 1e-12 then pl[#pl + 1] = { g.i, g.j } end
  end
end
R:put("panels", pl, "1")

H.substep_report(R, say, runs, preps)
local h5 = R:write()
say("wall time %.1f s (mode %s, workers %d); output %s", S.wall_s, opt.mode, opt.workers, h5)
sumfile:close()
if opt.plot then
  local ok = os.execute(("/usr/bin/python3 '%s/plot_hetero.py' random_subset '%s' --out '%s'"):format(here, h5, opt.out))
  if not ok then io.stderr:write("random_subset: plotting failed\n") end
end
