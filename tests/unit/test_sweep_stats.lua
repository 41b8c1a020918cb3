-- tsim.sweep_stats alone: task seeds against splitmix64's reference outputs, the
-- check of results, flattening, and mean / standard error against values worked
-- out by hand.
local T = require "check"
local S = require "tsim.sweep_stats"

-- splitmix64 seeded with 0: its first outputs (the reference vectors of the
-- generator, Steele, Lea & Flood 2014), shifted right by 12
T.ok(S.task_seed(0, 1) == 0xE220A8397B1DCDAF >> 12 and S.task_seed(0, 2) == 0x6E789E6AA1B965F4 >> 12
     and S.task_seed(0, 3) == 0x06C45D188009454F >> 12, "task_seed(0, k), k = 1..3: splitmix64 outputs >> 12")
T.ok(S.task_seed(0, 1) == tsim.task_seed(0, 1), "tsim.task_seed is sweep_stats.task_seed")

-- mean and standard error: {1, 2, 3, 4}: mean 2.5, sum of squares 5, s^2 = 5/3,
-- se = sqrt(5/3/4)
local m, se = S.mean_se{ 1, 2, 3, 4 }
T.ok(m == 2.5, "mean of 1..4 is 2.5", m)
T.close(se, math.sqrt(5 / 12), 1e-15, "se of 1..4 is sqrt(5/12)")
m, se = S.mean_se{ 7 }
T.ok(m == 7 and se ~= se, "one value: mean 7, se NaN (one replica says nothing of the spread)")
m, se = S.mean_se{ 1e16, 1, -1e16 }
T.ok(m == 1 / 3 * (1e16 + 1 - 1e16), "summed in replica order", m)

-- a point's statistics: scalars, nested fields, arrays of unequal length
local st = S.point_stats{
  { a = 1, c = { 1, 2, 3 }, g = { h = 2 } },
  { a = 3, c = { 3, 4 }, g = { h = 4 } },
}
T.ok(st.mean.a == 2 and st.se.a == 1 and st.count.a == 2, "scalar: mean 2, se sqrt(((1-2)^2+(3-2)^2)/1/2) = 1",
     st.mean.a .. " " .. st.se.a)
T.ok(st.mean.g.h == 3 and st.se.g.h == 1 and st.fields["g/h"].kind == "scalar", "nested field g/h: mean 3, se 1")
T.ok(#st.mean.c == 2 and st.mean.c[1] == 2 and st.mean.c[2] == 3 and st.se.c[1] == 1 and st.se.c[2] == 1,
     "arrays: column-wise over the shortest length (mean {2, 3}, se {1, 1})")
T.ok(st.truncated.c and st.truncated.c.shortest == 2 and st.truncated.c.longest == 3 and #st.notes == 1
     and st.notes[1]:find("lengths 2..3", 1, true), "unequal lengths are reported", st.notes[1])
local mixed = S.point_stats{ { x = 1 }, { x = { 1, 2 } } }
T.ok(mixed.mean.x == nil and mixed.notes[1]:find("number in some replicas and an array in others", 1, true),
     "a field that is a number here and an array there: no statistics, a note")

-- results
T.ok(S.check_result{ a = 1, b = { 1, 2 }, g = { h = 3, [2] = 4 } } == nil, "a good result passes")
T.ok(S.check_result(nil):find("returned nothing", 1, true), "nothing returned")
T.ok(S.check_result(3):find("returned a number", 1, true), "a number returned")
T.ok(S.check_result{ 1, 2 }:find("returned an array", 1, true), "an array returned")
T.ok(S.check_result{ x = 0 / 0 }:find("field 'x' is not finite", 1, true), "NaN field")
T.ok(S.check_result{ c = { 1, math.huge } }:find("field 'c'[2] is not finite", 1, true), "inf in an array")
T.ok(S.check_result{ g = { s = "no" } }:find("field 'g/s' is a string", 1, true), "a string field, with its path")
T.ok(S.check_result{ ["a b"] = 1 }:find("has a key 'a b'", 1, true), "a key that is no name")

-- flatten: paths and keys
local fl = S.flatten({ a = 1, g = { h = { 1, 2 }, k = { l = 5 } } }, {}, {}, "")
T.ok(fl.a.value == 1 and fl["g/h"].value[2] == 2 and fl["g/k/l"].value == 5 and fl["g/k/l"].keys[3] == "l"
     and fl.g == nil, "flatten: a, g/h (array), g/k/l")
T.ok(S.classify{ 1, 2 } == "array" and S.classify{} == "array" and S.classify{ 1, x = 2 } == "group"
     and S.classify{ 1, "a" } == "group", "classify: arrays of numbers vs groups")

T.done()
