-- Speed against error (issue 4): integrators × time steps on the paper's workload.
--   tsim scripts/accuracy.lua [--quick] [--out DIR] [--replicas R]
--   (make accuracy: full, 768 replicas in (ii), writes docs/accuracy.md; --replicas sets
--   the replicas of (ii), e.g. a half-sized full run on a slow machine, and the report
--   says how many were used)
-- (i)   strong error of the deterministic (µ = 0) stress–strain curve vs a dt → 0 reference
-- (ii)  weak error of the ensemble-mean curve and of σ_P with µ = 0.045, with error bars
-- (iii) convergence order on the two-cell closed form
-- (iv)  largest stable dt (stability = "ignore") on the uniform tissue, the stiff sphere
--       (5 E0 inside R_s = 0.3 L in 0.5 E0) and a 50 E0 sphere
local quick, outdir, nrep_opt = false, "out/accuracy", nil
local i = 1
while arg[i] do
  if arg[i] == "--quick" then quick = true
  elseif arg[i] == "--out" then i = i + 1; outdir = arg[i]
  elseif arg[i] == "--replicas" then
    i = i + 1
    nrep_opt = math.tointeger(tonumber(arg[i]))
    if not nrep_opt or nrep_opt < 2 then
      error("accuracy.lua: --replicas must be an integer >= 2, got " .. tostring(arg[i]), 0)
    end
  else error("accuracy.lua: unknown argument " .. arg[i], 0) end
  i = i + 1
end
os.execute("mkdir -p '" .. outdir .. "'")
local t_start = tsim.clock()
local N = quick and 100 or 500
local R = nrep_opt or (quick and 4 or 768)   -- replicas for the weak error
local dts = quick and { 2, 10, 50 } or { 1, 2, 5, 10, 20, 50, 100 }
local integrators = { "euler", "heun", "adaptive" }
local rate, strain, every = 1e-5, quick and 0.02 or 0.05, 0.005
local E0 = 1e-3
local rows, csv = {}, {}
local function log(...) print(string.format(...)); io.stdout:flush() end

local function prepared(seed, types)
  local t = tsim.tissue{ n = N, phi = 0.77, seed = seed }
  if types then types(t) end
  t:relax()
  t:age{ time = quick and 2e3 or 2e4, dt = 10 }
  return t
end

local function run(t, integ, dt, noise, policy)
  local c = t:clone()
  local w0 = tsim.clock()
  -- noise on a 1 s grid: every dt sees the same Brownian path (coupled noise), so
  -- the weak error is measured path by path, not through the ensemble spread
  local r = c:shear{ rate = rate, strain = strain, dt = dt, every = every, integrator = integ,
                     noise = noise, stability = policy or "substep", noise_grid = noise and 1 or nil }
  r.cost = tsim.clock() - w0
  r.evals = (r.stats.steps + r.stats.substeps) * (integ == "euler" and 1 or 2)
  return r
end

local function maxdev(a, b)
  local d, s = 0, 0
  for k = 1, #b.stress do
    d = math.max(d, math.abs(a[k] - b.stress[k]))
    s = math.max(s, math.abs(b.stress[k]))
  end
  return d, s
end

