-- scripts/bench.lua — tsim's side of `make bench` (scripts/bench.sh drives it; see
-- docs/performance.md for what is measured and how).
--
--   tsim scripts/bench.lua prepare OUT N            relax + age a tissue of N cells; write
--        OUT/tsim_N.ckp (checkpoint), OUT/tsim_N.data (LAMMPS data file), OUT/tsim_N.forces
--        (tsim's forces on it) and OUT/tsim_N.meta (box, kT, damping for LAMMPS)
--   tsim scripts/bench.lua time OUT CASE N SKIN REPS TAG   time one case on OUT/tsim_N.ckp
--        and append a line to OUT/results.tsv (TAG: cmp = beside LAMMPS, scan = cost
--        against N, fastpath = the fast-path table)
--   tsim scripts/bench.lua memory OUT N              resident bytes per cell
--   tsim scripts/bench.lua forcecheck OUT N DUMP SCREEN   compare LAMMPS's dumped forces
--        (and the stress in its screen output) with tsim's; append to OUT/results.tsv
--   tsim scripts/bench.lua report OUT DOC            write the markdown report DOC
--
-- The workload (issue 4): polydisperse (Σ = 8.5 %, R̄ = 8.5 µm) cells at φ = 0.77,
-- E = 1e-3 MPa, ν = 0.5, µ = 0.045 µm/√s, η = 0.005 with a ±10 % per-cell spread (the
-- defaults, docs/model.md), dt = 10 s, γ̇ = 1e-5 1/s with Lees–Edwards,
-- stress sampled every 100 steps, from a relaxed and aged configuration.
local cmd = arg[1]
local DT, RATE, MU, ETA = 10.0, 1e-5, 0.045, 0.005
local RADIUS, ETA_SPREAD = 8.5, 0.1
local SEED = 20240611

local function fail(msg) io.stderr:write("bench.lua: ", msg, "\n"); os.exit(1) end
local function path(out, n, ext) return ("%s/tsim_%d.%s"):format(out, n, ext) end

local function append(out, fields)
  local f = assert(io.open(out .. "/results.tsv", "a"))
  local keys = {}
  for k in pairs(fields) do keys[#keys + 1] = k end
  table.sort(keys)
  local parts = {}
  for _, k in ipairs(keys) do parts[#parts + 1] = k .. "=" .. tostring(fields[k]) end
  f:write(table.concat(parts, "\t"), "\n")
  f:close()
end

local function rss_kib()
  local f = io.open("/proc/self/status")
  if not f then return nil end
  for line in f:lines() do
    local v = line:match("^VmRSS:%s+(%d+)")
    if v then f:close(); return tonumber(v) end
  end
  f:close()
end

-- ---------------------------------------------------------------- prepare
local function prepare(out, n)
  local t = tsim.tissue{ n = n, phi = 0.77, polydispersity = 0.085, radius = RADIUS, seed = SEED + n, skin = 5,
                         type = tsim.celltype{ E = 1e-3, nu = 0.5, mu = MU, eta = ETA, eta_spread = ETA_SPREAD } }
  local r = t:relax{ max_iter = 4000 } -- converged below N ~ 5000; close to it above
  -- age without shear under the active dynamics (Appendix B), 300 steps of dt
  t:advance{ steps = 300, dt = DT, noise = true }
  t:checkpoint(path(out, n, "ckp"))
  local L = t:box()
  local p, R, a = t:positions(), t:radii(), t:friction()
  -- LAMMPS: fix langevin's drag is m/damp · v, so m_i = α_i · damp gives each cell
  -- tsim's friction α_i = 6π η_i R_i; kT = µ² ᾱ / 2 gives the mean cell the free
  -- diffusion constant µ²/2 of tsim's noise.
  local damp, asum = DT, 0
  for i = 1, n do asum = asum + a[i] end
  local kT = MU * MU * (asum / n) / 2
  local f = assert(io.open(path(out, n, "data"), "w"))
  f:write(("LAMMPS data file written by tsim scripts/bench.lua: N = %d, phi = 0.77, seed %d, relaxed and aged\n\n"):format(n, SEED + n))
  f:write(n, " atoms\n1 atom types\n\n")
  f:write(("0 %.17g xlo xhi\n0 %.17g ylo yhi\n0 %.17g zlo zhi\n0 0 0 xy xz yz\n\nAtoms # sphere\n\n"):format(L, L, L))
  for i = 1, n do
    local d = 2 * R[i]
    f:write(("%d 1 %.17g %.17g %.17g %.17g %.17g\n"):format(i, d, a[i] * damp / (math.pi / 6 * d ^ 3), p[i].x, p[i].y, p[i].z))
  end
  f:close()
  local F = t:forces()
  f = assert(io.open(path(out, n, "forces"), "w"))
  for i = 1, n do f:write(("%d %.17g %.17g %.17g\n"):format(i, F[i].x, F[i].y, F[i].z)) end
  f:close()
  local s = t:stress()
  f = assert(io.open(path(out, n, "meta"), "w"))
  f:write(("L=%.17g\nkT=%.17g\ndamp=%.17g\nrelax_iter=%d\ncontacts=%d\n"):format(L, kT, damp, r.iterations, t:contacts()))
  f:write(("sxx=%.17g\nsyy=%.17g\nszz=%.17g\nsxy=%.17g\nsxz=%.17g\nsyz=%.17g\n"):format(s.xx, s.yy, s.zz, s.xy, s.xz, s.yz))
  f:close()
  print(("prepared N = %d: L = %.3f um, %d FIRE iterations, %d contacts"):format(n, L, r.iterations, t:contacts()))
end

-- ---------------------------------------------------------------- cases
-- Each case gets a fresh copy of the prepared tissue and returns a function
-- run(steps) advancing it by `steps` steps the way the case says.
local function sheared(t, opts)
  opts = opts or {}
  local every = opts.every or 100
  return function(steps)
    local done, rebuilds = 0, 0
    while done < steps do
      local k = math.min(every, steps - done)
      local s = t:advance{ steps = k, dt = DT, rate = RATE, noise = opts.noise ~= false,
                           integrator = opts.integrator or "euler" }
      rebuilds = rebuilds + s.rebuilds
      if not opts.nostress then t:stress() end
      done = done + k
    end
    return rebuilds
  end
end

local cases = {}
cases.workload = { what = "the workload: one type, stress every 100 steps", setup = function(t) return sheared(t) end }
-- the workload after shearing to strain 3 (300 untimed steps at 1e-3 1/s): the cell
-- numbering of construction against the positions of a long run
cases.strain3 = { what = "the workload after shearing to strain 3", setup = function(t)
  t:advance{ steps = 300, dt = DT, rate = 1e-3 }
  return sheared(t)
end }
cases.types2 = { what = "two types (30 % soft cells, E = 0.5 E0; same mu)", setup = function(t)
  t:assign(tsim.celltype{ E = 0.5e-3, nu = 0.5, mu = MU, eta = ETA }, tsim.geometry.random{ fraction = 0.3, seed = 3 })
  return sheared(t)
end }
cases.types4 = { what = "four types (E = 0.5, 1, 1.5, 2 E0, nu 0.45-0.5; same mu)", setup = function(t)
  t:assign(tsim.celltype{ E = 0.5e-3, nu = 0.45, mu = MU, eta = ETA }, tsim.geometry.random{ fraction = 0.75, seed = 4 })
  t:assign(tsim.celltype{ E = 1.5e-3, nu = 0.48, mu = MU, eta = ETA }, tsim.geometry.random{ fraction = 0.5, seed = 5 })
  t:assign(tsim.celltype{ E = 2e-3, nu = 0.5, mu = MU, eta = ETA }, tsim.geometry.random{ fraction = 0.25, seed = 6 })
  return sheared(t)
end }
cases.active2 = { what = "two types, 30 % soft active cells (E = 0.5 E0, mu = 0.07: more rebuilds)", setup = function(t)
  t:assign(tsim.celltype{ E = 0.5e-3, nu = 0.5, mu = 0.07, eta = ETA }, tsim.geometry.random{ fraction = 0.3, seed = 3 })
  return sheared(t)
end }
cases.etaspread = { what = "one type, per-cell eta (eta_spread = 0.3)", setup = function(t)
  t:assign(tsim.celltype{ E = 1e-3, nu = 0.5, mu = MU, eta = ETA, eta_spread = 0.3 }, tsim.geometry.all())
  return sheared(t)
end }
cases.stress1 = { what = "stress every step", setup = function(t) return sheared(t, { every = 1 }) end }
cases.calls1 = { what = "one t:advance call per step, no stress (call overhead)", setup = function(t)
  return sheared(t, { every = 1, nostress = true })
end }
cases.nostress = { what = "no stress at all", setup = function(t) return sheared(t, { every = 100, nostress = true }) end }
cases.nonoise = { what = "noise off (noise = false)", setup = function(t) return sheared(t, { noise = false }) end }
cases.abp = { what = "active Brownian instead of white noise (mu = 0, v0 = 0.005 um/s, Dr = 1e-3 1/s)", setup = function(t)
  t:assign(tsim.celltype{ E = 1e-3, nu = 0.5, mu = 0, eta = ETA, v0 = 0.005, Dr = 1e-3 }, tsim.geometry.all())
  return sheared(t)
end }
cases.heun = { what = "stochastic Heun (two force evaluations per step)", setup = function(t)
  return sheared(t, { integrator = "heun" })
end }
cases.shear = { what = "t:shear protocol, sample every 100 steps", setup = function(t)
  return function(steps)
    local r = t:shear{ rate = RATE, strain = steps * RATE * DT, dt = DT, every = 100 * RATE * DT, progress = false }
    return r.stats and r.stats.rebuilds or 0
  end
end }
cases.d2min = { what = "t:shear with a D2min observer (2 strains, lag 1000 s)", setup = function(t)
  return function(steps)
    local g = steps * RATE * DT
    local d = tsim.observe.d2min{ strains = { g / 2, g }, lag = 1000 }
    local r = t:shear{ rate = RATE, strain = g, dt = DT, every = 100 * RATE * DT, observers = { d }, progress = false }
    return r.stats and r.stats.rebuilds or 0
  end
end }

local function steps_for(n)
  if os.getenv("BENCH_QUICK") == "1" then return 200 end
  -- about 0.3 s per repetition at 50 ns per cell-step, at least 200 steps
  return math.max(200, math.floor(6e6 / n / 100 + 0.5) * 100)
end

local function time_case(out, name, n, skin, reps, tag)
  local c = cases[name] or fail("unknown case " .. tostring(name))
  local ckp = path(out, n, "ckp")
  local steps = steps_for(n)
  if name == "d2min" or name == "shear" then steps = math.max(steps, 1000) end
  local vals, rebuilds = {}, 0
  local rss0 = rss_kib()
  local rss1
  for rep = 1, reps do
    local t = tsim.restore(ckp)
    t:set_skin(skin)
    local run = c.setup(t)
    t:advance{ steps = 50, dt = DT, rate = RATE } -- warm-up: first list build, caches
    local c0 = tsim.clock()
    rebuilds = run(steps)
    vals[#vals + 1] = (tsim.clock() - c0) / steps / n * 1e9
    rss1 = rss_kib()
    t:close()
  end
  table.sort(vals)
  local res = { tool = "tsim", tag = tag or "-", case = name, n = n, skin = skin, threads = os.getenv("TSIM_THREADS") or "default",
                reps = reps, steps = steps, simd = tsim.simd(), ns_min = ("%.2f"):format(vals[1]),
                ns_med = ("%.2f"):format(vals[(#vals + 1) // 2]), rebuild_every = ("%.1f"):format(steps / math.max(rebuilds, 1)) }
  if rss0 and rss1 then res.rss_kib = rss1 - rss0 end
  append(out, res)
  print(("tsim %-9s N = %6d skin %g threads %s: %.1f ns/cell-step (min of %d; median %.1f), list rebuilt every %s steps")
        :format(name, n, skin, res.threads, vals[1], reps, vals[(#vals + 1) // 2], res.rebuild_every))
end

-- Memory: resident set of one tissue after a sheared run, per cell.
local function memory(out, n)
  collectgarbage()
  local r0 = rss_kib()
  local t = tsim.restore(path(out, n, "ckp"))
  t:set_skin(5)
  sheared(t)(100)
  local r1 = rss_kib()
  local ni = t:neighbour_info()
  append(out, { tool = "tsim", case = "memory", n = n, rss_kib = r1 - r0, pairs = ni.pairs })
  print(("tsim memory N = %d: %.0f bytes per cell resident, %.2f listed pairs per cell"):format(n, (r1 - r0) * 1024 / n, ni.pairs / n))
  t:close()
end

local function forcecheck(out, n, dump)
  local mine = {}
  for line in io.lines(path(out, n, "forces")) do
    local i, x, y, z = line:match("^(%d+) (%S+) (%S+) (%S+)")
    mine[tonumber(i)] = { tonumber(x), tonumber(y), tonumber(z) }
  end
  local fmax, emax, nseen, in_atoms = 0, 0, 0, false
  local rel = {}
  for line in io.lines(dump) do
    if line:match("^ITEM: ATOMS") then in_atoms = true
    elseif in_atoms then
      local i, x, y, z = line:match("^(%d+) (%S+) (%S+) (%S+)")
      if i then
        local m = mine[tonumber(i)]
        local l = { tonumber(x), tonumber(y), tonumber(z) }
        local d2, m2 = 0, 0
        for c = 1, 3 do
          d2 = d2 + (l[c] - m[c]) ^ 2
          m2 = m2 + m[c] ^ 2
          fmax = math.max(fmax, math.abs(m[c]))
          emax = math.max(emax, math.abs(l[c] - m[c]))
        end
        if m2 > 0 then rel[#rel + 1] = math.sqrt(d2 / m2) end
        nseen = nseen + 1
      end
    end
  end
  table.sort(rel)
  -- the stress: LAMMPS's pressure tensor at step 0 (MPa; no velocities yet, so pure
  -- virial) against tsim's sigma (Pa)
  local meta = {}
  for line in io.lines(path(out, n, "meta")) do
    local k, v = line:match("^(%w+)=(.*)$")
    if k then meta[k] = tonumber(v) end
  end
  local srel = "n/a"
  local screen = arg[5] and io.open(arg[5])
  if screen then
    local want
    for line in screen:lines() do
      if line:match("^%s*Step%s+Pxy") then want = true
      elseif want then
        local v = {}
        for x in line:gmatch("%S+") do v[#v + 1] = tonumber(x) end
        if #v >= 7 then
          -- columns: step pxy pxx pyy pzz pxz pyz
          local l = { xy = v[2], xx = v[3], yy = v[4], zz = v[5], xz = v[6], yz = v[7] }
          local m, sm = 0, 0
          for _, k in ipairs{ "xx", "yy", "zz", "xy", "xz", "yz" } do
            m = math.max(m, math.abs(l[k] * 1e6 - meta["s" .. k]))
            sm = math.max(sm, math.abs(meta["s" .. k]))
          end
          srel = ("%.3g"):format(m / sm)
        end
        want = false
      end
    end
    screen:close()
  end
  append(out, { tool = "check", case = "forces", n = n, cells = nseen, max_abs = ("%.3g"):format(emax),
                max_force = ("%.4g"):format(fmax), max_rel_to_max = ("%.3g"):format(emax / fmax),
                median_rel = ("%.3g"):format(rel[(#rel + 1) // 2] or 0), stress_rel = srel })
  print(("force check N = %d: %d cells, max |F_lammps - F_tsim| = %.3g uN (max |F| = %.3g uN, ratio %.2g)")
        :format(n, nseen, emax, fmax, emax / fmax))
end

-- ---------------------------------------------------------------- report
-- The report (docs/performance.md) is scripts/bench_report.lua, beside this file.
local function report(out, doc, only)
  local dir = (arg[0] or ""):match("^(.*)/[^/]*$") or "."
  dofile(dir .. "/bench_report.lua").report(out, doc, cases, only)
end

-- ---------------------------------------------------------------- main
if cmd == "prepare" then
  prepare(arg[2] or fail("prepare OUT N"), math.tointeger(tonumber(arg[3])) or fail("prepare OUT N"))
elseif cmd == "time" then
  local out, name, n, skin, reps = arg[2], arg[3], tonumber(arg[4]), tonumber(arg[5]), tonumber(arg[6]) or 3
  if not (out and name and n and skin) then fail("time OUT CASE N SKIN [REPS [TAG]]") end
  time_case(out, name, math.tointeger(n), skin, math.tointeger(reps), arg[7])
elseif cmd == "memory" then
  memory(arg[2], math.tointeger(tonumber(arg[3])))
elseif cmd == "forcecheck" then
  forcecheck(arg[2], math.tointeger(tonumber(arg[3])), arg[4])
elseif cmd == "report" then
  report(arg[2] or fail("report OUT DOC [paths]"), arg[3] or fail("report OUT DOC [paths]"), arg[4])
else
  fail("usage: tsim scripts/bench.lua prepare|time|memory|forcecheck|report ...")
end
