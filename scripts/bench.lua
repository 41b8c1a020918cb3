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
                reps = reps, steps = steps, ns_min = ("%.2f"):format(vals[1]),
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
-- Rows of results.tsv; timing rows of the same (tool, tag, case, n, skin, threads)
-- are merged into one: the minimum (the runs least disturbed by other jobs).
local function read_results(out)
  local rows, seen = {}, {}
  local f = io.open(out .. "/results.tsv")
  if not f then return rows end
  for line in f:lines() do
    local r = {}
    for k, v in line:gmatch("([%w_]+)=([^\t]*)") do r[k] = tonumber(v) or v end
    if type(r.ns_min) == "number" then
      local key = table.concat({ r.tool, tostring(r.tag), tostring(r.case), r.n, r.skin, tostring(r.threads) }, "|")
      local old = seen[key]
      if not old then
        r.runs = 1
        seen[key] = r
        rows[#rows + 1] = r
      else
        old.runs = old.runs + 1
        if r.ns_min < old.ns_min then
          for k, v in pairs(r) do if k ~= "runs" then old[k] = v end end
        end
      end
    else
      rows[#rows + 1] = r
    end
  end
  f:close()
  return rows
end

local function read_text(file)
  local f = io.open(file)
  if not f then return nil end
  local s = f:read("a")
  f:close()
  return s
end

local function report(out, doc)
  local rows = read_results(out)
  local function select(pred)
    local s = {}
    for _, r in ipairs(rows) do if pred(r) then s[#s + 1] = r end end
    return s
  end
  local function best(list)
    local b
    for _, r in ipairs(list) do if not b or r.ns_min < b.ns_min then b = r end end
    return b
  end
  local info = {}
  for line in (read_text(out .. "/machine.txt") or ""):gmatch("[^\n]+") do
    local k, v = line:match("^([%w_]+)=(.*)$")
    if k then info[k] = v end
  end
  local o = {}
  local function w(...) o[#o + 1] = table.concat({ ... }) end
  w("# tsim performance")
  w("")
  w("Generated by `make bench` (scripts/bench.sh, scripts/bench.lua, bench/in.tsim_workload.lmp)",
    info.quick == "1" and " in its **quick** form (tiny sizes; the numbers are not meaningful)" or "", ".")
  w("Do not edit by hand: rerun `make bench`.")
  w("")
  w("- Date: ", info.date or "?")
  w("- Machine: ", info.cpu or "?", ", ", info.cores or "?", " cores (", info.flags or "", "), ", info.mem or "?", "; shared and noisy: every number is the minimum over repetitions, and ratios compare runs made side by side in this one `make bench`")
  w("- tsim ", info.tsim_version or "?", " (git ", info.git or "?", "), built with `", info.cflags or "?", "`")
  w("- LAMMPS: ", info.lammps or "not available", " (", info.lmp or "-", ")")
  w("- Commands: `make bench` = `sh scripts/bench.sh`; by hand: `", info.cmd_time or "", "`")
  w("")
  w("Unit of cost: **ns per cell-step** = wall time / (steps × cells), one thread unless said.")
  w("The workload (issue 4): N polydisperse cells (Σ = 8.5 %), φ = 0.77, E = 10⁻³ MPa, ν = 0.5,")
  w("µ = 0.045 µm/√s, η = 0.005, dt = 10 s, γ̇ = 10⁻⁵ s⁻¹ with Lees–Edwards, stress sampled every")
  w("100 steps, from a FIRE-relaxed configuration (at most 4000 iterations) aged 300 steps without")
  w("shear; the preparation is not timed.")
  w("")

  -- headline: tsim vs LAMMPS
  local lam = select(function(r) return r.tool == "lammps" end)
  local sizes = {}
  for _, r in ipairs(lam) do sizes[r.n] = true end
  local ns = {}
  for n in pairs(sizes) do ns[#ns + 1] = n end
  table.sort(ns)
  w("## tsim beside LAMMPS")
  w("")
  if #ns == 0 then
    w("LAMMPS was not available in this run (no `lmp`): no comparison.")
  else
    w("| N | tsim ns/cell-step (best skin) | LAMMPS ns/cell-step (best skin) | LAMMPS / tsim |")
    w("|---|---|---|---|")
    for _, n in ipairs(ns) do
      local bl = best(select(function(r) return r.tool == "lammps" and r.n == n end))
      local bt = best(select(function(r) return r.tool == "tsim" and r.tag == "cmp" and r.n == n end))
      if bl and bt then
        w(("| %d | %.1f (skin %g µm) | %.1f (skin %g µm) | **%.1f×** |"):format(n, bt.ns_min, bt.skin, bl.ns_min, bl.skin, bl.ns_min / bt.ns_min))
      end
    end
    w("")
    w("Neighbour skins tried (ns per cell-step, min over repetitions; list rebuilt every … steps):")
    w("")
    local skins = {}
    for _, r in ipairs(rows) do
      if (r.tool == "lammps" or (r.tool == "tsim" and r.tag == "cmp")) and sizes[r.n] then
        skins[#skins + 1] = r
      end
    end
    table.sort(skins, function(a, b)
      if a.n ~= b.n then return a.n < b.n end
      if a.tool ~= b.tool then return a.tool > b.tool end
      return a.skin < b.skin
    end)
    w("| N | code | skin µm | ns/cell-step | rebuild every (steps) | notes |")
    w("|---|---|---|---|---|---|")
    for _, r in ipairs(skins) do
      local note = ""
      if r.tool == "lammps" then note = ("pair %s %%, neigh %s %%, modify %s %%"):format(r.pair_pct or "?", r.neigh_pct or "?", r.modify_pct or "?") end
      w(("| %d | %s | %g | %.1f | %s | %s |"):format(r.n, r.tool, r.skin, r.ns_min, tostring(r.rebuild_every or "?"), note))
    end
    w("")
    w("**The LAMMPS run** (bench/in.tsim_workload.lmp) reads the very configuration tsim times (a data")
    w("file written by scripts/bench.lua) and uses: `atom_style sphere`; `pair_style granular` with")
    w("`hertz/material E 0 ν` (no damping) and `tangential linear_nohistory 0 0` (no tangential force),")
    w("which is the paper's Hertz force F = (4/3) E* √R* h^{3/2}, 1/E* = Σ(1−ν²)/E; one atom type (so the")
    w("2022 mixing bug of hertz/material between types cannot arise; give explicit `pair_coeff I J` for")
    w("several types); `fix deform 1 xy erate 1e-5 remap x` (simple shear, Lees–Edwards-equivalent")
    w("triclinic box); `thermo 100` with `pxy` (stress every 100 steps); `neighbor <skin> bin`,")
    w("`neigh_modify every 1 delay 0 check yes`.  Dynamics: Debian's LAMMPS has no BROWNIAN package,")
    w("so there is no overdamped integrator; the closest honest equivalent is `fix nve` + `fix langevin`")
    w("with damping time = dt = 10 s and per-cell mass m_i = α_i·dt, so that the drag m_i/damp is tsim's")
    w("friction α_i = 6πηR_i, and kT = µ²ᾱ/2 (the mean cell diffuses as tsim's µ).  This is heavily")
    w("damped Langevin dynamics, not the same trajectory; per step it does the same work as tsim — one")
    w("force evaluation, one update, one random displacement per cell.")
    w("")
    local fc = select(function(r) return r.tool == "check" end)
    if #fc > 0 then
      w("**Same force.** On the prepared configuration, LAMMPS's forces (`run 0`, `write_dump … fx fy fz`)")
      w("against tsim's `t:forces()`:")
      w("")
      w("| N | cells | max abs difference (µN) | max force (µN) | ratio | median per-cell relative | stress tensor, max rel. difference |")
      w("|---|---|---|---|---|---|---|")
      for _, r in ipairs(fc) do
        w(("| %d | %d | %s | %s | %s | %s | %s |"):format(r.n, r.cells, r.max_abs, r.max_force, r.max_rel_to_max, r.median_rel, tostring(r.stress_rel)))
      end
      w("")
    end
  end

  -- scaling with N
  w("## Cost against N")
  w("")
  local byN = {}
  for _, r in ipairs(rows) do
    if r.tool == "tsim" and r.tag == "scan" then
      byN[r.n] = byN[r.n] or {}
      byN[r.n][tostring(r.threads)] = r
    end
  end
  local nlist = {}
  for n in pairs(byN) do nlist[#nlist + 1] = n end
  table.sort(nlist)
  if #nlist > 0 then
    w("Skin ", tostring((byN[nlist[1]]["1"] or {}).skin or "?"), " µm, the workload, min over repetitions:")
    w("")
    w("| N | 1 thread ns/cell-step | rebuild every (steps) | 2 threads ns/cell-step | speed-up |")
    w("|---|---|---|---|---|")
    local lo, hi = math.huge, 0
    for _, n in ipairs(nlist) do
      local a, b = byN[n]["1"], byN[n]["2"]
      if a then lo = math.min(lo, a.ns_min); hi = math.max(hi, a.ns_min) end
      w(("| %d | %s | %s | %s | %s |"):format(n, a and ("%.1f"):format(a.ns_min) or "-", a and tostring(a.rebuild_every) or "-",
        b and ("%.1f"):format(b.ns_min) or "-", (a and b) and ("%.2f×"):format(a.ns_min / b.ns_min) or "-"))
    end
    w("")
    if hi > 0 then w(("Largest / smallest single-thread cost over N = %d … %d: **%.2f×**."):format(nlist[1], nlist[#nlist], hi / lo)) end
    w("")
    w("Threads: a fork/join pool of POSIX threads (src/parallel.c) splits the force kernel, the list")
    w("build and the update over cells, for tissues of ≥ 8192 cells (`TSIM_THREADS`, `tsim.threads(k)`")
    w("or `tsim_set_threads()` choose the count).  Results are bitwise identical for any thread count")
    w("(tests/unit/test_perfpaths.c).  Each thread works on the same range of cells in every loop and")
    w("the cells are numbered along space, so a thread's data stays in its own core's cache; a")
    w("thread that finishes early takes over the other's unclaimed chunks.  On this 2-core machine a")
    w("second thread competes with the other jobs that share it (load average ", info.load0 or "?",
      " before this bench, ", info.load1 or "?", " after it), so the speed-up measured here is a lower bound.")
    w("")
  end

  -- after a long shear
  local s3 = select(function(r) return r.tool == "tsim" and r.tag == "strain3" end)
  if #s3 > 0 then
    local by = {}
    for _, r in ipairs(s3) do by[tostring(r.threads)] = r end
    local a, b = by["1"], by["2"]
    local n3 = (a or b).n
    local z1, z2 = byN[n3] and byN[n3]["1"], byN[n3] and byN[n3]["2"]
    w("### After a long shear")
    w("")
    w(("The cells keep the numbers they got at construction, while a run moves them.  N = %d, the same"):format(n3))
    w("prepared tissue sheared first to strain 3 (300 untimed steps at 10⁻³ s⁻¹), then timed as above:")
    w("")
    w("| | 1 thread ns/cell-step | 2 threads ns/cell-step | speed-up |")
    w("|---|---|---|---|")
    local function row(label, x, y)
      w(("| %s | %s | %s | %s |"):format(label, x and ("%.1f"):format(x.ns_min) or "-", y and ("%.1f"):format(y.ns_min) or "-",
        (x and y) and ("%.2f×"):format(x.ns_min / y.ns_min) or "-"))
    end
    row("strain 0 (the scan above)", z1, z2)
    row("after strain 3", a, b)
    w("")
    w("The grid columns are numbered in rows of tiles along y (src/neighbour.c), so the cells of a")
    w("y-layer — which shear moves along x but not across layers — keep a contiguous range of ids.")
    w("")
  end

  -- memory
  local mem = select(function(r) return r.tool == "tsim" and r.case == "memory" end)
  w("## Memory")
  w("")
  if #mem > 0 then
    w("| N | resident bytes per cell (measured) | listed pairs per cell | N = 10⁶ would need |")
    w("|---|---|---|---|")
    for _, r in ipairs(mem) do
      local b = r.rss_kib * 1024 / r.n
      w(("| %d | %.0f | %.2f | %.2f GiB |"):format(r.n, b, r.pairs / r.n, b * 1e6 / 2 ^ 30))
    end
    w("")
  end
  w("Layout (bytes per cell): tissue state — position and radius 32, image counts 12, species 2,")
  w("1/α 8, force 24, displacement since the list build 24 (102); neighbour list — 12 per listed")
  w("neighbour (4-byte slot + 8-byte Hertz prefactor; a full list, 2 × pairs per cell entries,")
  w("padded to slices of 8 rows, ~6 % padding) plus 12 per row (id, slot, length); the list build's")
  w("copies in cell order — float coordinates and radius 16, 1/R and 1/α 16, id, row, species and")
  w("grid cell 16 — and the positions in slot order for the kernel 32; stress/energy partials 64")
  w("once the stress is asked for.  ABP scenes add 24 (direction), Heun runs 80 (predictor copy).")
  w("")
  -- fast paths
  local fp = select(function(r) return r.tool == "tsim" and r.tag == "fastpath" end)
  if #fp > 0 then
    local base = nil
    for _, r in ipairs(fp) do if r.case == "workload" then base = r end end
    w("## Model only what a scene needs: the fast paths one by one")
    w("")
    w(("N = %d, skin %g µm, one thread; each case on the same prepared configuration:"):format(fp[1].n, fp[1].skin))
    w("")
    w("| case | ns/cell-step | vs the workload | list rebuilt every (steps) |")
    w("|---|---|---|---|")
    local order = { "workload", "types2", "types4", "etaspread", "active2", "nostress", "stress1", "calls1", "nonoise", "abp", "heun", "shear", "d2min" }
    for _, name in ipairs(order) do
      for _, r in ipairs(fp) do
        if r.case == name then
          w(("| %s | %.1f | %s | %s |"):format(cases[name].what, r.ns_min, base and ("%.2f×"):format(r.ns_min / base.ns_min) or "-", tostring(r.rebuild_every)))
        end
      end
    end
    w("")
    local function val(name) for _, r in ipairs(fp) do if r.case == name then return r.ns_min end end end
    local function pct(a, b) return (a and b) and ("%+.0f %%"):format((a / b - 1) * 100) or "?" end
    w("Reading the table:")
    w("")
    w("- **Several types, per-cell η**: ", pct(val("types2"), val("workload")), " (two types), ",
      pct(val("types4"), val("workload")), " (four), ", pct(val("etaspread"), val("workload")),
      " (η spread) against the one-type workload.  The force kernel does not look at types: the")
    w("  Hertz prefactor c_ij/√(1/R_i+1/R_j) of every listed pair is computed once per list build,")
    w("  and 1/α_i is per cell in every case.  Soft *active* cells (µ = 0.07) cost more only because")
    w("  they move more, so the list is rebuilt more often (last column).")
    w("- **Stress**: the force kernel run once more with six more accumulators per row; sampled every 100 steps it costs ",
      pct(val("workload"), val("nostress")), " over no stress at all, every step ", pct(val("stress1"), val("calls1")),
      " over the same one-call-per-step loop without it.")
    w("- **Noise**: off, the step is ", pct(val("nonoise"), val("workload")), " (no Gaussians, and the list is rebuilt")
    w("  far less often); active Brownian instead of white noise ", pct(val("abp"), val("workload")), ".")
    w("- **Integrator**: stochastic Heun (two force evaluations per step) ", pct(val("heun"), val("workload")), ".")
    w("- **Protocol and observers**: `t:shear` ", pct(val("shear"), val("workload")), " against the bare")
    w("  `t:advance` loop; a D²min observer ", pct(val("d2min"), val("shear")), " on top of `t:shear` (it copies")
    w("  unwrapped positions only at its reference and sampling steps).")
    w("")
  end

  w("## How the engine is fast")
  w("")
  w("1. **Neighbour list** (src/neighbour.c): a full Verlet list in sliced-ELLPACK form (slices of")
  w("   8 rows, column-major; rows ordered by length in windows of 32, ~6 % padding), rows in")
  w("   cell-list order with the grid columns in 4 × 4 tiles, rows of tiles along y (locality),")
  w("   each row sorted by cell id.")
  w("   Listed pairs: |r_ij| < R_i + R_j + skin (per pair: ~40 % fewer than 2R_max + skin).  Build:")
  w("   counting sort into grid cells of edge ≥ r_c/2, a ±2-cell stencil (sheared rows shifted by")
  w("   the Lees–Edwards offset, stencil columns cached per home column), candidates filtered 16 at")
  w("   a time in float with each run's image offset and a rounding margin (never misses a pair),")
  w("   rows rank-sorted (branch-free), Hertz prefactors computed once per build.")
  w("2. **Forces** (src/force.c): 8 rows per AVX-512 register, one lane per row: for each column")
  w("   the 8 neighbours' (x, y, z, R) are loaded from a slot-ordered copy of the positions and")
  w("   transposed, the minimum image (LE shift first) is branch-free, and F/r = pref·h·√h/r is added")
  w("   under the contact mask.  Each lane adds its row's contacts one by one in increasing partner")
  w("   id, so the force on a cell is the same sum as the scalar reference — bit for bit — whatever")
  w("   the skin, the build time or the thread count.  The stability number's Σ_j k_ij is")
  w("   accumulated in the same pass, so the sub-step count is re-decided every step at no cost;")
  w("   the stress is the same pass with six more accumulators.")
  w("3. **Update** (src/integrate.c): blocks of 64 cells; the block's Gaussians in one vectorised")
  w("   pass (src/rng.h: Philox4x32-10 equal to Random123's, own ln and sincos(2πu), ~1 ulp); no")
  w("   call or data-dependent branch in the update loop; max |Δu|² for the rebuild test is")
  w("   computed in the same loop.")
  w("4. **Memory order**: `tsim.tissue{n = …}` numbers its cells in the list's slot order")
  w("   (src/tissue.c), so the per-step gather of positions into slot order, the scatter of")
  w("   forces and the update touch nearly contiguous memory at any N; the order survives shear")
  w("   (the slot order runs along y in rows of tiles, and shear moves cells along x within their")
  w("   y layer: see \"After a long shear\").")
  w("5. **Threads** (src/parallel.c): each loop is cut into 4 chunks per thread; thread τ runs its")
  w("   own chunks first (the same cells in every loop: they stay in its cache), then claims the")
  w("   others' leftovers; workers spin 2 ms for the next loop before sleeping (waking a thread")
  w("   costs tens of µs on this virtual machine).  Outputs per chunk, reductions in chunk order,")
  w("   so the bits never depend on the threads.")
  w("")
  w("Correctness of these paths (not their speed) is tested in tests/unit/test_perfpaths.c and")
  w("tests/unit/test_core.c: forces and stress equal the O(N²) brute force to 1e-12 at LE strains 0,")
  w("0.3, 1.7, 25 and after sheared dynamics; AVX-512 = scalar bit for bit; skins 3 and 6 µm,")
  w("rebuilding before every step, 1/2/3 threads and a checkpoint/restart all give bitwise")
  w("identical trajectories; the Gaussians' mean, variance, kurtosis, P(|g| > 3) and independence.")
  w("")
  local f = assert(io.open(doc, "w"))
  f:write(table.concat(o, "\n"), "\n")
  f:close()
  print("wrote " .. doc)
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
  report(arg[2] or fail("report OUT DOC"), arg[3] or fail("report OUT DOC"))
else
  fail("usage: tsim scripts/bench.lua prepare|time|memory|forcecheck|report ...")
end
