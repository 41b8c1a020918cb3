-- test_relax — t:relax{ method } and tsim.protocol.aqs{ method, warm } (issue 23):
-- the minimisers reach the same minimum (their stresses differ by what the stopping
-- rule allows, and the difference shrinks with ftol), warm starts change no converged
-- state beyond that, cyclic AQS avalanche statistics agree between methods in
-- distribution, and the history fields and errors.
local T = require "check"
local P = tsim.protocol
local METHODS = { "fire", "cg", "fire1" }

-- a minimised start: N = 300, φ = 0.8
local base = tsim.tissue{ n = 300, phi = 0.8, seed = 3 }
base:relax{ ftol = 1e-8, max_iter = 1000000 }
local R = base:radii()
local Rm = 0
for i = 1, #R do Rm = Rm + R[i] / #R end
local V = base:box() ^ 3

-- The stress the stopping rule allows: a state with |F_i| <= ftol differs from the
-- minimum by contact forces of order ftol, so σ by at most Σ_contacts |r_ij| ftol / V
-- <= N_c · 2 R̄ · ftol / V (µN/µm² = 1e6 Pa).
local function sigma_tol(t, ftol) return t:contacts() * 2 * Rm * ftol / V * 1e6 end

-- three elastic increments of 1e-4 from the start, minimised by `m` to ftol (each
-- increment leaves forces far above ftol: every minimisation has work to do)
local function sheared(m, ftol, warm)
  local t = base:clone()
  local dt
  for _ = 1, 3 do
    t:affine(1e-4)
    local r = t:relax{ method = m, ftol = ftol, max_iter = 1000000, dt = warm and dt or nil }
    assert(r.converged and r.iterations > 0, m .. " did not converge, or had nothing to do")
    dt = r.dt
  end
  return t:stress(), t
end

local function diff(a, b) return math.max(math.abs(a.xy - b.xy), math.abs(a.xx - b.xx), math.abs(a.yy - b.yy)) end

do
  local s1, s2, tref = {}, {}, nil
  for _, m in ipairs(METHODS) do
    s1[m], tref = sheared(m, 1e-6, true)
    s2[m] = sheared(m, 1e-8, true)
  end
  local tol = sigma_tol(tref, 1e-6)
  for _, pair in ipairs{ { "fire", "cg" }, { "fire", "fire1" }, { "cg", "fire1" } } do
    local a, b = pair[1], pair[2]
    local d1, d2 = diff(s1[a], s1[b]), diff(s2[a], s2[b])
    print(("# %s vs %s: max |delta sigma| %.3g Pa at ftol 1e-6 uN, %.3g Pa at 1e-8 (stress ~%.3g Pa; bound at 1e-6: %.3g Pa)")
          :format(a, b, d1, d2, math.abs(s1[a].xx), tol))
    T.ok(d1 <= tol, ("%s and %s: stresses at ftol = 1e-6 uN agree within N_c 2R ftol/V"):format(a, b),
         ("%.3g Pa > %.3g Pa"):format(d1, tol))
    T.ok(d2 <= d1 / 5 or d2 < 1e-9 * math.abs(s1[a].xx), ("%s and %s: 100x smaller ftol -> >= 5x closer (the same minimum)"):format(a, b),
         ("%.3g Pa then %.3g Pa"):format(d1, d2))
  end
  -- warm against cold starts
  for _, m in ipairs{ "fire", "cg" } do
    local c1, c2 = sheared(m, 1e-6, false), sheared(m, 1e-8, false)
    local d1, d2 = diff(c1, s1[m]), diff(c2, s2[m])
    print(("# %s warm vs cold: %.3g Pa at 1e-6 uN, %.3g Pa at 1e-8"):format(m, d1, d2))
    T.ok(d1 <= tol and d2 <= tol / 100,
         m .. ": warm starts reach the cold start's minimum, within the stopping rule's bound at ftol = 1e-6 and 1e-8 uN",
         ("%.3g Pa, %.3g Pa (bounds %.3g, %.3g Pa)"):format(d1, d2, tol, tol / 100))
  end
end

