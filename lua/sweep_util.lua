-- tsim.sweep_util — small helpers shared by the sweep modules (lua/sweep*.lua):
-- names, copies, messages, the clock, and raise(), which reports an error at the
-- user's line (the first caller outside the embedded Lua layer) instead of a line
-- of lua/sweep*.lua.
local tsim = require "tsim"
local U = {}

--- name_ok(s): a name of 1..64 characters of [A-Za-z0-9_.+-], not "." or "..".
function U.name_ok(s)
  return type(s) == "string" and #s > 0 and #s <= 64 and s:find("^[%w_.+-]+$") ~= nil and s ~= "." and s ~= ".."
end

function U.fmt_value(v)
  if math.type(v) == "float" then return ("%.6g"):format(v) end
  return tostring(v)
end

--- params_text({"a", "b"}, {a = 1, b = 0.5}) -> "a = 1, b = 0.5"
function U.params_text(names, p)
  local parts = {}
  for _, n in ipairs(names) do parts[#parts + 1] = n .. " = " .. U.fmt_value(p[n]) end
  return table.concat(parts, ", ")
end

--- copy(t): a shallow copy.
function U.copy(t)
  local c = {}
  for k, v in pairs(t) do c[k] = v end
  return c
end

--- sorted_keys(t): the keys of t, sorted.
function U.sorted_keys(t)
  local ks = {}
  for k in pairs(t) do ks[#ks + 1] = k end
  table.sort(ks)
  return ks
end

function U.file_exists(path)
  local f = io.open(path, "rb")
  if f then f:close() return true end
  return false
end

--- warn(fn, msg): "fn: msg" on stderr.
function U.warn(fn, msg)
  io.stderr:write(fn, ": ", msg, "\n")
  io.stderr:flush()
end

--- clock(): wall-clock seconds (tsim.clock, monotonic).
function U.clock() return tsim.clock() end

--- raise(msg): error(msg) at the position of the nearest caller that is neither
-- a file of the Lua layer nor a C function (the user's script, or stdin at the
-- prompt); no position if there is none (called from C, e.g. tsim --merge).
-- The rule is lua/init.lua's (tsim._layer.raise), shared by the whole Lua layer.
U.raise = tsim._layer.raise

return U
