-- options: one rule for option tables, in C (the getters of the C functions) and in
-- the Lua layer (tsim.options.check, lua/options.lua): the same bad field gives the
-- same message from a C-bound call and from a Lua-layer call.  The expected texts
-- are written out here, not taken from either side.
local T = require "check"
local options = tsim.options

local function message(f, ...)
  local ok, m = pcall(f, ...)
  if ok then return nil end
  return (tostring(m):gsub("^[^:]*:%d+: ", "")) -- drop "file:line: "
end

-- t:relax's options, as a Lua spec: the same names and ranges as in l_tissue.c
local relax_spec = {
  max_iter = { kind = "integer", min = 0, max = 1000000000 },
  ftol = { kind = "number", min = 0 },
  max_step = { kind = "number", min = 0, min_open = true },
  method = { kind = "string", choices = { "fire", "cg", "fire1" } },
  dt = { kind = "number", min = 0 },
  guess = { kind = "string" },
  guess_scale = { kind = "number" },
  moved = { kind = "boolean" },
}
local t = tsim.tissue{ n = 20, phi = 0.5, seed = 1 }
local cases = {
  { { max_ite = 10 }, "tissue:relax: unknown field 'max_ite' (did you mean 'max_iter'?); valid fields: dt, ftol, guess, guess_scale, max_iter, max_step, method, moved", "a misspelt field" },
  { { ftol = "small" }, "tissue:relax: field 'ftol' must be a number >= 0, got string", "a wrong type" },
  { { max_step = 0 }, "tissue:relax: field 'max_step' must be > 0, got 0", "out of range (open bound)" },
  { { max_iter = -1 }, "tissue:relax: field 'max_iter' must be an integer in [0, 1000000000], got -1", "an integer out of range" },
  { { max_iter = 2.5 }, "tissue:relax: field 'max_iter' must be an integer in [0, 1000000000], got 2.5", "not an integer" },
  { { ftol = 0 / 0 }, nil, "NaN" },
  { { [1] = 1 }, "tissue:relax: options table has a non-string key (only named fields are accepted)", "a non-string key" },
}
for _, c in ipairs(cases) do
  local from_c = message(t.relax, t, c[1])
  local from_lua = message(options.check, "tissue:relax", c[1], relax_spec)
  if c[2] then T.ok(from_c == c[2], "C: " .. c[3], from_c) end
  T.ok(from_c ~= nil and from_c == from_lua, "C and Lua give the same message: " .. c[3],
       ("C: %s | Lua: %s"):format(tostring(from_c), tostring(from_lua)))
end
T.ok((message(t.relax, t, { ftol = 0 / 0 }) or ""):find("field 'ftol' must be >= 0 and finite, got", 1, true),
     "NaN: the range and 'finite' are named")

-- the same field of a C function (t:advance) and of a Lua-layer one (t:age, t:shear)
local same = {
  { { integrator = "rk4" }, "field 'integrator' must be one of \"euler\", \"heun\", \"adaptive\", got \"rk4\"" },
  { { stability = 1 }, "field 'stability' must be a string, got number" },
  { { noise = 1 }, "field 'noise' must be a boolean, got number" },
}
for _, c in ipairs(same) do
  local a = { steps = 1 }
  local b = { time = 1 }
  for k, v in pairs(c[1]) do a[k], b[k] = v, v end
  T.ok(message(t.advance, t, a) == "tissue:advance: " .. c[2], "t:advance: " .. c[2], message(t.advance, t, a))
  T.ok(message(t.age, t, b) == "tissue:age: " .. c[2], "t:age: " .. c[2], message(t.age, t, b))
end

-- Lua specs: units follow the range; integers are named as such
T.ok(message(t.age, t, { time = 1, dt = -1 }) == "tissue:age: field 'dt' must be > 0 (s), got -1", "unit after the range",
     message(t.age, t, { time = 1, dt = -1 }))
T.ok(message(t.shear, t, { rate = 1e4, strain = 1 }) == "tissue:shear: field 'rate' must be in (0, 1000] (1/s), got 10000",
     "bounds and values printed as numbers (1000, not 1000.0)", message(t.shear, t, { rate = 1e4, strain = 1 }))
T.ok(message(t.shear, t, { strain = 1 }) == "tissue:shear: field 'rate' is required (a number in (0, 1000] (1/s))",
     "a required field names its kind, range and unit")
T.ok(message(t.age, t, { time = 1, frames = 1.5 }) == "tissue:age: field 'frames' must be an integer >= 1, got 1.5",
     "an integer field", message(t.age, t, { time = 1, frames = 1.5 }))

