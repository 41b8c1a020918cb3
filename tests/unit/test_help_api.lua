-- test_help_api — every public function of the tsim table has a help entry
-- (tsim.help.text finds it), and tsim.help works in a script and in `tsim -e`.
-- Internal modules are exempt, each with its reason.
local T = require "check"
local internal = {
  ["tsim.proc"] = "process plumbing of the sweep's worker pool (lua/sweep_pool.lua), not an API",
  ["tsim.serialize"] = "the checkpoint encoder of the protocol driver, not an API",
}
local missing, total, seen = {}, 0, {}
local function walk(t, prefix, depth)
  if depth > 3 or seen[t] or internal[prefix] then return end
  seen[t] = true
  local keys = {}
  for k in pairs(t) do if type(k) == "string" and not k:find("^_") then keys[#keys + 1] = k end end
  table.sort(keys)
  for _, k in ipairs(keys) do
    local v, name = t[k], prefix .. "." .. k
    if type(v) == "function" then
      total = total + 1
      local _, found = tsim.help.text(name)
      if not found then missing[#missing + 1] = name end
    elseif type(v) == "table" then
      walk(v, name, depth + 1)
    end
  end
end
walk(tsim, "tsim", 1)
T.ok(total > 70, "the walk finds the API's functions", total)
T.ok(#missing == 0, ("every public function has a help entry (%d checked)"):format(total), table.concat(missing, ", "))
for _, name in ipairs{ "flow_curve", "frequency_sweep", "amplitude_sweep", "bond_order", "stationarity", "oscillate" } do
  local txt, found = tsim.help.text(name)
  T.ok(found and #txt > 100, ("help %q has an entry"):format(name))
end
local h = io.popen((os.getenv("TSIM_TEST_BUILD") or "build") .. '/tsim -e \'tsim.help("flow_curve")\' 2>&1')
local out = h:read("a")
h:close()
T.ok(out:find("tsim.rheometer.flow_curve", 1, true) and out:find("stationarity", 1, true), "tsim.help works in tsim -e", out)
T.done()
