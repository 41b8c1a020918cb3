-- The uniform-tissue figure families of the paper (scripts/paper/yielding.lua,
-- nonaffine.lua, forms.lua, appendix_uniform.lua) in their quick form: each exits 0,
-- writes complete HDF5 files that pass the H5MD check and readable JSON summaries, writes
-- its PNGs, and its key numbers are finite.  Physics the quick data can show is asserted:
-- σ_P rises with γ̇ and with E, falls with µ; ⟨D²min⟩ vs the unstrained state is larger at
-- the lower rate; Q(γ) decays below 1 at the slow rate; α of P(x_NA) is in (0.5, 3).
local T = require "check"
local build = os.getenv("TSIM_TEST_BUILD") or "build"
local out = os.tmpname()
os.remove(out)

local function run(script)
  local w0 = tsim.clock()
  local cmd = ("%s/tsim scripts/paper/%s --quick --out %s 2>&1"):format(build, script, out)
  local p = io.popen(cmd)
  local text = p:read("a")
  local ok = p:close()
  local wall = tsim.clock() - w0
  T.ok(ok, script .. " --quick exits 0", text)
  print(("# %s --quick: %.1f s"):format(script, wall))
  return text
end

local function file_ok(path, magic)
  local f = io.open(path, "rb")
  if not f then return false end
  local head = f:read(#magic)
  f:close()
  return head == magic
end

local function h5_ok(name)
  local path = out .. "/" .. name .. ".h5"
  local v = io.popen("/usr/bin/python3 scripts/check_h5md.py " .. path .. " 2>&1")
  local vtext = v:read("a")
  T.ok(v:close(), name .. ".h5 passes the H5MD check (complete)", vtext)
  return path
end

local function json(name)
  local f = io.open(out .. "/" .. name .. ".json")
  T.ok(f ~= nil, name .. ".json written")
  if not f then return nil end
  local s = f:read("a")
  f:close()
  -- the summary is JSON; check it with python and read the numbers we need from HDF5
  local v = io.popen(("/usr/bin/python3 -c 'import json,sys; json.load(open(sys.argv[1]))' %s 2>&1"):format(out .. "/" .. name .. ".json"))
  local t = v:read("a")
  T.ok(v:close(), name .. ".json parses as JSON", t)
  return s
end

local function finite(x) return type(x) == "number" and x == x and x ~= math.huge and x ~= -math.huge end

local function dataset(path, key)
  -- read /tsim/analysis/<key> with h5py (the Lua reader reads H5MD series, not datasets)
  local cmd = ("/usr/bin/python3 -c \"import h5py,sys; d=h5py.File(sys.argv[1])['tsim/analysis/'+sys.argv[2]][()]; " ..
               "print(' '.join(repr(float(x)) for x in d.reshape(-1)))\" %s %s 2>&1"):format(path, key)
  local p = io.popen(cmd)
  local s = p:read("a")
  p:close()
  local v = {}
  for w in s:gmatch("%S+") do v[#v + 1] = tonumber(w) end
  return v, s
end

local function pngs(list)
  for _, n in ipairs(list) do
    T.ok(file_ok(out .. "/" .. n, "\137PNG\r\n\26\n"), "writes " .. n)
  end
end

-- ------------------------------------------------------------------ yielding
run("yielding.lua")
local y = h5_ok("yielding")
json("yielding")
pngs{ "yielding_abc.png", "yielding_def.png", "yielding_gh.png", "yielding_ij.png" }
do
  local nphi = dataset(y, "nphi")[1]
  local rates, sp = dataset(y, ("phi/%d/rates"):format(nphi)), dataset(y, ("phi/%d/sigma_p"):format(nphi))
  local allf = #sp > 0
  for _, v in ipairs(sp) do allf = allf and finite(v) and v > 0 end
  T.ok(allf, "yielding: sigma_P finite and positive at every rate", table.concat(sp, " "))
  -- rates are listed fastest first
  T.ok(rates[1] > rates[#rates] and sp[1] > sp[#sp], "yielding: sigma_P rises with the shear rate (phi = 0.77)",
       ("rates %s, sigma_P %s"):format(table.concat(rates, " "), table.concat(sp, " ")))
  local nmu = dataset(y, "nmu")[1]
  local s1, s2 = dataset(y, "mu/1/sigma_p")[1], dataset(y, ("mu/%d/sigma_p"):format(nmu))[1]
  T.ok(finite(s1) and finite(s2) and s1 > s2, "yielding: sigma_P falls with mu", ("%s vs %s"):format(s1, s2))
  local E = dataset(y, "E/1/1/sigma_p")
  T.ok(#E >= 2 and E[#E] > E[1], "yielding: sigma_P rises with E", table.concat(E, " "))
  local beta = dataset(y, "E/1/1/fit_free/beta")[1]
  T.ok(finite(beta) and beta > 0, "yielding: power-law exponent of sigma_P(E) finite and positive", tostring(beta))
  local s0 = dataset(y, ("phi/%d/hb04/sigma0"):format(nphi))[1]
  T.ok(finite(s0), "yielding: HB (n = 0.4) fit gives a finite sigma0", tostring(s0))
  -- the paper's dynamic yield stress: at the default R̄ = 8.5 µm the quick HB fit with
  -- n = 0.4 gives sigma0 = 0.31 ± 0.08 Pa at phi = 0.72 (0.12 ± 0.12 at 0.77); with the
  -- earlier R̄ = 4.5 µm it gave −0.51 ± 0.12 (docs/results.md, "Sensitivity")
  local s072, se072 = dataset(y, "phi/1/hb04/sigma0")[1], dataset(y, "phi/1/hb04/sigma0_se")[1]
  T.ok(finite(s072) and finite(se072) and s072 > se072,
       "yielding: HB (n = 0.4) yield stress positive (> 1 se) at phi = 0.72", ("%s ± %s Pa"):format(s072, se072))
end

-- issue 20: σ_P as the mean of per-replica peaks, and HB on it; a replica's raw maximum is
-- never below its smoothed one (a moving average cannot exceed the largest sample)
do
  local raw = dataset(y, "phi/1/replica_peaks/sigma_p")
  local sm = dataset(y, "phi/1/replica_peaks/sigma_p_smoothed")
  local ok = #raw >= 3 and #raw == #sm
  for k = 1, #raw do ok = ok and finite(raw[k]) and raw[k] >= sm[k] - 1e-12 end
  T.ok(ok, "yielding: mean of per-replica raw peaks finite and >= the smoothed ones", table.concat(raw, " "))
  T.ok(finite(dataset(y, "phi/1/replica_peaks/hb04/sigma0")[1]), "yielding: HB n = 0.4 on per-replica peaks")
end

-- ------------------------------------------------------------------ nonaffine
run("nonaffine.lua")
local na = h5_ok("nonaffine")
json("nonaffine")
pngs{ "nonaffine_abc.png", "nonaffine_def.png", "nonaffine_g.png", "nonaffine_hi.png" }
do
  local nr = dataset(na, "nrates")[1]
  local fast, slow = dataset(na, "rate/1/d2min_mean"), dataset(na, ("rate/%d/d2min_mean"):format(nr))
  T.ok(#fast > 0 and finite(fast[#fast]) and finite(slow[#slow]) and slow[#slow] > fast[#fast],
       "nonaffine: <D2min> vs the unstrained state is larger at the lower rate",
       ("%s vs %s"):format(tostring(slow[#slow]), tostring(fast[#fast])))
  local Q = dataset(na, ("rate/%d/Q"):format(nr))
  T.ok(#Q > 0 and Q[1] <= 1 and Q[#Q] < 0.95 and Q[#Q] >= 0, "nonaffine: Q(gamma) decays below 1 at the slow rate", table.concat(Q, " "))
  local chi = dataset(na, ("rate/%d/chi4"):format(nr))
  local okc = #chi > 0
  for _, v in ipairs(chi) do okc = okc and finite(v) and v >= 0 end
  T.ok(okc, "nonaffine: chi4 finite and non-negative")
  local w = dataset(na, "gmm/weights")
  T.ok(#w == 2 and math.abs(w[1] + w[2] - 1) < 1e-6, "nonaffine: GMM of the scaled collapse has two weights summing to 1")
  local m = dataset(na, "map/1/d2min")
  T.ok(#m > 10, "nonaffine: D2min map has cells")
  -- issue 20: χ4 peak (raw and parabola) with bootstrap errors at each D_c²; the χ4 curve at
  -- D_c² = 20 µm² equals the original one; P(D²min) under three windows; the rate collapse
  local okp = true
  for c = 1, 3 do
    for _, f in ipairs{ "peak_raw", "peak_fit", "peak_raw_se", "strain_fit" } do
      local v = dataset(na, ("rate/%d/chi4_dc/%d/%s"):format(nr, c, f))[1]
      okp = okp and finite(v) and v >= 0
    end
  end
  T.ok(okp, "nonaffine: chi4 peak estimates and errors at three D_c^2 finite")
  local c20 = dataset(na, ("rate/%d/chi4_dc/2/chi4"):format(nr))
  local same = #c20 == #chi
  for i = 1, #chi do same = same and math.abs(c20[i] - chi[i]) <= 1e-9 * math.max(1, chi[i]) end
  T.ok(same, "nonaffine: chi4 at D_c^2 = 20 from the new path equals the original curve")
  local okw = true
  for _, w in ipairs{ "lag500", "dgamma", "ref0" } do
    local a, b = dataset(na, ("rate/1/pd_window/%s/peak_kde"):format(w))[1], dataset(na, ("rate/1/pd_window/%s/mean"):format(w))[1]
    okw = okw and finite(a) and a > 0 and finite(b) and b > 0
  end
  T.ok(okw, "nonaffine: P(D2min) at fixed lag, fixed strain window and gamma = 0 reference")
  local ks = dataset(na, "collapse_rates/ref0/ks")
  T.ok(#ks == nr and ks[1] >= 0 and ks[1] <= 1, "nonaffine: KS distances of the rate collapse in [0, 1]")
end

-- ------------------------------------------------------------------ forms
run("forms.lua")
local fo = h5_ok("forms")
json("forms")
pngs{ "forms_ab.png", "forms_cd.png", "forms_dist.png" }
do
  local ne = dataset(fo, "nE")[1]
  local ok = ne and ne >= 2
  for j = 1, ne or 0 do
    local a = dataset(fo, ("E/%d/xna/alpha"):format(j))[1]
    ok = ok and finite(a) and a > 0.5 and a < 3
  end
  T.ok(ok, "forms: alpha of P(x_NA) over E finite and in (0.5, 3)")
  local Ng = dataset(fo, "base/small/Ng")[1]
  T.ok(finite(Ng) and Ng > 0, "forms: N_g of the small-D2min form finite and positive", tostring(Ng))
  local D = dataset(fo, "E/1/large/D")[1]
  T.ok(finite(D) and D > 0, "forms: tail form C2 exp(-D x^(alpha/2)) fitted with D > 0", tostring(D))
  -- issue 20: α at every lag by maximum likelihood and by the histogram fit, and the tail exponent free
  local okl = true
  for j, lag in ipairs{ 100, 500, 1000, 2000 } do
    local l = dataset(fo, ("base/lag/%d/lag"):format(j))[1]
    local a = dataset(fo, ("base/lag/%d/alpha_ml"):format(j))[1]
    local h = dataset(fo, ("base/lag/%d/xna/alpha"):format(j))[1]
    okl = okl and l == lag and finite(a) and a > 0.5 and a < 4 and finite(h)
  end
  T.ok(okl, "forms: alpha at lags 100, 500, 1000, 2000 s by ML and histogram, finite")
  local k = dataset(fo, "E/1/tail_free/k")[1]
  T.ok(finite(k) and k > 0, "forms: free tail exponent of P(D2min) finite and positive", tostring(k))
end

-- ------------------------------------------------------------------ appendix
run("appendix_uniform.lua")
for _, part in ipairs{ "sizes", "noshear", "poly", "steady", "steady_slow", "abp" } do
  h5_ok("appendix_" .. part)
  json("appendix_" .. part)
end
pngs{ "appendix_sizes.png", "appendix_noshear.png", "appendix_poly.png", "appendix_steady.png",
      "appendix_viscosity.png", "appendix_abp.png" }
do
  local ns = out .. "/appendix_noshear.h5"
  local nmu = dataset(ns, "nmu")[1]
  local m1 = dataset(ns, "mu/1/msd")
  local m2 = dataset(ns, ("mu/%d/msd"):format(nmu))
  T.ok(#m1 > 0 and m2[#m2] > m1[#m1], "appendix: MSD without shear grows with mu",
       ("%s vs %s"):format(tostring(m2[#m2]), tostring(m1[#m1])))
  local st = out .. "/appendix_steady.h5"
  local sss = dataset(st, "phi/1/sss/sigma")
  local okf = #sss > 0
  for _, v in ipairs(sss) do okf = okf and finite(v) end
  T.ok(okf, "appendix: steady-state stresses finite")
  local eta = dataset(st, "phi/1/eta")
  T.ok(#eta > 0 and finite(eta[1]) and eta[1] > 0, "appendix: viscosity finite and positive")
  -- issue 20: the global Q6 of every steady state, in [0, 1]
  local q = dataset(st, "phi/1/rate/1/Q6_end")
  T.ok(#q >= 1 and finite(q[1]) and q[1] >= 0 and q[1] <= 1, "appendix: Q6 at the end of the steady window in [0, 1]")
  local qs = dataset(out .. "/appendix_steady_slow.h5", "phi/1/rate/1/Q6_end")
  T.ok(#qs >= 1 and finite(qs[1]), "appendix: steady_slow part runs and reports Q6")
end

os.execute("rm -rf " .. out)
T.done()
