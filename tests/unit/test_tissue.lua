-- Tissue API: the calls of issue 2 exist with their names, behave, and every bad
-- input raises an error naming the function, the field and the allowed range.
local T = require "check"

local A = tsim.celltype{ name = "A", E = 1e-3, nu = 0.5, mu = 0.045, eta = 0.005 }
local B = A:with{ name = "B", E = 5e-3 }
T.ok(B.E == 5e-3 and B.nu == 0.5 and B.name == "B" and A.E == 1e-3, "celltype:with copies and changes")

local t = tsim.tissue{ n = 200, phi = 0.77, polydispersity = 0.085, type = A, seed = 1 }
T.ok(t:n() == 200, "t:n()")
local L = t:box()
local vol = 0
for _, R in ipairs(t:radii()) do vol = vol + 4 / 3 * math.pi * R ^ 3 end
T.close(vol / L ^ 3, 0.77, 1e-12, "box gives the asked packing fraction")
local radii = t:radii()
local m, s = 0, 0
for _, R in ipairs(radii) do m = m + R end
m = m / #radii
for _, R in ipairs(radii) do s = s + (R - m) ^ 2 end
s = math.sqrt(s / (#radii - 1))
T.close(s / m, 0.085, 0.15, "polydispersity of radii within sampling error")

local nsph = t:assign(B, tsim.geometry.sphere{ radius = 20 })
local inside = 0
for _, p in ipairs(t:positions()) do
  local d = math.sqrt((p.x - L / 2) ^ 2 + (p.y - L / 2) ^ 2 + (p.z - L / 2) ^ 2)
  if d <= 20 then inside = inside + 1 end
end
T.ok(nsph == inside and nsph > 0, "sphere selects the cells within the radius of the box centre")
local sp = t:species()
local nb = 0
for _, k in ipairs(sp) do if t:types()[k].name == "B" then nb = nb + 1 end end
T.ok(nb == nsph, "species follow the assignment")
T.ok(t:assign(B, tsim.geometry.random{ count = 50, seed = 2 }) == 50, "random{count} selects exactly count cells")
T.ok(#t:select(tsim.geometry.random{ fraction = 0.25, seed = 3 }) == 50, "random{fraction} selects round(f n) cells")
local a = t:select(tsim.geometry.random{ count = 30, seed = 9 })
local b = t:select(tsim.geometry.random{ count = 30, seed = 9 })
T.ok(table.concat(a, ",") == table.concat(b, ","), "random geometry is reproducible with its seed")
local s1 = tsim.geometry.sphere{ radius = 20 }
local slab = tsim.geometry.slab{ axis = "x", from = 0, to = L / 2 }
local both = #t:select(s1 * slab)
local either = #t:select(s1 + slab)
T.ok(both + either == #t:select(s1) + #t:select(slab), "and/or combinations: |A∩B| + |A∪B| = |A| + |B|")
T.ok(#t:select(-s1) == t:n() - #t:select(s1), "not: complement")
T.ok(t:assign(A) == t:n() and #t:select() == t:n(), "assign/select without a geometry take every cell")
t:assign(B, tsim.geometry.random{ count = 50, seed = 2 })

local r = t:relax()
T.ok(r.converged, "relax converges (max force " .. r.max_force .. " µN)")
t:age{ time = 1000, dt = 10 }
T.close(t:time(), 1000, 1e-12, "age advances the clock")
local res = t:shear{ rate = 1e-4, strain = 0.02, dt = 10, every = 0.005 }
T.ok(#res.strain == 5 and #res.stress == 5, "shear samples at every = 0.005 including γ = 0")
T.close(res.strain[5], 0.02, 1e-12, "sample strains are nominal")
local best = -math.huge
for _, v in ipairs(res.stress) do best = math.max(best, v) end
T.ok(res.peak.stress == best, "peak is the largest sampled shear stress")
local st = t:stress()
T.ok(st.xx > 0 and st.yy > 0 and st.zz > 0, "repulsive contacts give a positive diagonal stress")
T.ok(math.abs(res.stress[#res.stress] + st.xy) < 1e-12 * math.abs(st.xy) + 1e-15, "r.stress is -sigma_xy")
local f = t:forces()
local sx, sy, sz = 0, 0, 0
for _, v in ipairs(f) do sx, sy, sz = sx + v.x, sy + v.y, sz + v.z end
T.ok(math.abs(sx) + math.abs(sy) + math.abs(sz) < 1e-12, "forces sum to zero (Newton's third law)")
local g0 = t:strain()
local p0 = t:positions()
t:set_strain(0.3)
local p1 = t:positions()
T.ok(t:strain() == 0.3 and p0[7].x == p1[7].x, "set_strain moves no cell")
T.close(t:offset(), (0.3 * L) % L, 1e-12, "offset = strain·L mod L")
local ok = true
for _, p in ipairs(t:positions()) do
  if p.x < 0 or p.x >= L or p.y < 0 or p.y >= L or p.z < 0 or p.z >= L then ok = false end
end
T.ok(ok, "positions are wrapped into the box")

-- explicit cells
local u = tsim.tissue{ box = 88.0, cells = { { x = 1, y = 2, z = 3, R = 5, type = A }, { x = 10, y = 2, z = 3, R = 5, type = B } }, seed = 1 }
T.ok(u:n() == 2 and u:box() == 88 and #u:types() == 2, "tissue from explicit cells")
local fu = u:forces()
T.ok(fu[1].x < 0 and math.abs(fu[1].x + fu[2].x) < 1e-15, "overlapping explicit cells repel along x")

-- checkpoint and restore: bitwise identical continuation
local c1 = tsim.tissue{ n = 150, phi = 0.75, seed = 4, skin = 4 }
c1:relax()
c1:advance{ steps = 30, dt = 10, rate = 1e-4 }
local path = os.tmpname()
c1:checkpoint(path)
c1:advance{ steps = 77, dt = 10, rate = 1e-4 }
local c2 = tsim.restore(path)
c2:advance{ steps = 77, dt = 10, rate = 1e-4 }
local pa, pb = c1:positions(), c2:positions()
local same = true
for i = 1, #pa do if pa[i].x ~= pb[i].x or pa[i].y ~= pb[i].y or pa[i].z ~= pb[i].z then same = false end end
T.ok(same and c1:time() == c2:time() and c1:strain() == c2:strain(), "restore continues bitwise identically")
os.remove(path)

-- adaptive integrator: sub-steps where cells move fast, more accurate than fixed Heun
local function two_cells()
  local Z = tsim.celltype{ mu = 0 }
  return tsim.tissue{ box = 100, cells = { { x = 46, y = 50, z = 50, R = 5, type = Z }, { x = 54, y = 50, z = 50, R = 5, type = Z } } }
end
local function gap_after(opts)
  local c = two_cells()
  local s = c:advance(opts)
  local p = c:positions()
  return p[2].x - p[1].x, s
end
local exact = gap_after{ steps = 200000, dt = 0.01, integrator = "heun", noise = false }
local g_heun = gap_after{ steps = 20, dt = 100, integrator = "heun", noise = false, stability = "ignore" }
local g_ad, s_ad = gap_after{ steps = 20, dt = 100, integrator = "adaptive", tolerance = 0.01, noise = false, stability = "ignore" }
T.ok(s_ad.substeps > 0, "adaptive integrator sub-steps while the overlap relaxes (" .. s_ad.substeps .. ")")
T.ok(math.abs(g_ad - exact) < 0.2 * math.abs(g_heun - exact),
     ("adaptive (tol 0.01 µm) is >5x closer to the converged answer than fixed Heun at dt = 100 s (%.2e vs %.2e µm)"):format(
       math.abs(g_ad - exact), math.abs(g_heun - exact)))

-- coupled noise: with noise_grid the Brownian path does not depend on dt, so a free
-- cell (displacement = the noise alone) ends at the same place for dt = 10 and 1 s
local function free_end(dt, steps)
  local Z = tsim.celltype{ mu = 0.045 }
  local c = tsim.tissue{ box = 100, cells = { { x = 10, y = 20, z = 30, R = 2, type = Z } }, seed = 3 }
  c:advance{ steps = steps, dt = dt, noise_grid = 1 }
  return c:unwrapped()[1]
end
local fa, fb = free_end(10, 100), free_end(1, 1000)
T.ok(math.abs(fa.x - fb.x) + math.abs(fa.y - fb.y) + math.abs(fa.z - fb.z) < 1e-11 and math.abs(fa.x - 10) > 0.1,
     "noise_grid couples the noise across dt (free cell: dt = 10 s and 1 s end at the same point)")

-- bad input: each raises naming the function, the field and the range
local cases = {
  { function() tsim.celltype{ E = 0 } end, { "tsim.celltype", "'E'", "> 0" } },
  { function() tsim.celltype{ E = -1 } end, { "'E'" } },
  { function() tsim.celltype{ nu = 0.6 } end, { "'nu'", "(-1, 0.5]" } },
  { function() tsim.celltype{ nu = -1 } end, { "'nu'" } },
  { function() tsim.celltype{ mu = 0 / 0 } end, { "'mu'", "finite" } },
  { function() tsim.celltype{ E = "soft" } end, { "'E'", "number", "string" } },
  { function() tsim.celltype{ Ee = 1 } end, { "unknown field 'Ee'", "did you mean 'E'" } },
  { function() tsim.tissue{ n = 0, phi = 0.5 } end, { "tsim.tissue", "'n'" } },
  { function() tsim.tissue{ phi = 0.5 } end, { "'n'", "required" } },
  { function() tsim.tissue{ n = 10, phi = 1 } end, { "'phi'", "(0, 1)" } },
  { function() tsim.tissue{ n = 10, phi = 0 } end, { "'phi'" } },
  { function() tsim.tissue{ n = 10, phi = 0.5, polydispersity = 0.5 } end, { "'polydispersity'", "[0, 0.3]" } },
  { function() tsim.tissue{ n = 10, phi = 0.5, phy = 0.5 } end, { "unknown field 'phy'", "did you mean 'phi'" } },
  { function() tsim.tissue{ n = 10, phi = 0.5, type = "A" } end, { "'type'", "cell type" } },
  { function() tsim.tissue{ n = 2.5, phi = 0.5 } end, { "'n'", "integer" } },
  { function() tsim.tissue{ box = 10, cells = { { x = 1, y = 1, R = 1 } } } end, { "cells[1]", "'z'" } },
  { function() tsim.tissue{ box = 10, cells = { { x = 1, y = 1, z = 1, R = 6 } } } end, { "cells[1]", "'R'" } },
  { function() t:assign(B, tsim.geometry.sphere{ radius = 1e3 }) end, { "geometry.sphere", "radius", "half the box" } },
  { function() t:assign(B, tsim.geometry.random{ count = 201 }) end, { "geometry.random", "count", "200" } },
  { function() tsim.geometry.random{ count = 2, fraction = 0.1 } end, { "exactly one" } },
  { function() tsim.geometry.random{ fraction = 1.5 } end, { "'fraction'", "[0, 1]" } },
  { function() tsim.geometry.sphere{ } end, { "'radius'", "required" } },
  { function() tsim.geometry.sphere{ radius = -1 } end, { "'radius'" } },
  { function() t:assign("B") end, { "tissue:assign", "cell type" } },
  { function() t:age{ time = 10, dt = 0 } end, { "tissue:age", "'dt'" } },
  { function() t:age{ time = 10, dt = -1 } end, { "'dt'" } },
  { function() t:age{ dt = 10 } end, { "exactly one of 'time'" } },
  { function() t:shear{ rate = -1e-5, strain = 0.1 } end, { "tissue:shear", "'rate'", "(0," } },
  { function() t:shear{ rate = 1e-5 } end, { "'strain'", "required" } },
  { function() t:shear{ rate = 1e-5, strain = 0.1, integrator = "rk4" } end, { "'integrator'", "euler" } },
  { function() t:shear{ rate = 1e-5, strain = 0.1, dtt = 1 } end, { "unknown field 'dtt'", "did you mean 'dt'" } },
  { function() t:shear{ rate = 0 / 0, strain = 0.1 } end, { "'rate'", "finite" } },
  { function() t:advance{ steps = -1 } end, { "tissue:advance", "'steps'" } },
  { function() t:advance{ steps = 1, tolerance = -1 } end, { "tissue:advance", "'tolerance'" } },
  { function() t:advance{ steps = 1, dt = 10, noise_grid = 3 } end, { "advance", "multiple of noise_grid" } },
  { function() t:set_strain(1 / 0) end, { "set_strain", "finite" } },
  { function() tsim.restore("/nonexistent/file.ckpt") end, { "restore", "/nonexistent/file.ckpt" } },
  { function() t:checkpoint("/nonexistent/dir/x.ckpt") end, { "checkpoint", "/nonexistent/dir/x.ckpt.tmp" } },
  { function() tsim.threads(300) end, { "tsim.threads", "[0, 256]" } },
  { function() tsim.threads(1.5) end, { "tsim.threads", "integer" } },
}
for i, c in ipairs(cases) do
  T.raises(c[1], c[2], ("bad input case %d raises %q"):format(i, c[2][1]))
end

-- tsim.threads: set, read back, default again; a tissue above the threading
-- threshold (8192 cells) gives the same bits with 1 and 2 threads
do
  local default = tsim.threads()
  T.ok(tsim.threads(1) == 1 and tsim.threads() == 1, "tsim.threads(1) sets and reports one thread")
  T.ok(tsim.threads(0) == default, "tsim.threads(0) restores the default (" .. default .. ")")
  local function run(k)
    tsim.threads(k)
    local big = tsim.tissue{ n = 9000, phi = 0.7, seed = 5 }
    big:advance{ steps = 20, dt = 10, rate = 1e-4 }
    local p, s = big:positions(), big:stress()
    big:close()
    return p, s
  end
  local p1, s1 = run(1)
  local p2, s2 = run(2)
  tsim.threads(0)
  local same = s1.xy == s2.xy and s1.xx == s2.xx
  for i = 1, #p1 do same = same and p1[i].x == p2[i].x and p1[i].y == p2[i].y and p1[i].z == p2[i].z end
  T.ok(same, "9000 cells, 20 sheared noisy steps: 1 and 2 threads give bitwise identical positions and stress")
end
T.done()
