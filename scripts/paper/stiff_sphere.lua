-- Paper family 5 (Fig. TestSphereSimSphRadius): a stiff sphere (E = 5 E0) of radius R_s
-- at the box centre, in soft cells (E = 0.5 E0); µ = 0.045 µm/√s everywhere (a–d).
--   (a) a cross-section (xy slab at z = L/2, coloured by type);
--   (b) ensemble-averaged stress–strain for six R_s;
--   (c) P(D²min) of the stiff, the soft and all cells at the largest R_s, with R_s = 0;
--   (d) P(D²min) vs R_s, inset ⟨D²min⟩(R_s);
--   (e–h) σ_P and the peak of P(D²min) over (µ_core, µ_surr) at the largest R_s.
-- φ = 0.77, Σ = 8.5 %, γ̇ = 1e-5 1/s, dt = 10 s, D²min at γ = 0.2 with Δt = 100 s.
--
-- The box must hold the sphere.  With R̄ = 4.5 µm an N = 1000 box at φ = 0.77 is
-- 79.6 µm wide, and its farthest point from the centre is only 69 µm away: a 70 µm
-- sphere would hold every cell.  Full mode therefore uses N = 8000 (L ≈ 159 µm): the
-- R_s = 70 µm sphere fits (R_s < L/2) with ≈ 19 µm (two cell diameters) of soft cells
-- between it and its periodic images, and holds ≈ 36 % of the cells.  The R_s values
-- are stated for that box; at any other N (quick mode, --n) they are multiplied by
-- (N/8000)^{1/3} = L/L_full, so each sphere keeps its volume fraction — the scaling is
-- printed and written to the output (rs_scale).  No sphere is ever clipped:
-- tsim.geometry.sphere refuses R > L/2.
-- Usage: tsim scripts/paper/stiff_sphere.lua [--quick|--medium|--full] [--out DIR]
--        [--workers K] [--replicas R] [--n N] [--reanalyse] [--no-cache] [--no-plot]
-- Writes DIR/stiff_sphere.h5, .json, _summary.txt and stiff_sphere_*.png.
local here = (arg and arg[0] or ""):match("^(.*)/[^/]*$") or "."
package.path = here .. "/?.lua;" .. package.path
local H = require "hetero_common"
local C = H.C
local opt = H.args(arg, "stiff_sphere")
local R = C.results("stiff_sphere", opt)
local S = R.summary
local E0 = H.E0

H.sphere_n_full = 8000
local M = C.pick(opt, {
  quick = { n = 400, age_time = 5e3, reage = 500, strain = 0.25, strain_pd = 0.25,
            rs = { 0, 35, 70 }, replicas = 1, mu_grid = { 0.045, 0.07 }, pd_replicas = 1 },
  medium = { n = 8000, age_time = 1e5, reage = 5e3, strain = 0.4, strain_pd = 0.3,
             rs = { 0, 20, 35, 50, 60, 70 }, replicas = 2, mu_grid = { 0.045, 0.0575, 0.07 }, pd_replicas = 1 },
  full = { n = 8000, age_time = 1e5, reage = 5e3, strain = 0.4, strain_pd = 0.3,
           rs = { 0, 20, 35, 50, 60, 70 }, replicas = 4, mu_grid = { 0.045, 0.0575, 0.07 }, pd_replicas = 3 },
})
if opt.n then M.n = opt.n end
if opt.replicas then M.replicas, M.pd_replicas = opt.replicas, math.min(opt.replicas, M.pd_replicas) end
local N = M.n
local scale = (N / H.sphere_n_full) ^ (1 / 3)
local classes = { "core", "surr" }

local say, sumfile = H.reporter(opt.out .. "/stiff_sphere_summary.txt")
say("# stiff_sphere (paper family 5), mode %s: N = %d, %d replicas (R_s series), %d (phase diagram), tsim %s",
    opt.mode, N, M.replicas, M.pd_replicas, tostring(tsim.version))
say("# R_s given for the N = %d box; scale (N/%d)^(1/3) = %.4f applied%s", H.sphere_n_full, H.sphere_n_full, scale,
    math.abs(scale - 1) < 1e-12 and " (none: full size)" or "")
say("# prepared: uniform E0, mu 0.045, aged %g s; per condition: types assigned, re-aged %g s, sheared at %g 1/s",
    M.age_time, M.reage, H.scene.rate)

