-- tsim.sweep_grid alone: the points of a grid (order), explicit lists, the task
-- numbering k = (point - 1) * replicas + replica, the signature round trip, and
-- errors that name the caller's line.
local T = require "check"
local G = require "tsim.sweep_grid"
local S = require "tsim.sweep_stats"

local names, points, grid = G.grid_points("f", { b = { 1, 2 }, a = { "x", "y", "z" } })
T.ok(#names == 2 and names[1] == "a" and names[2] == "b", "names sorted")
local want = { { "x", 1 }, { "x", 2 }, { "y", 1 }, { "y", 2 }, { "z", 1 }, { "z", 2 } }
local same = #points == 6
for i, w in ipairs(want) do
  if not points[i] or points[i].a ~= w[1] or points[i].b ~= w[2] then same = false end
end
T.ok(same, "cartesian product, the first name varying slowest")
T.ok(#grid.a == 3 and grid.b[2] == 2, "the grid's axes")
local _, one = G.grid_points("f", { phi = 0.7 })
T.ok(#one == 1 and one[1].phi == 0.7, "a single value is a one-value axis")

local ctx = G.make_ctx("sweep", 7, 3, names, points, grid)
T.ok(ctx.ntasks == 18 and ctx.width == 2, "6 points x 3 replicas = 18 tasks, 2 digits")
local ok = true
for k = 1, 18 do
  local t = G.task_of(ctx, k)
  local p, r = math.floor((k - 1) / 3) + 1, (k - 1) % 3 + 1
  if t.point ~= p or t.replica ~= r or t.seed ~= S.task_seed(7, k) or t.params ~= points[p] or t.index ~= k then
    ok = false
  end
end
T.ok(ok, "task k: point (k-1)//replicas + 1, replica (k-1)%replicas + 1, seed task_seed(seed, k)")
local t4 = G.task_of(ctx, 4)
T.ok(t4.point == 2 and t4.replica == 1 and points[2].a == "x" and points[2].b == 2, "task 4 is point 2 (a = x, b = 2), replica 1")

local back = G.ctx_from_signature(ctx.signature, "test")
T.ok(back.ntasks == 18 and back.seed == 7 and back.points[6].a == "z" and back.grid.a[3] == "z"
     and back.signature == ctx.signature, "a context rebuilt from its signature is the same")

local en = G.make_ctx("ensemble", 1, 4, {}, { {} }, nil)
T.ok(en.ntasks == 4 and G.task_of(en, 4).replica == 4, "an ensemble: one point, replicas tasks")

local ln, lp = G.explicit_points("f", { { mu = 1, phi = 0.7 }, { phi = 0.8, mu = 2 } })
T.ok(#ln == 2 and ln[1] == "mu" and lp[2].phi == 0.8, "explicit points: names sorted, points copied")

-- errors name this file and line (not lua/sweep_grid.lua)
local function err_of(f, ...)
  local okk, e = pcall(f, ...)
  return not okk and tostring(e) or ""
end
local line = debug.getinfo(1, "l").currentline + 1
local e = err_of(function() local r = G.grid_points("tsim.sweep", { a = {} }); return r end)
T.ok(e:find("^tests/unit/test_sweep_grid%.lua:" .. line .. ": tsim%.sweep: parameter 'a' has no values"),
     "an empty axis: the error names the caller's file and line", e)
e = err_of(function() return G.explicit_points("tsim.sweep", { { a = 1 }, { b = 2 } }) end)
T.ok(e:find("test_sweep_grid.lua:", 1, true) and e:find("points[1] lacks parameter 'b'", 1, true),
     "a point without every parameter", e)
e = err_of(function() return G.grid_points("tsim.sweep", { a = { 0 / 0 } }) end)
T.ok(e:find("value 1 is not finite", 1, true), "a NaN value", e)
e = err_of(function() return G.grid_points("tsim.sweep", { ["bad name"] = { 1 } }) end)
T.ok(e:find("parameter name 'bad name'", 1, true), "a bad name", e)
e = err_of(G.ctx_from_signature, "return 1", "x.journal")
T.ok(e:find("'x.journal' does not hold a tsim sweep signature", 1, true), "a bad signature", e)

-- the slice options of the command line (tsim._take_args, lua/sweep.lua): what
-- `tsim script.lua ... --task I --tasks N` hands to the script
local function take(list)
  tsim.slice = nil
  local a = { [0] = "s.lua" }
  for i, x in ipairs(list) do a[i] = x end
  local ok, err = pcall(tsim._take_args, a)
  local sl = tsim.slice
  tsim.slice = nil
  return ok, ok and a or err, sl
end
local ok, a, sl = take{ "a", "--task", "2", "--tasks", "3", "b" }
T.ok(ok and #a == 2 and a[1] == "a" and a[2] == "b" and a[0] == "s.lua" and sl.task == 2 and sl.tasks == 3,
     "--task 2 --tasks 3 among the arguments: taken out, tsim.slice = {task = 2, tasks = 3}")
ok, a, sl = take{ "--tasks=4", "x", "--task=4" }
T.ok(ok and #a == 1 and a[1] == "x" and sl.task == 4 and sl.tasks == 4, "--task=I and --tasks=N")
ok, a, sl = take{ "x", "--taskz", "1" }
T.ok(ok and #a == 3 and sl == nil, "no slice options: arguments unchanged, no tsim.slice")
local errors = {
  { { "--task", "0", "--tasks", "2" }, "--task needs a whole number >= 1, got '0'" },
  { { "--task", "2.5", "--tasks", "3" }, "--task needs a whole number >= 1, got '2.5'" },
  { { "--task", "1", "--tasks", "x" }, "--tasks needs a whole number >= 1, got 'x'" },
  { { "--tasks" }, "--tasks needs a whole number >= 1, got ''" },
  { { "--task", "3", "--tasks", "2" }, "give --task I and --tasks N together, with 1 <= I <= N" },
  { { "--task", "1" }, "give --task I and --tasks N together, with 1 <= I <= N" },
}
for _, c in ipairs(errors) do
  local okk, msg = take(c[1])
  T.ok(not okk and msg == c[2], ("%s: %s"):format(table.concat(c[1], " "), c[2]), tostring(msg))
end

T.done()
