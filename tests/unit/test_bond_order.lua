-- test_bond_order — tsim.analysis.bond_order (Steinhardt q4, q6, Q4, Q6) against the
-- closed forms of fcc (12 neighbours) and bcc (8), the ideal gas (<q_l^2> = 1/k), and an
-- independent implementation (tests/fixtures/bond_order_ref.py: explicit Lees–Edwards
-- images and the Legendre addition theorem, no spherical harmonics) on a random
-- sheared configuration and on a tissue.
local T = require "check"
local PY = "/usr/bin/python3"

local function lattice(basis, m, a)
  local pos = {}
  for i = 0, m - 1 do for j = 0, m - 1 do for k = 0, m - 1 do
    for _, b in ipairs(basis) do pos[#pos + 1] = { a * (i + b[1]), a * (j + b[2]), a * (k + b[3]) } end
  end end end
  return pos
end
local fcc = lattice({ { 0, 0, 0 }, { 0.5, 0.5, 0 }, { 0.5, 0, 0.5 }, { 0, 0.5, 0.5 } }, 4, 1.0)
local f = tsim.analysis.bond_order{ pos = fcc, box = 4.0 }
T.close(f.q6, 0.57452, 1e-4, "fcc: q6 = 0.57452 (12 neighbours)")
T.close(f.q4, 0.19094, 1e-4, "fcc: q4 = 0.19094")
T.close(f.Q6, f.q6, 1e-10, "fcc: a perfect crystal: Q6 = q6")
T.ok(f.n == 256 and f.k == 12, "fcc: 256 cells, k = 12")
local bcc = lattice({ { 0, 0, 0 }, { 0.5, 0.5, 0.5 } }, 4, 1.0)
local b = tsim.analysis.bond_order{ pos = bcc, box = 4.0, k = 8 }
T.close(b.q6, 0.62854, 1e-4, "bcc: q6 = 0.62854 (8 neighbours)")
T.close(b.q4, 0.50918, 1e-4, "bcc: q4 = 0.50918 (8 neighbours)")

-- ideal gas: the k nearest neighbours of a Poisson point lie in independent uniform
-- directions, so <q_l^2> = 1/k; the global order vanishes as 1/sqrt(N k)
local seed = 4242
local function unif() seed = (seed * 1103515245 + 12345) % 2147483648; return (seed + 0.5) / 2147483648 end
local gas = {}
for i = 1, 2000 do gas[i] = { 12 * unif(), 12 * unif(), 12 * unif() } end
local g = tsim.analysis.bond_order{ pos = gas, box = 12 }
T.close(g.q6_sq, 1 / 12, 0.06, "ideal gas: <q6^2> = 1/k = 1/12 (6 %)")
T.ok(g.Q6 > 0 and g.Q6 < 0.03, "ideal gas: Q6 ~ 1/sqrt(N k) (< 0.03)", g.Q6)

-- against the independent implementation: a random configuration in a sheared box
local function reference(pos, L, off, k)
  local tmp = os.tmpname()
  local fh = io.open(tmp, "w")
  fh:write(("%d %.17g %.17g %.17g %.17g %d\n"):format(#pos, L[1], L[2], L[3], off, k))
  for _, p in ipairs(pos) do fh:write(("%.17g %.17g %.17g\n"):format(p[1], p[2], p[3])) end
  fh:close()
  local h = io.popen(PY .. " tests/fixtures/bond_order_ref.py < " .. tmp)
  local out = h:read("a")
  h:close()
  os.remove(tmp)
  local v = {}
  for x in out:gmatch("%S+") do v[#v + 1] = tonumber(x) end
  return v
end
local rnd = {}
for i = 1, 60 do rnd[i] = { 5 * unif(), 6 * unif(), 7 * unif() } end
local r = tsim.analysis.bond_order{ pos = rnd, box = { 5, 6, 7 }, offset = 2.3 }
local ref = reference(rnd, { 5, 6, 7 }, 2.3, 12)
T.ok(#ref == 4, "reference implementation ran", #ref)
T.close(r.q4, ref[1], 1e-9, "sheared box: q4 = independent implementation")
T.close(r.q6, ref[2], 1e-9, "sheared box: q6 = independent implementation")
T.close(r.Q4, ref[3], 1e-9, "sheared box: Q4 = independent implementation")
T.close(r.Q6, ref[4], 1e-9, "sheared box: Q6 = independent implementation")
local r0 = tsim.analysis.bond_order{ pos = rnd, box = { 5, 6, 7 } }
T.ok(math.abs(r0.Q6 - r.Q6) > 1e-6, "the Lees–Edwards offset changes the bonds across y (offset is used)")

-- a tissue: bond_order(t) = bond_order{ pos = t:positions(), box = t:box(), offset = t:offset() }
local t = tsim.tissue{ n = 100, phi = 0.75, seed = 3 }
t:run(tsim.protocol.steady{ rate = 1e-3, strain = 0.3 }, { dt = 10, noise = false, progress = false })
local bt = tsim.analysis.bond_order(t)
local bp = tsim.analysis.bond_order{ pos = t:positions(), box = t:box(), offset = t:offset() }
T.ok(bt.Q6 == bp.Q6 and bt.q6 == bp.q6 and t:offset() ~= 0, "bond_order(t) reads the tissue's positions, box and offset")
local L = t:box()
local pos = {}
for i, c in ipairs(t:positions()) do pos[i] = { c.x, c.y, c.z } end
local rt = reference(pos, { L, L, L }, t:offset(), 12)
T.close(bt.Q6, rt[4], 1e-9, "tissue: Q6 = independent implementation")

T.raises(function() tsim.analysis.bond_order{ pos = fcc } end, { "bond_order", "box" }, "box required")
T.raises(function() tsim.analysis.bond_order{ pos = fcc, box = 4, k = 0 } end, { "k" }, "k >= 1")
T.raises(function() tsim.analysis.bond_order{ pos = { { 0, 0 }, { 1, 1 } }, box = 4 } end, { "3D" }, "2D refused")
T.done()
