-- shear_order — shear-induced ordering (docs/rheometer.md): the stress in strain windows
-- 0-3, …, 27-30 and the bond order Q6 before and after a steady shear at 1e-3 1/s to
-- strain 30 (N = 1000, seed 5, dt = 10 s).  usage: tsim scripts/shear_order.lua [RADIUS_um]
local R = tonumber(arg and arg[1]) or nil
local t = tsim.tissue{ n = 1000, seed = 5, radius = R }
t:relax()
local q0 = tsim.analysis.bond_order(t)
local r = t:run(tsim.protocol.steady{ rate = 1e-3, strain = 30 }, { dt = 10, progress = false })
local q1 = tsim.analysis.bond_order(t)
local out = {}
for w = 0, 9 do
  local m, c = 0, 0
  for i = 1, #r.strain do if r.strain[i] >= 3 * w and r.strain[i] < 3 * w + 3 then m, c = m + r.stress[i], c + 1 end end
  out[#out + 1] = ("%.2f"):format(m / c)
end
print("window means (Pa):", table.concat(out, ", "))
print(("Q6 %.3f -> %.3f   q6 %.3f -> %.3f"):format(q0.Q6, q1.Q6, q0.q6, q1.q6))
local st = tsim.rheometer.stationarity(r.strain, r.stress, 15, 30)
print(("stationarity [15, 30]: steady %s drift %.3f +- %.3f"):format(tostring(st.steady), st.drift, st.drift_se))
