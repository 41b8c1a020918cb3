-- The main job's scenario in its short form: runs, prints σ_P, writes a readable,
-- complete H5MD file (validated with h5py by scripts/check_h5md.py) and a PNG.
local T = require "check"
local build = os.getenv("TSIM_TEST_BUILD") or "build"
local out = os.tmpname()
os.remove(out)
local cmd = ("%s/tsim scripts/demo.lua --quick --out %s 2>&1"):format(build, out)
local p = io.popen(cmd)
local text = p:read("a")
local ok = p:close()
T.ok(ok, "demo --quick exits 0", text)
T.ok(text:find("sigma_P = [%d%.e%-]+ Pa at strain [%d%.e%-]+"), "demo prints sigma_P and the strain at the peak", text)
T.ok(text:find("wall time"), "demo prints the wall time", text)
local h5 = out .. "/demo.h5"
local v = io.popen("/usr/bin/python3 scripts/check_h5md.py " .. h5 .. " 2>&1")
local vtext = v:read("a")
T.ok(v:close(), "demo output passes the H5MD check", vtext)
local f = tsim.h5.open(h5)
T.ok(f ~= nil, "demo output opens with tsim.h5.open")
local png = io.open(out .. "/demo_stress.png", "rb")
T.ok(png and png:read(8) == "\137PNG\r\n\26\n", "demo writes a PNG stress-strain figure")
if png then png:close() end
os.execute("rm -rf " .. out)
T.done()
