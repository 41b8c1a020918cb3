-- test_analysis — the Lua binding of tsim.analysis and tsim.fit: known answers through
-- the binding (D²min affine/shear/hand cases, histograms, Q/χ4, MSD/F_s/τ_α/D, g(r),
-- rheology, every fit, the GMM, CSV tracks) and the errors for bad input.
local T = require "check"
local tsim = rawget(_G, "tsim") or require "tsim"
local A, F = tsim.analysis, tsim.fit

math.randomseed(20240611)
local function gauss()
  local u1, u2 = math.random(), math.random()
  return math.sqrt(-2 * math.log(1 - u1)) * math.cos(2 * math.pi * u2)
end
local function maxabs(t, f)
  local m = 0
  for i = 1, #t do
    local v = f and f(t[i], i) or t[i]
    if v ~= v then return math.huge end
    m = math.max(m, math.abs(v))
  end
  return m
end

-- ------------------------------------------------------------------ D²min
do -- random affine map, 3D, points as {x=,y=,z=}
  local J0 = {}
  for a = 1, 3 do J0[a] = {} for c = 1, 3 do J0[a][c] = (a == c and 1 or 0) + 0.6 * (math.random() - 0.5) end end
  local P0, P1 = {}, {}
  for i = 1, 300 do
    local r = { math.random() * 50, math.random() * 50, math.random() * 50 }
    local c = {}
    for a = 1, 3 do c[a] = 2 + J0[a][1] * r[1] + J0[a][2] * r[2] + J0[a][3] * r[3] end
    P0[i] = { x = r[1], y = r[2], z = r[3] }
    P1[i] = { c[1], c[2], c[3] } -- array form
  end
  local d = A.d2min{ ref = P0, cur = P1, cutoff = 12.0, dim = 3 }
  T.ok(d.n_valid > 270 and d.cutoff == 12.0 and d.cutoff_from_rdf == false, "d2min affine 3D: valid cells, cutoff recorded")
  local md, mj, mna = 0, 0, 0
  for i = 1, #P0 do
    if d.valid[i] then
      md = math.max(md, d.d2min[i])
      for a = 1, 3 do for c = 1, 3 do mj = math.max(mj, math.abs(d.J[i][a][c] - J0[a][c])) end end
      mna = math.max(mna, math.abs(d.nonaffine[i].x), math.abs(d.nonaffine[i].y), math.abs(d.nonaffine[i].z))
    else
      T.ok(d.d2min[i] ~= d.d2min[i], "d2min affine 3D: invalid cell " .. i .. " is NaN")
    end
  end
  T.near(md, 0, 1e-10, "d2min affine 3D: D2min = 0")
  T.near(mj, 0, 1e-10, "d2min affine 3D: J recovered")
  T.near(mna, 0, 1e-10, "d2min affine 3D: non-affine displacement 0")
  T.ok(#d.values == d.n_valid and #d.na_x == d.n_valid and #d.J[1] == 3 and #d.J[1][1] == 3,
       "d2min: packed values, 3x3 J tables")
end

do -- simple shear past γ = 1 in a periodic box: unwrapped x += γ y
  local L, g = 40.0, 1.6
  local P0, P1 = {}, {}
  for i = 1, 700 do
    local x, y, z = math.random() * L, math.random() * L, math.random() * L
    P0[i] = { x = x, y = y, z = z }
    P1[i] = { x = x + g * y, y = y, z = z }
  end
  local d = A.d2min{ ref = P0, cur = P1, cutoff = 9.0, box = L, strain = g }
  T.ok(d.n_valid == 700, "d2min shear periodic: all cells valid")
  T.near(maxabs(d.d2min), 0, 1e-10, "d2min shear periodic (strain 1.6): D2min = 0")
  T.near(maxabs(d.J, function(J) return math.abs(J[1][2] - g) + math.abs(J[1][1] - 1) + math.abs(J[2][1]) end), 0, 1e-10,
         "d2min shear periodic: J_xy = strain")
  local d0 = A.d2min{ ref = P0, cur = P1, cutoff = 9.0, box = { L, L, L } }
  T.ok(maxabs(d0.d2min) > 1, "d2min shear periodic without strain: boundary pairs non-affine (the check can fail)")
end

