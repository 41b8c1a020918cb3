-- The estimators of scripts/paper/estimators.lua (issue 20) against closed forms and
-- brute force: ln Γ at known values; the generalized-normal ML shape on normal (α = 2)
-- and Laplace (α = 1) samples, its profile likelihood against the normal log-likelihood
-- in closed form and its maximum against a brute-force grid; the KDE mode of two points
-- (closed form) and of a normal sample; the local parabola on an exact parabola; the
-- velocity correlation of a cosine field on a cubic lattice (closed form at the first
-- two shells); the free tail exponent on exp(−x) and exp(−√x) samples.
local T = require "check"
package.path = "scripts/paper/?.lua;" .. package.path
local E = require "estimators"

local function near(a, b, tol, what) T.ok(math.abs(a - b) <= tol, what, ("%.10g vs %.10g (tol %g)"):format(a, b, tol)) end

-- ln Γ
near(E.lgamma(0.5), 0.5 * math.log(math.pi), 1e-12, "lgamma(1/2) = ln sqrt(pi)")
near(E.lgamma(5), math.log(24), 1e-12, "lgamma(5) = ln 24")
near(E.lgamma(0.25), math.log(3.6256099082219083), 1e-12, "lgamma(1/4)")
near(E.lgamma(101), 363.73937555556347, 1e-9, "lgamma(101) = ln 100!")
T.ok(not pcall(E.lgamma, 0), "lgamma(0) is an error")

-- samples
math.randomseed(20)
local function normal() return math.sqrt(-2 * math.log(1 - math.random())) * math.cos(2 * math.pi * math.random()) end
local N = 20000
local xn, xl = {}, {}
for i = 1, N do
  xn[i] = 0.7 * normal()
  xl[i] = (math.random() < 0.5 and -1 or 1) * (-math.log(1 - math.random())) * 1.3
end

local g2 = E.gennorm_mle(xn)
T.ok(math.abs(g2.alpha - 2) < 3 * g2.alpha_se, "gennorm_mle: normal sample gives alpha = 2 within 3 se",
     ("%g ± %g"):format(g2.alpha, g2.alpha_se))
T.ok(g2.alpha_se > 0.005 and g2.alpha_se < 0.05, "gennorm_mle: se of alpha at N = 2e4 is a few 0.01", g2.alpha_se)
local g1 = E.gennorm_mle(xl)
T.ok(math.abs(g1.alpha - 1) < 3 * g1.alpha_se, "gennorm_mle: Laplace sample gives alpha = 1 within 3 se",
     ("%g ± %g"):format(g1.alpha, g1.alpha_se))
near(g1.scale, 1.3, 0.05, "gennorm_mle: Laplace scale 1.3")
-- the likelihood at α = 2 is the normal one with σ² = mean x² (closed form)
do
  local s2 = 0
  for _, v in ipairs(xn) do s2 = s2 + v * v end
  s2 = s2 / N
  local ll_normal = -0.5 * N * (math.log(2 * math.pi * s2) + 1)
  local ll2 = E.gennorm_mle(xn).loglik
  -- profile at exactly α = 2 through a sample whose MLE is 2 is not available: compare with the
  -- brute-force maximum over a fine grid instead, and the α = 2 value to the closed form
  local function prof(a)
    local s = 0
    for _, v in ipairs(xn) do s = s + math.abs(v) ^ a end
    local sc = (a * s / N) ^ (1 / a)
    return N * (math.log(a) - math.log(2 * sc) - E.lgamma(1 / a)) - N / a
  end
  near(prof(2), ll_normal, 1e-6 * math.abs(ll_normal), "generalized normal at alpha = 2 is the normal likelihood")
  local best, ba = -math.huge, nil
  for a = 1.5, 2.5, 0.0005 do local v = prof(a); if v > best then best, ba = v, a end end
  near(g2.alpha, ba, 0.001, "gennorm_mle: maximum equals the brute-force grid maximum")
  T.ok(ll2 >= best - 1e-6, "gennorm_mle: its likelihood is not below the grid's")
end
T.ok(not pcall(E.gennorm_mle, { 1, 2 }), "gennorm_mle: too few values is an error")

-- KDE mode: two points at ±d (d < h) have the mode at 0 and height φ(d/h)/h
do
  local h, d = 1, 0.4
  local k = E.kde_mode({ -d, d }, { bw = h })
  near(k.mode, 0, 2e-3, "kde_mode: two symmetric points, mode at the centre")
  near(k.height, math.exp(-0.5 * d * d) / math.sqrt(2 * math.pi), 2e-3, "kde_mode: height phi(d/h)/h")
  local kn = E.kde_mode(xn)
  near(kn.mode, 0, 0.08, "kde_mode: normal sample (sd 0.7) has its mode at 0")
  near(kn.height, 1 / (0.7 * math.sqrt(2 * math.pi)), 0.04, "kde_mode: height close to 1/(sd sqrt(2 pi))")
  -- reflection at 0: exponential data, the density at the mode (x = 0) is ~1 (rate 1)
  local ex = {}
  for i = 1, N do ex[i] = -math.log(1 - math.random()) end
  local ke = E.kde_mode(ex, { reflect0 = true })
  T.ok(ke.mode < 0.1, "kde_mode reflect0: exponential mode at 0", ke.mode)
  near(ke.height, 1, 0.12, "kde_mode reflect0: exponential height ~1 (rate 1)")
