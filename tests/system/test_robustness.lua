-- Hard cases (scripts/robustness.lua --quick): each must pass.
local T = require "check"
local build = os.getenv("TSIM_TEST_BUILD") or "build"
local p = io.popen(build .. "/tsim scripts/robustness.lua --quick 2>&1")
local out = p:read("a")
local ok = p:close()
local n = 0
for line in out:gmatch("[^\n]+") do
  local status, name, numbers = line:match("^(%u%u%u%u) (.-)%s%s+(.*)$")
  if status then
    n = n + 1
    T.ok(status == "PASS", "hard case: " .. name, numbers)
  end
end
T.ok(n >= 11, "all hard cases ran (" .. n .. ")", out)
T.ok(ok, "robustness script exits 0", out)
T.done()
