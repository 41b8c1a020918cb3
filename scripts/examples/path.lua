-- Any strain history (tsim.protocol.path): a function of time, and points.
-- usage: tsim scripts/examples/path.lua [OUT.h5]
local P = tsim.protocol
local t = tsim.tissue{ n = 150, phi = 0.8, seed = 6 }
t:relax()
local chirp = P.path{ strain = function(s) return 0.01 * math.sin(2 * math.pi * s * (1 + s / 2000) / 1000) end, time = 2000 }
local ramp = P.path{ points = { { 0, 0 }, { 500, 0.02 }, { 1000, 0.02 }, { 1500, 0 } } }
local r = t:run(P.sequence{ chirp, ramp }, { dt = 10, output = arg[1], overwrite = true, every = 100 })
for k = 1, #r.time, 2 do print(("t = %5.0f s  strain %+.4f  −σxy %+.4g Pa  (segment %d)"):format(r.time[k], r.strain[k], r.stress[k], r.segment[k])) end
