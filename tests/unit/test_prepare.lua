-- tsim.prepare (lua/prepare.lua): the shared glass preparation and its cache.
local T = require "check"

local dir = os.tmpname()
os.remove(dir)
local function same_state(a, b)
  if a:n() ~= b:n() or a:box() ~= b:box() or a:time() ~= b:time() then return false end
  local pa, pb = a:unwrapped(), b:unwrapped()
  for i = 1, a:n() do
    if pa[i].x ~= pb[i].x or pa[i].y ~= pb[i].y or pa[i].z ~= pb[i].z then return false end
  end
  local fa, fb = a:friction(), b:friction()
  for i = 1, a:n() do if fa[i] ~= fb[i] then return false end end
  return true
end

-- 1. the same steps written out by hand give the same state, bit for bit
local A = tsim.celltype{ name = "normal", mu = 0.045 }
local ref = tsim.tissue{ n = 60, phi = 0.7, radius = 6, polydispersity = 0.1, type = A, seed = 4 }
ref:relax{ max_iter = 20000 }
ref:age{ time = 300, dt = 10 }
local t, info = tsim.prepare{ n = 60, phi = 0.7, radius = 6, polydispersity = 0.1, type = A, seed = 4, age = 300 }
T.ok(same_state(t, ref), "prepare = tissue + relax + age{time = age, dt = 10}, bitwise")
T.ok(info.cached == false and info.path == nil and info.relax and info.relax.iterations > 0, "no cache: built, relax result returned")
T.ok(t:time() == 300, "aged for `age` seconds", tostring(t:time()))

-- 2. the cache: a second call restores the same state; any changed parameter misses
local c1, i1 = tsim.prepare{ n = 60, phi = 0.7, radius = 6, polydispersity = 0.1, type = A, seed = 4, age = 300, cache = dir }
local c2, i2 = tsim.prepare{ n = 60, phi = 0.7, radius = 6, polydispersity = 0.1, type = A, seed = 4, age = 300, cache = dir }
T.ok(i1.cached == false and i2.cached == true, "second call is served from the cache", ("%s %s"):format(tostring(i1.cached), tostring(i2.cached)))
T.ok(same_state(c1, ref) and same_state(c2, ref), "cached state = freshly prepared state, bitwise")
T.ok(i1.path == i2.path and io.open(i2.path .. ".key") ~= nil, "checkpoint and key file in the cache directory")
local variants = {
  { radius = 6.5 }, { seed = 5 }, { age = 200 }, { phi = 0.71 }, { polydispersity = 0.09 },
  { type = A:with{ eta_spread = 0.2 } }, { type = A:with{ mu = 0.05 } }, { dt = 5 },
}
for _, v in ipairs(variants) do
  local p = { n = 60, phi = 0.7, radius = 6, polydispersity = 0.1, type = A, seed = 4, age = 300, cache = dir }
  local name = next(v)
  p[name] = v[name]
  local _, iv = tsim.prepare(p)
  T.ok(iv.cached == false and iv.path ~= i1.path, "a changed '" .. name .. "' is not served the cached state")
end
-- a damaged key file is a miss, not a wrong state
local f = io.open(i1.path .. ".key", "w"); f:write("something else"); f:close()
local _, i3 = tsim.prepare{ n = 60, phi = 0.7, radius = 6, polydispersity = 0.1, type = A, seed = 4, age = 300, cache = dir }
T.ok(i3.cached == false, "a key that does not match is a miss")

-- 3. defaults: the default cell type and the default tissue (R̄ = 8.5 µm, φ = 0.77)
local d = tsim.prepare{ n = 50, age = 0 }
local dr = tsim.tissue{ n = 50 }
dr:relax()
T.ok(same_state(d, dr), "defaults: tsim.tissue{n}'s defaults, age 0 = relax only")

-- 4. bad input names the field
T.raises(function() tsim.prepare{ phi = 0.7 } end, { "tsim.prepare", "'n'" }, "n is required")
T.raises(function() tsim.prepare{ n = 10, age = -1 } end, { "tsim.prepare", "'age'", ">= 0" }, "negative age refused")
T.raises(function() tsim.prepare{ n = 10, type = 3 } end, { "tsim.prepare", "'type'", "CellType" }, "type must be a CellType")
T.raises(function() tsim.prepare{ n = 10, cache = 3 } end, { "tsim.prepare", "'cache'" }, "cache must be a directory")
T.raises(function() tsim.prepare{ n = 10, agee = 5 } end, { "unknown field 'agee'", "did you mean 'age'" }, "unknown field refused")

os.execute("rm -rf '" .. dir .. "'")
T.done()
