-- tsim.repl — what the prompt (src/app/repl.c) prints: values shown readably, and
-- error messages at the user's line without a traceback into the Lua layer
-- (docs/cli.md, "The prompt").
--
--   R.format(v [, opts]) -> text    opts: depth (3), items (8), width (100)
--   R.show(...)                     print the values, tab-separated (a string as is)
--   R.message(msg) -> text          the prompt's message handler
--
-- Tables print as {key = value, ...} with sorted keys, on one line if it fits in
-- `width` columns, else one field per line; nested tables down to `depth` levels
-- ({… N fields} below); arrays longer than `items` show their first entries, a
-- count and the last.  A stress tensor {xx, yy, zz, xy, xz, yz} prints in that order;
-- the result of t:shear gets a summary line; userdata (tissues, cell types) and
-- tables with __tostring print with it.  Floats inside tables print with 6
-- significant digits, a number on its own in full (as tostring does).
local R = {}

R.depth, R.items, R.width = 3, 8, 100

local STRESS = { "xx", "yy", "zz", "xy", "xz", "yz" }

local function count(t)
  local n = 0
  for _ in pairs(t) do n = n + 1 end
  return n
end

local function is_array(t, n)
  n = n or count(t)
  return n > 0 and #t == n
end

local function is_stress(t, n)
  if (n or count(t)) ~= 6 then return false end
  for _, k in ipairs(STRESS) do if type(t[k]) ~= "number" then return false end end
  return true
end

local function number_text(x, nested)
  if x ~= x then return "nan" end -- not tostring's "-nan": a NaN has no sign
  if math.type(x) == "integer" or not nested then return tostring(x) end
  if x == math.huge then return "inf" end
  if x == -math.huge then return "-inf" end
  return ("%.6g"):format(x)
end

local function key_text(k)
  if type(k) == "string" and k:find("^[%a_][%w_]*$") then return k end
  if type(k) == "string" then return ("[%q]"):format(k) end
  return "[" .. (type(k) == "number" and number_text(k, true) or tostring(k)) .. "]"
end

local function key_order(a, b)
  local ta, tb = type(a), type(b)
  if ta ~= tb then return ta == "number" end -- numbers first, then strings, then the rest
  if ta == "number" or ta == "string" then return a < b end
  return tostring(a) < tostring(b)
end

local function has_tostring(v)
  local mt = getmetatable(v)
  return type(mt) == "table" and mt.__tostring ~= nil
end

-- A one-line summary of a t:shear result (nil if v is none).
local function run_summary(t)
  if type(t.peak) ~= "table" or type(t.strain) ~= "table" or type(t.stress) ~= "table"
     or type(t.sigma) ~= "table" or #t.strain == 0 then
    return nil
  end
  local p = t.peak
  return ("-- shear run: %d samples, strain %s … %s, peak −σxy = %s Pa at strain %s%s"):format(
    #t.strain, number_text(t.strain[1], true), number_text(t.strain[#t.strain], true),
    number_text(tonumber(p.stress) or 0 / 0, true), number_text(tonumber(p.strain) or 0 / 0, true),
    type(t.wall) == "number" and (", %.3g s"):format(t.wall) or "")
end

local format

