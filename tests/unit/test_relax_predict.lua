-- test_relax_predict — the AQS predictor (t:relax{ guess, guess_scale, moved },
-- tsim.protocol.aqs{ predict }): predicted and cold-started minimisations reach the
-- same minimum within the stopping rule's bound; the energy guard (a guess is kept
-- only when it lowers the energy, else the cells are put back bit for bit) checked
-- against an independent move of the cells, also right after an avalanche; the
-- avalanche statistics of cyclic AQS unchanged in distribution; errors.
local T = require "check"
local P = tsim.protocol

-- a minimised start: N = 300, φ = 0.8 (as tests/unit/test_relax.lua)
local base = tsim.tissue{ n = 300, phi = 0.8, seed = 3 }
base:relax{ ftol = 1e-8, max_iter = 1000000 }
local N = base:n()
local R = base:radii()
local Rm = 0
for i = 1, N do Rm = Rm + R[i] / N end
local V = base:box() ^ 3
-- the stress the stopping rule allows (test_relax.lua): N_c · 2 R̄ · ftol / V
local function sigma_tol(t, ftol) return t:contacts() * 2 * Rm * ftol / V * 1e6 end
local function diff(a, b) return math.max(math.abs(a.xy - b.xy), math.abs(a.xx - b.xx), math.abs(a.yy - b.yy)) end

-- the displacement string of t:relax's r.moved, decoded
local function decode(s)
  local u, pos = {}, 1
  for k = 1, 3 * N do u[k], pos = string.unpack("d", s, pos) end
  return u
end
-- an independent application of a guess: each cell moved by t:set_position
local function moved_by_hand(t, u, scale)
  local c = t:clone()
  local p = c:positions()
  for i = 1, N do
    c:set_position(i, { p[i].x + scale * u[3 * i - 2], p[i].y + scale * u[3 * i - 1], p[i].z + scale * u[3 * i] })
  end
  return c
end
local function same_positions(a, b)
  local pa, pb = a:positions(), b:positions()
  for i = 1, N do
    if pa[i].x ~= pb[i].x or pa[i].y ~= pb[i].y or pa[i].z ~= pb[i].z then return false end
  end
  return true
end

-- 1. predicted against cold starts: four elastic increments of 1e-4 by tsim.protocol.aqs
do
  local function run(pr, ftol)
    local t = base:clone()
    local r = t:run(P.aqs{ step = 1e-4, strain = 4e-4, ftol = ftol, predict = pr }, { noise = false })
    return t:stress(), r.segments[1], t
  end
  for _, ftol in ipairs{ 1e-6, 1e-8 } do
    local sp, segp, tp = run(true, ftol)
    local sc, segc = run(false, ftol)
    local tol = sigma_tol(tp, ftol)
    local d = diff(sp, sc)
    local ip, ic, kept = 0, 0, 0
    for j = 2, #segp.iterations do
      ip, ic = ip + segp.iterations[j], ic + segc.iterations[j]
      kept = kept + (segp.predicted[j] and 1 or 0)
    end
    print(("# ftol %g: predicted vs cold max |delta sigma| %.3g Pa (bound %.3g Pa); iterations %d vs %d; %d of 3 guesses kept")
          :format(ftol, d, tol, ip, ic, kept))
    T.ok(d <= tol, ("predict: the cold start's minimum within N_c 2R ftol/V at ftol = %g uN"):format(ftol),
         ("%.3g Pa > %.3g Pa"):format(d, tol))
    T.ok(kept == 3 and segp.predicted[2] == false and segc.predicted[3] == false and ip < ic,
         ("predict (ftol %g): the guess used from the second increment on, fewer iterations; predict = false never guesses"):format(ftol),
         ("kept %d, iterations %d vs %d"):format(kept, ip, ic))
  end
end

-- 2. the guard against an independent move: a good guess (the last step's
-- displacement) and a bad one (the same, reversed and tripled)
do
  local t = base:clone()
  t:affine(1e-4)
  local r1 = t:relax{ ftol = 1e-8, max_iter = 1000000, moved = true }
  t:affine(1e-4)
  local u = decode(r1.moved)
  local e_aff = t:energy()
  for _, case in ipairs{ { 1, true }, { -3, false } } do
    local scale, expect = case[1], case[2]
    local hand = moved_by_hand(t, u, scale)
    local e_hand = hand:energy()
    local c = t:clone()
    local rc = c:relax{ ftol = 1e-8, max_iter = 0, guess = r1.moved, guess_scale = scale }
    T.ok(rc.guess_kept == expect and rc.guess_kept == (e_hand < e_aff) and rc.energy_affine == e_aff
         and math.abs(rc.energy_guess - e_hand) <= 1e-12 * e_aff,
         ("guard, scale %g: kept = %s, as the energies of the cells moved by hand say (E %.12g -> %.12g)"):format(scale, tostring(expect), e_aff, e_hand),
         ("kept %s, E_guess %.17g vs %.17g by hand"):format(tostring(rc.guess_kept), rc.energy_guess, e_hand))
    local back = expect and hand or t
    local maxd = 0
    local pa, pb = c:positions(), back:positions()
    for i = 1, N do maxd = math.max(maxd, math.abs(pa[i].x - pb[i].x), math.abs(pa[i].y - pb[i].y), math.abs(pa[i].z - pb[i].z)) end
    if expect then
      T.ok(maxd <= 1e-12, "guard: a kept guess leaves the cells where the hand-moved copy has them", ("%.3g um"):format(maxd))
    else
      T.ok(same_positions(c, t), "guard: a refused guess puts every cell back bit for bit", ("%.3g um"):format(maxd))
    end
  end
