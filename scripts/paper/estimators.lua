-- Estimators for the paper scripts' open choices (issue 20): each is a plain function of
-- numbers, tested against closed forms in tests/system/test_paper_estimators.lua.
--
--   E.lgamma(x)                       ln Γ(x), x > 0 (Lanczos, |error| < 1e-13)
--   E.gennorm_mle(x)                  maximum-likelihood generalized normal
--                                     p(x) = α/(2sΓ(1/α)) exp(−|x/s|^α): { alpha, scale, alpha_se, loglik, n }
--   E.kde_mode(x, {bw, reflect0, hi}) mode and height of a Gaussian kernel density
--   E.local_peak(x, y, {half})        vertex of a least-squares parabola through the
--                                     2·half+1 points around the maximum of y
--   E.bootstrap(n, B, seed, f)        f(pick) over B resamples (with replacement) of 1..n
--   E.corr_length(pos, u, box, o)     C(r) = ⟨δu_i·δu_j⟩_r / ⟨δu²⟩ over pairs, and the
--                                     length ξ where C first falls below 1/e
--   E.tail_exponent(v, xmin, o)       free fit of P(x) = C exp(−D x^k) over x ≥ xmin (histogram)
--   E.tail_exponent_ml(v, xmin, o)    the same by maximum likelihood (truncated density)
-- Errors name the function and the field.
local E = {}

local function fail(fn, msg) error(("estimators.%s: %s"):format(fn, msg), 2) end

local LG = { 0.99999999999980993, 676.5203681218851, -1259.1392167224028, 771.32342877765313,
             -176.61502916214059, 12.507343278686905, -0.13857109526572012, 9.9843695780195716e-6,
             1.5056327351493116e-7 }
function E.lgamma(x)
  if not (type(x) == "number" and x > 0) then fail("lgamma", "x must be > 0, got " .. tostring(x)) end
  if x < 0.5 then return math.log(math.pi / math.sin(math.pi * x)) - E.lgamma(1 - x) end
  x = x - 1
  local a, t = LG[1], x + 7.5
  for i = 2, 9 do a = a + LG[i] / (x + i - 1) end
  return 0.5 * math.log(2 * math.pi) + (x + 0.5) * math.log(t) - t + math.log(a)
end

-- profile log-likelihood of the generalized normal at shape α (scale at its MLE)
local function gn_profile(ax, alpha)
  local n, s = #ax, 0
  for _, a in ipairs(ax) do if a > 0 then s = s + a ^ alpha end end
  local scale = (alpha * s / n) ^ (1 / alpha)
  return n * (math.log(alpha) - math.log(2 * scale) - E.lgamma(1 / alpha)) - n / alpha, scale
end

