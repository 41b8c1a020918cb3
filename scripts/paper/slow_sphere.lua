-- Paper family 6 (Fig. TestSphereSimChangingMu): a sphere of slow cells (µ = 0.045 µm/√s)
-- of radius R_s at the box centre, in faster cells (µ = 0.065); E = E0 for every cell.
--   (a) ensemble-averaged stress–strain for four R_s;  (b) P(D²min) vs R_s
--   (plus ⟨D²min⟩(R_s), P(D²min) of core / surround / all and a cross-section).
-- φ = 0.77, Σ = 8.5 %, γ̇ = 1e-5 1/s, dt = 10 s, D²min at γ = 0.2 with Δt = 100 s.
-- The box holds the sphere as in stiff_sphere.lua: full mode uses the paper's N = 1000
-- (L ≈ 150 µm at R̄ = 8.5 µm, R_s = 70 µm < L/2); at any other N or R̄ the stated R_s are
-- multiplied by (N/1000)^{1/3}·R̄/8.5.
-- The prepared tissues are the same as stiff_sphere.lua's (shared through OUT/cache).
-- Usage: tsim scripts/paper/slow_sphere.lua [--quick|--medium|--full] [--out DIR]
--        [--workers K] [--replicas R] [--n N] [--reanalyse] [--no-cache] [--no-plot]
-- Writes DIR/slow_sphere.h5, .json, _summary.txt and slow_sphere_*.png.
local here = (arg and arg[0] or ""):match("^(.*)/[^/]*$") or "."
package.path = here .. "/?.lua;" .. package.path
local H = require "hetero_common"
local C = H.C
local opt = H.args(arg, "slow_sphere")
local R = C.results("slow_sphere", opt)
local S = R.summary
local E0 = H.E0

local n_full = 1000
local M = C.pick(opt, {
  quick = { n = 400, age_time = 5e3, reage = 500, strain = 0.25, rs = { 0, 35, 70 }, replicas = 2 },
  medium = { n = 1000, age_time = 1e5, reage = 5e3, strain = 0.4, rs = { 0, 35, 50, 70 }, replicas = 4 },
  full = { n = 1000, age_time = 1e5, reage = 5e3, strain = 0.4, rs = { 0, 35, 50, 70 }, replicas = 8 },
})
if opt.n then M.n = opt.n end
if opt.replicas then M.replicas = opt.replicas end
local N = M.n
local scale = H.rs_scale(N, n_full)
local classes = { "core", "surr" }
local mu_core, mu_surr = 0.045, 0.065

local say, sumfile = H.reporter(opt.out .. "/slow_sphere_summary.txt")
say("# slow_sphere (paper family 6), mode %s: N = %d, %d replicas, tsim %s", opt.mode, N, M.replicas,
    tostring(tsim.version))
say("# R_s given for the N = %d, R = %g um box; scale (N/%d)^(1/3) R/%g = %.4f applied%s", n_full, H.rs_radius,
    n_full, H.rs_radius, scale,
    math.abs(scale - 1) < 1e-12 and " (none: full size)" or "")
say("# prepared: uniform E0, mu 0.045, aged %g s; per condition: types assigned, re-aged %g s, sheared at %g 1/s",
    M.age_time, M.reage, H.scene.rate)

local conditions = {}
for k, rs in ipairs(M.rs) do
  conditions[k] = { key = ("rs_%d"):format(k), strain = M.strain, replicas = M.replicas, classes = classes,
                    keep_config = (k == #M.rs),
                    setup = function(t)
                      t:assign(tsim.celltype{ name = "surr", E = E0, mu = mu_surr, eta_spread = C.defaults.eta_spread }, nil)
                      if rs > 0 then
                        t:assign(tsim.celltype{ name = "core", E = E0, mu = mu_core, eta_spread = C.defaults.eta_spread },
                                 tsim.geometry.sphere{ radius = rs * scale })
                      end
                    end }
end

local runs, preps = H.run_all{ n = N, age_time = M.age_time, reage = M.reage, seed = 1, conditions = conditions,
                               name = "slow_sphere", out = opt.out, reanalyse = opt.reanalyse,
                               log = function(s) say("%s", s) end }
local box = runs.rs_1[1].box
local rs_act = {}
for k, rs in ipairs(M.rs) do rs_act[k] = rs * scale end
S.settings = { n = N, box = box, rs = M.rs, rs_actual = rs_act, rs_scale = scale, n_full = n_full,
               age_time = M.age_time, reage = M.reage, strain = M.strain, replicas = M.replicas,
               rate = H.scene.rate, dt = H.scene.dt, d2min_strain = H.scene.d2min_strain, lag = H.scene.lag,
               cutoff = H.scene.cutoff, window = H.window, hist_max = H.hist_max, hist_bins = H.hist_bins,
               types = { core = { E = E0, mu = mu_core }, surr = { E = E0, mu = mu_surr } } }
R:put("hist_centres", H.hist_centres(), "um^2")
R:put("rs_list", M.rs, "um")
R:put("rs_actual", rs_act, "um")
R:put("rs_scale", scale, "1")
R:put("n", N, "1")
R:put("box", box, "um")
say("# box %.2f um (L/2 = %.2f um); largest sphere R_s = %.2f um", box, box / 2, rs_act[#rs_act])

H.rs_series(R, say, runs, M.rs, rs_act, M.strain, ("mu %.3g inside, %.3g outside, E = E0"):format(mu_core, mu_surr))
local kc = ("rs_%d"):format(#M.rs)
if runs[kc][1].config then H.config(R, "config", runs[kc][1].config, classes) end

H.substep_report(R, say, runs, preps)
local h5 = R:write()
say("wall time %.1f s (mode %s, workers %d); output %s", S.wall_s, opt.mode, opt.workers, h5)
sumfile:close()
if opt.plot then
  local ok = os.execute(("/usr/bin/python3 '%s/plot_hetero.py' slow_sphere '%s' --out '%s'"):format(here, h5, opt.out))
  if not ok then io.stderr:write("slow_sphere: plotting failed\n") end
end
