-- test_lammps_protocols — tsim's protocols against LAMMPS (Debian's `lmp`, pair
-- granular hertz/material: the paper's Hertz force, as bench/in.tsim_workload.lmp),
-- noise off, from the same configuration (N = 128, φ = 0.85, relaxed):
--   aqs       ↔ change_box … xy delta … remap + minimize (FIRE), five steps of 1e-3
--               (tsim's fire, cg and fire1 each against LAMMPS's min_style fire):
--               minimised stresses equal within the minimisers' tolerance;
--   step      ↔ change_box … xy final … remap: the stress just after the affine jump,
--               equal to round-off; then the hold (LAMMPS: Newton + drag, see below);
--   oscillate ↔ fix deform … xy wiggle: the stress series over two cycles.
-- LAMMPS integrates Newton's equations; tsim the overdamped ones.  LAMMPS approaches
-- the overdamped limit with fix langevin at T = 0 and m_i = α_i·damp (drag α_i), up to
-- terms of order damp/τ (τ ≈ 20 s, the contact relaxation time α/k): with damp = 0.05 s
-- and tsim's Heun at dt = 0.5 s the two dynamic series agree to the tolerance stated
-- at each check (docs/rheometer.md).  Skipped (one "ok # SKIP" line) without `lmp`.
local T = require "check"
local P = tsim.protocol

local function find_lmp()
  for _, c in ipairs{ "lmp", "lmp_serial", "lmp_stable" } do
    local h = io.popen("command -v " .. c .. " 2>/dev/null")
    local p = h:read("l")
    h:close()
    if p and p ~= "" then return p end
  end
end
local lmp = find_lmp()
if not lmp then
  print("ok - lammps comparison # SKIP (required) no lmp (sh scripts/install-deps.sh --bench installs it)")
  T.done()
end

local dir = os.tmpname()
os.remove(dir)
os.execute("mkdir -p " .. dir)
local N, DAMP = 128, 0.05

local function build()
  local t = tsim.tissue{ n = N, phi = 0.85, seed = 3 }
  t:relax{ ftol = 1e-11, max_iter = 200000 }
  return t
end

-- a LAMMPS data file of t; mass: "unit" (m = 1, for minimisation) or "drag" (m = α·damp)
local function write_data(t, path, mass)
  local L, p, R, a = t:box(), t:positions(), t:radii(), t:friction()
  local f = assert(io.open(path, "w"))
  f:write("tsim test_lammps_protocols\n\n", t:n(), " atoms\n1 atom types\n\n")
  f:write(("0 %.17g xlo xhi\n0 %.17g ylo yhi\n0 %.17g zlo zhi\n0 0 0 xy xz yz\n\nAtoms # sphere\n\n"):format(L, L, L))
  for i = 1, t:n() do
    local d = 2 * R[i]
    local m = mass == "unit" and 1 or a[i] * DAMP
    f:write(("%d 1 %.17g %.17g %.17g %.17g %.17g\n"):format(i, d, m / (math.pi / 6 * d ^ 3), p[i].x, p[i].y, p[i].z))
  end
  f:close()
end

local head = [[
units lj
atom_style sphere
boundary p p p
newton off
comm_modify vel yes
read_data ${data}
pair_style granular
pair_coeff * * hertz/material 1.0e-3 0.0 0.5 tangential linear_nohistory 0.0 0.0
neighbor 2.0 bin
neigh_modify every 1 delay 0 check yes
thermo_modify format float %.17g
]]