-- the nearest name: ties go to the first in alphabetical order, in C and Lua alike
local tie = { ab = { kind = "number" }, ac = { kind = "number" }, zz = { kind = "number" } }
T.ok(message(options.check, "f", { a = 1 }, tie) == "f: unknown field 'a' (did you mean 'ab'?); valid fields: ab, ac, zz",
     "a tie between near names is broken alphabetically")
T.ok(message(options.check, "f", { qqqqq = 1 }, tie) == "f: unknown field 'qqqqq'; valid fields: ab, ac, zz",
     "no hint when nothing is near")

-- values: defaults filled in, integers as integers, nil options allowed, not a table refused
local o = options.check("f", { n = 2.0, s = "x" }, { n = { kind = "integer" }, d = { default = 5 }, s = { kind = "string" } })
T.ok(o.n == 2 and math.type(o.n) == "integer" and o.d == 5 and o.s == "x", "values and defaults")
local d = options.check("f", nil, { d = { kind = "number", default = 0.5 } })
T.ok(d.d == 0.5, "nil options: the defaults")
T.ok(message(options.check, "f", 5, {}) == "f: expected a table of options, got number", "options must be a table")

-- the error is raised at the line of the caller of the checking function (level 2)
local function api(opts) return options.check("api", opts, relax_spec) end
local line = debug.getinfo(1, "l").currentline + 1
local ok, m = pcall(api, { ftol = -1 })
T.ok(not ok and tostring(m):find(":" .. line .. ": api: field 'ftol'", 1, true), "the caller's line", tostring(m))
local ok2, m2 = pcall(function() t:relax{ ftol = -1 } end) local line2 = debug.getinfo(1, "l").currentline
T.ok(not ok2 and tostring(m2):find(":" .. line2 .. ": tissue:relax: field 'ftol'", 1, true), "C: the caller's line", tostring(m2))

-- the shared specs (lua/specs.lua): the integrator names are the engine's, t:age's
-- fields are a part of the run fields, and checking an output leaves the user's
-- math.random sequence alone
local specs = require "tsim.specs"
for _, name in ipairs(specs.integrators) do
  local ok3, m3 = pcall(function() return t:clone():advance{ steps = 1, dt = 10, integrator = name } end)
  T.ok(ok3, "specs.integrators: the engine runs '" .. name .. "'", tostring(m3))
end
local engine_names = message(function() t:clone():advance{ steps = 1, integrator = "no-such" } end) or ""
local listed = {}
for q in engine_names:gmatch('"([^"]+)"') do if q ~= "no-such" then listed[#listed + 1] = q end end
T.ok(table.concat(listed, ",") == table.concat(specs.integrators, ","),
  "specs.integrators is the engine's list (t:advance's message)", engine_names)
T.ok(message(function() t:age{ time = 10, integrator = "rk4" } end) ==
  'tissue:age: field \'integrator\' must be one of "euler", "heun", "adaptive", got "rk4"',
  "t:age: a bad integrator is refused at the call, with the allowed names")
T.ok(message(function() t:run(tsim.protocol.steady{ rate = 1e-3, strain = 0.01 }, { integrator = "rk4" }) end) ==
  'tissue:run: field \'integrator\' must be one of "euler", "heun", "adaptive", got "rk4"',
  "t:run: a bad integrator is refused at the call, with the allowed names")
T.ok(message(function() t:age{ time = 10, noise_grid = 10 } end) ==
  "tissue:age: unknown field 'noise_grid'; valid fields: author, dt, dump, dump_time, every, frames, integrator, " ..
  "log, noise, observe, output, overwrite, progress, stability, stability_limit, steps, thermo, time, tolerance, " ..
  "wrap, xyz",
  "t:age takes its part of the run fields only")
T.ok(message(function() t:age{ time = 10, dt = 0 } end) == "tissue:age: field 'dt' must be > 0 (s), got 0",
  "t:age: the shared dt spec")
T.ok(not pcall(specs.pick, specs.run_fields, { "dt", "no_such_field" }), "specs.pick: an unknown field is an error")
local merged = specs.with({ a = 1, b = 2 }, { b = 3 })
T.ok(merged.a == 1 and merged.b == 3, "specs.with: later specs win")
math.randomseed(7)
local want = { math.random(), math.random() }
math.randomseed(7)
local dir = T.tmpdir()
tsim.check_output(dir .. "/out.h5")
T.ok(math.random() == want[1] and math.random() == want[2], "tsim.check_output leaves math.random's sequence alone")
os.execute("rm -rf " .. T.q(dir))
T.done()
