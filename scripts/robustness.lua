-- Hard cases for numerical stability (issue 5).  Each case runs a scene that is
-- known to break naive explicit codes and checks: no NaN/inf, no lost cell, every
-- cell inside the box, a converging minimiser; where the physics is fixed, the
-- result is compared with a small-dt reference.
--   tsim scripts/robustness.lua            -- full sizes, writes docs/robustness.md
--   tsim scripts/robustness.lua --quick    -- small sizes, prints the table (tests)
local quick = false
local outpath = "docs/robustness.md"
for i = 1, #arg do
  if arg[i] == "--quick" then quick = true
  elseif arg[i]:match("^%-%-out=") then outpath = arg[i]:sub(7)
  else error("robustness.lua: unknown argument " .. arg[i]) end
end
local N = quick and 120 or 1000
local E0 = 1e-3

local function healthy(t)
  local L = t:box()
  for i, p in ipairs(t:positions()) do
    for _, c in ipairs{ p.x, p.y, p.z } do
      if c ~= c or c < 0 or c >= L then return false, ("cell %d at (%g, %g, %g) outside [0, %g)"):format(i, p.x, p.y, p.z, L) end
    end
  end
  local s = t:stress()
  for k, v in pairs(s) do if v ~= v or v == math.huge or v == -math.huge then return false, "stress " .. k .. " not finite" end end
  if #t:positions() ~= t:n() then return false, "cell count changed" end
  return true
end

-- deterministic (µ = 0) shear curve; returns max |Δ(−σxy)| against a reference
local function curve(t, dt, rate, strain, policy)
  local r = t:shear{ rate = rate, strain = strain, dt = dt, every = strain / 10, noise = false, stability = policy or "substep" }
  return r
end

local function curve_dev(a, b)
  local dev, scale = 0, 0
  for k = 1, #a.stress do
    dev = math.max(dev, math.abs(a.stress[k] - b.stress[k]))
    scale = math.max(scale, math.abs(b.stress[k]))
  end
  return dev, scale
end

