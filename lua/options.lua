-- tsim.options — checking option tables in the Lua layer, with the same error
-- style as the C binding: "<function>: field '<name>' must be ..., got ...".
local M = {}

local function distance(a, b)
  local la, lb = #a, #b
  if la > 40 or lb > 40 then return 99 end
  local prev = {}
  for j = 0, lb do prev[j] = j end
  for i = 1, la do
    local cur = { [0] = i }
    for j = 1, lb do
      local cost = (a:sub(i, i) == b:sub(j, j)) and 0 or 1
      cur[j] = math.min(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + cost)
    end
    prev = cur
  end
  return prev[lb]
end

-- level counts from the function that called check (2 = its caller)
local function fail(fn, msg, level)
  error(fn .. ": " .. msg, level + 2)
end

local function range_text(s)
  local lo, hi = s.min, s.max
  local lb = s.min_open and ">" or ">="
  local ub = s.max_open and "<" or "<="
  if lo and hi then
    return ("in %s%s, %s%s"):format(s.min_open and "(" or "[", tostring(lo), tostring(hi), s.max_open and ")" or "]")
  elseif lo then return lb .. " " .. tostring(lo)
  elseif hi then return ub .. " " .. tostring(hi)
  end
  return "a finite number"
end

-- check(fn, opts, spec) -> table of values with defaults filled in.
-- spec[field] = { kind = "number"|"integer"|"string"|"boolean"|"function"|"table"|"any",
--                 default = v, required = bool, min =, max =, min_open =, max_open =,
--                 choices = {...}, unit = "s" }
function M.check(fn, opts, spec, level)
  level = level or 2
  if opts == nil then opts = {} end
  if type(opts) ~= "table" then fail(fn, "expected a table of options, got " .. type(opts), level) end
  for k in pairs(opts) do
    if type(k) ~= "string" then fail(fn, "options table has a non-string key", level) end
    if spec[k] == nil then
      local names, best, near = {}, 99, nil
      for name in pairs(spec) do
        names[#names + 1] = name
        local d = distance(k, name)
        if d < best then best, near = d, name end
      end
      table.sort(names)
      local hint = (near and best <= 2 + #k // 4) and (" (did you mean '" .. near .. "'?)") or ""
      fail(fn, ("unknown field '%s'%s; valid fields: %s"):format(k, hint, table.concat(names, ", ")), level)
    end
  end
  local out = {}
  for name, s in pairs(spec) do
    local v = opts[name]
    local unit = s.unit and (" (" .. s.unit .. ")") or ""
    if v == nil then
      if s.required then
        fail(fn, ("field '%s' is required (%s%s)"):format(name, s.kind == "number" and ("a number " .. range_text(s)) or s.kind, unit), level)
      end
      v = s.default
    else
      local kind = s.kind or "any"
      if kind == "number" or kind == "integer" then
        if type(v) ~= "number" then
          fail(fn, ("field '%s' must be a number %s%s, got %s"):format(name, range_text(s), unit, type(v)), level)
        end
        if v ~= v or v == math.huge or v == -math.huge then
          fail(fn, ("field '%s' must be finite, got %s"):format(name, tostring(v)), level)
        end
        if kind == "integer" and math.type(v) ~= "integer" and v ~= math.floor(v) then
          fail(fn, ("field '%s' must be an integer, got %s"):format(name, tostring(v)), level)
        end
        if kind == "integer" then v = math.tointeger(v) or v end
        local bad = (s.min and (s.min_open and v <= s.min or v < s.min)) or
                    (s.max and (s.max_open and v >= s.max or v > s.max))
        if bad then
          fail(fn, ("field '%s' must be %s%s, got %s"):format(name, range_text(s), unit, tostring(v)), level)
        end
      elseif kind == "string" then
        if type(v) ~= "string" then fail(fn, ("field '%s' must be a string, got %s"):format(name, type(v)), level) end
        if s.choices then
          local ok = false
          for _, c in ipairs(s.choices) do if c == v then ok = true end end
          if not ok then
            fail(fn, ("field '%s' must be one of \"%s\", got \"%s\""):format(name, table.concat(s.choices, "\", \""), v), level)
          end
        end
      elseif kind ~= "any" and type(v) ~= kind then
        fail(fn, ("field '%s' must be a %s, got %s"):format(name, kind, type(v)), level)
      end
    end
    out[name] = v
  end
  return out
end

return M
