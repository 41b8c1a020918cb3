-- The main job (make demo): the paper's uniform tissue, prepared, aged and sheared.
--   N = 1000, φ = 0.77, Σ = 8.5 %, R̄ = 8.5 µm, E = 1e-3 MPa, ν = 0.5, µ = 0.045 µm/√s,
--   η = 0.005 with a ±10 % per-cell spread (the defaults; docs/model.md gives their source),
--   relaxed (FIRE), aged 1e5 s, sheared at γ̇ = 1e-5 1/s to γ = 0.5 with dt = 10 s.
-- Writes out/demo.h5 (H5MD) and out/demo_stress.png; prints σ_P, the strain at the
-- peak and the wall time.
-- With --readme FILE, the run's numbers are written into FILE's block between
-- <!-- demo:begin --> and <!-- demo:end --> (make demo: README.md; scripts/fill_block.lua).
-- Usage: tsim scripts/demo.lua [--quick] [--out DIR] [--readme FILE]
local quick, outdir, readme = false, "out", nil
local i = 1
while arg and arg[i] do
  if arg[i] == "--quick" then quick = true
  elseif arg[i] == "--out" then i = i + 1; outdir = arg[i]
  elseif arg[i] == "--readme" then i = i + 1; readme = arg[i]
  else error("demo.lua: unknown argument '" .. arg[i] .. "' (use --quick, --out DIR, --readme FILE)") end
  i = i + 1
end
os.execute("mkdir -p '" .. outdir .. "'")

local n, age_time, strain = 1000, 1e5, 0.5
if quick then n, age_time, strain = 200, 2e3, 0.02 end

local wall0 = tsim.clock()
local A = tsim.celltype{ name = "normal", E = 1e-3, nu = 0.5, mu = 0.045, eta = 0.005, eta_spread = 0.1 }
local t = tsim.tissue{ n = n, phi = 0.77, polydispersity = 0.085, radius = 8.5, type = A, seed = 1 }
local rel = t:relax()
print(("prepared: %d cells, box %.2f µm, FIRE %d iterations, max force %.2e µN"):format(
  t:n(), t:box(), rel.iterations, rel.max_force))
t:age{ time = age_time, dt = 10, progress = tsim.isatty(2) }
print(("aged %.0f s"):format(age_time))
local h5 = outdir .. "/demo.h5"
local r = t:shear{ rate = 1e-5, strain = strain, dt = 10, every = quick and 0.005 or 0.005,
                   output = h5, overwrite = true, frames = quick and 2 or 10, progress = tsim.isatty(2) }
local wall = tsim.clock() - wall0
print(("sigma_P = %.4g Pa at strain %.4g (largest sample of the curve)"):format(r.peak.stress, r.peak.strain))
local y = tsim.analysis.yield{ strain = r.strain, stress = r.stress, smooth = 9 }
print(("         %.4g Pa at strain %.4g (running mean over %d samples, %.3g of strain)"):format(
  y.sigma_p, y.strain_p, y.smooth, y.smooth * 0.005))
print(("shear: %d steps (%d extra sub-steps), %d neighbour-list rebuilds, largest stability number %.3g"):format(
  r.stats.steps, r.stats.substeps, r.stats.rebuilds, r.stats.max_stability))
print(("wall time %.2f s (shear %.2f s); output %s"):format(wall, r.wall, h5))
local png = outdir .. "/demo_stress.png"
local ok = os.execute(("/usr/bin/python3 scripts/plot_stress.py '%s' --out '%s' --title 'tsim demo: N=%d, phi=0.77, rate=1e-5/s'"):format(h5, png, n))
if ok then print("figure " .. png) else io.stderr:write("demo.lua: plotting failed (is python3-matplotlib installed?)\n") end

-- the numbers for README.md (make demo): one run of one tissue (seed 1), so no error bar
if readme then
  local cmd = "./tsim scripts/demo.lua" .. (quick and " --quick" or "") .. " --readme " .. readme
  local text = ([[
`%s` on %s UTC (tsim %s, %d cores), one tissue (seed 1, so no error bar):
N = %d, box %.2f µm, σ_P = %.4g Pa at γ = %.3g (%.3g Pa on the running mean over %d samples),
%.2f s of wall time on the program's clock, of which the shear is %.2f s (%d steps) and the
rest the preparation (FIRE, %g s of ageing); the figure is drawn after that.]]):format(
    cmd, os.date("!%Y-%m-%d %H:%M"), tsim.version, tsim.proc.ncpu(), t:n(), t:box(), r.peak.stress, r.peak.strain,
    y.sigma_p, y.smooth, wall, r.wall, r.stats.steps, age_time)
  dofile("scripts/fill_block.lua")(readme, "demo", text)
  print("numbers written into " .. readme)
end