end

-- 3. the guard after an avalanche: monotonic AQS in steps of 2e-3; at the largest
-- stress drop, the next step's guess (the avalanche's displacement) is judged by
-- the energies, and a refused guess gives bitwise the minimisation without one
do
  local t = base:clone()
  t:relax{ ftol = 1e-8, max_iter = 1000000 }
  local last, s_prev, big = nil, -t:stress().xy, { size = 0 }
  for k = 1, 40 do
    t:affine(2e-3)
    local r = t:relax{ ftol = 1e-8, max_iter = 1000000, moved = true, guess = last }
    local s = -t:stress().xy
    if s_prev - s > big.size then big = { size = s_prev - s, k = k, t = t:clone(), moved = r.moved } end
    last, s_prev = r.moved, s
  end
  T.ok(big.size > 0, "monotonic AQS N = 300: a stress drop within 40 steps of 2e-3", ("largest %.3g Pa at step %s"):format(big.size, tostring(big.k)))
  local a = big.t
  a:affine(2e-3)
  local e_aff = a:energy()
  local e_hand = moved_by_hand(a, decode(big.moved), 1):energy()
  local c, d = a:clone(), a:clone()
  local rc = c:relax{ ftol = 1e-8, max_iter = 1000000, guess = big.moved }
  local rd = d:relax{ ftol = 1e-8, max_iter = 1000000 }
  print(("# after the drop of %.3g Pa at step %d: E affine %.12g, with the avalanche's displacement again %.12g (by hand), kept %s")
        :format(big.size, big.k, e_aff, e_hand, tostring(rc.guess_kept)))
  T.ok(rc.guess_kept == (e_hand < e_aff), "after an avalanche: the guess is kept exactly when the hand-moved energy is lower")
  T.ok(rc.guess_kept == false, "after an avalanche: repeating the avalanche's displacement raises the energy and is refused",
       ("E %.17g -> %.17g"):format(e_aff, e_hand))
  if not rc.guess_kept then
    T.ok(same_positions(c, d) and rc.iterations == rd.iterations and rc.evaluations == rd.evaluations + 2,
         "after an avalanche: the refused guess costs two energy evaluations and changes nothing else (bitwise)",
         ("iterations %d vs %d"):format(rc.iterations, rd.iterations))
  end
end

-- 4. cyclic AQS: avalanches with and without the predictor, the same in distribution
do
  local drops, stats = {}, {}
  for _, pr in ipairs{ true, false } do
    local t = base:clone()
    local r = t:run(P.aqs{ step = 2e-3, amplitude = 0.08, cycles = 2, ftol = 1e-6, predict = pr }, { noise = false })
    local s = r.segments[1]
    local d, sum = {}, 0
    for _, x in ipairs(s.drops) do d[#d + 1] = x.size; sum = sum + x.size end
    table.sort(d)
    local it, kept = 0, 0
    for j, x in ipairs(s.iterations) do it = it + x; kept = kept + (s.predicted[j] and 1 or 0) end
    drops[pr] = d
    stats[pr] = { n = #d, mean = #d > 0 and sum / #d or 0, it = it / #s.iterations }
    print(("# cyclic AQS (N = 300, amplitude 0.08, 2 cycles, 320 steps), predict = %s: %d drops, mean size %.3g Pa, %.1f iterations per step, %d guesses kept")
          :format(tostring(pr), #d, stats[pr].mean, stats[pr].it, kept))
  end
  local a, b = stats[true], stats[false]
  T.ok(a.n >= 10 and b.n >= 10 and math.abs(a.n - b.n) <= 3 * math.sqrt(a.n + b.n),
       "cyclic AQS: as many drops with and without the predictor (within 3 Poisson sigma)", ("%d and %d"):format(a.n, b.n))
  -- two-sample Kolmogorov–Smirnov on the drop sizes, at level 0.001 (c = 1.95)
  local i, j, D = 1, 1, 0
  local x, y = drops[true], drops[false]
  while i <= #x and j <= #y do
    if x[i] <= y[j] then i = i + 1 else j = j + 1 end
    D = math.max(D, math.abs((i - 1) / #x - (j - 1) / #y))
  end
  local crit = 1.95 * math.sqrt((#x + #y) / (#x * #y))
  T.ok(D <= crit, "cyclic AQS: drop sizes with and without the predictor, same distribution (KS D <= D_0.001)",
       ("D = %.3g > %.3g"):format(D, crit))
end

-- 5. errors
do
  T.raises(function() base:clone():relax{ guess = "abc" } end, { "tissue:relax", "guess", "bytes" }, "t:relax: a guess of the wrong length is refused")
  T.raises(function() base:clone():relax{ guess = 3 } end, { "tissue:relax", "guess" }, "t:relax: a guess that is not a string is refused")
  local bad = string.pack("d", 0 / 0) .. string.rep(string.pack("d", 0), 3 * N - 1)
  T.raises(function() base:clone():relax{ guess = bad } end, { "relax", "guess", "finite" }, "t:relax: a non-finite guess is refused")
  T.raises(function() P.aqs{ step = 1e-3, strain = 1e-2, predict = 1 } end, { "tsim.protocol.aqs", "predict" }, "aqs: predict must be a boolean")
end
T.done()
