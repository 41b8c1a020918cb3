-- test_rheometer — tsim.rheometer programmes on tiny tissues (seconds): the sweep's
-- per-replica results equal a direct run of the same seed (t:run + the analysis), the
-- tables are the means and standard errors over replicas, a second call resumes from
-- the journal with the same numbers, the flow curve's HB fit is the weighted fit of
-- its table, the HDF5 tables are written, bad fields are refused.
local T = require "check"
local P, A = tsim.protocol, tsim.analysis
local dir = os.tmpname()
os.remove(dir)
os.execute("mkdir -p " .. dir)

local function build(seed)
  local t = tsim.tissue{ n = 40, phi = 0.75, seed = seed }
  t:relax{ max_iter = 2000 }
  return t
end
local per = 400
local opts = { build = build, period = per, amplitudes = { 0.02, 0.1 }, cycles = 3, replicas = 2, workers = 2,
               noise = false, output = dir .. "/amp.h5", tables = dir .. "/amp_tables.h5", quiet = true }
local a = tsim.rheometer.amplitude_sweep(opts)
T.ok(#a.amplitude == 2 and a.amplitude[1] == 0.02 and a.amplitude[2] == 0.1 and a.n[1] == 2 and a.n[2] == 2, "amplitude_sweep: 2 amplitudes x 2 replicas",
     ("%d amplitudes, n = %s, %s; amplitude[1] = %s"):format(#a.amplitude, tostring(a.n[1]), tostring(a.n[2]), tostring(a.amplitude[1])))
-- replica 2 of amplitude 0.1, run directly
local pt = a.sweep.points[2]
local t = build(pt.seeds[2])
local r = t:run(P.oscillate{ amplitude = 0.1, period = per, cycles = 3 }, { noise = false, dt = per / 64 }) -- 64 steps per cycle
local m = A.oscillatory{ time = r.time, strain = r.strain, stress = r.stress, period = per, skip = 1 }
T.ok(pt.replicas[2].storage == m.storage and pt.replicas[2].loss == m.loss and pt.replicas[2].I3 == m.harmonics[3],
     "amplitude_sweep: a replica's G', G'', I3/I1 = a direct run of its seed (bitwise)")
local s1, s2 = pt.replicas[1].storage, pt.replicas[2].storage
T.close(a.storage[2], (s1 + s2) / 2, 1e-14, "amplitude_sweep: storage = mean over replicas")
T.close(a.storage_se[2], math.abs(s1 - s2) / 2, 1e-12, "amplitude_sweep: storage_se = sd/sqrt(n) over replicas")
-- ratios of means over the replicas, not means of ratios (computed here from the replicas)
local rp = pt.replicas
local ma = (rp[1].storage + rp[2].storage) / 2
local mb = (rp[1].loss + rp[2].loss) / 2
T.close(a.tan_delta[2], mb / ma, 1e-12, "amplitude_sweep: tan_delta = mean G'' / mean G' over the replicas")
T.ok(a.tan_delta[2] ~= (rp[1].tan_delta + rp[2].tan_delta) / 2, "amplitude_sweep: ... and not the mean of the replicas' ratios")
-- delta method by hand: d(b/a) = db/a - b da/a^2 per replica
local v = 0
for i = 1, 2 do v = v + ((rp[i].loss - mb) / ma - mb * (rp[i].storage - ma) / ma ^ 2) ^ 2 end
T.close(a.tan_delta_se[2], math.sqrt(v / 2), 1e-10, "amplitude_sweep: tan_delta_se by the delta method over the replicas")
T.ok(a.floor[2] > 0 and (a.I3_resolved[2] == 0 or a.I3_resolved[2] == 1) and
     (a.I3_resolved[2] == 1) == (a.I3[2] >= 2 * a.floor[2]), "amplitude_sweep: noise floor and I3 resolved against twice it")
T.close(a.gamma0[2], 0.1, 1e-3, "amplitude_sweep: gamma0, the measured strain amplitude, is the one set")
T.ok(#a.lissajous[1].strain > 30 and #a.lissajous[1].strain == #a.lissajous[1].stress, "amplitude_sweep: a Lissajous cycle per amplitude")
local c0 = tsim.clock()
opts.overwrite = true     -- the tables file exists: replace it
local b = tsim.rheometer.amplitude_sweep(opts)   -- resumes: every task in the journal
T.ok(b.storage[1] == a.storage[1] and b.loss[2] == a.loss[2] and tsim.clock() - c0 < 5,
     "amplitude_sweep: a second call resumes from the journal with the same results")
local h = io.popen("h5ls -r " .. dir .. "/amp_tables.h5 2>&1")
local ls = h:read("a")
h:close()
T.ok(ls:find("/tsim/rheometer/amplitude_sweep/storage_se", 1, true) and ls:find("lissajous/2/stress", 1, true),
     "amplitude_sweep: the tables in HDF5")
do
  local hu = io.popen(("/usr/bin/python3 -c \"import h5py; g = h5py.File('%s')['/tsim/rheometer/amplitude_sweep']; "
                       .. "u = lambda k: (lambda x: x.decode() if isinstance(x, bytes) else x)(g[k].attrs['unit']); "
                       .. "print(u('storage_se'), u('etaM_se'), u('tan_delta_se'), u('dt'))\""):format(dir .. "/amp_tables.h5"))
  local us = hu:read("a")
  hu:close()
  T.ok(us:find("Pa Pa s 1 s", 1, true), "amplitude_sweep: every _se dataset carries its value's unit (Pa, Pa s, 1; dt in s)", us)
end

local f = tsim.rheometer.frequency_sweep{ build = build, amplitude = 0.05, periods = { 200, 800 }, cycles = 3, replicas = 1,
                                          workers = 2, noise = false, quiet = true }
T.ok(#f.period == 2 and math.abs(f.omega[1] - 2 * math.pi / 200) < 1e-15 and f.storage[2] == f.storage[2],
     "frequency_sweep: periods, omega, moduli")
T.ok(f.dt[1] == 200 / 64 and f.dt[2] == 10 and f.sweep.points[1].replicas[1].dt == 200 / 64,
     "frequency_sweep: the shortest period (200 s) forces dt = 200/64 s (steps_per_cycle = 64); dt is a column", f.dt[1])
local own = f.sweep.points[1].replicas[1].own_se
T.ok(f.storage_se[1] == own.storage and own.storage > 0 and f.tan_delta_se[1] == own.tan_delta,
     "one replica: the _se are the run's own errors over its cycles, not 0")

local fc = tsim.rheometer.flow_curve{ build = build, rates = { 1e-4, 3e-4, 1e-3, 3e-3 }, strain = 0.2, replicas = 2,
                                      workers = 2, noise = false, n = 0.5, quiet = true, tables = dir .. "/flow.h5" }
T.ok(#fc.rate == 4 and fc.fit and fc.fit.n == 0.5, "flow_curve: 4 rates, HB fit with n fixed", fc.fit_error)
local w = true
for k = 1, 4 do w = w and fc.stress_se[k] > 0 end
local ref = tsim.fit.herschel_bulkley{ rate = fc.rate, stress = fc.stress, sigma = w and fc.stress_se or nil, n = 0.5 }
T.ok(fc.fit.sigma0 == ref.sigma0 and fc.fit.K == ref.K and fc.fit.se.K == ref.se.K, "flow_curve: the fit is the (weighted) HB fit of the table")
local from, steady = tsim.rheometer.steady_start({ 0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5,
  1.6, 1.7, 1.8, 1.9, 2.0 }, { 0, 1, 2, 3, 4, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5 }, 0)
T.ok(steady and from >= 0.5 - 1e-12 and from <= 1.0 + 1e-12,
     "steady_start (tolerance 0): a ramp then a plateau: the steady state starts on the plateau", from)

-- the stationarity test over the whole window (synthetic series; an AR(1) noise of
-- correlation strain ~0.2 and sd 0.15 Pa, sampled every 0.01)
do
  local seed = 777
  local function unif() seed = (seed * 1103515245 + 12345) % 2147483648; return (seed + 0.5) / 2147483648 end
  local function gauss() return math.sqrt(-2 * math.log(unif())) * math.cos(2 * math.pi * unif()) end
  local function series(level)
    local g, st, x = {}, {}, 0
    for i = 0, 3000 do
      x = 0.95 * x + math.sqrt(1 - 0.95 ^ 2) * gauss()
      g[#g + 1], st[#st + 1] = 0.01 * i, level(0.01 * i) + 0.15 * x
    end
    return g, st
  end
  -- the issue's measurement: mean stress in strain windows 0-3, ..., 27-30 (N = 1000,
  -- 1e-3 1/s), interpolated between the window centres
  local w = { 5.15, 5.32, 4.82, 4.33, 3.98, 3.70, 3.43, 3.27, 2.89, 2.80 }
  local function measured(g)
    local u = math.max(0, math.min(8.999, (g - 1.5) / 3))
    local j = math.floor(u)
    return w[j + 1] + (u - j) * (w[j + 2] - w[j + 1])
  end
  local g, st = series(measured)
  local _, steady = tsim.rheometer.steady_start(g, st)
  local never = not steady
  for lo = 0, 15 do never = never and not tsim.rheometer.stationarity(g, st, lo, 30).steady end
  T.ok(never, "stationarity: the measured 1e-3 1/s, strain-30 decay is never steady (steady_start, any window from 0..15 to 30)")
  local d = tsim.rheometer.stationarity(g, st, 15, 30)
  T.ok(d.drift < -0.2 and d.drift_se > 0 and d.drift_se < 0.1, "stationarity: its drift over [15, 30] is about -25 % with an error", d.drift)
  -- a linear decay: the drift is the closed form slope * L / mean
  local gl, sl = {}, {}
  for i = 0, 3000 do gl[#gl + 1], sl[#sl + 1] = 0.01 * i, 5 - 0.05 * 0.01 * i end
  local dl = tsim.rheometer.stationarity(gl, sl, 15, 30)
  T.close(dl.drift, -0.05 * 15 / (5 - 0.05 * 22.5), 1e-3, "stationarity: drift of a linear decay = slope L / mean")
  T.ok(not dl.steady, "stationarity: a 19 % linear decay is not steady")
  -- stationary noise: coverage of drift_se over 200 series (t with 8 dof: 65 %)
  local hits, steadies = 0, 0
  for _ = 1, 200 do
    local g2, s2 = series(function() return 3 end)
    local r = tsim.rheometer.stationarity(g2, s2, 0, 30)
    if math.abs(r.drift) <= r.drift_se then hits = hits + 1 end
    if r.steady then steadies = steadies + 1 end
  end
  T.ok(hits / 200 > 0.56 and hits / 200 < 0.76, "stationarity: drift_se covers ~65 % (1 sigma) of 200 stationary series", hits / 200)
  T.ok(steadies / 200 > 0.85, "stationarity: stationary series are steady (> 85 %; two 5 % tests pass ~90 %)", steadies / 200)
end
T.ok(fc.steady[1] >= 0 and fc.steady[1] <= 1 and fc.drift[1] == fc.drift[1] and fc.drift_se[1] >= 0,
     "flow_curve: steady (fraction of replicas), drift and drift_se per rate")
do -- Q6 at the end of a replica's run = bond_order of that replica's tissue, run directly
  local p1 = fc.sweep.points[1]
  local tq = build(p1.seeds[1])
  tq:run(P.steady{ rate = 1e-4, strain = 0.2 }, { noise = false })
  local rq = build(p1.seeds[1]):run(P.steady{ rate = 1e-4, strain = 0.2 }, { noise = false })
  local m1 = tsim.rheometer.stationarity(rq.strain, rq.N1, p1.replicas[1].from, rq.strain[#rq.strain]).mean
  T.ok(p1.replicas[1].N1 == m1 and fc.N1_se[1] == fc.N1_se[1] and fc.N2[1] == fc.N2[1],
       "flow_curve: N1, N2 per rate (a replica's = mean of r.N1 over its steady window) with errors")
  T.ok(p1.replicas[1].Q6 == A.bond_order(tq).Q6 and fc.Q6[1] == fc.Q6[1] and fc.Q6_start[1] == fc.Q6_start[1],
       "flow_curve: Q6 per rate, a replica's = bond_order of its tissue at the end (and Q6_start before)")
end

-- the amplitude sweep's reductions on a synthetic table (closed forms): G' = 100 up to
-- 0.01 then falling as a power law; G'' = 20 rising; values at the points exactly
do
  local Red = require "tsim.rheometer_reduce"
  local amp, Gp, Gpp = { 0.001, 0.01, 0.1, 1 }, { 100, 100, 80, 10 }, { 20, 20, 40, 30 }
  local tab = { amplitude = amp, storage = Gp, loss = Gpp, storage_se = { 1, 1, 1, 1 }, loss_se = { 1, 1, 1, 1 } }
  local ll = Red.linear_limit(tab)
  -- 0.95 * 100 = 95 between (0.01, 100) and (0.1, 80): u = 0.25 in ln gamma
  T.close(ll.strain, math.exp(math.log(0.01) + 0.25 * math.log(10)), 1e-12, "linear_limit: 5 % below the plateau, in ln gamma0")
  T.ok(ll.strain_se > 0 and ll.strain_se < ll.strain, "linear_limit: with an error", ll.strain_se)
  local co = Red.crossover(tab)
  -- G' - G'': 40 at 0.1, -20 at 1: u = 2/3
  local gc = math.exp(math.log(0.1) + 2 / 3 * math.log(10))
  T.close(co.strain, gc, 1e-12, "crossover: G' = G'' interpolated in ln gamma0")
  T.close(co.stress, gc * math.sqrt((80 + 2 / 3 * (10 - 80)) ^ 2 + (40 + 2 / 3 * (30 - 40)) ^ 2), 1e-12, "crossover: stress = gamma |G*|")
  T.ok(co.strain_se > 0 and co.stress_se > 0, "crossover: with errors")
  T.ok(Red.crossover{ amplitude = { 1, 2 }, storage = { 5, 5 }, loss = { 1, 1 }, storage_se = { 1, 1 }, loss_se = { 1, 1 } }.note,
       "crossover: none in range says so")
end
-- CSV: a row of names, a row of units, a row per point
do
  local csv = dir .. "/amp.csv"
  local a2 = tsim.rheometer.amplitude_sweep{ build = build, period = per, amplitudes = { 0.02, 0.1 }, cycles = 3, replicas = 2,
                                             workers = 2, noise = false, output = dir .. "/amp.h5", quiet = true, tables_csv = csv }
  local lines = {}
  for l in io.lines(csv) do lines[#lines + 1] = l end
  local names, units = {}, {}
  for x in lines[1]:gmatch("[^,]+") do names[#names + 1] = x end
  for x in lines[2]:gmatch("[^,]+") do units[#units + 1] = x end
  local col = {}
  for i, nm in ipairs(names) do col[nm] = i end
  local row3 = {}
  for x in lines[4]:gmatch("[^,]+") do row3[#row3 + 1] = x end
  T.ok(#lines == 4 and units[col.storage_se] == "Pa" and units[col.amplitude] == "1" and tonumber(row3[col.storage]) == a2.storage[2],
       "tables_csv: names, units (storage_se in Pa), one row per amplitude, full precision")
  T.raises(function() tsim.rheometer.amplitude_sweep{ build = build, period = per, amplitudes = { 0.02 }, cycles = 3, replicas = 1,
                                                      output = dir .. "/amp.h5", quiet = true, tables_csv = csv } end,
           { "tables_csv", "exists" }, "tables_csv: an existing file is not overwritten")
end
do -- save: units on every dataset, _se with the value's unit
  local rel = tsim.analysis.relaxation{ time = { 1, 2, 3 }, stress = { 3, 2, 1 }, strain = 0.1, pre = { 0.1, -0.1, 0.1, -0.1, 0.1, -0.1 } }
  local path = tsim.rheometer.save{ path = dir .. "/s.h5", relaxation = rel }
  local h = io.popen(("%s -c \"import h5py; f = h5py.File('%s'); g = f['/tsim/rheometer/relaxation']; "
                      .. "print(*[(lambda u: u.decode() if isinstance(u, bytes) else u)(g[k].attrs['unit']) for k in ('G', 'G_se', 't', 'G0_se')])\""):format("/usr/bin/python3", path))
  local out = h:read("a")
  h:close()
  T.ok(out:find("Pa Pa s Pa", 1, true), "save: units Pa for G, G_se, G0_se and s for t", out)
end

-- amplitude_sweep{ ramp = true }: the amplitudes in order on one tissue per replica
do
  local ar = tsim.rheometer.amplitude_sweep{ build = build, period = per, amplitudes = { 0.02, 0.1 }, cycles = 3, replicas = 2,
                                             workers = 2, noise = false, quiet = true, ramp = true, output = dir .. "/ramp.h5" }
  local rep = ar.sweep.points[1].replicas[2]
  local tr = build(ar.sweep.points[1].seeds[2])
  local ro = { noise = false, dt = per / 64 }
  tr:run(P.oscillate{ amplitude = 0.02, period = per, cycles = 3 }, ro)
  local r2 = tr:run(P.oscillate{ amplitude = 0.1, period = per, cycles = 3 }, ro)
  local m2 = A.oscillatory{ time = r2.time, strain = r2.strain, stress = r2.stress, period = per, skip = 1 }
  T.ok(ar.ramp and rep.steps[2].storage == m2.storage and #ar.amplitude == 2 and ar.n[2] == 2,
       "amplitude_sweep ramp: point 2 of a replica = a direct run of 0.1 after 0.02 on the same tissue (bitwise)")
  local s1, s2 = ar.sweep.points[1].replicas[1].steps[2].storage, rep.steps[2].storage
  T.close(ar.storage[2], (s1 + s2) / 2, 1e-14, "amplitude_sweep ramp: storage = mean over the replicas' point 2")
end
-- three_interval and loop on N = 40 (quick)
do
  local a3 = tsim.rheometer.three_interval{ build = build, rest_rate = 1e-4, high_rate = 1e-2, times = { 2000, 200, 2000 },
                                            replicas = 2, workers = 2, quiet = true, noise = false, dt = 2,
                                            output = dir .. "/tit.h5", tables_csv = dir .. "/tit.csv" }
  local reps = a3.sweep.points[1].replicas
  T.close(a3.recovery[3], 100 * (reps[1].at[3] + reps[2].at[3]) / (reps[1].ref + reps[2].ref), 1e-12,
          "three_interval: recovery = 100 mean(eta_3(t)) / mean(eta_1), a ratio of the replica means")
  T.ok(#a3.time == 3 and a3.time[3] == 2000 and a3.recovery_se[3] > 0 and a3.mode == "rotational",
       "three_interval: recovery at 1/4, 1/2 and all of interval 3 by default, with errors")
  -- a replica's level by hand: the mean stress of interval 3 over [1900, 2100] ∩ interval
  local t3 = build(a3.sweep.points[1].seeds[1])
  local r3 = t3:run(P.sequence{ P.steady{ rate = 1e-4, time = 2000 }, P.steady{ rate = 1e-2, time = 200 },
                                P.steady{ rate = 1e-4, time = 2000 } }, { noise = false, dt = 2 })
  local sg, m, c = r3.segments[3], 0, 0
  for i = 1, #sg.time do if sg.time[i] >= 1900 then m, c = m + sg.stress[i], c + 1 end end
  T.ok(reps[1].at[3] == m / c, "three_interval: the level at t is the mean stress over the window around t (direct run)")
  T.raises(function() tsim.rheometer.three_interval{ build = build, high_rate = 1, times = { 1, 1, 1 } } end,
           { "three_interval", "rest_rate", "amplitude" }, "three_interval: rest_rate or amplitude required")
  local lp = tsim.rheometer.loop{ build = build, rate_max = 1e-3, time = 2000, loops = 2, steps = 5, replicas = 2, workers = 2,
                                  quiet = true, noise = false, dt = 2, output = dir .. "/loop.h5" }
  local rp = lp.sweep.points[1].replicas[2]
  local area = 0
  for j = 2, 5 do area = area + 0.5 * ((rp.up[j] + rp.up[j - 1]) - (rp.down[j] + rp.down[j - 1])) * (lp.rate[j] - lp.rate[j - 1]) end
  T.close(rp.area[2], area, 1e-12, "loop: hysteresis area = trapezoid of up minus down over the rates")
  T.ok(#lp.up == 5 and #lp.down == 5 and #lp.area == 2 and lp.area_se[1] > 0 and lp.rate[5] == 1e-3,
       "loop: up and down curves, an area per loop with errors")
end

T.raises(function() tsim.rheometer.amplitude_sweep{ period = 1, amplitudes = { 0.1 } } end, { "amplitude_sweep", "build" },
         "amplitude_sweep: build required")
T.raises(function() tsim.rheometer.amplitude_sweep{ build = build, period = 1, amplitudes = {} } end, { "amplitudes" },
         "amplitude_sweep: empty amplitudes refused")
T.raises(function() tsim.rheometer.amplitude_sweep{ build = build, period = 1, amplitudes = { 0.1 }, cycles = 2, skip = 2 } end,
         { "skip" }, "amplitude_sweep: skip >= cycles refused")
T.raises(function() tsim.rheometer.flow_curve{ build = build, rates = { -1 }, strain = 0.1 } end, { "rates", "> 0" },
         "flow_curve: negative rate refused")
os.execute("rm -rf " .. dir)
T.done()