do -- hand case: square neighbourhood, centre moved by δ
  local P0 = { { x = 0, y = 0 }, { x = 1, y = 0 }, { x = -1, y = 0 }, { x = 0, y = 1 }, { x = 0, y = -1 } }
  local P1 = {}
  for i, p in ipairs(P0) do P1[i] = { x = p.x, y = p.y } end
  P1[1].x, P1[1].y = 0.1, -0.05
  local d = A.d2min{ ref = P0, cur = P1, cutoff = 1.2 }
  T.close(d.d2min[1], 0.1 ^ 2 + 0.05 ^ 2, 1e-12, "d2min square: D2min = |delta|^2")
  T.close(d.nonaffine[1].x, 0.1, 1e-12, "d2min square: u_NA = delta (x)")
  T.close(d.nonaffine[1].y, -0.05, 1e-12, "d2min square: u_NA = delta (y)")
  T.ok(d.valid[1] and not d.valid[2] and d.neighbours[1] == 4 and d.neighbours[2] == 1 and d.dim == 2 and #d.J[1] == 2,
       "d2min square: validity, neighbour counts, 2x2 J")
  -- a one-sided neighbourhood, checked against the normal equations solved here
  local R = { { 0, 0 }, { 1, 0.1 }, { 0.2, 1 }, { -0.8, 0.3 }, { 0.5, -0.9 } }
  local C = { { 0.05, 0 }, { 1.1, 0.3 }, { 0.1, 1.2 }, { -0.7, 0.2 }, { 0.6, -1.0 } }
  local rp, cp = {}, {}
  for i = 1, 5 do rp[i] = { x = R[i][1], y = R[i][2] }; cp[i] = { x = C[i][1], y = C[i][2] } end
  local dd = A.d2min{ ref = rp, cur = cp, cutoff = 1.5, min_neighbours = 2 }
  local X, Y = { { 0, 0 }, { 0, 0 } }, { { 0, 0 }, { 0, 0 } }
  for i = 2, 5 do
    local r = { R[i][1] - R[1][1], R[i][2] - R[1][2] }
    local c = { C[i][1] - C[1][1], C[i][2] - C[1][2] }
    for a = 1, 2 do for b = 1, 2 do X[a][b] = X[a][b] + r[a] * r[b]; Y[a][b] = Y[a][b] + c[a] * r[b] end end
  end
  local det = X[1][1] * X[2][2] - X[1][2] * X[2][1]
  local Xi = { { X[2][2] / det, -X[1][2] / det }, { -X[2][1] / det, X[1][1] / det } }
  local J = { { 0, 0 }, { 0, 0 } }
  for a = 1, 2 do for b = 1, 2 do J[a][b] = Y[a][1] * Xi[1][b] + Y[a][2] * Xi[2][b] end end
  local s = 0
  for i = 2, 5 do
    local r = { R[i][1] - R[1][1], R[i][2] - R[1][2] }
    local c = { C[i][1] - C[1][1], C[i][2] - C[1][2] }
    for a = 1, 2 do local e = c[a] - J[a][1] * r[1] - J[a][2] * r[2]; s = s + e * e end
  end
  T.ok(dd.neighbours[1] == 4, "d2min hand: 4 neighbours of cell 1")
  T.close(dd.d2min[1], s / 4, 1e-10, "d2min hand: D2min = (1/NN) sum |dc - J dr|^2 with J = Y X^-1 by hand")
  T.close(dd.J[1][1][2], J[1][2], 1e-10, "d2min hand: J_xy by hand")
end

