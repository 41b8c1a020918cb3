-- tsim.repl alone: how the prompt prints values (against strings written out by
-- hand) and its message handler; tsim.help's index of the docs.
local T = require "check"
local R = require "tsim.repl"
local F = R.format

T.ok(F({ 1, 2, 3 }) == "{1, 2, 3}", "an array", F({ 1, 2, 3 }))
T.ok(F({ b = 2, a = 1.5 }) == "{a = 1.5, b = 2}", "fields in sorted order", F({ b = 2, a = 1.5 }))
T.ok(F({ 1, 2, x = 3 }) == "{1, 2, x = 3}", "array part first, then fields")
T.ok(F({ ["a b"] = 1, [2.5] = true }) == '{[2.5] = true, ["a b"] = 1}', "keys that are no names", F({ ["a b"] = 1, [2.5] = true }))
T.ok(F({ s = "x\ny" }) == '{s = "x\\ny"}' and F("x\ny") == "x\ny", "strings quoted inside tables, raw alone")
T.ok(F({}) == "{}" and F(nil) == "nil" and F(true) == "true", "empty table, nil, boolean")
T.ok(F({ yz = 6, xx = 1, yy = 2, zz = 3, xy = 4, xz = 5 }) == "{xx = 1, yy = 2, zz = 3, xy = 4, xz = 5, yz = 6}",
     "a stress tensor in the order xx yy zz xy xz yz")
T.ok(F({ 0.1234567891 }) == "{0.123457}" and F(0.1234567891) == "0.1234567891",
     "floats: 6 digits inside a table, all alone")
T.ok(F({ 0 / 0, math.huge, -math.huge, 3 }) == "{nan, inf, -inf, 3}", "nan and inf")
local a20 = {}
for i = 1, 20 do a20[i] = i end
T.ok(F(a20) == "{1, 2, 3, 4, 5, 6, 7, 8, … (20 items) …, 20}", "a long array: the first 8, the count, the last", F(a20))
local a9 = { 1, 2, 3, 4, 5, 6, 7, 8, 9 }
T.ok(F(a9) == "{1, 2, 3, 4, 5, 6, 7, 8, 9}", "9 items: all of them")
T.ok(F({ a = { b = { c = { d = 1 } } } }) == "{a = {b = {c = {… 1 field}}}}", "nested to depth 3",
     F({ a = { b = { c = { d = 1 } } } }))
T.ok(F({ a = { b = { 1, 2 } } }, { depth = 2 }) == "{a = {b = {… 2 items}}}", "depth is an option")
local cyc = {}
cyc.self = cyc
T.ok(F(cyc) == "{self = <cycle>}", "a cycle")
T.ok(F({ f = print }) == "{f = <function>}", "functions")
local wide = {}
for i = 1, 30 do wide["field" .. i] = i end
local wt = F(wide)
T.ok(wt:sub(1, 4) == "{\n  " and wt:sub(-2) == "\n}" and select(2, wt:gsub("\n", "")) == 31,
     "a table wider than 100 columns: one field per line", wt)
local obj = setmetatable({}, { __tostring = function() return "custom" end })
T.ok(F(obj) == "custom" and F({ obj }) == "{custom}", "__tostring is used")

-- a t:shear result: a summary line, then the table
local run = { strain = { 0, 0.25, 0.5 }, stress = { 0, 2, 1 }, sigma = { {}, {}, {} },
              peak = { stress = 2, strain = 0.25, index = 2 }, wall = 1.5 }
local rt = F(run)
T.ok(rt:find("^%-%- shear run: 3 samples, strain 0 … 0.5, peak −σxy = 2 Pa at strain 0.25, 1.5 s\n{"),
     "a shear result: its summary line", rt)
-- a real one, and a tissue
local t = tsim.tissue{ n = 20, seed = 3 }
T.ok(F(t) == tostring(t) and F(t):find("tissue: 20 cells", 1, true), "a tissue prints as tostring")
local s = F(t:stress())
T.ok(s:find("^{xx = %S+, yy = %S+, zz = %S+, xy = %S+, xz = %S+, yz = %S+}$"), "t:stress() prints in order", s)
local r = t:shear{ rate = 1e-3, strain = 0.04, every = 0.02, progress = false }
T.ok(F(r):find("^%-%- shear run: 3 samples, strain 0 … 0.04"), "a real t:shear result", F(r):sub(1, 120))

-- the message handler
local function handled(f, ...) return select(2, xpcall(f, R.message, ...)) end
local line = debug.getinfo(1, "l").currentline + 1
local m = handled(function() error("boom") end)
T.ok(m == "tests/unit/test_repl.lua:" .. line .. ": boom", "an error of the user's code is kept as it is", m)
T.ok(handled(function() error("bare", 0) end) == "bare", "... also without a position")
T.ok(handled(error, {}) == "(error object is a table value)", "a non-string error object")
line = debug.getinfo(1, "l").currentline + 1
m = handled(function() local o = tsim.options.check("f", { x = 1 }, {}); return o end)
T.ok(m:find("^tests/unit/test_repl%.lua:" .. line .. ": f: unknown field 'x'") and not m:find("lua/options", 1, true)
     and not m:find("traceback", 1, true), "an error raised in the Lua layer: the user's line, no traceback", m)
m = handled(function() return tsim.options.check("f", { x = 1 }, {}) end) -- a tail call: no frame of the caller left
T.ok(m:find("^tests/unit/test_repl%.lua:%d+: f: unknown field 'x'") or m:find("^stdin:1: f: unknown field 'x'"),
     "... also through a tail call", m)

-- help
local H = require "tsim.help"
local keys = {}
for _, k in ipairs(H.keys()) do keys[k] = true end
T.ok(keys["tsim.tissue"] and keys["t:shear"] and keys["tsim.sweep"] and keys["tsim.analysis.d2min"]
     and keys["tsim.fit.herschel_bulkley"] and keys["tsim.geometry.slab"] and keys["t:relax"],
     "help's index has the calls of docs/api.md, analysis.md and sweeps.md")
local ht, found = H.text("shear")
T.ok(found and ht:find("^t:shear{ rate, strain") and ht:find("Simple shear at constant rate", 1, true)
     and not ht:find("`", 1, true), "help 'shear': t:shear's section, as plain text", ht:sub(1, 200))
ht = H.text(tsim.tissue)
T.ok(ht:find("^tsim.tissue{ n, phi") and ht:find("packing fraction", 1, true)
     and ht:find("tsim.tissue{ box, cells", 1, true), "help(tsim.tissue): both forms, the field table", ht:sub(1, 200))
ht = H.text(t.relax)
T.ok(ht:find("^t:relax{ method") and ht:find("FIRE", 1, true), "help(t.relax): its section (docs/api.md)", ht)
ht = H.text()
T.ok(ht:find("Tissues (docs/api.md)", 1, true) and ht:find("t:shear", 1, true) and ht:find("tsim.merge", 1, true),
     "help(): the API by section", ht:sub(1, 300))
ht, found = H.text("no_such_call")
T.ok(not found and ht:find("no documentation for 'no_such_call'", 1, true), "an unknown name says so")
T.done()
