-- test_rheometry — the Lua side of the rheometer analyses: tsim.analysis.oscillatory,
-- relaxation, creep and avalanches on synthetic series built here from closed forms,
-- and their errors (named fields).
local T = require "check"

local pi = math.pi
local T0, g0, phi = 25.0, 0.1, 0.4
local Gp = { [1] = 300, [3] = -20, [5] = 6, [7] = -1.5 }
local Gpp = { [1] = 90, [3] = 11, [5] = -3, [7] = 0.8 }
local w = 2 * pi / T0
local time, strain, stress = {}, {}, {}
for i = 0, math.floor(4.6 * 64) do
  local t = 3 + T0 * i / 64 + (i % 3 == 1 and 0.05 or 0)   -- non-uniform sampling
  local th = w * t + phi
  local s = 2.0
  for n = 1, 7, 2 do s = s + g0 * (Gp[n] * math.sin(n * th) + Gpp[n] * math.cos(n * th)) end
  time[#time + 1], strain[#strain + 1], stress[#stress + 1] = t, 0.5 + g0 * math.sin(th), s
end
local r = tsim.analysis.oscillatory{ time = time, strain = strain, stress = stress, period = T0 }
T.ok(r.cycles == 3, "oscillatory: 3 whole cycles after skip = 1 (4.6 cycles, partial last dropped)", r.cycles)
T.close(r.storage, Gp[1], 1e-9, "oscillatory: storage = G'_1")
T.close(r.loss, Gpp[1], 1e-9, "oscillatory: loss = G''_1")
T.close(r.tan_delta, Gpp[1] / Gp[1], 1e-9, "oscillatory: tan_delta")
local I1 = math.sqrt(Gp[1] ^ 2 + Gpp[1] ^ 2)
T.close(r.modulus, I1, 1e-9, "oscillatory: modulus")
for _, n in ipairs{ 3, 5, 7 } do
  T.close(r.harmonics[n], math.sqrt(Gp[n] ^ 2 + Gpp[n] ^ 2) / I1, 1e-9, "oscillatory: I" .. n .. "/I1")
  T.close(r.e[n], Gp[n] * (-1) ^ ((n - 1) // 2), 1e-9, "oscillatory: e" .. n .. " = G'_n (-1)^((n-1)/2)")
  T.close(r.v[n], Gpp[n] / w, 1e-9, "oscillatory: v" .. n .. " = G''_n / omega")
end
T.close(r.GL, Gp[1] - Gp[3] + Gp[5] - Gp[7], 1e-9, "oscillatory: GL")
T.close(r.GM, Gp[1] + 3 * Gp[3] + 5 * Gp[5] + 7 * Gp[7], 1e-9, "oscillatory: GM")
T.close(r.etaL, (Gpp[1] + Gpp[3] + Gpp[5] + Gpp[7]) / w, 1e-9, "oscillatory: etaL")
T.close(r.etaM, (Gpp[1] - 3 * Gpp[3] + 5 * Gpp[5] - 7 * Gpp[7]) / w, 1e-9, "oscillatory: etaM")
T.ok(#r.per_cycle == 3 and r.per_cycle[2].samples >= 64 and r.se.storage < 1e-6, "oscillatory: per_cycle and se")
T.raises(function() tsim.analysis.oscillatory{ time = time, strain = strain, stress = stress } end,
  { "tsim.analysis.oscillatory", "period" }, "oscillatory: period required")
T.raises(function() tsim.analysis.oscillatory{ time = time, strain = strain, stress = { 1, 2 }, period = 1 } end,
  { "stress", "time" }, "oscillatory: lengths must match")
T.raises(function() tsim.analysis.oscillatory{ time = time, strain = strain, stress = stress, period = T0, skip = 9 } end,
  { "no whole cycle" }, "oscillatory: no cycle after skip")
T.raises(function() tsim.analysis.oscillatory{ time = time, strain = strain, stress = stress, period = T0, skp = 1 } end,
  { "skp" }, "oscillatory: unknown field")

-- Maxwell relaxation: G(t) = G exp(-t/tau)
local tt, ss = {}, {}
for i = 1, 60 do tt[i] = 0.1 * i; ss[i] = 0.02 * 150 * math.exp(-tt[i] / 1.3) end
local rel = tsim.analysis.relaxation{ time = tt, stress = ss, strain = 0.02 }
T.close(rel.G[10], 150 * math.exp(-tt[10] / 1.3), 1e-13, "relaxation: G(t) Maxwell")
T.close(rel.tau_e, tt[1] + 1.3, 1e-12, "relaxation: tau_e")
T.raises(function() tsim.analysis.relaxation{ time = tt, stress = ss, strain = 0 } end, { "strain" }, "relaxation: strain 0 refused")

-- Kelvin-Voigt creep J = (1 - exp(-t/tau))/G, then Maxwell flow
local gg = {}
for i = 1, 60 do gg[i] = 20 * (1 - math.exp(-(tt[i] - tt[1]) / 0.05)) / 400 + 20 * tt[i] / 1e4 end
local cr = tsim.analysis.creep{ time = tt, strain = gg, stress = 20 }
T.close(cr.J[30], (1 - math.exp(-(tt[30] - tt[1]) / 0.05)) / 400 + (tt[30] - tt[1]) / 1e4, 1e-12, "creep: J(t)")
T.close(cr.rate, 20 / 1e4, 1e-9, "creep: long-time rate = sigma/eta")
T.close(cr.viscosity, 1e4, 1e-9, "creep: viscosity")

-- sawtooth: rises of 1 per step, drops of 3 at steps 5 and 9
local g, s, E = {}, {}, {}
local v = 0
for i = 1, 12 do
  g[i] = 0.01 * i
  if i == 6 or i == 10 then v = v - 3 else v = v + (i > 1 and 1 or 0) end
  s[i] = v; E[i] = v * v / 2
end
local av = tsim.analysis.avalanches{ strain = g, stress = s, energy = E }
T.ok(av.n == 2 and av.drops[1].index == 5 and av.drops[2].index == 9, "avalanches: two drops at the known samples")
T.close(av.size[1], 3, 1e-15, "avalanches: drop size")
T.close(av.energy[1], E[5] - E[6], 1e-15, "avalanches: drop energy")
T.close(av.strain[2], g[9], 1e-15, "avalanches: drop strain")
T.raises(function() tsim.analysis.avalanches{ strain = g, stress = { 1 } } end, { "stress" }, "avalanches: lengths must match")
-- Herschel–Bulkley through the binding: a negative sigma0 warns; nonnegative holds it at 0
local rates, sig = {}, {}
for i = 1, 12 do rates[i] = 1e-6 * 10 ^ (2 * (i - 1) / 11); sig[i] = -50 + 2e4 * rates[i] ^ 0.4 end
local hb = tsim.fit.herschel_bulkley{ rate = rates, stress = sig }
T.ok(hb.sigma0 < 0 and hb.warning and hb.warning:find("nonnegative", 1, true) and hb.tau_c ~= hb.tau_c
     and hb.tau_c_note and hb.tau_c_note:find("sigma0 < 0", 1, true) and hb.at_bound == false,
     "herschel_bulkley: sigma0 < 0 comes with a warning and tau_c NaN with its note")
local hb0 = tsim.fit.herschel_bulkley{ rate = rates, stress = sig, nonnegative = true }
T.ok(hb0.sigma0 == 0 and hb0.at_bound and hb0.se.sigma0 ~= hb0.se.sigma0 and hb0.fixed.sigma0 == false
     and hb0.warning and hb0.warning:find("one-sided", 1, true),
     "herschel_bulkley nonnegative: sigma0 held at the bound: se NaN (not 0) and a warning")
-- the one-sided bound, checked by brute force: refit with sigma0 fixed (K, n free) by
-- tsim.fit.power_law on stress - u, and find where chi2 rises by chi2_dof
do
  local function chi2_at(u)
    local y = {}
    for i = 1, #sig do y[i] = sig[i] - u end
    local f = tsim.fit.power_law{ x = rates, y = y }
    local c = 0
    for i = 1, #sig do c = c + (f.eval(rates[i]) - y[i]) ^ 2 end
    return c
  end
  local up = hb0.sigma0_upper
  T.ok(up and up > 0, "herschel_bulkley at bound: sigma0_upper > 0", up)
  T.close(chi2_at(up) - chi2_at(0), hb0.chi2_dof, 1e-3, "herschel_bulkley at bound: profile chi2 rises by chi2_dof at sigma0_upper")
end
T.raises(function() tsim.fit.line{ x = rates, y = sig, nonnegative = true } end, { "nonnegative" },
         "nonnegative is a field of herschel_bulkley only")

-- creep rate_se by batch means: coverage of the 1-sigma interval over 400 synthetic
-- creep series (strain = integral of a rate with AR(1) fluctuations, lag-1 0.95 per
-- sample, plus white noise), the true rate known.  An error that assumed independent
-- samples (the window's least-squares error, tsim.fit.line) covers 1.3 % of these series
-- (measured); batch means with B = 10
-- (a t with 9 degrees of freedom) ~66 %.
do
  local seed = 12345
  local function unif() seed = (seed * 1103515245 + 12345) % 2147483648; return (seed + 0.5) / 2147483648 end
  local function gauss() return math.sqrt(-2 * math.log(unif())) * math.cos(2 * pi * unif()) end
  local rate0, hits, M, blocks = 1e-3, 0, 400, 0
  for _ = 1, M do
    local tt2, gg2, x, g = {}, {}, 0, 0
    for i = 1, 2000 do
      x = 0.95 * x + math.sqrt(1 - 0.95 ^ 2) * gauss()
      g = g + rate0 * (1 + 0.5 * x)
      tt2[i], gg2[i] = i, g + 1e-4 * gauss()
    end
    local c = tsim.analysis.creep{ time = tt2, strain = gg2, stress = 1 }
    if math.abs(c.rate - rate0) <= c.rate_se then hits = hits + 1 end
    blocks = c.blocks
  end
  T.ok(blocks == 10, "creep: 10 batch-means blocks", blocks)
  T.ok(hits / M > 0.58 and hits / M < 0.76, "creep: rate_se from batch means covers ~66 % (1 sigma, t9) of 400 series", hits / M)
  local c = tsim.analysis.creep{ time = { 1, 2, 3, 4, 5 }, strain = { 0, 1, 2, 3, 4 }, stress = 1, from = 1 }
  T.ok(c.rate == 1 and c.rate_se ~= c.rate_se and c.blocks == 0, "creep: too few samples for batch means: rate_se NaN, not 0")
end

-- relaxation after a pre-sheared state: the pre-step stress (-0.075 Pa) is subtracted;
-- G_se from the pre-step series (sd and its batch-means se, computed here by hand)
do
  local pre, tt3, ss3 = {}, {}, {}
  for i = 1, 40 do pre[i] = -0.075 + 0.01 * ((i % 4) - 1.5) end        -- mean -0.075, blocks of 4 equal
  for i = 1, 30 do tt3[i] = i; ss3[i] = -0.075 + 0.01 * 39.8 * math.exp(-i / 7) end
  local rr = tsim.analysis.relaxation{ time = tt3, stress = ss3, strain = 0.01, pre = pre }
  T.close(rr.stress_pre, -0.075, 1e-12, "relaxation: pre-step stress = mean of pre")
  T.close(rr.G0, 39.8 * math.exp(-1 / 7), 1e-10, "relaxation: G0 with the pre-step stress subtracted")
  local sd = 0
  for i = 1, 40 do sd = sd + (pre[i] + 0.075) ^ 2 end
  sd = math.sqrt(sd / 39)
  T.ok(math.abs(rr.stress_pre_se) < 1e-12, "relaxation: batch means of a series whose 10 blocks agree: se 0", rr.stress_pre_se)
  T.close(rr.G0_se, sd / 0.01, 1e-10, "relaxation: G0_se = sqrt(sd^2 + se^2)/strain")
  local r0 = tsim.analysis.relaxation{ time = tt3, stress = ss3, strain = 0.01 }
  T.close(r0.G0, (ss3[1]) / 0.01, 1e-12, "relaxation: without pre the stress is taken as is")
  T.ok(r0.G0_se ~= r0.G0_se, "relaxation: without pre no error is claimed (NaN)")
end

-- detrend: a strain drifting linearly (creep under stress control) leaks into the first
-- harmonic's phase; the linear term removes it exactly
do
  local tt4, gg4, ss4 = {}, {}, {}
  for i = 0, 4 * 64 do
    local tm = 10 * i / 64
    local th = 2 * pi * tm / 10
    tt4[#tt4 + 1], gg4[#gg4 + 1] = tm, 0.01 * math.sin(th) + 0.002 * tm
    ss4[#ss4 + 1] = 0.01 * (40 * math.sin(th) + 9 * math.cos(th)) + 0.3 * tm
  end
  local plain = tsim.analysis.oscillatory{ time = tt4, strain = gg4, stress = ss4, period = 10 }
  local dt4 = tsim.analysis.oscillatory{ time = tt4, strain = gg4, stress = ss4, period = 10, detrend = true }
  T.close(dt4.storage, 40, 1e-9, "oscillatory detrend: G' of a drifting signal exact")
  T.close(dt4.loss, 9, 1e-9, "oscillatory detrend: G'' of a drifting signal exact")
  T.ok(math.abs(plain.loss - 9) > 0.5, "oscillatory without detrend: the drift biases G''", plain.loss)
end

T.done()