end

-- local parabola
do
  local x, y = {}, {}
  for i = 1, 21 do x[i] = 0.1 * i; y[i] = 3 - 2 * (x[i] - 1.234) ^ 2 end
  local p = E.local_peak(x, y, { half = 3 })
  near(p.x, 1.234, 1e-9, "local_peak: vertex of an exact parabola")
  near(p.y, 3, 1e-9, "local_peak: height of an exact parabola")
  T.ok(not p.fallback, "local_peak: no fallback on a parabola")
  local q = E.local_peak({ 1, 2, 3 }, { 0, 1, 2 })
  T.ok(q.fallback and q.x == 3, "local_peak: monotonic data fall back to the raw maximum")
end

-- bootstrap of the mean of 1..n: the sd is close to sd/sqrt(n)
do
  local v = {}
  for i = 1, 100 do v[i] = i end
  local bs = E.bootstrap(100, 2000, 7, function(p) local s = 0 for _, i in ipairs(p) do s = s + v[i] end return s / 100 end)
  local exact = math.sqrt((100 * 100 - 1) / 12 / 100)   -- population sd / sqrt(n)
  near(E.sd(bs), exact, 0.1 * exact, "bootstrap: sd of the mean of 1..100")
end

-- velocity correlation of u = (cos kx, 0, 0) on an n³ cubic lattice of spacing a:
-- C(a) = (cos ka + 2)/3, C(a√2) = (2 cos ka + 1)/3
do
  local n, a = 8, 2.0
  local L = n * a
  local k = 2 * math.pi / L
  local pos, u = {}, {}
  for i = 0, n - 1 do for j = 0, n - 1 do for l = 0, n - 1 do
    pos[#pos + 1] = { i * a, j * a, l * a }
    u[#u + 1] = { math.cos(k * i * a), 0, 0 }
  end end end
  local c = E.corr_length(pos, u, { L, L, L }, { rmax = 3.2, dr = 0.4 })
  local function at(r)
    for m, x in ipairs(c.r) do if math.abs(x - r) < 0.2 + 1e-9 then return c.C[m] end end
  end
  near(at(2.2), (math.cos(k * a) + 2) / 3, 1e-12, "corr_length: first shell (cos ka + 2)/3")
  near(at(3.0), (2 * math.cos(k * a) + 1) / 3, 1e-12, "corr_length: second shell (2 cos ka + 1)/3")
  -- independent random vectors: no correlation, xi within the first shell
  local ur = {}
  for m = 1, #pos do ur[m] = { normal(), normal(), normal() } end
  local cr = E.corr_length(pos, ur, { L, L, L }, { rmax = 6, dr = 1 })
  T.ok(math.abs(cr.C[#cr.C]) < 0.1, "corr_length: random vectors are uncorrelated", cr.C[#cr.C])
  T.ok(not pcall(E.corr_length, pos, u, { L, L, L }, { dr = 0 }), "corr_length: dr = 0 is an error")
end

-- free tail exponent: exp(−x) (k = 1) and exp(−√x) (x = G², G ~ Gamma(2), k = 1/2)
do
  local e1, e2 = {}, {}
  for i = 1, 50000 do
    e1[i] = -math.log(1 - math.random())
    local g = -math.log(1 - math.random()) - math.log(1 - math.random())
    e2[i] = g * g
  end
  local t1 = E.tail_exponent(e1, 1, { xmax = 8 })
  T.ok(math.abs(t1.k - 1) < math.max(3 * t1.k_se, 0.05), "tail_exponent: exp(-x) gives k = 1", ("%g ± %g"):format(t1.k, t1.k_se))
  local t2 = E.tail_exponent(e2, 4, { xmax = 60 })
  T.ok(math.abs(t2.k - 0.5) < math.max(3 * t2.k_se, 0.05), "tail_exponent: exp(-sqrt x) gives k = 1/2",
       ("%g ± %g"):format(t2.k, t2.k_se))
  T.ok(not pcall(E.tail_exponent, e1, -1), "tail_exponent: xmin < 0 is an error")
  local m1 = E.tail_exponent_ml(e1, 1, { xmax = 8 })
  T.ok(math.abs(m1.k - 1) < 3 * m1.k_se, "tail_exponent_ml: exp(-x) gives k = 1 within 3 se", ("%g ± %g"):format(m1.k, m1.k_se))
  near(m1.D, 1, 0.15, "tail_exponent_ml: exp(-x) gives D = 1")
  local m2 = E.tail_exponent_ml(e2, 4, { xmax = 60 })
  T.ok(math.abs(m2.k - 0.5) < 3 * m2.k_se, "tail_exponent_ml: exp(-sqrt x) gives k = 1/2 within 3 se",
       ("%g ± %g"):format(m2.k, m2.k_se))
  -- a small sample (80 values, as in a quick run's tail): k is still within 3 se of 1
  local small = {}
  for i = 1, 80 do small[i] = 1 - math.log(1 - math.random()) end
  local ms = E.tail_exponent_ml(small, 1)
  T.ok(math.abs(ms.k - 1) < 3 * ms.k_se and ms.k_se < 1, "tail_exponent_ml: 80 values, k = 1 within 3 se",
       ("%g ± %g"):format(ms.k, ms.k_se))
end
T.done()
