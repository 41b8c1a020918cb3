-- tsim.sweep_grid — the task grid of a sweep (docs/sweeps.md): the points of a
-- parameter grid (cartesian product, the first name in sorted order varying
-- slowest) or of an explicit list, and the numbering of tasks
--   task k = (point - 1) * replicas + replica,  seed_k = task_seed(seed, k).
-- ctx (make_ctx) holds everything that defines a sweep and its signature, the
-- serialized form journals carry, from which merge rebuilds it.
local serialize = require "tsim.serialize"
local U = require "tsim.sweep_util"
local S = require "tsim.sweep_stats"
local name_ok, copy, sorted_keys, raise = U.name_ok, U.copy, U.sorted_keys, U.raise
local task_seed = S.task_seed

-- ctx: everything that defines the sweep (kind, seed, replicas, names, points, grid),
-- reconstructible from its signature (merge needs nothing else).
local function make_ctx(kind, seed, replicas, names, points, grid)
  local ctx = { kind = kind, seed = seed, replicas = replicas, names = names, points = points, grid = grid }
  ctx.signature = serialize.dump{ version = 1, kind = kind, seed = seed, replicas = replicas, names = names,
                                  points = points, grid = grid or false }
  ctx.ntasks = #points * replicas
  ctx.width = #tostring(math.max(ctx.ntasks, 1))
  return ctx
end

local function ctx_from_signature(sig, where)
  local ok, s = pcall(serialize.load, sig, "=" .. where)
  if not ok or type(s) ~= "table" or s.version ~= 1 then
    raise(("tsim.merge: '%s' does not hold a tsim sweep signature"):format(where))
  end
  return make_ctx(s.kind, s.seed, s.replicas, s.names, s.points, s.grid or nil)
end

local function task_of(ctx, k)
  local p = (k - 1) // ctx.replicas + 1
  local r = (k - 1) % ctx.replicas + 1
  return { index = k, point = p, replica = r, seed = task_seed(ctx.seed, k), params = ctx.points[p] }
end

local function grid_points(fn, params)
  if type(params) ~= "table" then raise(fn .. ": field 'params' must be a table { name = {values...} }") end
  local names = sorted_keys(params)
  for _, n in ipairs(names) do
    if not name_ok(n) then
      raise(("%s: parameter name '%s' must be 1..64 characters of [A-Za-z0-9_.+-]"):format(fn, tostring(n)))
    end
  end
  if #names == 0 then raise(fn .. ": field 'params' is empty (use tsim.ensemble for replicas only)") end
  local grid = {}
  for _, n in ipairs(names) do
    local v = params[n]
    if type(v) ~= "table" then v = { v } end
    if #v == 0 then raise(("%s: parameter '%s' has no values"):format(fn, n)) end
    for i = 1, #v do
      local x = v[i]
      local tx = type(x)
      if not (tx == "number" or tx == "string" or tx == "boolean") then
        raise(("%s: parameter '%s' value %d is a %s (numbers, strings or booleans)"):format(fn, n, i, tx))
      end
      if tx == "number" and (x ~= x or x == math.huge or x == -math.huge) then
        raise(("%s: parameter '%s' value %d is not finite"):format(fn, n, i))
      end
    end
    grid[n] = copy(v)
  end
  -- cartesian product, the first name (in sorted order) varying slowest
  local points = { {} }
  for _, n in ipairs(names) do
    local nxt = {}
    for _, base in ipairs(points) do
      for _, x in ipairs(grid[n]) do
        local q = copy(base)
        q[n] = x
        nxt[#nxt + 1] = q
      end
    end
    points = nxt
  end
  return names, points, grid
end

local function explicit_points(fn, pts)
  if type(pts) ~= "table" or #pts == 0 then raise(fn .. ": field 'points' must be a non-empty array of parameter tables") end
  local names, seen = {}, {}
  for i, p in ipairs(pts) do
    if type(p) ~= "table" then raise(("%s: points[%d] must be a table of parameters"):format(fn, i)) end
    for k, x in pairs(p) do
      if not name_ok(k) then raise(("%s: points[%d] has a bad parameter name '%s'"):format(fn, i, tostring(k))) end
      local tx = type(x)
      if not (tx == "number" or tx == "string" or tx == "boolean") then
        raise(("%s: points[%d].%s is a %s (numbers, strings or booleans)"):format(fn, i, k, tx))
      end
      if not seen[k] then seen[k] = true; names[#names + 1] = k end
    end
  end
  table.sort(names)
  for i, p in ipairs(pts) do
    for _, n in ipairs(names) do
      if p[n] == nil then raise(("%s: points[%d] lacks parameter '%s' (every point needs all of them)"):format(fn, i, n)) end
    end
  end
  local points = {}
  for i, p in ipairs(pts) do points[i] = copy(p) end
  return names, points
end

return {
  make_ctx = make_ctx,
  ctx_from_signature = ctx_from_signature,
  task_of = task_of,
  grid_points = grid_points,
  explicit_points = explicit_points,
}