local function setup_for(rs, mu_core, mu_surr)
  return function(t)
    t:assign(tsim.celltype{ name = "surr", E = 0.5 * E0, mu = mu_surr, eta_spread = C.defaults.eta_spread }, nil)
    if rs > 0 then
      t:assign(tsim.celltype{ name = "core", E = 5 * E0, mu = mu_core, eta_spread = C.defaults.eta_spread }, tsim.geometry.sphere{ radius = rs * scale })
    end
  end
end

local conditions = {}
for k, rs in ipairs(M.rs) do
  conditions[#conditions + 1] = { key = ("rs_%d"):format(k), setup = setup_for(rs, 0.045, 0.045), strain = M.strain,
                                  replicas = M.replicas, classes = classes, keep_config = (k == #M.rs) }
end
local rs_pd = M.rs[#M.rs]
local grid = {}
for i, mc in ipairs(M.mu_grid) do
  for j, ms in ipairs(M.mu_grid) do
    local key = ("pd_%d_%d"):format(i, j)
    grid[#grid + 1] = { key = key, mu_core = mc, mu_surr = ms, i = i, j = j }
    -- (0.045, 0.045) is the R_s series' largest sphere: reuse its runs cut at strain_pd
    local alias = (mc == 0.045 and ms == 0.045 and M.replicas >= M.pd_replicas and M.strain >= M.strain_pd)
                  and ("rs_%d"):format(#M.rs) or nil
    conditions[#conditions + 1] = { key = key, setup = setup_for(rs_pd, mc, ms), strain = M.strain_pd,
                                    replicas = M.pd_replicas, classes = classes, alias = alias }
  end
end

local runs, preps = H.run_all{ n = N, age_time = M.age_time, reage = M.reage, seed = 1, conditions = conditions,
                               name = "stiff_sphere", out = opt.out, reanalyse = opt.reanalyse,
                               log = function(s) say("%s", s) end }
local box = runs.rs_1[1].box

local rs_act = {}
for k, rs in ipairs(M.rs) do rs_act[k] = rs * scale end
S.settings = { n = N, box = box, rs = M.rs, rs_actual = rs_act, rs_scale = scale, n_full = H.sphere_n_full,
               age_time = M.age_time, reage = M.reage, strain = M.strain, strain_pd = M.strain_pd,
               replicas = M.replicas, pd_replicas = M.pd_replicas, mu_grid = M.mu_grid, rs_phase = rs_pd * scale,
               rate = H.scene.rate, dt = H.scene.dt, d2min_strain = H.scene.d2min_strain, lag = H.scene.lag,
               cutoff = H.scene.cutoff, window = H.window, hist_max = H.hist_max, hist_bins = H.hist_bins,
               types = { core = { E = 5 * E0, mu = 0.045 }, surr = { E = 0.5 * E0, mu = 0.045 } } }
R:put("hist_centres", H.hist_centres(), "um^2")
R:put("rs_list", M.rs, "um")
R:put("rs_actual", rs_act, "um")
R:put("rs_scale", scale, "1")
R:put("n", N, "1")
R:put("box", box, "um")
say("# box %.2f um (L/2 = %.2f um); largest sphere R_s = %.2f um", box, box / 2, rs_act[#rs_act])

-- (b–d) over R_s, (c) by class at the largest R_s
H.rs_series(R, say, runs, M.rs, rs_act, M.strain, "mu = 0.045 everywhere")

local kc = ("rs_%d"):format(#M.rs)
if runs[kc][1].config then H.config(R, "config", runs[kc][1].config, classes) end

-- (e–h) phase diagram over (µ_core, µ_surr) at the largest R_s
say("\n## phase diagram over (mu_core, mu_surr), R_s = %.2f um, shear to %g", rs_pd * scale, M.strain_pd)
say("%8s %8s %16s %18s %18s %18s %18s", "mu_core", "mu_surr", "sigma_P (Pa)", "peak P all", "peak P core",
    "peak P surr", "<D2min> all")
local k = #M.mu_grid
local Ms, Mse, Mp, Mpe, mask = {}, {}, {}, {}, {}
for j = 1, k do
  Ms[j], Mse[j], Mp[j], Mpe[j], mask[j] = {}, {}, {}, {}, {}
  for i = 1, k do Ms[j][i], Mse[j][i], Mp[j][i], Mpe[j][i], mask[j][i] = 0, 0, 0, 0, 1 end
end
S.phase = {}
for _, g in ipairs(grid) do
  local Sc = H.condition(R, g.key, runs[g.key], { "all", "core", "surr" })
  local a, c_, s_ = Sc.classes.all, Sc.classes.core, Sc.classes.surr
  say("%8.4f %8.4f %16s %18s %18s %18s %18s", g.mu_core, g.mu_surr, H.pm(Sc.sigma_p, Sc.sigma_p_se),
      H.pm(a.peak, a.peak_se), H.pm(c_.peak, c_.peak_se), H.pm(s_.peak, s_.peak_se), H.pm(a.mean, a.mean_se))
  g.S = Sc
  Ms[g.j][g.i], Mse[g.j][g.i] = Sc.sigma_p, C.finite(Sc.sigma_p_se) and Sc.sigma_p_se or 0
  Mp[g.j][g.i], Mpe[g.j][g.i] = a.peak, C.finite(a.peak_se) and a.peak_se or 0
  S.phase[#S.phase + 1] = { mu_core = g.mu_core, mu_surr = g.mu_surr, sigma_p = H.clean(Sc.sigma_p),
                            sigma_w = H.clean(Sc.sigma_w), sigma_w_se = H.clean(Sc.sigma_w_se),
                            sigma_p_se = H.clean(Sc.sigma_p_se), pdf_peak = H.clean(a.peak),
                            pdf_peak_se = H.clean(a.peak_se), pdf_peak_core = H.clean(c_.peak),
                            pdf_peak_surr = H.clean(s_.peak), d2min_mean = H.clean(a.mean),
                            d2min_mean_se = H.clean(a.mean_se), substeps = Sc.substeps, steps = Sc.steps,
                            replicas = Sc.replicas }
end
R:put("phase/mu", M.mu_grid, "um/s^0.5")
R:put("phase/mask", mask, "1")
R:put("phase/sigma_p", Ms, "Pa"); R:put("phase/sigma_p_se", Mse, "Pa")
R:put("phase/pdf_peak", Mp, "1/um^2"); R:put("phase/pdf_peak_se", Mpe, "1/um^2")
H.phase_file(opt.out .. "/stiff_sphere_phase.h5", { x = M.mu_grid, y = M.mu_grid, xname = "mu_core", yname = "mu_surr",
  mask = mask, replicas = M.pd_replicas,
  fields = { { name = "sigma_p", mean = Ms, se = Mse, unit = "Pa" }, { name = "pdf_peak", mean = Mp, se = Mpe, unit = "1/um^2" } } })
S.trend_phase = {}
for j, ms in ipairs(M.mu_grid) do
  local x, y1, s1, y2, s2 = {}, {}, {}, {}, {}
  for _, g in ipairs(grid) do
    if g.j == j then
      x[#x + 1], y1[#y1 + 1], s1[#s1 + 1] = g.mu_core, g.S.sigma_p, g.S.sigma_p_se
      y2[#y2 + 1], s2[#s2 + 1] = g.S.classes.all.peak, g.S.classes.all.peak_se
    end
  end
  local a1, a1e = H.slope(x, y1, s1)
  local a2, a2e = H.slope(x, y2, s2)
  say("fixed mu_surr = %.4f (%d points): d sigma_P/d mu_core = %s Pa/(um/s^0.5), d peak/d mu_core = %s", ms, #x,
      H.pm(a1, a1e), H.pm(a2, a2e))
  S.trend_phase[#S.trend_phase + 1] = { mu_surr = ms, points = #x, dsigma_p = H.clean(a1), dsigma_p_se = H.clean(a1e),
                                        dpeak = H.clean(a2), dpeak_se = H.clean(a2e) }
end

H.substep_report(R, say, runs, preps)
local h5 = R:write()
say("wall time %.1f s (mode %s, workers %d); output %s", S.wall_s, opt.mode, opt.workers, h5)
sumfile:close()
if opt.plot then
  local ok = os.execute(("/usr/bin/python3 '%s/plot_hetero.py' stiff_sphere '%s' --out '%s'"):format(here, h5, opt.out))
  if not ok then io.stderr:write("stiff_sphere: plotting failed\n") end
end
