-- test_layers — the direction of dependencies between the layers (scripts/dev/check_layers.sh):
-- includes go only down (core <- analysis, io <- lua <- app), no Lua header in the library,
-- no include circle between the files of src/, and over the built objects no circle of
-- calls between .c files and no call into a layer that may not be used.
-- The script prints the ok / not ok lines; this file passes them on and fails if the
-- script fails without saying why.
local T = require "check"
local build = os.getenv("TSIM_TEST_BUILD") or "build"
local p = assert(io.popen("sh scripts/dev/check_layers.sh '" .. build .. "' 2>&1", "r"))
local out = p:read("a")
local ok, _, code = p:close()
local lines, bad = 0, 0
for line in out:gmatch("[^\n]+") do
  if line:match("^ok") then
    lines = lines + 1
    print(line)
  elseif line:match("^not ok") then
    lines = lines + 1
    bad = bad + 1
    T.failed = T.failed + 1
    print(line)
  else
    print("# " .. line)
  end
end
T.ok(lines >= 5 and (ok or bad > 0), "layers: check_layers.sh ran all its checks",
  ("%d result lines, exit %s"):format(lines, tostring(code)))
T.done()
