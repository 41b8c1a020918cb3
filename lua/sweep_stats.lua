-- tsim.sweep_stats — seeds and result statistics of sweeps and ensembles
-- (docs/sweeps.md): the task seeds, the check of a run's result, flattening a
-- result into fields, and the mean and standard error of each field over the
-- replicas of a point.  Pure functions: no files, no processes.
local U = require "tsim.sweep_util"
local name_ok, copy, sorted_keys = U.name_ok, U.copy, U.sorted_keys

-- ------------------------------------------------------------------ seeds
local GOLDEN = 0x9E3779B97F4A7C15 -- wraps to a 64-bit integer (Lua 5.4 hex literals)
local function mix64(z)
  z = (z ~ (z >> 30)) * 0xBF58476D1CE4E5B9
  z = (z ~ (z >> 27)) * 0x94D049BB133111EB
  return z ~ (z >> 31)
end
--- tsim.task_seed(seed, k): splitmix64 output k (state = seed + k * 0x9E3779B97F4A7C15,
-- mixed), shifted right by 12: an integer in [0, 2^52).
local function task_seed(seed, k)
  return mix64(seed + k * GOLDEN) >> 12
end

-- ------------------------------------------------------------------ results
-- A result is a table of numbers, arrays of numbers, and nested tables of those.
-- check_result returns nil if fine, else the reason.
local function classify(t)
  -- "array" (all values numbers at keys 1..n, or empty) or "group"
  local n = #t
  local count = 0
  for k, v in pairs(t) do
    count = count + 1
    if not (math.type(k) == "integer" and k >= 1 and k <= n and type(v) == "number") then return "group" end
  end
  if count ~= n then return "group" end
  return "array"
end

local function check_value(v, path, depth)
  local tv = type(v)
  if tv == "number" then
    if v ~= v or v == math.huge or v == -math.huge then
      return ("field '%s' is not finite (%s)"):format(path, tostring(v))
    end
    return nil
  end
  if tv ~= "table" then
    return ("field '%s' is a %s (a result holds numbers, arrays of numbers and tables of those)"):format(path, tv)
  end
  if depth > 16 then return ("field '%s' is nested too deeply"):format(path) end
  if classify(v) == "array" then
    for i = 1, #v do
      local x = v[i]
      if x ~= x or x == math.huge or x == -math.huge then
        return ("field '%s'[%d] is not finite (%s)"):format(path, i, tostring(x))
      end
    end
    return nil
  end
  for k, x in pairs(v) do
    local kp
    if math.type(k) == "integer" and k >= 1 then kp = tostring(k)
    elseif name_ok(k) then kp = k
    else
      return ("field '%s' has a key %s (keys are names of [A-Za-z0-9_.+-] or positive integers)"):format(
        path, type(k) == "string" and ("'" .. k .. "'") or tostring(k))
    end
    local err = check_value(x, path == "" and kp or (path .. "/" .. kp), depth + 1)
    if err then return err end
  end
  return nil
end

local function check_result(r)
  if type(r) ~= "table" then
    return ("run returned %s; it must return a table of numbers and arrays of numbers"):format(
      r == nil and "nothing" or ("a " .. type(r)))
  end
  if next(r) ~= nil and classify(r) == "array" then
    return "run returned an array; return a table of named fields, e.g. { curve = {...} }"
  end
  local err = check_value(r, "", 0)
  return err and ("result " .. err) or nil
end

-- Flatten a result into fields[path] = { keys = {...}, value = number | array }.
local function flatten(r, out, keys, prefix)
  for k, v in pairs(r) do
    local kk = copy(keys)
    kk[#kk + 1] = k
    local path = prefix == "" and tostring(k) or (prefix .. "/" .. tostring(k))
    if type(v) == "table" and classify(v) == "group" then
      flatten(v, out, kk, path)
    else
      out[path] = { keys = kk, value = v }
    end
  end
  return out
end

local function set_nested(t, keys, v)
  for i = 1, #keys - 1 do
    local k = keys[i]
    if t[k] == nil then t[k] = {} end
    t = t[k]
  end
  t[keys[#keys]] = v
end

-- Mean and standard error (std with n - 1, over sqrt(n)), summing in replica order.
-- One replica says nothing of the spread: se = NaN, never 0 by construction (the
-- sweep's file leaves such an se out; a programme with the run's own errors, e.g.
-- tsim.rheometer, puts those in its place).
local function mean_se(xs)
  local n = #xs
  local s = 0
  for i = 1, n do s = s + xs[i] end
  local m = s / n
  if n < 2 then return m, 0 / 0 end
  local q = 0
  for i = 1, n do local d = xs[i] - m; q = q + d * d end
  return m, math.sqrt(q / (n - 1) / n)
end

-- Statistics of one point from its successful results (replica order).
local function point_stats(results)
  local flats = {}
  for i, r in ipairs(results) do flats[i] = flatten(r, {}, {}, "") end
  local paths = {}
  for _, fl in ipairs(flats) do for path, f in pairs(fl) do paths[path] = paths[path] or f.keys end end
  local st = { mean = {}, se = {}, count = {}, fields = {}, truncated = {}, notes = {} }
  for _, path in ipairs(sorted_keys(paths)) do
    local vals, nnum, ntab = {}, 0, 0
    for _, fl in ipairs(flats) do
      local f = fl[path]
      if f then
        vals[#vals + 1] = f.value
        if type(f.value) == "number" then nnum = nnum + 1 else ntab = ntab + 1 end
      end
    end
    local keys = paths[path]
    if nnum > 0 and ntab > 0 then
      st.notes[#st.notes + 1] = ("field '%s' is a number in some replicas and an array in others: no statistics"):format(path)
    elseif nnum > 0 then
      local m, se = mean_se(vals)
      st.fields[path] = { kind = "scalar", mean = m, se = se, n = #vals, keys = keys }
      set_nested(st.mean, keys, m)
      set_nested(st.se, keys, se)
      set_nested(st.count, keys, #vals)
    else
      local short, long = math.huge, 0
      for _, a in ipairs(vals) do short = math.min(short, #a); long = math.max(long, #a) end
      local ma, sa = {}, {}
      local col = {}
      for j = 1, short do
        for i, a in ipairs(vals) do col[i] = a[j] end
        ma[j], sa[j] = mean_se(col)
      end
      st.fields[path] = { kind = "array", mean = ma, se = sa, n = #vals, keys = keys, length = short,
                          longest = long }
      if short ~= long then
        st.truncated[path] = { shortest = short, longest = long }
        st.notes[#st.notes + 1] = ("field '%s': arrays of lengths %d..%d, statistics over the first %d entries"):format(
          path, short, long, short)
      end
      set_nested(st.mean, keys, ma)
      set_nested(st.se, keys, sa)
      set_nested(st.count, keys, #vals)
    end
  end
  return st
end

return {
  task_seed = task_seed,
  classify = classify,
  check_result = check_result,
  flatten = flatten,
  set_nested = set_nested,
  mean_se = mean_se,
  point_stats = point_stats,
}
