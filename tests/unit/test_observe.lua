-- Analysis observers attached to t:shear: D²min at chosen strains and lags.
local T = require "check"

-- 1. Purely affine flow across Lees–Edwards images: a dilute tissue without noise
--    sheared past γ = 1 moves affinely, so D²min = 0 and J = [[1, γ, 0], [0,1,0], [0,0,1]].
--    Cells of radius 0.5 µm on a jittered lattice of spacing 10 µm: rows differ in y
--    by ~10 µm, so no two cells ever touch and the motion is exactly affine.
local A = tsim.celltype{ mu = 0 }
local cells, k = {}, 0
for i = 0, 5 do for j = 0, 5 do for l = 0, 5 do
  k = k + 1
  cells[k] = { x = 10 * i + 1 + (k * 0.37) % 3, y = 10 * j + 2, z = 10 * l + 1 + (k * 0.73) % 3, R = 0.5, type = A }
end end end
local t = tsim.tissue{ box = 60, cells = cells }
local d = tsim.observe.d2min{ strains = { 1.5 }, cutoff = 16 }
t:shear{ rate = 1e-3, strain = 1.5, dt = 10, every = 0.5, observers = { d } }
local res = d.results[1]
local worst, jerr = 0, 0
for i = 1, t:n() do
  if res.valid[i] then
    worst = math.max(worst, res.d2min[i])
    local J = res.J[i]
    jerr = math.max(jerr, math.abs(J[1][2] - 1.5), math.abs(J[1][1] - 1), math.abs(J[2][2] - 1), math.abs(J[2][1]))
  end
end
T.ok(res.n_valid == 216, "every cell has enough neighbours (" .. res.n_valid .. ")")
T.ok(worst < 1e-10, ("affine shear to strain 1.5 across LE images: max D²min = %.3g µm²"):format(worst))
T.ok(jerr < 1e-10, ("affine shear: J recovers the shear tensor (max err %.3g)"):format(jerr))

-- 2. The observer equals a direct computation from frames taken by hand.
local function scene()
  local u = tsim.tissue{ n = 300, phi = 0.77, seed = 8 }
  u:relax()
  return u
end
local u = scene()
local obs = tsim.observe.d2min{ strains = { 0.02, 0.04 }, lag = 50 }
u:shear{ rate = 1e-4, strain = 0.04, dt = 10, every = 0.01, observers = { obs } }
local v = scene()
v:advance{ steps = 15, dt = 10, rate = 1e-4 }            -- strain 0.015 = 0.02 - 50 s
local ref = { pos = v:unwrapped(), offset = v:offset(), strain = v:strain() }
v:advance{ steps = 5, dt = 10, rate = 1e-4 }
local direct = tsim.analysis.d2min{ ref = ref.pos, cur = v:unwrapped(), box = v:box(), offset = ref.offset,
                                    strain = v:strain() - ref.strain }
local same = #direct.d2min == #obs.results[1].d2min
for i = 1, #direct.d2min do
  local a, b = direct.d2min[i], obs.results[1].d2min[i]
  if not (a == b or (a ~= a and b ~= b)) then same = false end
end
T.ok(same, "observer D²min at strain 0.02 (lag 50 s) equals the direct computation bitwise")
T.ok(obs.results[2].mean > 0 and obs.results[2].strain == 0.04, "second strain observed")

-- 3. frames observer
local w = scene()
local fr = tsim.observe.frames{ every = 0.01 }
w:shear{ rate = 1e-4, strain = 0.03, dt = 10, every = 0.01, observers = { fr } }
T.ok(#fr.frames == 4 and fr.strain[4] == 0.03 * 1 and #fr.frames[1] == 300, "frames observer keeps 4 frames")

-- bad input
T.raises(function() tsim.observe.d2min{ strains = { -1 } } end, { "tsim.observe.d2min", "strains[1]" }, "negative strain refused")
T.raises(function() tsim.observe.d2min{ strains = { 0.1 }, lagg = 5 } end, { "unknown field 'lagg'", "did you mean 'lag'" }, "unknown field refused")
T.raises(function() scene():shear{ rate = 1e-4, strain = 0.01, observers = { tsim.observe.d2min{ strains = { 0.5 } } } } end,
  { "beyond the shear's end" }, "strain beyond the run refused")
T.raises(function() scene():shear{ rate = 1e-4, strain = 0.01, observers = { 42 } } end, { "observers[1]" }, "bad observer refused")
T.done()
