-- test_symbols — libtsim.so is sealed (issue: code health): built with
-- -fvisibility=hidden, it exports exactly the functions its public headers mark
-- TSIM_API (src/core/api.h) — no internal name ending in `_`, no data (no mutable
-- global a host could write), and every marked function is there.
local T = require "check"
local B = os.getenv("TSIM_TEST_BUILD") or "build"
local so = B .. "/lib/libtsim.so"
if not io.open(so) then
  print("ok - libtsim.so exports # SKIP (required) " .. so .. " not built (make lib)")
  T.done()
end
local out = T.capture("nm -D --defined-only " .. T.q(so))
local funcs, data, internal = {}, {}, {}
for kind, name in out:gmatch("%x+ (%a) ([%w_@.]+)") do
  name = name:gsub("@.*", "")
  if kind == "T" or kind == "W" then funcs[name] = true
  elseif name ~= "" and not name:match("^_") then data[#data + 1] = kind .. " " .. name end
  if name:match("_$") then internal[#internal + 1] = name end
end
local n = 0
for _ in pairs(funcs) do n = n + 1 end
T.ok(n > 100, ("libtsim.so exports the public API (%d functions)"):format(n))
T.ok(#internal == 0, "no internal name (ending in '_') is exported", table.concat(internal, " "))
T.ok(#data == 0, "no data symbol is exported (no global a host could change)", table.concat(data, " "))
-- every function a public header marks TSIM_API is exported
local hdrs = { "src/core/tsim.h", "src/core/err.h", "src/core/interrupt.h", "src/io/h5md.h", "src/lua/tsim_lua.h" }
for f in T.capture("ls src/analysis/*.h"):gmatch("%S+") do hdrs[#hdrs + 1] = f end
local missing, marked = {}, 0
for _, h in ipairs(hdrs) do
  local text = T.readfile(h) or ""
  for name in text:gmatch("TSIM_API[^(;{]-([%a_][%w_]*)%s*%(") do
    marked = marked + 1
    if not funcs[name] then missing[#missing + 1] = name end
  end
end
T.ok(marked > 100 and #missing == 0, ("each of the %d functions marked TSIM_API is exported"):format(marked),
     table.concat(missing, " "))
T.ok(funcs.luaopen_tsim and funcs.tsim_simd_path and funcs.tsim_tissue_new and funcs.tsim_advance,
     "luaopen_tsim, tsim_simd_path, tsim_tissue_new and tsim_advance are among them")
T.done()
