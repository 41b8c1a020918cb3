-- lbind: the classes of the binding (tsimL_class): methods through __index, and for a
-- class that owns a resource __gc = __close, idempotent, with a clear error on use
-- after closing.
local T = require "check"
local reg = debug.getregistry()

for _, name in ipairs{ "tsim.Tissue", "tsim.Geometry", "tsim.H5File", "tsim.H5Reader" } do
  local mt = reg[name]
  T.ok(mt and mt.__gc and mt.__gc == mt.__close, name .. ": __gc is __close")
end
for _, name in ipairs{ "tsim.Tissue", "tsim.H5File", "tsim.H5Reader" } do
  T.ok(type(reg[name].__index) == "table" and reg[name].__name == name, name .. ": a method table and a dotted name")
end

-- a tissue: <close>, then closing again (the collector does) is harmless
local kept
do
  local t <close> = tsim.tissue{ n = 10, phi = 0.5, seed = 1 }
  kept = t
  T.ok(#t:positions() == 10 and #t:radii() == 10 and #t:species() == 10, "per-cell arrays of an open tissue")
end
T.ok(pcall(getmetatable(kept).__gc, kept), "closing a closed tissue again is a no-op")
local ok, m = pcall(function() return kept:positions() end)
T.ok(not ok and tostring(m):find("closed", 1, true), "a closed tissue says so", tostring(m))

-- a geometry: the same
local g
do
  local s <close> = tsim.geometry.sphere{ radius = 2 }
  g = s
end
T.ok(pcall(getmetatable(g).__gc, g), "closing a closed geometry again is a no-op")
local t = tsim.tissue{ n = 10, phi = 0.5, seed = 1 }
ok, m = pcall(function() return t:select(g) end)
T.ok(not ok and tostring(m):find("tissue:select: argument 2 is a closed geometry", 1, true), "a closed geometry says so", tostring(m))
T.ok(#t:select(tsim.geometry.all()) == 10, "an open geometry selects")
local a = tsim.geometry.slab{ axis = "x", from = 0, to = 1e-9 }
local u = a + tsim.geometry.all()
getmetatable(a).__close(a)
T.ok(#t:select(u) == 10, "a union outlives closing its part (it holds its own reference)")

-- H5 files: close twice, then a clear error
local path = os.tmpname()
local f = tsim.h5.create{ path = path, overwrite = true }
f:close{ complete = true }
T.ok(f:close() == true and not f:isopen(), "closing an H5 file twice")
ok, m = pcall(function() f:flush() end)
T.ok(not ok and tostring(m):find("tsim.H5File:flush: file '" .. path .. "' is closed", 1, true), "a closed H5 file says so", tostring(m))
local r = tsim.h5.open(path)
getmetatable(r).__close(r)
T.ok(r:close() == true, "closing a reader after __close")
os.remove(path)
T.done()