--- E.gennorm_mle(x) -> { alpha, scale, alpha_se, loglik, n } for centred data
-- The shape is found on ln α ∈ [ln 0.2, ln 10] (a grid, then golden section); its error
-- is 1/sqrt(−d²ℓ/dα²) of the profile likelihood (numerical second difference).
function E.gennorm_mle(x)
  if type(x) ~= "table" or #x < 10 then fail("gennorm_mle", "x must be a list of >= 10 numbers") end
  local ax = {}
  for i, v in ipairs(x) do
    if v ~= v or v == math.huge or v == -math.huge then fail("gennorm_mle", ("x[%d] is not finite"):format(i)) end
    ax[i] = math.abs(v)
  end
  local f = function(la) return (gn_profile(ax, math.exp(la))) end
  local lo, hi, best, bl = math.log(0.2), math.log(10), -math.huge, nil
  for k = 0, 40 do
    local la = lo + (hi - lo) * k / 40
    local v = f(la)
    if v > best then best, bl = v, la end
  end
  local step = (hi - lo) / 40
  local a, b = bl - step, bl + step
  local g = (math.sqrt(5) - 1) / 2
  local c, d = b - g * (b - a), a + g * (b - a)
  local fc, fd = f(c), f(d)
  for _ = 1, 80 do
    if fc > fd then b, d, fd = d, c, fc; c = b - g * (b - a); fc = f(c)
    else a, c, fc = c, d, fd; d = a + g * (b - a); fd = f(d) end
  end
  local alpha = math.exp((a + b) / 2)
  local ll, scale = gn_profile(ax, alpha)
  local h = 1e-3 * alpha
  local d2 = ((gn_profile(ax, alpha + h)) - 2 * ll + (gn_profile(ax, alpha - h))) / (h * h)
  return { alpha = alpha, scale = scale, alpha_se = d2 < 0 and 1 / math.sqrt(-d2) or 0 / 0, loglik = ll, n = #x }
end

local function sorted_copy(x)
  local s = {}
  for i, v in ipairs(x) do s[i] = v end
  table.sort(s)
  return s
end

--- E.kde_mode(x, { bw = h, reflect0 = bool, hi = x_max }) -> { mode, height, bw, n }
-- Gaussian kernel density (bandwidth h; default Silverman's 0.9 min(sd, IQR/1.34) n^(−1/5));
-- reflect0 mirrors the kernels at x = 0 (for data ≥ 0 such as D²min). The data are binned
-- linearly (each value split between its two nodes, so the mean is kept) on a grid of width h/20 (the binned estimate differs from the exact one by O(1e-3)
-- relative), the density is evaluated on 400 points, and the maximum is refined by a
-- parabola through the best grid point and its two neighbours.
function E.kde_mode(x, o)
  o = o or {}
  local fn = "kde_mode"
  if type(x) ~= "table" or #x < 2 then fail(fn, "x must be a list of >= 2 numbers") end
  local s = sorted_copy(x)
  local n = #s
  local h = o.bw
  if h == nil then
    local m, q = 0, 0
    for _, v in ipairs(s) do m = m + v end
    m = m / n
    for _, v in ipairs(s) do q = q + (v - m) ^ 2 end
    local sd = math.sqrt(q / (n - 1))
    local iqr = s[math.max(1, math.floor(0.75 * n + 0.5))] - s[math.max(1, math.floor(0.25 * n + 0.5))]
    local spread = (iqr > 0) and math.min(sd, iqr / 1.34) or sd
    h = 0.9 * spread * n ^ (-0.2)
  end
  if not (type(h) == "number" and h > 0 and h < math.huge) then fail(fn, "bw must be > 0 (data have no spread?)") end
  local w = h / 20
  local x0 = s[1] - 4 * h
  local nb = math.floor((s[n] + 4 * h - x0) / w) + 1
  if nb > 2e6 then fail(fn, "range/bandwidth too large (" .. nb .. " bins)") end
  local cnt = {}
  for _, v in ipairs(s) do
    local t = (v - x0) / w
    local b = math.floor(t)
    cnt[b] = (cnt[b] or 0) + (b + 1 - t)
    cnt[b + 1] = (cnt[b + 1] or 0) + (t - b)
  end
  local bins = {}
  for b, c in pairs(cnt) do if c > 0 then bins[#bins + 1] = { x0 + b * w, c } end end
  local norm = 1 / (n * h * math.sqrt(2 * math.pi))
  local function dens(t)
    local acc = 0
    for _, bc in ipairs(bins) do
      local z = (t - bc[1]) / h
      if z < 8 and z > -8 then acc = acc + bc[2] * math.exp(-0.5 * z * z) end
      if o.reflect0 then
        local zr = (t + bc[1]) / h
        if zr < 8 and zr > -8 then acc = acc + bc[2] * math.exp(-0.5 * zr * zr) end
      end
    end
    return acc * norm
  end
  local a = o.reflect0 and math.max(0, s[1]) or s[1]
  -- the mode is searched up to `hi` (default the 99.5 % quantile, so that a far outlier
  -- does not coarsen the grid), on 400 points refined by a parabola
  local b = o.hi or s[math.max(1, math.floor(0.995 * n))]
  if b <= a then b = s[n] end
  local K = 400
  local best, bk, vals = -1, 0, {}
  for k = 0, K do
    vals[k] = dens(a + (b - a) * k / K)
    if vals[k] > best then best, bk = vals[k], k end
  end
  local dx = (b - a) / K
  local mode = a + dx * bk
  if bk > 0 and bk < K then
    local y0, y1, y2 = vals[bk - 1], vals[bk], vals[bk + 1]
    local den = y0 - 2 * y1 + y2
    if den < 0 then mode = mode + 0.5 * dx * (y0 - y2) / den end
  end
  return { mode = mode, height = dens(mode), bw = h, n = n }
end

--- E.local_peak(x, y, { half = k }) -> { x, y, raw_x, raw_y, i, npoints }
-- y's maximum refined by a least-squares parabola over the points i−k … i+k (clipped to
-- the data; k = 2 by default). When the parabola is not concave or its vertex leaves
-- those points, the raw maximum is returned (fallback = true).
function E.local_peak(x, y, o)
  local fn = "local_peak"
  if type(x) ~= "table" or type(y) ~= "table" or #x ~= #y or #x < 3 then
    fail(fn, "x and y must be lists of the same length >= 3")
  end
  local k = (o and o.half) or 2
  local im, ym = 1, -math.huge
  for i, v in ipairs(y) do if v == v and v > ym then im, ym = i, v end end
  local i0, i1 = math.max(1, im - k), math.min(#x, im + k)
  local raw = { x = x[im], y = ym, raw_x = x[im], raw_y = ym, i = im, npoints = i1 - i0 + 1, fallback = true }
  if i1 - i0 < 2 then return raw end
  -- normal equations of y = c0 + c1 t + c2 t², t = x − x[im]
  local S = { 0, 0, 0, 0, 0 }
  local T = { 0, 0, 0 }
  for i = i0, i1 do
    local t = x[i] - x[im]
    local p = 1
    for m = 1, 5 do S[m] = S[m] + p; if m <= 3 then T[m] = T[m] + p * y[i] end; p = p * t end
  end
  local A = { { S[1], S[2], S[3], T[1] }, { S[2], S[3], S[4], T[2] }, { S[3], S[4], S[5], T[3] } }
  for c = 1, 3 do
    local piv = c
    for r = c + 1, 3 do if math.abs(A[r][c]) > math.abs(A[piv][c]) then piv = r end end
    A[c], A[piv] = A[piv], A[c]
    if A[c][c] == 0 then return raw end
    for r = 1, 3 do
      if r ~= c then
        local f = A[r][c] / A[c][c]
        for m = c, 4 do A[r][m] = A[r][m] - f * A[c][m] end
      end
    end
  end
  local c0, c1, c2 = A[1][4] / A[1][1], A[2][4] / A[2][2], A[3][4] / A[3][3]
  if not (c2 < 0) then return raw end
  local tv = -c1 / (2 * c2)
  if x[im] + tv < x[i0] or x[im] + tv > x[i1] then return raw end
  return { x = x[im] + tv, y = c0 + c1 * tv + c2 * tv * tv, raw_x = x[im], raw_y = ym, i = im,
           npoints = i1 - i0 + 1, fallback = false }
end

--- E.bootstrap(n, B, seed, f) -> list of f(pick) for B resamples pick of {1..n} (with replacement)
function E.bootstrap(n, B, seed, f)
  if not (math.tointeger(n) and n >= 1) then fail("bootstrap", "n must be an integer >= 1") end
  math.randomseed(seed or 1)
  local out = {}
  for b = 1, B do
    local pick = {}
    for i = 1, n do pick[i] = math.random(n) end
    out[b] = f(pick)
  end
  return out
end

--- E.sd(list) -> sample standard deviation of the finite entries (NaN with fewer than 2)
function E.sd(v)
  local n, m, q = 0, 0, 0
  for _, x in ipairs(v) do if x == x then n = n + 1; m = m + x end end
  if n < 2 then return 0 / 0 end
  m = m / n
  for _, x in ipairs(v) do if x == x then q = q + (x - m) ^ 2 end end
  return math.sqrt(q / (n - 1))
end

-- minimum-image separation in a periodic box with a Lees–Edwards x offset
local function sep(a, b, L, off)
  local dx, dy, dz = b[1] - a[1], b[2] - a[2], b[3] - a[3]
  local ny = math.floor(dy / L[2] + 0.5)
  dy = dy - ny * L[2]
  dx = dx - ny * off
  dx = dx - math.floor(dx / L[1] + 0.5) * L[1]
  dz = dz - math.floor(dz / L[3] + 0.5) * L[3]
  return math.sqrt(dx * dx + dy * dy + dz * dz)
end

--- E.corr_length(pos, u, box, { rmax, dr, offset }) -> { r, C, npairs, xi }
-- pos[i] and u[i] are {x, y, z}; box an edge or three edges; the mean of u is removed (δu = u − ⟨u⟩). Pairs are
-- binned by distance in shells of width dr up to rmax (default min(L)/2); C is
-- Σ δu_i·δu_j / (npairs ⟨|δu|²⟩) per shell. ξ is the first crossing of C = 1/e (linear
-- interpolation between shell centres), NaN if C stays above it within rmax.
function E.corr_length(pos, u, box, o)
  local fn = "corr_length"
  o = o or {}
  if type(pos) ~= "table" or type(u) ~= "table" or #pos ~= #u or #pos < 2 then
    fail(fn, "pos and u must be lists of {x,y,z} of the same length >= 2")
  end
  local L = type(box) == "number" and { box, box, box } or { box[1] or box.x, box[2] or box.y, box[3] or box.z }
  local rmax = o.rmax or 0.5 * math.min(L[1], L[2], L[3])
  local dr = o.dr or rmax / 20
  if not (dr > 0 and rmax > 0) then fail(fn, "rmax and dr must be > 0") end
  local n, mu = #u, { 0, 0, 0 }
  for _, v in ipairs(u) do for c = 1, 3 do mu[c] = mu[c] + v[c] / n end end
  local du, u2 = {}, 0
  for i, v in ipairs(u) do du[i] = { v[1] - mu[1], v[2] - mu[2], v[3] - mu[3] }; u2 = u2 + (du[i][1] ^ 2 + du[i][2] ^ 2 + du[i][3] ^ 2) / n end
  if not (u2 > 0) then fail(fn, "u has no fluctuation about its mean") end
  local nb = math.floor(rmax / dr + 1e-9)
  local sum, cnt = {}, {}
  for k = 1, nb do sum[k], cnt[k] = 0, 0 end
  local off = o.offset or 0
  for i = 1, n - 1 do
    local a, da = pos[i], du[i]
    for j = i + 1, n do
      local r = sep(a, pos[j], L, off)
      local k = math.floor(r / dr) + 1
      if k <= nb then
        local db = du[j]
        sum[k] = sum[k] + da[1] * db[1] + da[2] * db[2] + da[3] * db[3]
        cnt[k] = cnt[k] + 1
      end
    end
  end
  local rr, Cc, np = {}, {}, {}
  for k = 1, nb do
    if cnt[k] > 0 then rr[#rr + 1], Cc[#Cc + 1], np[#np + 1] = (k - 0.5) * dr, sum[k] / (cnt[k] * u2), cnt[k] end
  end
  local xi, e1 = 0 / 0, math.exp(-1)
  for k = 2, #rr do
    if Cc[k - 1] >= e1 and Cc[k] < e1 then
      xi = rr[k - 1] + (rr[k] - rr[k - 1]) * (Cc[k - 1] - e1) / (Cc[k - 1] - Cc[k])
      break
    end
  end
  return { r = rr, C = Cc, npairs = np, xi = xi }
end

-- least squares of ln p = a − D x^k at fixed k (closed form): SSE, a, D
local function tail_sse(xs, lp, k)
  local m, sx, sy, sxx, sxy = #xs, 0, 0, 0, 0
  for i = 1, m do
    local t = xs[i] ^ k
    sx, sy, sxx, sxy = sx + t, sy + lp[i], sxx + t * t, sxy + t * lp[i]
  end
  local den = m * sxx - sx * sx
  if den <= 0 then return math.huge end
  local b = (m * sxy - sx * sy) / den
  local a = (sy - b * sx) / m
  local sse = 0
  for i = 1, m do sse = sse + (lp[i] - a - b * xs[i] ^ k) ^ 2 end
  return sse, a, -b
end

--- E.tail_exponent(values, xmin, { bins = 30, xmax }) -> { k, k_se, D, C, npoints, sse }
-- The exponent k of P(x) = C exp(−D x^k) fitted free to a linear histogram of the values
-- in [xmin, xmax] (xmax: default the largest value; the density is normalised over all
-- values), by least squares on ln P over the non-empty bins: for each k the fit is linear
-- in (ln C, D), and k minimises the residual over ln k ∈ [ln 0.05, ln 5] (grid, then golden
-- section). k_se = sqrt(2 s² / SSE''(k)), s² = SSE/(m − 3), the usual curvature error.
function E.tail_exponent(values, xmin, o)
  o = o or {}
  local fn = "tail_exponent"
  if type(values) ~= "table" or #values < 10 then fail(fn, "values must be a list of >= 10 numbers") end
  if not (type(xmin) == "number" and xmin >= 0) then fail(fn, "xmin must be >= 0") end
  local xmax = o.xmax
  if not xmax then xmax = -math.huge; for _, v in ipairs(values) do if v > xmax then xmax = v end end end
  if not (xmax > xmin) then fail(fn, "no values above xmin") end
  local nb = o.bins or 30
  local w = (xmax - xmin) / nb
  local c = {}
  for k = 1, nb do c[k] = 0 end
  for _, v in ipairs(values) do
    if v >= xmin and v <= xmax then local k = math.min(nb, math.floor((v - xmin) / w) + 1); c[k] = c[k] + 1 end
  end
  local xs, lp = {}, {}
  for k = 1, nb do
    if c[k] > 0 then xs[#xs + 1], lp[#lp + 1] = xmin + (k - 0.5) * w, math.log(c[k] / (#values * w)) end
  end
  if #xs < 5 then fail(fn, ("only %d non-empty bins above xmin (need >= 5)"):format(#xs)) end
  local f = function(lk) return (tail_sse(xs, lp, math.exp(lk))) end
  local lo, hi, best, bl = math.log(0.05), math.log(5), math.huge, nil
  for q = 0, 60 do
    local lk = lo + (hi - lo) * q / 60
    local v = f(lk)
    if v < best then best, bl = v, lk end
  end
  local step = (hi - lo) / 60
  local a, b = bl - step, bl + step
  local g = (math.sqrt(5) - 1) / 2
  local cc, dd = b - g * (b - a), a + g * (b - a)
  local fc, fd = f(cc), f(dd)
  for _ = 1, 80 do
    if fc < fd then b, dd, fd = dd, cc, fc; cc = b - g * (b - a); fc = f(cc)
    else a, cc, fc = cc, dd, fd; dd = a + g * (b - a); fd = f(dd) end
  end
  local k = math.exp((a + b) / 2)
  local sse, la, D = tail_sse(xs, lp, k)
  local h = 1e-3 * k
  local d2 = ((tail_sse(xs, lp, k + h)) - 2 * sse + (tail_sse(xs, lp, k - h))) / (h * h)
  local s2 = sse / math.max(1, #xs - 3)
  local se = d2 > 0 and math.sqrt(2 * s2 / d2) or 0 / 0
  local at_bound = k < 0.051 or k > 4.99
  return { k = k, k_se = se, D = D, C = math.exp(la), sse = sse, npoints = #xs, at_bound = at_bound }
end

-- golden-section maximum of f on [a, b] (f unimodal there)
local function golden_max(f, a, b, iters)
  local g = (math.sqrt(5) - 1) / 2
  local c, d = b - g * (b - a), a + g * (b - a)
  local fc, fd = f(c), f(d)
  for _ = 1, iters or 60 do
    if fc > fd then b, d, fd = d, c, fc; c = b - g * (b - a); fc = f(c)
    else a, c, fc = c, d, fd; d = a + g * (b - a); fd = f(d) end
  end
  return (a + b) / 2
end

-- mean log-likelihood of the truncated density exp(−D x^k)/Z on [x0, x1] (Simpson, 200 panels)
local function tail_ll(tk, x0, x1, k, D)
  local m, h, z = 200, (x1 - x0) / 200, 0
  for i = 0, m do
    local wgt = (i == 0 or i == m) and 1 or (i % 2 == 1 and 4 or 2)
    z = z + wgt * math.exp(-D * ((x0 + i * h) ^ k - tk.ref))
  end
  z = z * h / 3
  return -D * tk.s - math.log(z)
end

--- E.tail_exponent_ml(values, xmin, { xmax }) -> { k, k_se, D, n }
-- Maximum likelihood of the tail form P(x) ∝ exp(−D x^k) for the values in [xmin, xmax]
-- (truncated at both ends; the normalisation by Simpson's rule). For each k the best
-- D is a one-dimensional concave maximum; k maximises that profile over ln k ∈
-- [ln 0.05, ln 5]. k_se from the curvature of the profile log-likelihood.
function E.tail_exponent_ml(values, xmin, o)
  o = o or {}
  local fn = "tail_exponent_ml"
  if type(values) ~= "table" then fail(fn, "values must be a list of numbers") end
  if not (type(xmin) == "number" and xmin >= 0) then fail(fn, "xmin must be >= 0") end
  local xmax = o.xmax
  if not xmax then xmax = -math.huge; for _, v in ipairs(values) do if v > xmax then xmax = v end end end
  local tk = { x = {} }
  for _, v in ipairs(values) do if v >= xmin and v <= xmax then tk.x[#tk.x + 1] = v end end
  if #tk.x < 10 or not (xmax > xmin) then fail(fn, ("only %d values in [xmin, xmax] (need >= 10)"):format(#tk.x)) end
  local n = #tk.x
  local function prof(k)
    tk.ref = xmin ^ k
    local acc = 0
    for _, x in ipairs(tk.x) do acc = acc + (x ^ k - tk.ref) end
    tk.s = acc / #tk.x
    local span = xmax ^ k - xmin ^ k
    -- D from nearly flat to a decay of e^-200 over the range (log-spaced search)
    local ld = golden_max(function(l) return tail_ll(tk, xmin, xmax, k, math.exp(l)) end,
                          math.log(1e-3 / span), math.log(200 / span), 60)
    return n * tail_ll(tk, xmin, xmax, k, math.exp(ld)), math.exp(ld)
  end
  local lo, hi, best, bl = math.log(0.05), math.log(5), -math.huge, nil
  for q = 0, 30 do
    local lk = lo + (hi - lo) * q / 30
    local v = prof(math.exp(lk))
    if v > best then best, bl = v, lk end
  end
  local step = (hi - lo) / 30
  local k = math.exp(golden_max(function(l) return (prof(math.exp(l))) end, bl - step, bl + step, 50))
  local ll, D = prof(k)
  local h = 1e-2 * k
  local d2 = ((prof(k + h)) - 2 * ll + (prof(k - h))) / (h * h)
  return { k = k, k_se = d2 < 0 and 1 / math.sqrt(-d2) or 0 / 0, D = D, n = n, loglik = ll,
           at_bound = k < 0.051 or k > 4.99 }
end

return E