-- The entries of table t as strings "key = value" (or values for an array part).
local function entries(t, level, o, seen, indent)
  local n = count(t)
  local out = {}
  if is_stress(t, n) then
    for _, k in ipairs(STRESS) do out[#out + 1] = k .. " = " .. number_text(t[k], true) end
    return out
  end
  local len = #t
  local array = len > 0 and len == n
  if array or len > 0 then
    local show = len
    if len > o.items + 1 then show = o.items end
    for i = 1, show do out[#out + 1] = format(t[i], level + 1, o, seen, indent) end
    if show < len then
      out[#out + 1] = ("… (%d items) …"):format(len)
      out[#out + 1] = format(t[len], level + 1, o, seen, indent)
    end
  end
  if not array then
    local keys = {}
    for k in pairs(t) do
      if not (math.type(k) == "integer" and k >= 1 and k <= len) then keys[#keys + 1] = k end
    end
    table.sort(keys, key_order)
    for _, k in ipairs(keys) do
      out[#out + 1] = key_text(k) .. " = " .. format(t[k], level + 1, o, seen, indent)
    end
  end
  return out
end

format = function(v, level, o, seen, indent)
  local tv = type(v)
  if tv == "string" then return level == 0 and v or ("%q"):format(v):gsub("\\\n", "\\n") end
  if tv == "number" then return number_text(v, level > 0) end
  if tv == "table" and not has_tostring(v) then
    if seen[v] then return "<cycle>" end
    local n = count(v)
    if n == 0 then return "{}" end
    if level >= o.depth then
      if is_array(v, n) then return ("{… %d item%s}"):format(#v, #v == 1 and "" or "s") end
      return ("{… %d field%s}"):format(n, n == 1 and "" or "s")
    end
    seen[v] = true
    local inner = indent .. "  "
    local parts = entries(v, level, o, seen, inner)
    seen[v] = nil
    local line = "{" .. table.concat(parts, ", ") .. "}"
    if #line + #indent <= o.width and not line:find("\n") then return line end
    if #v == n and not line:find("\n") then -- an array: as many entries per line as fit
      local lines, cur = {}, nil
      for _, p in ipairs(parts) do
        if cur and #inner + #cur + 2 + #p > o.width then
          lines[#lines + 1] = cur .. ","
          cur = nil
        end
        cur = cur and (cur .. ", " .. p) or p
      end
      lines[#lines + 1] = cur
      return "{\n" .. inner .. table.concat(lines, "\n" .. inner) .. "\n" .. indent .. "}"
    end
    return "{\n" .. inner .. table.concat(parts, ",\n" .. inner) .. "\n" .. indent .. "}"
  end
  if tv == "function" then return "<function>" end
  local ok, s = pcall(tostring, v)
  return ok and s or ("<" .. tv .. ">")
end

--- R.format(v [, opts]) -> the text the prompt prints for v.
function R.format(v, opts)
  local o = { depth = R.depth, items = R.items, width = R.width }
  for k, x in pairs(opts or {}) do o[k] = x end
  local text = format(v, 0, o, {}, "")
  if type(v) == "table" and not has_tostring(v) then
    local s = run_summary(v)
    if s then text = s .. "\n" .. text end
  end
  return text
end

--- R.show(...): print the values (the results of a line at the prompt).
function R.show(...)
  local n = select("#", ...)
  local parts = {}
  for i = 1, n do parts[i] = R.format((select(i, ...))) end
  io.write(table.concat(parts, "\t"), "\n")
  io.flush()
end

-- Whether a chunk source is a file of the embedded Lua layer.
-- a frame of the embedded Lua layer (the rule of lua/init.lua)
local function internal(info) return require("tsim")._layer.internal(info) end

-- Where the prompt's line runs: a line compiled as "return <line>" tail-calls a
-- function of the Lua layer, which then replaces the line's frame on the stack.
R.chunk = "stdin"

--- R.message(msg): the prompt's message handler.  An error raised in the Lua layer
-- (lua/*.lua) gets the position of the user's innermost line instead of the
-- layer's ("lua/init.lua:85: " or none -> "stdin:1: "); no traceback (the message
-- names the line).
function R.message(msg)
  if type(msg) ~= "string" then
    if has_tostring(msg) then
      local ok, s = pcall(tostring, msg)
      if ok and type(s) == "string" then return s end
    end
    return ("(error object is a %s value)"):format(type(msg))
  end
  local user, raiser = {}, nil
  for level = 2, 200 do
    local info = debug.getinfo(level, "Sln")
    if not info then break end
    if info.what ~= "C" then
      local mine = internal(info)
      if raiser == nil then raiser = mine and "layer" or "user" end
      if not mine then user[#user + 1] = info end
    end
  end
  if raiser ~= "user" then
    local where = user[1] and (user[1].short_src .. ":" .. user[1].currentline .. ": ") or (R.chunk .. ":1: ")
    local base, rest = msg:match("^lua/([%w_-]+)%.lua:%d+: (.*)$")
    if base and package.preload["tsim." .. base] then
      msg = where .. rest
    elseif not msg:find("^[^%s:]+:%d+: ") then
      msg = where .. msg
    end
  end
  return msg
end

return R
