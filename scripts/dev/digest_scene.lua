-- Representative outputs for the "results bitwise unchanged" check of a refactor
-- (scripts/dev/digests.sh).  Parameters are all explicit, so a change of a default
-- does not change these outputs.  Usage: tsim scripts/dev/digest_scene.lua OUTDIR
local out = assert(arg[1], "usage: tsim scripts/dev/digest_scene.lua OUTDIR")
local A = tsim.celltype{ name = "normal", E = 1e-3, nu = 0.5, mu = 0.045, eta = 0.005, eta_spread = 0 }
local B = A:with{ name = "stiff", E = 5e-3 }
local t = tsim.tissue{ n = 300, phi = 0.77, radius = 4.5, polydispersity = 0.085, type = A, seed = 7 }
t:assign(B, tsim.geometry.sphere{ radius = 8 })
t:relax()
t:age{ time = 2e3, dt = 10 }
t:checkpoint(out .. "/mid.ckpt")
local r = t:shear{ rate = 1e-5, strain = 0.03, dt = 10, output = out .. "/shear.h5", overwrite = true,
                   frames = 3, xyz = out .. "/frames.xyz" }
local f = io.open(out .. "/numbers.txt", "w")
local function put(name, v) f:write(("%s %.17g\n"):format(name, v)) end
for k = 1, #r.stress do put("stress" .. k, r.stress[k]) end
local s = t:stress()
for _, k in ipairs{ "xx", "yy", "zz", "xy", "xz", "yz" } do if s[k] then put("sigma_" .. k, s[k]) end end
local u = tsim.restore(out .. "/mid.ckpt")
local r2 = u:shear{ rate = 1e-5, strain = 0.03, dt = 10 }
for k = 1, #r2.stress do put("restored" .. k, r2.stress[k]) end
local t2 = tsim.tissue{ n = 200, phi = 0.7, radius = 4.5, polydispersity = 0.085, type = A, seed = 3 }
t2:relax()
local r3 = t2:shear{ rate = 1e-5, strain = 0.01, dt = 10, integrator = "heun" }
for k = 1, #r3.stress do put("heun" .. k, r3.stress[k]) end
f:close()
