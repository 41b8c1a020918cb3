-- Every scenario in scripts/examples/ runs to the end and writes a complete,
-- readable H5MD file with a stress sample at every protocol step.
local T = require "check"
local build = os.getenv("TSIM_TEST_BUILD") or "build"
local dir = os.tmpname()
os.remove(dir)
os.execute("mkdir -p " .. dir)
local list = io.popen("ls scripts/examples/*.lua"):read("a")
local n = 0
for path in list:gmatch("[^\n]+") do
  n = n + 1
  local name = path:match("([^/]+)%.lua$")
  local h5 = ("%s/%s.h5"):format(dir, name)
  local p = io.popen(("%s/tsim %s %s 2>&1"):format(build, path, h5))
  local out = p:read("a")
  local ok = p:close()
  T.ok(ok and #out > 0, ("example %s runs"):format(name), out)
  local okf, f = pcall(tsim.h5.open, h5)
  if okf then
    local info = f:info()
    local s = f:series("shear_stress")
    local seg = f:series("segment")
    T.ok((info.complete == true or info.complete == 1) and #s.value >= 2 and #seg.value == #s.value,
         ("example %s: complete output, %d stress samples"):format(name, #s.value))
    f:close()
  else
    T.ok(false, ("example %s: output opens"):format(name), tostring(f))
  end
end
T.ok(n >= 10, ("%d examples found"):format(n))
os.execute("rm -rf " .. dir)
T.done()
