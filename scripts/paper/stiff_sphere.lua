-- Paper family 5 (Fig. TestSphereSimSphRadius): a stiff sphere (E = 5 E0) of radius R_s
-- at the box centre, in soft cells (E = 0.5 E0); µ = 0.045 µm/√s everywhere (a–d).
--   (a) a cross-section (xy slab at z = L/2, coloured by type);
--   (b) ensemble-averaged stress–strain for six R_s;
--   (c) P(D²min) of the stiff, the soft and all cells at the largest R_s, with R_s = 0;
--   (d) P(D²min) vs R_s, inset ⟨D²min⟩(R_s);
--   (e–h) σ_P and the peak of P(D²min) over (µ_core, µ_surr) at the largest R_s.
-- φ = 0.77, Σ = 8.5 %, γ̇ = 1e-5 1/s, dt = 10 s, D²min at γ = 0.2 with Δt = 100 s.
--
-- The box must hold the sphere (R_s ≤ L/2; tsim.geometry.sphere refuses more).  The
-- paper puts R_s up to 70 µm into N = 1000 cells.  With the default R̄ = 8.5 µm
-- (docs/model.md) that box is ≈ 150 µm wide (L/2 ≈ 75 µm), so full mode runs the
-- paper's own scene: N = 1000 and R_s = 0, 20, 35, 50, 60, 70 µm (the 70 µm sphere holds
-- ≈ 42 % of the cells, ≈ 10 µm of soft cells between it and its periodic images).
-- The R_s values are stated for that box (N = 1000, R̄ = 8.5 µm); at any other N or R̄
-- (quick mode, --n, --radius) they are multiplied by L/L_paper = (N/1000)^{1/3}·R̄/8.5,
-- so each sphere keeps its volume fraction — the factor is printed and written to the
-- output (rs_scale).  No sphere is ever clipped.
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

H.sphere_n_full = 1000
local M = C.pick(opt, {
  quick = { n = 400, age_time = 5e3, reage = 500, strain = 0.25, strain_pd = 0.25,
            rs = { 0, 35, 70 }, replicas = 1, mu_grid = { 0.045, 0.07 }, pd_replicas = 1 },
  medium = { n = 1000, age_time = 1e5, reage = 5e3, strain = 0.4, strain_pd = 0.3,
             rs = { 0, 20, 35, 50, 60, 70 }, replicas = 4, mu_grid = { 0.045, 0.0575, 0.07 }, pd_replicas = 2 },
  full = { n = 1000, age_time = 1e5, reage = 5e3, strain = 0.4, strain_pd = 0.3,
           rs = { 0, 20, 35, 50, 60, 70 }, replicas = 8, mu_grid = { 0.045, 0.0575, 0.07 }, pd_replicas = 6 },
})
if opt.n then M.n = opt.n end
if opt.replicas then M.replicas, M.pd_replicas = opt.replicas, math.min(opt.replicas, M.pd_replicas) end
local N = M.n
local scale = H.rs_scale(N, H.sphere_n_full)
local classes = { "core", "surr" }

local say, sumfile = H.reporter(opt.out .. "/stiff_sphere_summary.txt")
say("# stiff_sphere (paper family 5), mode %s: N = %d, %d replicas (R_s series), %d (phase diagram), tsim %s",
    opt.mode, N, M.replicas, M.pd_replicas, tostring(tsim.version))
say("# R_s given for the N = %d, R = %g um box; scale (N/%d)^(1/3) R/%g = %.4f applied%s", H.sphere_n_full, H.rs_radius,
    H.sphere_n_full, H.rs_radius, scale,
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
local mask = {}
for j = 1, #M.mu_grid do mask[j] = {} ; for i = 1, #M.mu_grid do mask[j][i] = 1 end end
H.phase_section(R, say, runs, { grid = grid, mu = M.mu_grid, xkey = "mu_core", ykey = "mu_surr", xname = "mu_core",
                                yname = "mu_surr", classes = { "core", "surr" }, mask = mask, replicas = M.pd_replicas,
                                file = opt.out .. "/stiff_sphere_phase.h5" })

H.substep_report(R, say, runs, preps)
local h5 = R:write()
say("wall time %.1f s (mode %s, workers %d); output %s", S.wall_s, opt.mode, opt.workers, h5)
sumfile:close()
if opt.plot then
  local ok = os.execute(("/usr/bin/python3 '%s/plot_hetero.py' stiff_sphere '%s' --out '%s'"):format(here, h5, opt.out))
  if not ok then io.stderr:write("stiff_sphere: plotting failed\n") end
end
