-- tsim.options — checking option tables in the Lua layer.  The rule and every message
-- are the C binding's (tsimL_check_options in src/lua/lbind.c runs the same code as the
-- getters of the C functions), so a bad field reads the same from a C function
-- (t:advance) and from the Lua layer (t:age):
--   "<function>: field '<name>' must be ..., got ..."
--   "<function>: unknown field '<name>' (did you mean '<nearest>'?); valid fields: ..."
local M = {}

local c_check = require("tsim")._check_options

-- check(fn, opts, spec[, level]) -> table of values with defaults filled in.
-- spec[field] = { kind = "number"|"integer"|"string"|"boolean"|"function"|"table"|"any",
--                 default = v, required = bool, min =, max =, min_open =, max_open =,
--                 choices = {...}, unit = "s" }
-- level counts from the function that called check (2, the default: its caller).
function M.check(fn, opts, spec, level)
  local out = c_check(fn, opts, spec, (level or 2) + 1) -- + 1: this function
  return out
end

return M