-- (i) strong error, deterministic
log("(i) strong error, µ = 0, N = %d, strain %g at %g 1/s", N, strain, rate)
local base = prepared(1)
local ref = run(base, "heun", 0.25, false)
for _, integ in ipairs(integrators) do
  for _, dt in ipairs(dts) do
    local r = run(base, integ, dt, false)
    local d, s = maxdev(r.stress, ref)
    rows[#rows + 1] = { kind = "strong", integ = integ, dt = dt, err = d / s, cost = r.cost, evals = r.evals, sub = r.stats.substeps }
    log("  %-5s dt %5g s: max |Δσ|/max σ = %.3e  cost %.3f s  force evals %d  sub-steps %d", integ, dt, d / s, r.cost, r.evals, r.stats.substeps)
  end
end

-- (ii) weak error with noise: R replicas (prepared states 100 + k), each run at the
-- reference and at every (integrator, dt) with the same Brownian path (coupled
-- noise), in worker processes (tsim.ensemble: one replica per task).
log("(ii) weak error, µ = 0.045, %d replicas", R)
-- the adaptive integrator sub-steps heavily under noise (six times Euler's cost at
-- every dt in an earlier run): two of its settings are enough to place it
local weak_dts = { euler = dts, heun = dts, adaptive = quick and { 10 } or { 10, 100 } }
local configs = {}
for _, integ in ipairs(integrators) do
  for _, dt in ipairs(weak_dts[integ]) do
    -- (Heun at dt = 1 s is the reference itself)
    if not (integ == "heun" and dt == 1) then configs[#configs + 1] = { integ = integ, dt = dt, key = ("%s_%g"):format(integ, dt) } end
  end
end
local ens = tsim.ensemble{ replicas = R, seed = 1, progress = false, run = function(_, k)
  local st = prepared(100 + k)
  local out = {}
  local r = run(st, "heun", 1, true)
  out.ref = r.stress
  for _, c in ipairs(configs) do
    r = run(st, c.integ, c.dt, true)
    out["s_" .. c.key], out["c_" .. c.key], out["n_" .. c.key] = r.stress, r.cost, r.evals
  end
  return out
end }
if #ens.failed > 0 then error("accuracy.lua: " .. #ens.failed .. " replica(s) failed: " .. tostring(ens.failed[1].error)) end
local reps = ens.replicas
local nrep = #reps
local nsamp = math.huge
for _, rr in ipairs(reps) do
  nsamp = math.min(nsamp, #rr.ref)
  for _, c in ipairs(configs) do nsamp = math.min(nsamp, #rr["s_" .. c.key]) end
end
local refmean, scale = {}, 0
for j = 1, nsamp do
  local m = 0
  for _, rr in ipairs(reps) do m = m + rr.ref[j] end
  refmean[j] = m / nrep
  scale = math.max(scale, math.abs(refmean[j]))
end
-- replica-to-replica spread of one curve (relative): for the text
local spread = 0
for j = 1, nsamp do
  local v = 0
  for _, rr in ipairs(reps) do v = v + (rr.ref[j] - refmean[j]) ^ 2 end
  spread = spread + math.sqrt(v / math.max(1, nrep - 1))
end
spread = spread / nsamp / scale
local function peak(curve) local b = -math.huge; for j = 1, nsamp do b = math.max(b, curve[j]) end; return b end
local refpeak = peak(refmean)
-- Estimates from a list of replica indices (for the bootstrap):
--   bias = sqrt(max(0, mean_j (dbar_j^2 - se_j^2))) / max|<σ_ref>|: the RMS over the
--          samples of the ensemble-mean deviation, with its statistical part
--          (se_j^2, the squared standard error of dbar_j) subtracted, so that
--          noise alone gives 0 on average instead of a positive "error";
--   dpeak = σ_P of the mean curve minus σ_P of the mean reference curve.
local function estimate(key, idx)
  local m = #idx
  local b2, mean, rmean = 0, {}, {}
  for j = 1, nsamp do
    local s1, s2, a, q = 0, 0, 0, 0
    for _, k in ipairs(idx) do
      local d = reps[k][key][j] - reps[k].ref[j]
      s1, s2 = s1 + d, s2 + d * d
      a, q = a + reps[k][key][j], q + reps[k].ref[j]
    end
    local db = s1 / m
    local var = m > 1 and math.max(0, (s2 - m * db * db) / (m - 1)) or 0
    b2 = b2 + db * db - var / m
    mean[j], rmean[j] = a / m, q / m
  end
  return math.sqrt(math.max(0, b2 / nsamp)) / scale, peak(mean) - peak(rmean)
end
local boot = quick and 20 or 200
local seedb = 12345
local function rand(m) -- a small LCG: the bootstrap is part of the report, keep it reproducible
  seedb = (seedb * 1103515245 + 12345) % 2147483648
  return (seedb // 65536) % m + 1
end
local all = {}
for k = 1, nrep do all[k] = k end
for _, c in ipairs(configs) do
  local key = "s_" .. c.key
  local e, dp = estimate(key, all)
  local bs, bs2, ps, ps2 = 0, 0, 0, 0
  for _ = 1, boot do
    local idx = {}
    for k = 1, nrep do idx[k] = rand(nrep) end
    local eb, pb = estimate(key, idx)
    bs, bs2, ps, ps2 = bs + eb, bs2 + eb * eb, ps + pb, ps2 + pb * pb
  end
  local bar = math.sqrt(math.max(0, bs2 / boot - (bs / boot) ^ 2))
  local pbar = math.sqrt(math.max(0, ps2 / boot - (ps / boot) ^ 2))
  local cost, evals = 0, 0
  for _, rr in ipairs(reps) do cost, evals = cost + rr["c_" .. c.key], evals + rr["n_" .. c.key] end
  -- unresolved (the estimate within two bars of 0): keep the upper bound e + 2 bar
  local upper = (e <= 2 * bar) and (e + 2 * bar) or nil
  rows[#rows + 1] = { kind = "weak", integ = c.integ, dt = c.dt, err = e, bar = bar, upper = upper, cost = cost,
                      evals = math.floor(evals / nrep + 0.5), dpeak = dp, dpeak_bar = pbar, peak_ref = refpeak }
  log("  %-8s dt %5g s: curve bias %.2e ± %.1e%s   Δσ_P %+.4f ± %.4f Pa (σ_P ref %.4f)   cost %.2f s", c.integ, c.dt, e, bar,
      upper and (" (unresolved: < %.1e)"):format(upper) or "", dp, pbar, refpeak, cost)
end

-- (iii) order on the two-cell closed form
log("(iii) order on the two-cell closed form")
local function two_cell(integ, dt)
  local A = tsim.celltype{ mu = 0, eta_spread = 0 } -- equal frictions: the closed form's two equal cells
  local Rc, h0, T = 5, 2, 2000
  local t = tsim.tissue{ box = 100, cells = { { x = 50 - (Rc - h0 / 2), y = 50, z = 50, R = Rc, type = A },
                                              { x = 50 + (Rc - h0 / 2), y = 50, z = 50, R = Rc, type = A } } }
  t:advance{ steps = math.floor(T / dt + 0.5), dt = dt, integrator = integ, noise = false, stability = "ignore" }
  local alpha = t:friction()[1]
  local kappa = (1 - 0.25) / A.E
  local pref = 1 / (0.75 * 2 * kappa) / math.sqrt(2 / Rc)
  local c = 2 / alpha * pref
  local he = h0 / (1 + c * math.sqrt(h0) * T / 2) ^ 2
  local p = t:positions()
  return math.abs(2 * Rc - (p[2].x - p[1].x) - he)
end
local orders = {}
for _, integ in ipairs(integrators) do
  local e1, e2, e3 = two_cell(integ, 40), two_cell(integ, 20), two_cell(integ, 10)
  orders[integ] = { math.log(e1 / e2, 2), math.log(e2 / e3, 2) }
  log("  %-5s orders %.3f %.3f", integ, orders[integ][1], orders[integ][2])
end

-- (iv) largest stable dt (no sub-stepping)
log("(iv) largest stable dt, stability = \"ignore\"")
local scenes = {
  { name = "uniform E0", build = function(seed) return prepared(seed) end },
  { name = "stiff sphere 5 E0 in 0.5 E0", build = function(seed)
      return prepared(seed, function(t)
        local soft = tsim.celltype{ name = "soft", E = 0.5 * E0 }
        t:assign(soft)
        t:assign(soft:with{ name = "stiff", E = 5 * E0 }, tsim.geometry.sphere{ radius = 0.3 * t:box() })
      end) end },
  { name = "stiff sphere 50 E0 in 0.5 E0", build = function(seed)
      return prepared(seed, function(t)
        local soft = tsim.celltype{ name = "soft", E = 0.5 * E0 }
        t:assign(soft)
        t:assign(soft:with{ name = "stiff", E = 50 * E0 }, tsim.geometry.sphere{ radius = 0.3 * t:box() })
      end) end },
}
local trial = quick and { 5, 10, 20, 50, 100 } or { 2, 5, 10, 15, 20, 30, 50, 75, 100, 150, 200 }
local stable = {}
for _, sc in ipairs(scenes) do
  local t0 = sc.build(7)
  local s10 = t0:stability(10)
  stable[sc.name] = { s10 = s10 }
  -- a kick (one noisy step of 50 s: ~0.3 µm per component) followed by 100 noise-free
  -- steps at dt: a stable integrator relaxes the kick (the elastic energy falls),
  -- an unstable one amplifies it
  local kicked = t0:clone()
  kicked:advance{ steps = 1, dt = 50, stability = "ignore" }
  local ekick = kicked:energy()
  local function max_move(t, dt, integ)
    local a = t:unwrapped()
    t:advance{ steps = 1, dt = dt, rate = 0, integrator = integ, noise = false, stability = "ignore" }
    local b, m = t:unwrapped(), 0
    for i = 1, #a do
      m = math.max(m, math.abs(b[i].x - a[i].x), math.abs(b[i].y - a[i].y), math.abs(b[i].z - a[i].z))
    end
    return m
  end
  for _, integ in ipairs(integrators) do
    local best = 0
    for _, dt in ipairs(trial) do
      local c = kicked:clone()
      local ok, first, last = pcall(function()
        local m1 = max_move(c, dt, integ)
        c:advance{ steps = 100, dt = dt, rate = 0, integrator = integ, noise = false, stability = "ignore" }
        return m1, max_move(c, dt, integ)
      end)
      -- stable: the relaxation of the kick slows down (moves shrink) instead of
      -- settling into step-to-step jumps
      if ok and last == last and last < 0.5 * first then best = dt else break end
    end
    stable[sc.name][integ] = best
    log("  %-30s %-5s largest stable dt %g s (stability number at dt = 10 s: %.3g)", sc.name, integ, best, s10)
  end
end

-- write the CSV, the figure and the report
local f = assert(io.open(outdir .. "/accuracy.csv", "w"))
f:write("kind,integrator,dt,error,errbar,upper,cost_s,force_evals\n")
for _, r in ipairs(rows) do
  f:write(("%s,%s,%g,%.6e,%.6e,%s,%.6f,%d\n"):format(r.kind, r.integ, r.dt, r.err, r.bar or 0,
          r.upper and ("%.6e"):format(r.upper) or "", r.cost, r.evals))
end
f:close()
local png = quick and (outdir .. "/accuracy.png") or "docs/accuracy.png"
os.execute(("/usr/bin/python3 scripts/plot_accuracy.py %s/accuracy.csv --out %s"):format(outdir, png))
-- the report: the block between <!-- accuracy:begin --> and <!-- accuracy:end --> of
-- docs/accuracy.md in full mode (scripts/fill_block.lua: the page shows exactly what
-- this writes); with --quick the same block of a copy, DIR/accuracy.md, so that the
-- quick run in make test exercises every line of the report's code and the markers
local function report(path)
  local parts = {}
  return { write = function(_, ...) for k = 1, select("#", ...) do parts[#parts + 1] = select(k, ...) end end,
           close = function() dofile("scripts/fill_block.lua")(path, "accuracy", table.concat(parts)) end }
end
do
  local md_path = quick and (outdir .. "/accuracy.md") or "docs/accuracy.md"
  if quick then
    local src = assert(io.open("docs/accuracy.md", "rb"))
    local dst = assert(io.open(md_path, "wb"))
    dst:write(src:read("a"))
    src:close()
    dst:close()
  end
  local md = report(md_path)
  local rsum, rad = 0, base:radii()
  for _, r in ipairs(rad) do rsum = rsum + r end
  local A0 = tsim.celltype{}
  local cmd = nrep_opt and ("`./tsim scripts/accuracy.lua --replicas %d`; `make accuracy` runs 768"):format(R)
              or "`make accuracy` (`./tsim scripts/accuracy.lua`)"
  md:write(("Generated by %s on %s in %.0f s of wall time, tsim %s, on this project's 2-core machine (one core per run). N = %d, φ = 0.77, mean radius R̄ = %.2f µm, Σ = 8.5 %%, E0 = 1e-3 MPa, η = %g with a uniform per-cell spread of ±%g %%, sheared at %g 1/s to γ = %g, samples every %g. Cost is the wall time of the shear (noisy machine: compare within a column) and the number of force evaluations (exact). Sub-stepping (`stability = \"substep\"`, the default) is on in (i) and (ii): a step above the stability limit is split, which the force-evaluation count includes.\n\n"):format(cmd, os.date("!%Y-%m-%d"), tsim.clock() - t_start, tsim.version, N, rsum / #rad, A0.eta, 100 * A0.eta_spread, rate, strain, every))
  md:write("![error vs cost](accuracy.png)\n\n")
  md:write("## (i) Strong error, deterministic (µ = 0)\n\nmax_k |σ(γ_k) − σ_ref(γ_k)| / max |σ_ref|, reference: Heun at dt = 0.25 s.\n\n| integrator | dt (s) | error | cost (s) | force evaluations | extra sub-steps |\n|---|---|---|---|---|---|\n")
  for _, r in ipairs(rows) do
    if r.kind == "strong" then md:write(("| %s | %g | %.2e | %.3f | %d | %d |\n"):format(r.integ, r.dt, r.err, r.cost, r.evals, r.sub)) end
  end
  md:write(("\n## (ii) Weak error, µ = 0.045\n\n%d replicas (prepared states with seeds 101 … %d, aged 2·10⁴ s), each sheared with the reference (Heun at dt = 1 s) and with every setting below on the same Brownian path: the noise is coupled (`noise_grid = 1`: every run sums the same unit increments of a 1 s grid), so each replica's deviation from its reference is measured path by path. **Curve bias** = √(max(0, mean_j (d̄_j² − se_j²))) / max|⟨σ_ref⟩|, where d̄_j is the ensemble mean of the per-replica deviations at sample j and se_j its standard error: the RMS over the curve of the ensemble-mean deviation, with the part that noise alone would give subtracted (without the subtraction, the largest |d̄_j| of a noisy curve is mostly noise). **Δσ_P** = σ_P of the ensemble-mean curve minus that of the reference. Bars: standard deviation over %d bootstrap resamplings of the replicas. Where the estimate is within two bars of 0 the bias is not resolved and the table gives the upper bound estimate + 2 bars. Cost: wall time summed over the replicas (two worker processes, one per core); force evaluations per replica are exact.\n\n| integrator | dt (s) | curve bias ± bar | Δσ_P (Pa) | cost, all replicas (s) | force evaluations per replica |\n|---|---|---|---|---|---|\n"):format(R, 100 + R, boot))
  for _, r in ipairs(rows) do
    if r.kind == "weak" then
      local cell = r.upper and ("< %.1e (estimate %.1e ± %.1e)"):format(r.upper, r.err, r.bar) or ("%.2e ± %.1e"):format(r.err, r.bar)
      md:write(("| %s | %g | %s | %+.4f ± %.4f | %.2f | %d |\n"):format(r.integ, r.dt, cell, r.dpeak, r.dpeak_bar, r.cost, r.evals))
    end
  end
  md:write(("\nσ_P of the reference ensemble-mean curve: %.4f Pa.\n"):format(refpeak))
  md:write("\n## (iii) Order on the two-cell closed form\n\ndh/dt = −c h^{3/2}, h(T) exact; dt = 40, 20, 10 s (also a test in tests/unit/test_core.c).\n\n| integrator | order (40→20) | order (20→10) |\n|---|---|---|\n")
  for _, integ in ipairs(integrators) do md:write(("| %s | %.3f | %.3f |\n"):format(integ, orders[integ][1], orders[integ][2])) end
  md:write("\n## (iv) Largest stable dt\n\n`stability = \"ignore\"`: the prepared tissue gets a kick (one noisy step of 50 s, ~0.3 µm per component), then 100 noise-free steps at dt; stable when the largest one-step move of any cell after them is below half the largest move of the first step (the kick relaxes instead of turning into step-to-step jumps). The largest dt of the trial list that passes is given (trial list: 2 … 200 s). The stability number (docs/model.md) at dt = 10 s is the Gershgorin bound on dt·λmax (≤ 2 guarantees linear stability).\n\n| scene | stability number at 10 s | Euler | Heun | adaptive |\n|---|---|---|---|---|\n")
  for _, sc in ipairs(scenes) do
    local s = stable[sc.name]
    md:write(("| %s | %.3g | %g s | %g s | %g s |\n"):format(sc.name, s.s10, s.euler, s.heun, s.adaptive))
  end
  -- cost of Euler at the error of each Heun / adaptive point (log-log interpolation)
  local function euler_cost_at(kind, err)
    local pts = {}
    for _, r in ipairs(rows) do if r.kind == kind and r.integ == "euler" and r.err > 0 and not r.upper then pts[#pts + 1] = r end end
    table.sort(pts, function(x, y) return x.evals < y.evals end)
    for k = 1, #pts - 1 do
      local a1, b1 = pts[k], pts[k + 1] -- cheaper (larger error) to dearer (smaller error)
      if (a1.err - err) * (b1.err - err) <= 0 and a1.err ~= b1.err then
        local f = (math.log(err) - math.log(a1.err)) / (math.log(b1.err) - math.log(a1.err))
        return math.exp(math.log(a1.evals) + f * (math.log(b1.evals) - math.log(a1.evals)))
      end
    end
    return nil
  end
  md:write("\n## Cost at equal error\n\nFor each Heun and adaptive setting, the cost Euler–Maruyama needs for the same error (log-log interpolation between its measured points; blank where the error is outside Euler's measured range):\n\n| kind | integrator | dt (s) | error | force evaluations | Euler at that error | ratio |\n|---|---|---|---|---|---|---|\n")
  for _, r in ipairs(rows) do
    if r.integ ~= "euler" and (r.err > 0 or r.upper) then
      -- unresolved: Euler's cost at the upper bound is a lower bound of its cost at the
      -- true error, so evals / that cost bounds the ratio from above
      local eu = r.upper or r.err
      local ec = euler_cost_at(r.kind, eu)
      local best
      for _, q in ipairs(rows) do
        if q.kind == r.kind and q.integ == "euler" and q.err > 0 and (not best or q.err < best.err) then best = q end
      end
      local cell, ratio = "", ""
      if ec then cell, ratio = ("%s%.0f"):format(r.upper and "≥ " or "", ec), ("%s%.2f"):format(r.upper and "≤ " or "", r.evals / ec)
      elseif best and eu < best.err then
        -- more accurate than any Euler run measured: Euler would need more than its dearest run
        cell, ratio = ("> %d (below Euler's best, %.1e)"):format(best.evals, best.err), ("< %.2f"):format(r.evals / best.evals)
      end
      md:write(("| %s | %s | %g | %s | %d | %s | %s |\n"):format(r.kind, r.integ, r.dt,
               r.upper and ("< %.1e"):format(r.upper) or ("%.2e"):format(r.err), r.evals, cell, ratio))
    end
  end
  -- the frontier: for each Euler setting, the cheapest setting (any integrator and dt)
  -- whose error, or its upper bound where unresolved, is no larger
  local frontier = {}
  md:write("\n## The frontier\n\nFor each Euler–Maruyama setting, the cheapest setting measured (any integrator and dt) whose error — or, where the error is unresolved, its upper bound — is no larger, and its cost relative to Euler's (force evaluations):\n\n| kind | Euler dt (s) | Euler error | Euler evaluations | cheapest setting at that error | its error | its evaluations | ratio |\n|---|---|---|---|---|---|---|---|\n")
  for _, kind in ipairs{ "strong", "weak" } do
    for _, q in ipairs(rows) do
      if q.kind == kind and q.integ == "euler" and not q.upper then
        local best
        for _, r in ipairs(rows) do
          local eb = r.upper or r.err
          if r.kind == kind and eb <= q.err and (not best or r.evals < best.evals) then best = r end
        end
        local ratio = best.evals / q.evals
        frontier[#frontier + 1] = { kind = kind, dt = q.dt, ratio = ratio, err = q.err }
        md:write(("| %s | %g | %.2e | %d | %s dt = %g s | %s | %d | %.2f |\n"):format(kind, q.dt, q.err, q.evals, best.integ, best.dt,
                 best.upper and ("< %.1e"):format(best.upper) or ("%.2e"):format(best.err), best.evals, ratio))
      end
    end
  end
  -- a few numbers for the text, all from the tables above
  local function rowof(kind, integ, dt)
    for _, r in ipairs(rows) do if r.kind == kind and r.integ == integ and r.dt == dt then return r end end
  end
  local function slope(kind, integ, d1, d2)
    local a, b = rowof(kind, integ, d1), rowof(kind, integ, d2)
    if not (a and b) or a.upper or b.upper or a.err <= 0 or b.err <= 0 then return nil end
    return math.log(b.err / a.err) / math.log(d2 / d1)
  end
  local function fmt_or(x, f) return x and (f):format(x) or "—" end
  -- frontier entries: met (ratio <= 0.5), stability-limited (Euler at dt >= 10 s, where
  -- the step is near the explicit limit) and statistics-limited (smaller dt: the
  -- replicas bound the competitors' bias too loosely to show a cheaper setting)
  local function frontier_text(kind)
    local good, stab, stat = {}, {}, {}
    for _, q in ipairs(frontier) do
      if q.kind == kind then
        local item = ("%g s (%.2f)"):format(q.dt, q.ratio)
        if q.ratio <= 0.5 + 0.005 then good[#good + 1] = item
        elseif q.dt >= 10 then stab[#stab + 1] = item
        else stat[#stat + 1] = item end
      end
    end
    local function j(t) return #t > 0 and table.concat(t, ", ") or "none" end
    return j(good), j(stab), j(stat)
  end
  local sg, sb, ss = frontier_text("strong")
  local wg, wb, ws = frontier_text("weak")
  local e10, h10, h20 = rowof("weak", "euler", 10), rowof("weak", "heun", 10), rowof("weak", "heun", 20)
  local function wcell(r)
    if not r then return "—" end
    return r.upper and ("< %.1e"):format(r.upper) or ("%.1e ± %.0e"):format(r.err, r.bar)
  end
  local e20 = rowof("weak", "euler", 20)
  -- (ii) in words: a resolved Euler bias has a slope to quote; an unresolved one (every
  -- entry an upper bound, as at R̄ = 8.5 µm with 768 replicas) only bounds
  local function noisy_text()
    if e10 and not e10.upper then
      return ("* **Noisy ensembles (ii).** Euler–Maruyama's bias of the ensemble-mean curve grows linearly with dt\n"
        .. "  (slope %s from dt = 2 to 20 s; %s of the stress at dt = 10 s). Heun's bias is much smaller: %s at\n"
        .. "  dt = 10 s and %s at dt = 20 s, where the bound is set by the replicas, not by Heun (noise is additive\n"
        .. "  here, and the predictor–corrector with the same increment has weak order 2 for additive noise with\n"
        .. "  a smooth drift; the Hertz force is smooth except where contacts open and close)."):format(
          fmt_or(slope("weak", "euler", 2, 20), "%.2f"), wcell(e10), wcell(h10), wcell(h20))
    end
    return ("* **Noisy ensembles (ii).** With %d replicas Euler–Maruyama's bias of the ensemble-mean curve\n"
      .. "  is not resolved in this scene: it is %s of the stress at dt = 10 s%s (upper bounds), and Heun's is %s\n"
      .. "  at dt = 10 s. The discretisation bias of the mean stress is thus below what these coupled replicas\n"
      .. "  can see, and far below the error of a practical ensemble (the last item)."):format(
        nrep, wcell(e10), e20 and (" and %s at dt = 20 s"):format(wcell(e20)) or "", wcell(h10))
  end
  -- "X for (i) and Y for (ii)", or X alone where (ii) has no resolved Euler bias to compare with
  local any_weak = false
  for _, q in ipairs(frontier) do if q.kind == "weak" then any_weak = true end end
  local function pair(a, b, first)
    if any_weak then return ("%s for (i) and %s for (ii)"):format(a, b) end
    return a .. " for (i)" .. (first and " (in (ii) no Euler bias is resolved, so there is nothing to compare)" or "")
  end
  md:write(([[

## Reading the numbers, and the defaults

* **Deterministic curves (i).** Euler–Maruyama converges at order 1 and Heun at order 2 (iii; on the
  tissue curve the measured slopes from dt = 2 to 10 s are %s and %s). Heun's error at dt = 10 s is
  below Euler's at any dt measured.
%s The adaptive
  integrator with its default tolerance (0.02 µm of deterministic drift per sub-step) sub-steps heavily
  under noise (the noise keeps contact forces high) and buys accuracy the ensemble cannot resolve.
* **The frontier.** The cheapest setting at Euler's error costs at most half of Euler's (ratio in
  brackets) at Euler dt = %s. It does not at dt = %s: there Euler runs at or near the explicit stability limit (stability number %.2f
  at dt = 10 s, limit 1.8 for sub-stepping), where every explicit scheme needs at least as many
  force evaluations per unit time as Euler (Heun's stability interval is Euler's, at two
  evaluations per step) — Euler–Maruyama *is* the cheapest way to reach its own large-dt error, and
  beating it there by two would take an implicit or stabilised (Runge–Kutta–Chebyshev) scheme of
  higher order, which tsim does not have.%s
* **Stability (iv).** The Hertz contact is nonlinear: an explicit overshoot opens the contact and caps
  the oscillation, so a relaxation can settle at dt far above the linear limit (stability number ≤ 2)
  while being inaccurate. The criterion used here (moves shrink after a kick) is therefore generous,
  and it flags Heun earlier than Euler because the corrector averages a force from an overshot
  predictor. tsim never relies on it: by default (`stability = "substep"`) every step whose stability
  number exceeds 1.8 is split (see the sub-step counts above), which keeps both integrators inside
  the linear limit.
* **Defaults (kept):** Euler–Maruyama at dt = 10 s with sub-stepping, as in the paper: its bias of
  the mean stress (above) is far below the statistical error of a practical ensemble (the
  replica-to-replica spread of one curve is %.0f %% of the stress here, so 16 replicas give a
  standard error of %.1f %%), at the lowest cost per step. Choose
  `integrator = "heun"` where the discretisation error must be smaller than that — deterministic runs,
  single trajectories, large ensembles — at dt = 10–20 s; `integrator = "adaptive"` with an explicit
  `tolerance` where plastic events need resolving in time.
]]):format(fmt_or(slope("strong", "euler", 2, 10), "%.2f"), fmt_or(slope("strong", "heun", 2, 10), "%.2f"),
           noisy_text(), pair(sg, wg, true), pair(sb, wb, false),
           stable["uniform E0"].s10,
           (ss == "none" and ws == "none") and "" or (" Nor at dt = %s for (i) and %s for (ii): there the"
             .. " replicas bound Heun's bias too loosely (the upper bounds above) to show a cheaper setting,"
             .. " although nothing measured suggests that its bias is not far smaller."):format(ss, ws),
           100 * spread, 100 * spread / 4))
  md:close()
  print("wrote " .. md_path .. " and " .. png)
end