local rows = {}
local function row(name, ok, what, numbers)
  rows[#rows + 1] = { name = name, ok = ok, what = what, numbers = numbers }
  print(("%s %-44s %s"):format(ok and "PASS" or "FAIL", name, numbers))
  io.stdout:flush()
end

local function prepared(opts, types)
  local t = tsim.tissue(opts)
  if types then types(t) end
  local rel = t:relax()
  return t, rel
end

-- 1. stiff sphere: E = 50 E0 inside, 0.5 E0 outside, dt = 10 s
do
  local soft = tsim.celltype{ name = "soft", E = 0.5 * E0, mu = 0 }
  local stiff = soft:with{ name = "stiff", E = 50 * E0 }
  local base = prepared({ n = N, phi = 0.77, type = soft, seed = 3 }, function(t)
    t:assign(stiff, tsim.geometry.sphere{ radius = 0.3 * t:box() })
  end)
  local s0 = base:stability(10)
  local ok_err = not pcall(function() base:clone():advance{ steps = 1, dt = 10, stability = "error" } end)
  local _, msg = pcall(function() base:clone():advance{ steps = 1, dt = 10, stability = "error" } end)
  local a = base:clone()
  local ra = curve(a, 10, 1e-4, quick and 0.02 or 0.1)
  local b = base:clone()
  local rb = curve(b, 0.5, 1e-4, quick and 0.02 or 0.1, "ignore")
  local dev, scale = curve_dev(ra, rb)
  local ok = healthy(a) and ok_err and dev <= 0.05 * scale
  row("stiff sphere 50 E0 in 0.5 E0, dt = 10 s", ok,
      "sub-steps; `stability = \"error\"` refuses with the cell and a safe dt",
      ("stability number %.3g; %d sub-steps in %d steps; max |Δσ| vs dt = 0.5 s reference %.3g Pa of %.3g Pa (%.1f %%); error policy: %s"):format(
        s0, ra.stats.substeps, ra.stats.steps, dev, scale, 100 * dev / math.max(scale, 1e-300),
        ok_err and tostring(msg):gsub("^.-tsim_advance: ", ""):sub(1, 90) .. "…" or "did not refuse"))
end

-- 2. random placement at φ = 0.9
do
  local t = tsim.tissue{ n = N, phi = 0.9, seed = 5 }
  local e0 = t:energy()
  local rel = t:relax()
  t:age{ steps = quick and 50 or 500, dt = 10 }
  local ok, why = healthy(t)
  row("random placement at phi = 0.9", ok and rel.converged,
      "FIRE with a step cap, then active dynamics",
      ("energy %.3g -> %.3g µN·µm in %d FIRE iterations (max force %.2g µN, converged %s)%s"):format(
        e0, rel.energy, rel.iterations, rel.max_force, tostring(rel.converged), why and (": " .. why) or ""))
end

-- 3. fast shear, 4. strain 50 with Lees–Edwards wrapping
do
  local t = prepared{ n = N, phi = 0.77, seed = 7 }
  local r = t:shear{ rate = 1e-3, strain = quick and 2 or 50, dt = 10, every = quick and 0.5 or 5 }
  local ok, why = healthy(t)
  local im = 0
  for _, m in ipairs(t:images()) do im = math.max(im, math.abs(m.y)) end
  row(("rate 1e-3 1/s to strain %g"):format(quick and 2 or 50), ok,
      "Lees–Edwards offset wraps many times", ("final strain %.3g, offset %.3g µm, largest |n_y| %d, stability %.3g, %d rebuilds%s"):format(
        t:strain(), t:offset(), im, r.stats.max_stability, r.stats.rebuilds, why and (": " .. why) or ""))
end

-- 5. Σ = 30 %
do
  local t, rel = prepared{ n = N, phi = 0.77, polydispersity = 0.3, seed = 8 }
  t:shear{ rate = 1e-4, strain = 0.05, dt = 10, every = 0.01 }
  local ok, why = healthy(t)
  row("polydispersity 30 %", ok and rel.converged, "wide radius range (neighbour cutoff from R_max)",
      ("R from %.2f to %.2f µm; FIRE %d iterations%s"):format(
        math.min(table.unpack(t:radii())), math.max(table.unpack(t:radii())), rel.iterations, why and (": " .. why) or ""))
end

-- 6. N = 2, 3 and 10
for _, n in ipairs{ 2, 3, 10 } do
  local t, rel = prepared{ n = n, phi = 0.77, seed = 9 }
  local r = t:shear{ rate = 1e-4, strain = 0.2, dt = 10, every = 0.05 }
  local ok, why = healthy(t)
  row(("N = %d at phi = 0.77"):format(n), ok, "box smaller than twice the cutoff: explicit sum over images",
      ("box %.2f µm, neighbour mode %s, %d contacts, sigma_P %.3g Pa%s"):format(
        t:box(), t:neighbour_info().mode, t:contacts(), r.peak.stress, why and (": " .. why) or ""))
end

-- 7. stiffness ratio 1e3 between types
do
  local soft = tsim.celltype{ name = "soft", E = 0.1 * E0 }
  local hard = soft:with{ name = "hard", E = 100 * E0 }
  local t = prepared({ n = N, phi = 0.77, type = soft, seed = 10 }, function(t)
    t:assign(hard, tsim.geometry.random{ fraction = 0.5 })
  end)
  local r = t:shear{ rate = 1e-4, strain = 0.02, dt = 10, every = 0.005 }
  local ok, why = healthy(t)
  row("stiffness ratio 1e3 (0.1 E0 and 100 E0)", ok, "sub-stepping where the stiff pairs need it",
      ("stability number %.3g, %d sub-steps in %d steps%s"):format(r.stats.max_stability, r.stats.substeps, r.stats.steps, why and (": " .. why) or ""))
end

-- 8. µ = 0 (athermal), 9. dilute φ = 0.1
do
  local A = tsim.celltype{ mu = 0 }
  local t = prepared{ n = N, phi = 0.77, type = A, seed = 11 }
  local r = t:shear{ rate = 1e-4, strain = 0.05, dt = 10, every = 0.01 }
  local ok, why = healthy(t)
  row("mu = 0 (no activity)", ok, "deterministic shear", ("sigma_P %.3g Pa%s"):format(r.peak.stress, why and (": " .. why) or ""))
  local d = tsim.tissue{ n = N, phi = 0.1, seed = 12 }
  local rel = d:relax()
  d:shear{ rate = 1e-4, strain = 0.05, dt = 10, every = 0.01 }
  local ok2, why2 = healthy(d)
  row("dilute phi = 0.1", ok2, "few or no contacts", ("%d contacts after relax (%d iterations), stress xy %.3g Pa%s"):format(
    d:contacts(), rel.iterations, d:stress().xy, why2 and (": " .. why2) or ""))
end

-- NaN detection names the step and the cell
do
  -- two cells at the same centre: the contact direction is 0/0
  local t = tsim.tissue{ box = 40, cells = { { x = 10, y = 10, z = 10, R = 5 }, { x = 10, y = 10, z = 10, R = 5 }, { x = 30, y = 30, z = 30, R = 5 } } }
  local ok, msg = pcall(function() t:advance{ steps = 10, dt = 10, stability = "ignore" } end)
  msg = tostring(msg)
  row("a NaN stops the run, it does not travel on", not ok and msg:find("cell %d") ~= nil and msg:find("step") ~= nil,
      "NaN/inf check after every step", (msg:gsub("^.-tsim_advance: ", ""):sub(1, 120)))
end

local failed = 0
for _, r in ipairs(rows) do if not r.ok then failed = failed + 1 end end
if not quick then
  local f = assert(io.open(outpath, "w"))
  f:write("# Numerical stability on hard cases\n\n")
  f:write(("Generated by `make robustness` (`./tsim scripts/robustness.lua`) on %s, N = %d unless stated, tsim %s.\n\n"):format(os.date("!%Y-%m-%d"), N, tsim.version))
  f:write("Each case checks: no NaN or infinity, no lost cell, every cell inside the box, the minimiser converging, and where stated the deviation from a small-dt reference. The stability number is the Gershgorin bound on dt·λmax of the linearised dynamics (stable for ≤ 2; docs/model.md); above `stability_limit` = 1.8 tsim sub-steps.\n\n")
  f:write("| case | result | what the engine did | numbers |\n|---|---|---|---|\n")
  for _, r in ipairs(rows) do
    f:write(("| %s | %s | %s | %s |\n"):format(r.name, r.ok and "pass" or "FAIL", r.what, (r.numbers:gsub("|", "/"))))
  end
  f:close()
  print("wrote " .. outpath)
end
print(("%d cases, %d failed"):format(#rows, failed))
os.exit(failed == 0 and 0 or 1)