-- run LAMMPS on `body`; returns the lines of its log starting with tag
local function run_lmp(name, data, body, vars)
  local inp = dir .. "/in." .. name
  local f = assert(io.open(inp, "w"))
  f:write(head, body)
  f:close()
  local log = dir .. "/" .. name .. ".log"
  local cmd = ("%s -in %s -var data %s -log %s -screen none -echo none"):format(lmp, inp, data, log)
  for k, v in pairs(vars or {}) do cmd = cmd .. (" -var %s %.17g"):format(k, v) end
  local c0 = tsim.clock()
  local ok = os.execute(cmd .. " > /dev/null 2>&1")
  local wall = tsim.clock() - c0
  local rows = {}
  local lf = io.open(log)
  if lf then
    for line in lf:lines() do
      local tag, rest = line:match("^(%u+) (.*)$")
      if tag == "AQS" or tag == "STEP" or tag == "OSC" then
        local v = {}
        for x in rest:gmatch("%S+") do v[#v + 1] = tonumber(x) end
        rows[#rows + 1] = { tag = tag, v = v }
      end
    end
    lf:close()
  end
  return ok, rows, wall
end

-- the LAMMPS row at time tm (s), or nil
local function at_time(rows, tm)
  for _, row in ipairs(rows) do
    if math.abs(row.v[1] - tm) < 1e-6 then return row.v end
  end
end

-- ------------------------------------------------------------------ AQS
do
  local t0 = build()
  write_data(t0, dir .. "/unit.data", "unit")
  local ok, rows, lw = run_lmp("aqs", dir .. "/unit.data", [[
timestep 0.5
thermo_style custom step pxy pxx pyy
min_style fire
min_modify norm max
minimize 0.0 1e-11 200000 400000
print "AQS 0 $(pxy:%.17g) $(pxx:%.17g) $(pyy:%.17g)"
variable d equal 1e-3*lx
variable k loop 5
label loop
change_box all xy delta ${d} remap units box
minimize 0.0 1e-11 200000 400000
print "AQS ${k} $(pxy:%.17g) $(pxx:%.17g) $(pyy:%.17g)"
next k
jump SELF loop
]])
  -- every tsim minimiser (issue 23) against LAMMPS's FIRE, from the same start
  for _, method in ipairs{ "fire", "cg", "fire1" } do
    local t = t0:clone()
    local c0 = tsim.clock()
    local r = t:run(P.aqs{ step = 1e-3, strain = 5e-3, ftol = 1e-11, max_iter = 200000, method = method }, { noise = false })
    local tw = tsim.clock() - c0
    local seg = r.segments[1]
    T.ok(ok and #rows == 6 and #seg.stress == 6, "aqs (" .. method .. ") vs LAMMPS: both ran 1 + 5 minimisations",
         ("lmp ok %s, %d LAMMPS rows, %d tsim samples"):format(tostring(ok), #rows, #seg.stress))
    -- tolerance: each minimum is reached to max|F_i| <= ftol, so the two stopping points
    -- differ by ~ftol/k per cell and the stresses by about N·ftol·d/V times the basin's
    -- conditioning: 1e-6 Pa here (the stresses are 0.4–19 Pa; measured: ~1e-8 Pa)
    local worst, worst_rel = 0, 0
    for k = 1, math.min(#rows, #seg.stress) do
      local l = rows[k].v
      local d1 = math.abs(seg.stress[k] - (-l[2] * 1e6))
      local d2 = math.abs(seg.sigma[k].xx - l[3] * 1e6)
      local d3 = math.abs(seg.sigma[k].yy - l[4] * 1e6)
      worst = math.max(worst, d1, d2, d3)
      worst_rel = math.max(worst_rel, d1 / math.abs(seg.stress[k]))
    end
    local its = 0
    for _, x in ipairs(seg.iterations) do its = its + x end
    print(("# aqs (%s) vs LAMMPS fire: max |delta sigma| = %.3g Pa (shear stress rel. %.3g) over 6 minimised states; %d tsim iterations; wall tsim %.2f s, LAMMPS %.2f s (incl. start-up)")
          :format(method, worst, worst_rel, its, tw, lw))
    T.ok(#rows == 6 and worst < 1e-6, "aqs (" .. method .. ") vs LAMMPS: -sigma_xy, sigma_xx, sigma_yy of every minimised state equal within 1e-6 Pa",
         ("max difference %.3g Pa"):format(worst))
  end
end

-- ------------------------------------------------------------------ step
do
  local t = build()
  write_data(t, dir .. "/drag.data", "drag")
  local g0, hold, dt, every = 0.02, 40, 0.5, 2.5
  local r = t:run(P.step{ strain = g0, time = hold, every = every }, { noise = false, dt = dt, integrator = "heun" })
  local h = 0.005
  local ok, rows = run_lmp("step", dir .. "/drag.data", ([[
timestep %.17g
variable g equal %.17g*lx
change_box all xy final ${g} remap units box
thermo_style custom step time pxy pxx
run 0
print "STEP 0 $(pxy:%%.17g) $(pxx:%%.17g)"
fix integrate all nve
fix drag all langevin 0.0 0.0 %.17g 1 zero yes
thermo_style custom step time pxy pxx
thermo %d
variable t equal time
fix out all print %d "STEP ${t} $(pxy:%%.17g) $(pxx:%%.17g)"
run %d
]]):format(h, g0, DAMP, math.floor(every / h + 0.5), math.floor(every / h + 0.5), math.floor(hold / h + 0.5)))
  T.ok(ok and #rows >= 2, "step vs LAMMPS: LAMMPS ran the jump and the hold", ("%d rows"):format(#rows))
  if #rows >= 1 then
    local l = rows[1].v
    local d = math.abs(r.stress[1] - (-l[2] * 1e6)) / math.abs(r.stress[1])
    local dx = math.abs(r.sigma[1].xx - l[3] * 1e6) / math.abs(r.sigma[1].xx)
    print(("# step vs LAMMPS at t = 0: -sigma_xy %.15g (tsim) %.15g (LAMMPS) Pa, rel. %.2g; sigma_xx rel. %.2g")
          :format(r.stress[1], -l[2] * 1e6, d, dx))
    T.ok(l[1] == 0 and d < 1e-12 and dx < 1e-12, "step vs LAMMPS: the stress just after the affine jump equal to round-off (1e-12)",
         ("rel. %.3g, %.3g"):format(d, dx))
  end
  -- the hold: tolerance 1e-3 of the stress just after the jump (Newton with drag at
  -- damp = 0.05 s against overdamped Heun at dt = 0.5 s: inertia O(damp/τ) and Heun
  -- O((dt/τ)²); measured 7e-5)
  local worst, n = 0, 0
  for k = 2, #r.stress do
    local l = at_time(rows, r.time[k])
    if l then
      worst = math.max(worst, math.abs(r.stress[k] - (-l[2] * 1e6)) / math.abs(r.stress[1]))
      n = n + 1
    end
  end
  print(("# step hold vs LAMMPS (Newton + drag, damp %.3g s): max |delta| = %.3g of the initial stress over %d samples; stress fell from %.4g to %.4g Pa")
        :format(DAMP, worst, n, r.stress[1], r.stress[#r.stress]))
  T.ok(n >= 10 and worst < 1e-3, "step hold vs LAMMPS: relaxing stress within 1e-3 of its initial value", ("%.3g over %d samples"):format(worst, n))
end

-- ------------------------------------------------------------------ oscillate
do
  local t = build()
  write_data(t, dir .. "/drag.data", "drag")
  local g0, per, cycles, dt = 0.02, 160, 2, 0.5
  local r = t:run(P.oscillate{ amplitude = g0, period = per, cycles = cycles }, { noise = false, dt = dt, integrator = "heun" })
  local h, every = 0.005, per / 64
  local ok, rows = run_lmp("osc", dir .. "/drag.data", ([[
timestep %.17g
variable A equal %.17g*lx
fix integrate all nve
fix drag all langevin 0.0 0.0 %.17g 1 zero yes
thermo_style custom step time pxy
run 0
print "OSC 0 $(pxy:%%.17g)"
fix wiggle all deform 1 xy wiggle ${A} %.17g remap x
thermo %d
variable t equal time
fix out all print %d "OSC ${t} $(pxy:%%.17g)"
run %d
]]):format(h, g0, DAMP, per, math.floor(every / h + 0.5), math.floor(every / h + 0.5), math.floor(cycles * per / h + 0.5)))
  local worst, n, amp = 0, 0, 0
  for k = 1, #r.stress do amp = math.max(amp, math.abs(r.stress[k] - r.stress[1])) end
  for k = 1, #r.stress do
    local l = at_time(rows, r.time[k])
    if l then
      worst = math.max(worst, math.abs(r.stress[k] - (-l[2] * 1e6)))
      n = n + 1
    end
  end
  print(("# oscillate vs LAMMPS fix deform wiggle: max |delta| = %.3g Pa = %.3g of the stress swing %.3g Pa over %d samples")
        :format(worst, worst / amp, amp, n))
  T.ok(ok and n >= 100 and worst < 2e-3 * amp, "oscillate vs LAMMPS wiggle: stress series within 2e-3 of its swing",
       ("%.3g of the swing over %d samples"):format(worst / math.max(amp, 1e-300), n))
end

if not os.getenv("TSIM_KEEP") then os.execute("rm -rf " .. dir) else print("# kept " .. dir) end
T.done()
