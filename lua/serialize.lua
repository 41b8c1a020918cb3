-- tsim.serialize — exact text form of plain Lua data (numbers, strings, booleans,
-- nested tables without cycles), for protocol state stored in checkpoints and for
-- sweep results.  Floats are written in hexadecimal (%a), so they read back
-- bit for bit.
local M = {}

local function ser(v, out, depth)
  local tv = type(v)
  if tv == "number" then
    if math.type(v) == "integer" then out[#out + 1] = string.format("%d", v)
    elseif v ~= v then out[#out + 1] = "(0/0)"
    elseif v == math.huge then out[#out + 1] = "math.huge"
    elseif v == -math.huge then out[#out + 1] = "-math.huge"
    else out[#out + 1] = string.format("%a", v) end
  elseif tv == "string" then out[#out + 1] = string.format("%q", v)
  elseif tv == "boolean" then out[#out + 1] = tostring(v)
  elseif tv == "nil" then out[#out + 1] = "nil"
  elseif tv == "table" then
    if depth > 64 then error("serialize: table nested too deeply (cycle?)", depth + 2) end
    out[#out + 1] = "{"
    local n = #v
    for i = 1, n do ser(v[i], out, depth + 1); out[#out + 1] = "," end
    local keys = {}
    for k in pairs(v) do
      if not (math.type(k) == "integer" and k >= 1 and k <= n) then keys[#keys + 1] = k end
    end
    table.sort(keys, function(a, b)
      if type(a) == type(b) then return a < b end
      return type(a) < type(b)
    end)
    for _, k in ipairs(keys) do
      out[#out + 1] = "["
      ser(k, out, depth + 1)
      out[#out + 1] = "]="
      ser(v[k], out, depth + 1)
      out[#out + 1] = ","
    end
    out[#out + 1] = "}"
  else
    error("serialize: cannot store a " .. tv, depth + 2)
  end
end

function M.dump(v)
  local out = { "return " }
  ser(v, out, 0)
  return table.concat(out)
end

function M.load(s, name)
  local f, err = load(s, name or "=serialized", "t", { math = math })
  if not f then error("serialize.load: " .. err, 2) end
  return f()
end

return M
