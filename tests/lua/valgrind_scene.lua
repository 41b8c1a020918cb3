-- A short scenario for valgrind memcheck (tests/lua/test_valgrind.lua).
local out = arg[1]
local A = tsim.celltype{ name = "A" }
local B = A:with{ name = "B", E = 5e-3 }
local t = tsim.tissue{ n = 60, phi = 0.75, seed = 2 }
t:assign(B, tsim.geometry.random{ count = 20 } + tsim.geometry.sphere{ radius = 5 })
t:relax{ max_iter = 200 }
t:age{ steps = 20, dt = 10 }
local d = tsim.observe.d2min{ strains = { 0.01 }, lag = 20 }
local r = t:shear{ rate = 1e-4, strain = 0.02, dt = 10, every = 0.005, output = out, overwrite = true,
                   frames = 2, observers = { d }, integrator = "heun" }
local ck = out .. ".ckpt"
t:checkpoint(ck)
local u = tsim.restore(ck)
u:advance{ steps = 5, dt = 10, rate = 1e-4 }
os.remove(ck)
local h = tsim.analysis.histogram{ data = d.results[1].values, bins = 10 }
print(#r.stress, #h.density, tsim.h5.open(out):info().nframes)