-- cyclic AQS: avalanches (stress drops) of the three methods, the same in distribution
do
  local drops, stats = {}, {}
  for _, m in ipairs(METHODS) do
    local t = base:clone()
    local r = t:run(P.aqs{ step = 2e-3, amplitude = 0.08, cycles = 2, ftol = 1e-6, method = m }, { noise = false })
    local s = r.segments[1]
    local d, sum = {}, 0
    for _, x in ipairs(s.drops) do d[#d + 1] = x.size; sum = sum + x.size end
    table.sort(d)
    drops[m] = d
    local it = 0
    for _, x in ipairs(s.iterations) do it = it + x end
    stats[m] = { n = #d, mean = #d > 0 and sum / #d or 0, it = it / #s.iterations, s = s }
    print(("# cyclic AQS (N = 300, amplitude 0.08, 2 cycles, 320 steps) with %s: %d drops, mean size %.3g Pa, %.1f iterations per step")
          :format(m, #d, stats[m].mean, stats[m].it))
  end
  -- where the minima part: the first step at which the stresses differ by more than 1e-3 Pa
  local sf, sc = stats.fire.s.stress, stats.cg.s.stress
  local first
  for i = 1, #sf do if not first and math.abs(sf[i] - sc[i]) > 1e-3 then first = i end end
  print(("# fire and cg part (|delta stress| > 1e-3 Pa) first at AQS step %s of %d: after an instability each reaches a nearby minimum of its own")
        :format(tostring(first and first - 1), #sf - 1))
  -- two-sample Kolmogorov–Smirnov on the drop sizes, at level 0.001 (c = 1.95)
  local function ks(a, b)
    local i, j, D = 1, 1, 0
    while i <= #a and j <= #b do
      if a[i] <= b[j] then i = i + 1 else j = j + 1 end
      D = math.max(D, math.abs((i - 1) / #a - (j - 1) / #b))
    end
    return D, 1.95 * math.sqrt((#a + #b) / (#a * #b))
  end
  for _, m in ipairs{ "cg", "fire1" } do
    local a, b = stats.fire, stats[m]
    T.ok(a.n >= 10 and b.n >= 10 and math.abs(a.n - b.n) <= 3 * math.sqrt(a.n + b.n),
         ("cyclic AQS: fire and %s find as many drops (within 3 Poisson sigma)"):format(m), ("%d and %d"):format(a.n, b.n))
    local D, crit = ks(drops.fire, drops[m])
    T.ok(D <= crit, ("cyclic AQS: drop sizes of fire and %s, same distribution (KS D <= D_0.001)"):format(m),
         ("D = %.3g > %.3g"):format(D, crit))
  end
end

-- history fields, max_iter, errors
do
  local t = base:clone()
  local r = t:run(P.aqs{ step = 1e-4, strain = 3e-4, ftol = 1e-7, method = "fire" }, { noise = false })
  local s = r.segments[1]
  local ok = #s.max_force == 4 and #s.evaluations == 4 and #s.energy_before == 4 and #s.iterations == 4 and s.method == "fire"
  for k = 1, #s.max_force do ok = ok and s.max_force[k] <= 1e-7 and s.evaluations[k] >= s.iterations[k] and s.energy[k] <= s.energy_before[k] end
  T.ok(ok and s.unconverged == 0, "aqs: per minimisation max_force <= ftol, evaluations >= iterations, energy <= energy_before; method named")
  local t2 = base:clone()
  local r2 = t2:run(P.aqs{ step = 1e-2, strain = 2e-2, ftol = 1e-9, max_iter = 3, method = "cg" }, { noise = false })
  local s2 = r2.segments[1]
  local nf = 0
  for _, c in ipairs(s2.converged) do if not c then nf = nf + 1 end end
  T.ok(s2.unconverged == nf and nf >= 2 and s2.converged[3] == false and s2.converged[2] == false and s2.iterations[2] == 3 and s2.max_force[2] > 1e-9,
       "aqs: minimisations stopped at max_iter are counted (r.segments[k].unconverged) and flagged", tostring(s2.unconverged))
  local rr = base:clone():relax{ method = "fire", max_iter = 0, ftol = 0 }
  T.ok(rr.converged == false and rr.iterations == 0 and rr.max_iter == 0 and rr.method == "fire", "t:relax: max_iter = 0 -> not converged, the limit reported")
  T.raises(function() base:relax{ method = "bfgs" } end, { "tissue:relax", "method", "fire", "cg", "fire1" }, "t:relax: an unknown method is refused, the choices named")
  T.raises(function() base:relax{ dt = -1 } end, { "tissue:relax", "dt" }, "t:relax: dt < 0 refused")
  T.raises(function() P.aqs{ step = 1e-3, strain = 1e-2, method = "sd" } end, { "tsim.protocol.aqs", "method" }, "aqs: an unknown method is refused")
end
T.done()