do -- default cutoff: first minimum of g(r) of a jittered cubic lattice
  local P, a, m = {}, 9.0, 6
  for i = 0, m - 1 do for j = 0, m - 1 do for k = 0, m - 1 do
    P[#P + 1] = { x = i * a + 0.3 * gauss(), y = j * a + 0.3 * gauss(), z = k * a + 0.3 * gauss() }
  end end end
  local d = A.d2min{ ref = P, cur = P, box = m * a }
  T.ok(d.cutoff_from_rdf and d.cutoff > 1.1 * a and d.cutoff < 1.41 * a,
       "d2min default cutoff from g(r): " .. tostring(d.cutoff))
  local r = A.rdf{ pos = P, box = m * a, bins = 80 }
  T.ok(math.abs(r.r_max - a) < 0.3 and r.first_min > a and r.first_min < 1.41 * a, "rdf lattice: r_max = a, first minimum before sqrt(2) a")
end

-- -------------------------------------------------------- histogram, Q, χ4
do
  local h = A.histogram{ data = { 1, 2, 2, 3, 3, 3 }, bins = 3, min = 0.5, max = 3.5 }
  T.ok(h.counts[1] == 1 and h.counts[2] == 2 and h.counts[3] == 3 and #h.edges == 4, "histogram: counts and edges")
  T.close(h.density[3], 0.5, 1e-12, "histogram: density = count/(n width)")
  T.ok(h.peak == h.density[3] and h.peak_at == 3 and h.centers[1] == 1 and h.centres[1] == 1, "histogram: peak, centres")
  local xs = {}
  for i = 1, 5000 do xs[i] = math.exp(3 * math.random()) end
  local hl = A.histogram{ data = xs, bins = 15, log = true }
  local s = 0
  for k = 1, 15 do s = s + hl.density[k] * (hl.edges[k + 1] - hl.edges[k]) end
  T.close(s, 1, 1e-12, "histogram log: density integrates to 1")
  T.close(hl.centers[2], math.sqrt(hl.edges[2] * hl.edges[3]), 1e-12, "histogram log: geometric centres")
end
do
  local nan = 0 / 0
  local q, n = A.overlap{ d2min = { 1, 5, 19.9, 20, 25, nan } }
  T.close(q, 0.8, 1e-15, "overlap: Q = 4/5 with default cutoff 20, NaN skipped")
  T.ok(n == 5, "overlap: 5 valid cells")
  local q2 = A.overlap{ d2min = { d2min = { 1, 30 } }, cutoff = 10 }
  T.close(q2, 0.5, 1e-15, "overlap: accepts a d2min result")
  local fields = {}
  for f = 1, 3 do
    fields[f] = {}
    for i = 1, 10 do fields[f][i] = i <= 2 * f and 1 or 100 end
  end
  local c = A.chi4{ fields = fields, cutoff = 20 }
  T.close(c.Q, 0.4, 1e-14, "chi4: <Q> = 0.4")
  T.close(c.chi4, 10 * 0.08 / 3, 1e-12, "chi4: N(<Q^2> - <Q>^2)")
  T.ok(#c.q == 3 and math.abs(c.q[2] - 0.4) < 1e-15 and c.n == 10 and c.m == 3, "chi4: per-field Q, N, M")
end

-- ----------------------------------------------------------------- dynamics
do -- free diffusion: MSD = 3 µ² t, F_s = exp(-k² µ² t/2), D = µ²/2, τ_α = 2/(k² µ²)
  local N, nf, mu, dt = 1500, 11, 0.4, 10.0
  local frames = { {} }
  for i = 1, N do frames[1][i] = { x = 80 * math.random(), y = 80 * math.random(), z = 80 * math.random() } end
  local s = mu * math.sqrt(dt)
  for f = 2, nf do
    frames[f] = {}
    for i = 1, N do
      local p = frames[f - 1][i]
      frames[f][i] = { x = p.x + s * gauss(), y = p.y + s * gauss(), z = p.z + s * gauss() }
    end
  end
  local m = A.msd{ frames = frames, dt = dt }
  local want = 3 * mu * mu * m.t[nf]
  T.ok(math.abs(m.msd[nf] - want) < 4.5 * want * math.sqrt(6 / 9 / N), "msd free: MSD(100 s) = 3 mu^2 t (" .. m.msd[nf] .. " vs " .. want .. ")")
  T.ok(m.t[nf] == 100 and #m.x == nf and m.count[2] == N, "msd: times, components, counts")
  local ma = A.msd{ frames = frames, dt = dt, origins = "all" }
  local D = A.diffusion(ma)
  T.close(D.D, mu * mu / 2, 0.07, "diffusion from the msd result: D = mu^2/2")
  local k = 2 * math.pi / 9
  local fs = A.isf{ frames = frames, dt = dt, r_max = 9.0 }
  local worst = 0
  for f = 2, nf do
    local a = k * k * mu * mu * fs.t[f]
    local sem = math.sqrt((0.5 * (1 + math.exp(-2 * a)) - math.exp(-a)) / N)
    worst = math.max(worst, math.abs(fs.fs[f] - math.exp(-a / 2)) / sem)
  end
  T.ok(worst < 4.5, "isf free: F_s = exp(-k^2 mu^2 t / 2) within 4.5 sem (worst " .. string.format("%.2f", worst) .. ")")
  T.close(fs.k, k, 1e-14, "isf: k = 2 pi / r_max")
  local tau = A.tau_alpha(fs)
  T.close(tau, 2 / (k * k * mu * mu), 0.06, "tau_alpha from the isf result = 2/(k^2 mu^2)")
  local tau2, msg = A.tau_alpha{ t = { 0, 1, 2 }, fs = { 1, 0.9, 0.8 } }
  T.ok(tau2 == nil and msg:find("never", 1, true), "tau_alpha not reached: nil and a message")
end
do -- shear-advected cell without noise: zero non-affine MSD
  local rate, frames, times = 1e-3, {}, {}
  for f = 1, 9 do
    local t = 12.5 * (f - 1)
    times[f] = t
    frames[f] = { { x = 3 + rate * 30 * t, y = 30, z = 1 }, { x = -2 + rate * (-10) * t, y = -10, z = 4 } }
  end
  local m = A.msd{ frames = frames, times = times, rate = rate }
  T.near(maxabs(m.msd), 0, 1e-20, "msd shear advection: non-affine MSD = 0")
  local m0 = A.msd{ frames = frames, times = times }
  T.ok(m0.x[9] > 1e-3, "msd without rate: affine drift visible (the check can fail)")
end
do -- ideal gas: g(r) -> 1
  local P, L = {}, 60
  for i = 1, 3000 do P[i] = { x = L * math.random(), y = L * math.random(), z = L * math.random() } end
  local r = A.rdf{ pos = P, box = L, range = 15, bins = 15 }
  local worst = 0
  for b = 8, 15 do worst = math.max(worst, math.abs(r.g[b] - 1)) end
  T.ok(worst < 0.05, "rdf ideal gas: g(r) = 1 within 0.05 for r > 7 um")
  T.ok(r.r_max == nil and r.landmarks_error:find("peak", 1, true), "rdf ideal gas: no first peak reported")
end

-- ----------------------------------------------------------------- rheology
do
  local strain, stress = {}, {}
  for i = 1, 301 do
    local g = (i - 1) * 0.002
    strain[i] = g
    local x = g / 0.15
    stress[i] = x <= 1 and 200 * x * (2 - x) or 200 * (0.75 + 0.25 * math.exp(-4 * (x - 1) ^ 2))
  end
  local y = A.yield{ strain = strain, stress = stress }
  T.close(y.sigma_p, 200, 1e-12, "yield: sigma_P")
  T.close(y.strain_p, 0.15, 1e-12, "yield: strain at peak")
  T.ok(y.index == 76 and y.smooth == 1, "yield: index (1-based), smoothing recorded")
  local ys = A.yield{ strain = strain, stress = stress, smooth = 9 }
  T.ok(ys.sigma_p < 200 and ys.sigma_p > 199 and ys.smooth == 9, "yield smoothed: window 9 recorded, peak slightly lower")
  local ss = A.steady_state{ strain = strain, stress = stress, from = 0.5 }
  T.close(ss.mean, 150, 1e-3, "steady state: mean over strain >= 0.5 -> 150")
  T.ok(ss.n == 51 and ss.to == 0.6, "steady state: window samples")
  local eta = A.viscosity{ stress = { 10, 20 }, rate = 1e-5 }
  T.close(eta[2], 2e6, 1e-12, "viscosity: sigma / rate")
  T.close(A.viscosity{ stress = 5, rate = 0.5 }, 10, 1e-15, "viscosity: scalar")
end

-- --------------------------------------------------------------------- fits
local function within(r, name, want, k)
  local z = math.abs(r[name] - want) / r.se[name]
  return T.ok(r.se[name] > 0 and z <= (k or 4),
              string.format("%s: %s = %.5g +- %.3g recovers %.5g (%.2f se)", r.model, name, r[name], r.se[name], want, z))
end
do
  local x, y = {}, {}
  for i = 1, 40 do x[i] = 0.1 * i; y[i] = 1.5 - 2 * x[i] + 0.1 * gauss() end
  local l = F.line{ x = x, y = y }
  within(l, "a", 1.5); within(l, "b", -2)
  T.close(l.eval(2), l.a + 2 * l.b, 1e-14, "line: eval")
  T.close(l:eval(2), l.a + 2 * l.b, 1e-14, "line: eval as a method")
end
do
  local x, y, s = {}, {}, {}
  for i = 1, 30 do
    x[i] = 0.5 * 1.2 ^ i
    local f = 2.5 * x[i] ^ 0.75
    s[i] = 0.03 * f
    y[i] = f + s[i] * gauss()
  end
  local pl = F.power_law{ x = x, y = y, sigma = s }
  within(pl, "a", 2.5); within(pl, "beta", 0.75)
  local pf = F.power_law{ x = x, y = y, beta = 0.75 }
  T.ok(pf.fixed.beta and pf.se.beta == 0 and pf.beta == 0.75 and pf.linear, "power law beta fixed: closed form")
  within(pf, "a", 2.5)
end
do -- Herschel–Bulkley
  local rate, sig = {}, {}
  for i = 1, 14 do
    rate[i] = 1e-7 * 10 ^ (3 * (i - 1) / 13)
    sig[i] = 80 + 1.5e4 * rate[i] ^ 0.4 + 1.5 * gauss()
  end
  local hb = F.herschel_bulkley{ rate = rate, stress = sig }
  within(hb, "sigma0", 80); within(hb, "K", 1.5e4); within(hb, "n", 0.4)
  T.close(hb.tau_c, (hb.K / hb.sigma0) ^ (1 / hb.n), 1e-12, "HB: tau_c = (K/sigma0)^(1/n)")
  T.ok(hb.se.tau_c == hb.tau_c_se and hb.tau_c_se > 0, "HB: se of tau_c")
  local hf = F.herschel_bulkley{ rate = rate, stress = sig, n = 0.4 }
  local S, Sz, Szz, Sy, Szy = #rate, 0, 0, 0, 0
  for i = 1, #rate do
    local z = rate[i] ^ 0.4
    Sz, Szz, Sy, Szy = Sz + z, Szz + z * z, Sy + sig[i], Szy + z * sig[i]
  end
  local K = (S * Szy - Sz * Sy) / (S * Szz - Sz * Sz)
  T.close(hf.K, K, 1e-10, "HB n fixed: K = hand-solved least squares")
  T.close(hf.sigma0, (Sy - K * Sz) / S, 1e-10, "HB n fixed: sigma0 = hand-solved least squares")
  T.ok(hf.n == 0.4 and hf.fixed.n and hf.npoints == 14, "HB n fixed: n reported, fixed, 14 points")
end
do
  local x, y = {}, {}
  for i = 1, 50 do x[i] = -2 + 0.1 * i; y[i] = 4 * math.exp(-(x[i] - 0.5) ^ 2 / (2 * 0.6 ^ 2)) + 0.05 * gauss() end
  local g = F.gaussian{ x = x, y = y }
  within(g, "A", 4); within(g, "mean", 0.5); within(g, "sd", 0.6)
end
do
  local x, p = {}, {}
  for i = 1, 81 do x[i] = -4 + 0.1 * (i - 1); p[i] = 0.8 * math.exp(-1.3 * math.abs(x[i]) ^ 1.5) + 0.004 * gauss() end
  local se = F.stretched_exp{ x = x, p = p }
  within(se, "A", 0.8); within(se, "B", 1.3); within(se, "alpha", 1.5)
  local sl = F.stretched_exp{ x = x, y = p, alpha = 1.5 }
  T.ok(sl.fixed.alpha and sl.alpha == 1.5, "stretched exp: alpha fixed, y accepted for p")
end
do
  local x, p, s = {}, {}, {}
  for i = 1, 30 do x[i] = 0.05 + 0.02 * i; local f = 0.05 * x[i] ^ 2; s[i] = 0.02 * f; p[i] = f + s[i] * gauss() end
  local sm = F.d2min_small{ x = x, p = p, sigma = s }
  within(sm, "C1", 0.05); within(sm, "Ng", 6)
  local X, P, S = {}, {}, {}
  for i = 1, 40 do X[i] = 2 + 0.5 * i; local f = 0.3 * math.exp(-0.9 * X[i] ^ 0.7); S[i] = 0.03 * f; P[i] = f + S[i] * gauss() end
  local lg = F.d2min_large{ x = X, p = P, alpha = 1.4, sigma = S }
  within(lg, "C2", 0.3); within(lg, "D", 0.9)
  T.ok(lg.alpha == 1.4 and lg.fixed.alpha, "d2min_large: alpha as given")
end
do -- GMM of a log-normal two-component mixture
  local xs = {}
  for i = 1, 4000 do
    local z = math.random() < 0.3 and (0 + 0.5 * gauss()) or (2 + 0.3 * gauss())
    xs[i] = math.exp(z)
  end
  local g = F.gmm{ data = xs, k = 2, log = true, seed = 1 }
  T.ok(math.abs(g.weights[1] - 0.3) < 0.04 and math.abs(g.means[1]) < 0.08 and math.abs(g.means[2] - 2) < 0.05
       and math.abs(g.sds[1] - 0.5) < 0.05 and math.abs(g.sds[2] - 0.3) < 0.03,
       string.format("gmm: recovers w=0.3, means 0, 2, sds 0.5, 0.3 (got %.3f, %.3f %.3f, %.3f %.3f)",
                     g.weights[1], g.means[1], g.means[2], g.sds[1], g.sds[2]))
  local z = (math.log(3) - g.means[2]) / g.sds[2]
  local z1 = (math.log(3) - g.means[1]) / g.sds[1]
  local want = (g.weights[1] * math.exp(-z1 * z1 / 2) / g.sds[1] + g.weights[2] * math.exp(-z * z / 2) / g.sds[2])
               / math.sqrt(2 * math.pi) / 3
  T.close(g.density(3), want, 1e-12, "gmm: density(x) in x with the Jacobian 1/x")
  T.close(g:density(3), want, 1e-12, "gmm: g:density(x)")
  T.ok(#g:density({ 1, 2, 3 }) == 3, "gmm: density of an array")
  local g1 = F.gmm{ data = xs, k = 1, log = true }
  T.ok(g.bic < g1.bic and g.k == 2 and g.log, "gmm: BIC prefers 2 components")
end

-- ------------------------------------------------------------------- tracks
do
  local path = os.tmpname()
  local f = io.open(path, "w")
  f:write("id,frame,x,y\n")
  local truth = {}
  for id = 1, 40 do
    local x, y = 10 * ((id - 1) % 8), 10 * ((id - 1) // 8)
    f:write(string.format("%d,0,%.10g,%.10g\n", id, x, y))
    if id ~= 7 then f:write(string.format("%d,1,%.10g,%.10g\n", id, x + 0.2 * y, y)) end
    truth[id] = true
  end
  f:write("99,1,500,500\n")
  f:close()
  local t = A.read_tracks(path)
  T.ok(t.dim == 2 and #t.frames == 2 and t.frames[1] == 0 and t.n_records == 80, "read_tracks: 2D, 2 frames, 80 records")
  T.ok(#t.frame[t.index[1]].ids == 40, "read_tracks: frame 1 holds 40 cells")
  local ref, cur, ids = t:pair(0, 1)
  T.ok(#ref == 39 and #cur == 39 and ids[7] == 8, "track pair: the 39 cells present in both frames, matched by id")
  local d = A.d2min{ ref = ref, cur = cur, cutoff = 15 }
  T.near(maxabs(d.d2min, function(v) return v == v and v or 0 end), 0, 1e-10, "tracks -> d2min: shear of a lattice is affine")
  T.raises(function() t:pair(0, 5) end, { "tsim.analysis.track_pair", "frame 5" }, "track pair error: missing frame")
  f = io.open(path, "w"); f:write("1,0,1,2\n1,0,abc,2\n"); f:close()
  T.raises(function() A.read_tracks(path) end, { "tsim.analysis.read_tracks", "line 2", "'x'" }, "read_tracks error: bad number")
  os.remove(path)
  T.raises(function() A.read_tracks("/nonexistent/t.csv") end, { "read_tracks", "cannot open" }, "read_tracks error: missing file")
end

-- ----------------------------------------------- with the engine's shear
if tsim.tissue then
  -- tiny cells (no contacts) carried by the engine's Lees–Edwards shear
  local L, cells = 40, {}
  for i = 1, 300 do cells[i] = { x = L * math.random(), y = L * math.random(), z = L * math.random(), R = 0.05 } end
  -- cells 1 and 2 within the engine's list cutoff (not touching), so its Verlet list is
  -- never empty at cell 1 (src/core/neighbour.c qsorts a NULL list otherwise: UBSan in make asan)
  cells[2].x, cells[2].y, cells[2].z = cells[1].x + 1.0, cells[1].y, cells[1].z
  local t = tsim.tissue{ box = L, cells = cells, type = tsim.celltype{ mu = 0 }, seed = 3 }
  local frames, times = {}, {}
  t:advance{ steps = 40, dt = 10, rate = 1e-3 }
  local P0, g0, o0 = t:unwrapped(), t:strain(), t:offset()
  for f = 1, 6 do
    frames[f], times[f] = t:unwrapped(), t:time()
    t:advance{ steps = 30, dt = 10, rate = 1e-3 }
  end
  local P1, g1 = t:unwrapped(), t:strain()
  local d = A.d2min{ ref = P0, cur = P1, cutoff = 8, box = L, offset = o0, strain = g1 - g0 }
  T.ok(g1 - g0 > 1.5 and d.n_valid > 250, "engine shear: strain increment > 1.5, cells valid")
  T.near(maxabs(d.d2min, function(v) return v == v and v or 0 end), 0, 1e-10, "engine shear (no noise): D2min = 0 from t:unwrapped()")
  T.close(d.J[1][1][2], g1 - g0, 1e-9, "engine shear: J_xy = strain increment")
  local m = A.msd{ frames = frames, times = times, rate = 1e-3 }
  T.near(maxabs(m.msd), 0, 1e-16, "engine shear (no noise): non-affine MSD = 0 with the trapezoid correction")
  -- with noise: D²min does not depend on how the reference is represented (wrapped
  -- t:positions() or unwrapped t:unwrapped()) when the LE offset of the reference is
  -- given; the wrapped representative's continuation moves with its sheared image.
  local tn = tsim.tissue{ box = L, cells = cells, type = tsim.celltype{ mu = 0.05 }, seed = 4 }
  tn:advance{ steps = 60, dt = 10, rate = 1e-3 }
  local U0, W0, h0, off0 = tn:unwrapped(), tn:positions(), tn:strain(), tn:offset()
  tn:advance{ steps = 100, dt = 10, rate = 1e-3 }
  local U1, dg = tn:unwrapped(), tn:strain() - h0
  local W1, nw = {}, 0
  for i = 1, #U0 do
    local ny = math.floor((U0[i].y - W0[i].y) / L + 0.5)
    if ny ~= 0 then nw = nw + 1 end
    W1[i] = { x = W0[i].x + U1[i].x - U0[i].x - ny * dg * L, y = W0[i].y + U1[i].y - U0[i].y, z = W0[i].z + U1[i].z - U0[i].z }
  end
  local du = A.d2min{ ref = U0, cur = U1, cutoff = 8, box = L, offset = off0, strain = dg }
  local dw = A.d2min{ ref = W0, cur = W1, cutoff = 8, box = L, offset = off0, strain = dg }
  local dx = A.d2min{ ref = W0, cur = W1, cutoff = 8, box = L, strain = dg }
  local diff, bad = 0, 0
  for i = 1, #U0 do
    if du.valid[i] then diff = math.max(diff, math.abs(du.d2min[i] - dw.d2min[i])) end
    if du.valid[i] and dx.valid[i] then bad = math.max(bad, math.abs(du.d2min[i] - dx.d2min[i])) end
  end
  T.ok(nw > 0, "engine noise: some cells have crossed the gradient boundary (" .. nw .. ")")
  T.near(diff, 0, 1e-9, "engine noise: D2min(wrapped ref) = D2min(unwrapped ref) with the LE offset")
  T.ok(bad > 1, "engine noise: without the offset the wrapped reference pairs wrong images (the check can fail)")
end

-- -------------------------------------------------------------- bad input
local P3 = {}
for i = 1, 3 do P3[i] = { x = i, y = 0 } end
T.raises(function() A.d2min{ ref = P3, cur = { P3[1], P3[2] } } end, { "tsim.analysis.d2min", "'cur'", "'ref'" },
         "d2min error: mismatched ref/cur lengths")
T.raises(function() A.d2min{ ref = P3, cur = P3, cutoff = 2 } end, { "tsim.analysis.d2min", "min_neighbours" },
         "d2min error: fewer cells than neighbours needed")
T.raises(function() A.d2min{ ref = P3, cur = P3, cutoff = -1 } end, { "tsim.analysis.d2min", "'cutoff'" },
         "d2min error: negative cutoff")
T.raises(function() A.d2min{ ref = P3, cur = P3, cutof = 2 } end, { "tsim.analysis.d2min", "cutof", "did you mean 'cutoff'" },
         "d2min error: misspelt field")
T.raises(function() A.d2min{ ref = P3, cur = P3, box = -5 } end, { "tsim.analysis.d2min", "'box'" }, "d2min error: box <= 0")
T.raises(function() A.d2min{ ref = P3, cur = P3, strain = 0.5 } end, { "tsim.analysis.d2min", "'strain'", "box" },
         "d2min error: strain without a box")
T.raises(function() A.d2min{ ref = { { x = 0 / 0, y = 0 } }, cur = P3 } end, { "tsim.analysis.d2min", "'ref'", "finite" },
         "d2min error: NaN position")
T.raises(function() A.histogram{ data = { 1, 0 / 0 } } end, { "tsim.analysis.histogram", "'data'[2]", "finite" },
         "histogram error: NaN")
T.raises(function() A.histogram{ data = { 1, -2 }, log = true } end, { "tsim.analysis.histogram", "data[2]", "> 0" },
         "histogram error: non-positive data with log bins")
T.raises(function() F.gmm{ data = { 1, 2, 3, 4 }, k = 0 } end, { "tsim.fit.gmm", "'k'" }, "gmm error: k < 1")
T.raises(function() F.gmm{ data = { 1, 2, -3, 4 }, log = true } end, { "tsim.fit.gmm", "data[3]", "> 0" },
         "gmm error: non-positive data with log")
T.raises(function() F.gmm{ data = { 1, 2, 0 / 0, 4 } } end, { "tsim.fit.gmm", "'data'[3]" }, "gmm error: NaN")
T.raises(function() F.power_law{ x = { 1, 2, 3 }, y = { 1, 2 } } end, { "tsim.fit.power_law", "'y'", "'x'" },
         "power law error: mismatched lengths")
T.raises(function() F.power_law{ x = { 1, 2, 3 }, y = { 1, 0, 2 }, log = true } end, { "tsim.fit.power_law", "y[2]", "log" },
         "power law error: non-positive data for a log fit")
T.raises(function() F.herschel_bulkley{ rate = { 1, -2, 3 }, stress = { 1, 2, 3 } } end, { "tsim.fit.herschel_bulkley", "rate[2]" },
         "HB error: negative rate")
T.raises(function() F.herschel_bulkley{ rate = { 1, 2, 3 }, stress = { 1, 2, 3 }, n = 0 } end, { "tsim.fit.herschel_bulkley", "'n'" },
         "HB error: fixed n <= 0")
T.raises(function() F.d2min_large{ x = { 1, 2, 3 }, p = { 1, 0.5, 0.2 } } end, { "tsim.fit.d2min_large", "'alpha'", "required" },
         "d2min_large error: alpha required")
T.raises(function() F.stretched_exp{ x = { 1, 2, 3 }, p = { 1, 0.5, 0.2 }, sigma = { 1, 1 } } end, { "tsim.fit.stretched_exp", "'sigma'" },
         "stretched exp error: sigma length")
T.raises(function() A.msd{ frames = { { { x = 1, y = 2 } }, { { x = 1, y = 2 }, { x = 3, y = 4 } } } } end,
         { "tsim.analysis.msd", "frames'[2]" }, "msd error: frames of different sizes")
T.raises(function() A.msd{ frames = { P3, P3 }, times = { 0, 1, 2 } } end, { "tsim.analysis.msd", "'times'", "'frames'" },
         "msd error: times length")
T.raises(function() A.isf{ frames = { P3, P3 } } end, { "tsim.analysis.isf", "'k'", "'r_max'" }, "isf error: k or r_max needed")
T.raises(function() A.chi4{ fields = { { 1, 2 }, { 1, "a" } } } end, { "tsim.analysis.chi4", "fields'[2]" }, "chi4 error: bad field entry")
T.raises(function() A.yield{ strain = { 1, 2 }, stress = { 1, 2 }, smooth = 2 } end, { "tsim.analysis.yield", "'smooth'", "odd" },
         "yield error: even smoothing window")
T.raises(function() A.viscosity{ stress = { 1 }, rate = 0 } end, { "tsim.analysis.viscosity", "'rate'" }, "viscosity error: rate 0")
T.raises(function() A.steady_state{ strain = { 1, 2 }, stress = { 1, 2 }, from = 5 } end, { "tsim.analysis.steady_state", "window" },
         "steady state error: empty window")

T.done()
