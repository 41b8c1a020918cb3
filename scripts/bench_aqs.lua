-- bench_aqs — an AQS step of tsim beside LAMMPS's change_box + minimize on the same
-- configuration at the same tolerance (issues 13 and 23, Speed), as ratios measured
-- side by side in one run; and the preparation relax from random placement.
--   tsim scripts/bench_aqs.lua [OUT.md] [N ...] [--prep N ...] [--rounds R]
--   (defaults: N = 1000 4000, --prep 1000, --rounds 2)
-- scripts/bench.sh calls it (needs `lmp`; without it only tsim is timed).
-- Per N: a tissue (φ = 0.77, seed 1) minimised to ftol (classic FIRE, so that the start
-- does not change when the default minimiser is tuned); from that same
-- state (t:clone) K = 10 affine steps of Δγ = 1e-4, each minimised to max|F_i| ≤ ftol
-- = 1e-6 µN, by each tsim method as tsim.protocol.aqs does it (t:affine + t:relax;
-- "fire1 cold": today's minimiser before issue 23, no warm start; "fire", "cg": warm
-- starts, the adaptive step carried from step to step; "fire (warm + predict)": also
-- the predictor of tsim.protocol.aqs, each step started from the affine state plus the
-- last step's non-affine displacement when that lowers the energy, its two energy
-- passes counted as evaluations); LAMMPS: change_box all xy
-- delta … remap + minimize 0 ftol, min_modify norm max (the same criterion), m = 1
-- per cell, min_style fire at timesteps 2, 8, 16 (its fastest; 0.5 is slower, 32
-- diverges).  Not LAMMPS's min_style cg: its line searches need the energy, which
-- pair_style granular does not compute (zero), so it stops after one iteration
-- ("linesearch alpha is zero"); with min_modify line forcezero the first
-- minimisation had not ended after 60 s (N = 1000).  Times are the minimisation loops only (LAMMPS: the
-- "Loop time" of each minimize; tsim: the wall clock of the K steps), one thread
-- each, the fastest of R rounds (tsim and LAMMPS alternate within a round).
local out, sizes, prep, rounds = nil, {}, {}, 2
do
  local i, list = 1, sizes
  while i <= #arg do
    local a = arg[i]
    if a == "--prep" then list = prep
    elseif a == "--rounds" then rounds = tonumber(arg[i + 1]); i = i + 1
    elseif tonumber(a) then list[#list + 1] = tonumber(a)
    elseif i == 1 then out = a
    else error("bench_aqs: unknown argument '" .. a .. "'") end
    i = i + 1
  end
end
if #sizes == 0 then sizes = { 1000, 4000 } end
if #prep == 0 then prep = { 1000 } end
local K, DG, FTOL = 10, 1e-4, 1e-6
local METHODS = { { name = "fire1", warm = false, label = "fire1 cold (before)" },
                  { name = "fire", warm = true, label = "fire (FIRE 2.0, warm)" },
                  { name = "fire", warm = true, predict = true, label = "fire (warm + predict)" },
                  { name = "cg", warm = true, label = "cg (warm)" } }
tsim.threads(1)
local h = io.popen("command -v lmp 2>/dev/null")
local lmp = h:read("l")
h:close()
local dir = os.tmpname()
os.remove(dir)
os.execute("mkdir -p " .. dir)

local function write_data(t, path)
  local n, L, p, R = t:n(), t:box(), t:positions(), t:radii()
  local f = assert(io.open(path, "w"))
  f:write("tsim bench_aqs\n\n", n, " atoms\n1 atom types\n\n")
  f:write(("0 %.17g xlo xhi\n0 %.17g ylo yhi\n0 %.17g zlo zhi\n0 0 0 xy xz yz\n\nAtoms # sphere\n\n"):format(L, L, L))
  for i = 1, n do
    local d = 2 * R[i]
    f:write(("%d 1 %.17g %.17g %.17g %.17g %.17g\n"):format(i, d, 1 / (math.pi / 6 * d ^ 3), p[i].x, p[i].y, p[i].z))
  end
  f:close()
end

-- tsim: K AQS steps of one method from a clone of the start; per step s, iterations, evaluations
local function run_tsim(base, m)
  local t = base:clone()
  local it, ev, dt, moved = 0, 0, nil, nil
  local c0 = tsim.clock()
  for _ = 1, K do
    t:affine(DG)
    local r = t:relax{ method = m.name, ftol = FTOL, max_iter = 1000000, dt = m.warm and dt or nil,
                       guess = moved, moved = m.predict }
    assert(r.converged, "bench_aqs: a tsim minimisation did not converge")
    it, ev, dt, moved = it + r.iterations, ev + r.evaluations, r.dt, r.moved
  end
  local w = tsim.clock() - c0
  return { s = w / K, it = it / K, ev = ev / K, sxy = t:stress().xy }
end

-- LAMMPS: the same K steps; per step s, iterations, force evaluations, final pxy (Pa)
local function run_lammps(style, ts)
  local f = assert(io.open(dir .. "/in.aqs", "w"))
  f:write(([[
units lj
atom_style sphere
boundary p p p
newton off
comm_modify vel yes
read_data %s/c.data
pair_style granular
pair_coeff * * hertz/material 1.0e-3 0.0 0.5 tangential linear_nohistory 0.0 0.0
neighbor 2.0 bin
neigh_modify every 1 delay 0 check yes
timestep %.17g
min_style %s
min_modify norm max
thermo_style custom step pxy fmax
minimize 0.0 %.17g 1000000 2000000
variable d equal %.17g*lx
variable k loop %d
label loop
change_box all xy delta ${d} remap units box
minimize 0.0 %.17g 1000000 2000000
next k
jump SELF loop
print "PXY $(pxy:%%.17g)"
]]):format(dir, ts, style, FTOL, DG, K, FTOL))
  f:close()
  os.execute(("OMP_NUM_THREADS=1 %s -in %s/in.aqs -log %s/log -screen none -echo none > /dev/null 2>&1"):format(lmp, dir, dir))
  local loops, iters, evals, pxy = {}, {}, {}, nil
  for line in io.lines(dir .. "/log") do
    local lt = line:match("^Loop time of (%S+)")
    if lt then loops[#loops + 1] = tonumber(lt) end
    local ni, ne = line:match("Iterations, force evaluations = (%d+) (%d+)")
    if ni then iters[#iters + 1], evals[#evals + 1] = tonumber(ni), tonumber(ne) end
    local px = line:match("^PXY (%S+)")
    if px then pxy = tonumber(px) end
  end
  if #loops ~= K + 1 then return nil end
  local s, si, se = 0, 0, 0
  for k = 2, K + 1 do s, si, se = s + loops[k], si + iters[k], se + evals[k] end
  return { s = s / K, it = si / K, ev = se / K, sxy = pxy and -pxy * 1e6 }
end

local function keep_best(best, key, r)
  if r and (not best[key] or r.s < best[key].s) then best[key] = r end
end

local rows = {}
for _, n in ipairs(sizes) do
  local base = tsim.tissue{ n = n, phi = 0.77, seed = 1 }
  base:relax{ ftol = FTOL, max_iter = 1000000, method = "fire1" } -- a start that does not move with the default
  write_data(base, dir .. "/c.data")
  local best = {}
  for round = 1, rounds do
    for _, m in ipairs(METHODS) do keep_best(best, m.label, run_tsim(base, m)) end
    if lmp then
          for _, ts in ipairs{ 2, 8, 16 } do keep_best(best, "lammps fire " .. ts, run_lammps("fire", ts)) end
    end
    print(("N = %d: round %d of %d done"):format(n, round, rounds))
  end
  local lf
  for _, ts in ipairs{ 2, 8, 16 } do
    local r = best["lammps fire " .. ts]
    if r and (not lf or r.s < lf.s) then lf = r; lf.ts = ts end
  end
  rows[#rows + 1] = { n = n, best = best, lf = lf }
end

-- preparation: t:relax from random placement at φ = 0.77 to the default ftol (what
-- tsim.prepare does), seeds 1..S, per method: force evaluations, iterations, wall
local prow = {}
for _, n in ipairs(prep) do
  local S = n <= 1000 and 20 or 2
  local row = { n = n, seeds = S }
  for _, m in ipairs{ "fire1", "fire", "cg" } do
    local ev, ev2, it, w, conv = 0, 0, 0, 0, 0
    for seed = 1, S do
      local t = tsim.tissue{ n = n, phi = 0.77, seed = seed }
      local c0 = tsim.clock()
      local r = t:relax{ method = m, max_iter = 100000 }
      w = w + tsim.clock() - c0
      ev, ev2, it, conv = ev + r.evaluations, ev2 + r.evaluations ^ 2, it + r.iterations, conv + (r.converged and 1 or 0)
    end
    local sd = S > 1 and math.sqrt(math.max(0, (ev2 - ev * ev / S) / (S - 1))) or 0 / 0
    row[m] = { ev = ev / S, sd = sd, it = it / S, s = w / S, conv = conv }
  end
  prow[#prow + 1] = row
  print(("prep N = %d done"):format(n))
end
os.execute("rm -rf " .. dir)

local L = { "| N | minimiser | s/step | iterations/step | force evaluations/step | −σxy after 10 steps (Pa) | LAMMPS fire / this (per step) |",
            "|---|---|---|---|---|---|---|" }
for _, r in ipairs(rows) do
  local function line(label, x, lam)
    local fr = r.lf and ("%.2f"):format(r.lf.s / x.s) or "–"
    L[#L + 1] = ("| %d | %s | %.4g | %.1f | %.1f | %s | %s |"):format(r.n, label, x.s, x.it, x.ev,
      x.sxy and ("%.6g"):format(lam and x.sxy or -x.sxy) or "–", fr)
  end
  for _, m in ipairs(METHODS) do line("tsim " .. m.label, r.best[m.label]) end
  if r.lf then line(("LAMMPS fire (timestep %g)"):format(r.lf.ts), r.lf, true) end
end
local md = table.concat(L, "\n") .. ("\n\nAQS step = affine Δγ = %g + minimisation to max|F_i| ≤ %g µN (LAMMPS: min_modify norm max), K = %d steps from the same minimised start (φ = 0.77, seed 1), one thread, the fastest of %d rounds (tsim and LAMMPS alternating). Iterations: FIRE steps or CG line searches; tsim's cg counts a force and an energy pass per evaluation. The stresses differ between minimisers where a step crossed an instability (each reaches a nearby minimum of its own).\n"):format(DG, FTOL, K, rounds)
local P = { "| N | minimiser | force evaluations (mean ± s.e.; sd) | iterations (mean) | s per relax (mean) | converged | evaluations / fire1's |", "|---|---|---|---|---|---|---|" }
for _, r in ipairs(prow) do
  for _, m in ipairs{ "fire1", "fire", "cg" } do
    local x = r[m]
    P[#P + 1] = ("| %d | %s | %.0f ± %.0f; %.0f | %.0f | %.3g | %d of %d | %.2f |"):format(r.n, m, x.ev, x.sd / math.sqrt(r.seeds), x.sd, x.it, x.s,
                                                                        x.conv, r.seeds, x.ev / r.fire1.ev)
  end
end
md = md .. "\n" .. table.concat(P, "\n") .. ("\n\nPreparation: t:relax{ method } from uniform random placement at φ = 0.77 to the default ftol (1e-3 of the Hertz force at h = 0.1 R̄), seeds 1..S (S = 20 at N ≤ 1000, else 2), one thread; no error bar beyond the spread over seeds (it is wide: each start finds its own minimum).\n")
if out then local fo = assert(io.open(out, "w")); fo:write(md); fo:close() end
print(md)
