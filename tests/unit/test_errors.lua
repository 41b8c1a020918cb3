-- test_errors — errors a user meets: "did you mean" for a method of every class of the
-- binding (tsimL_class), errors that name the user's own call and field, NaN written
-- "nan" (printf's "-nan" has a sign a NaN does not have).
local T = require "check"
local dir = T.tmpdir()
local t = tsim.tissue{ n = 30, phi = 0.6 }
T.raises(function() t:sheer{ rate = 1e-4, strain = 0.1 } end, { "test_errors.lua:", "tsim.Tissue", "no method 'sheer'", "did you mean 'shear'?" },
         "t:sheer -> did you mean 'shear', at the user's line")
T.raises(function() t:qqqqzzzz() end, { "no method 'qqqqzzzz'", "methods: ", "shear" }, "a name near no method lists the methods")
T.ok(t.shear ~= nil and t.n ~= nil, "existing methods are found as before")
local f = tsim.h5.create(dir .. "/a.h5")
T.raises(function() f:fram{} end, { "tsim.H5File", "no method 'fram'", "did you mean 'frame'?" }, "an H5 file's methods: did you mean")
f:close()
local rd = tsim.h5.open(dir .. "/a.h5")
T.raises(function() rd:infos() end, { "no method 'infos'", "did you mean 'info'?" }, "an H5 reader's methods: did you mean")
rd:close()

T.raises(function() t:shear{ rate = 1e-4, strain = 0.01, dt = 1e-300 } end,
         { "tissue:shear: dt = 1e-300 s is below", "at most 1e12 steps" }, "a dt too small names t:shear and dt, not tissue:advance")
T.raises(function() t:age{ time = 10, dt = 1e-299 } end, { "tissue:age: dt = 1e-299 s is below" }, "... and t:age")
T.raises(function() t:shear{ rate = 0 / 0, strain = 0.1 } end, { "got nan" }, "a NaN option prints as nan")
local ok, msg = pcall(function() t:shear{ rate = 0 / 0, strain = 0.1 } end)
T.ok(not ok and not msg:find("-nan", 1, true), "... never -nan", msg)
ok, msg = pcall(function() t:set_strain(-(0 / 0)) end)
T.ok(not ok and msg:find("got nan", 1, true) and not msg:find("-nan", 1, true), "a NaN refused by the core prints as nan", msg)
T.raises(function() tsim.geometry.slab{ axis = "w", from = 0, to = 1 } end, { "tsim.geometry.slab", "axis" }, "geometry: a bad axis is refused in Lua")
local repl = require "tsim.repl"
T.ok(repl.format(0 / 0) == "nan" and repl.format({ -(0 / 0) }):find("nan", 1, true) and not repl.format({ 0 / 0 }):find("-nan", 1, true),
     "the REPL shows NaN as nan", repl.format(0 / 0))
os.execute("rm -rf " .. T.q(dir))
T.done()
