-- bench_aqs — an AQS step of tsim beside LAMMPS's change_box + minimize (FIRE) on the
-- same configuration at the same tolerance (issue 13, Speed), as a ratio.
--   tsim scripts/bench_aqs.lua [OUT.md] [N ...]          (default N = 1000 4000)
-- scripts/bench.sh can call it (needs `lmp`; without it only tsim is timed).
-- Per N: a tissue (φ = 0.77, seed 1) minimised to ftol; then K = 10 affine steps of
-- Δγ = 1e-4, each minimised to max|F_i| ≤ ftol (tsim: t:affine + t:relax, what
-- tsim.protocol.aqs does per step; LAMMPS: change_box all xy delta … remap + minimize
-- 0 ftol with min_style fire, min_modify norm max = the same criterion, m = 1 per cell,
-- the fastest of timesteps 0.5, 2, 8, 16 (32 diverges)).  Times are the minimisation
-- loops only (LAMMPS: its "Loop time" of each minimize; tsim: the wall clock of the
-- K steps), one thread each.
local out = arg[1] and not tonumber(arg[1]) and arg[1] or nil
local sizes = {}
for i = out and 2 or 1, #arg do sizes[#sizes + 1] = tonumber(arg[i]) end
if #sizes == 0 then sizes = { 1000, 4000 } end
local K, DG, FTOL = 10, 1e-4, 1e-6
tsim.threads(1)
local h = io.popen("command -v lmp 2>/dev/null")
local lmp = h:read("l")
h:close()
local dir = os.tmpname()
os.remove(dir)
os.execute("mkdir -p " .. dir)
local rows = {}
for _, n in ipairs(sizes) do
  local t = tsim.tissue{ n = n, phi = 0.77, seed = 1 }
  t:relax{ ftol = FTOL, max_iter = 1e6 }
  local L, p, R = t:box(), t:positions(), t:radii()
  local f = assert(io.open(dir .. "/c.data", "w"))
  f:write("tsim bench_aqs\n\n", n, " atoms\n1 atom types\n\n")
  f:write(("0 %.17g xlo xhi\n0 %.17g ylo yhi\n0 %.17g zlo zhi\n0 0 0 xy xz yz\n\nAtoms # sphere\n\n"):format(L, L, L))
  for i = 1, n do
    local d = 2 * R[i]
    f:write(("%d 1 %.17g %.17g %.17g %.17g %.17g\n"):format(i, d, 1 / (math.pi / 6 * d ^ 3), p[i].x, p[i].y, p[i].z))
  end
  f:close()
  local it, c0 = 0, tsim.clock()
  for _ = 1, K do
    t:affine(DG)
    it = it + t:relax{ ftol = FTOL, max_iter = 1e6 }.iterations
  end
  local tw = tsim.clock() - c0
  local row = { n = n, tsim = tw / K, tsim_it = it / K }
  local function run_lammps(ts)
    f = assert(io.open(dir .. "/in.aqs", "w"))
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
min_style fire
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
]]):format(dir, ts, FTOL, DG, K, FTOL))
    f:close()
    os.execute(("%s -in %s/in.aqs -log %s/log -screen none -echo none > /dev/null 2>&1"):format(lmp, dir, dir))
    local loops, iters = {}, {}
    for line in io.lines(dir .. "/log") do
      local lt = line:match("^Loop time of (%S+)")
      if lt then loops[#loops + 1] = tonumber(lt) end
      local ni = line:match("Iterations, force evaluations = (%d+)")
      if ni then iters[#iters + 1] = tonumber(ni) end
    end
    local s, si = 0, 0
    for k = 2, #loops do s = s + loops[k] end
    for k = 2, #iters do si = si + iters[k] end
    if #loops == K + 1 then return s / K, si / K end
  end
  if lmp then
    for _, ts in ipairs{ 0.5, 2, 8, 16 } do
      local w, it2 = run_lammps(ts)
      if w then print(("  LAMMPS timestep %g: %.4g s per step, %.0f iterations"):format(ts, w, it2)) end
      if w and (not row.lammps or w < row.lammps) then row.lammps, row.lammps_it, row.ts = w, it2, ts end
    end
  end
  rows[#rows + 1] = row
  print(("N = %d: tsim %.4g s per AQS step (%.0f FIRE iterations); LAMMPS %s"):format(n, row.tsim, row.tsim_it,
        row.lammps and ("%.4g s (%.0f iterations), LAMMPS/tsim = %.2f"):format(row.lammps, row.lammps_it, row.lammps / row.tsim)
        or "not run"))
end
os.execute("rm -rf " .. dir)
local lines = { "| N | tsim s/step | tsim FIRE iterations | LAMMPS s/step (best timestep) | LAMMPS iterations | LAMMPS / tsim per step | LAMMPS / tsim per iteration |", "|---|---|---|---|---|---|---|" }
for _, r in ipairs(rows) do
  lines[#lines + 1] = ("| %d | %.4g | %.0f | %s | %s | %s | %s |"):format(r.n, r.tsim, r.tsim_it,
    r.lammps and ("%.4g (%g)"):format(r.lammps, r.ts) or "–", r.lammps_it and ("%.0f"):format(r.lammps_it) or "–",
    r.lammps and ("%.2f"):format(r.lammps / r.tsim) or "–",
    r.lammps and ("%.2f"):format((r.lammps / r.lammps_it) / (r.tsim / r.tsim_it)) or "–")
end
local md = table.concat(lines, "\n") .. ("\n\nAQS step = affine Δγ = %g + minimisation to max|F_i| ≤ %g µN, K = %d steps, one thread.\n"):format(DG, FTOL, K)
if out then local fo = assert(io.open(out, "w")); fo:write(md); fo:close() end
print(md)
