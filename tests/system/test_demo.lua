-- The main job's scenario in its short form: runs, prints σ_P, writes a readable,
-- complete H5MD file (validated with h5py by scripts/check_h5md.py) and a PNG.
local T = require "check"
local build = os.getenv("TSIM_TEST_BUILD") or "build"
local out = os.tmpname()
os.remove(out)
-- the README's numbers block (make demo --readme README.md), filled in a copy
os.execute("mkdir -p " .. T.q(out))
local readme = T.readfile("README.md")
T.writefile(out .. "/README.md", readme)
local cmd = ("%s/tsim scripts/demo.lua --quick --out %s --readme %s/README.md 2>&1"):format(build, out, out)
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
-- the block holds this run's numbers, and nothing outside it changed
local function split_block(text)
  local a, b = text:find("<!%-%- demo:begin[^\n]*%-%->\n")
  local c = text:find("<!%-%- demo:end %-%->", b or 1)
  if not (a and c) then return nil end
  return text:sub(1, b), text:sub(b + 1, c - 1), text:sub(c)
end
local pre0, _, post0 = split_block(readme)
T.ok(pre0 ~= nil, "README.md has the demo block's markers")
local filled = T.readfile(out .. "/README.md") or ""
local pre1, block, post1 = split_block(filled)
T.ok(pre1 == pre0 and post1 == post0, "demo --readme changes only the block")
local sp = text:match("sigma_P = ([%d%.e%-]+) Pa")
T.ok(block and block:find("N = 200,", 1, true) and sp and block:find("σ_P = " .. sp .. " Pa", 1, true)
     and block:find("demo.lua --quick --readme", 1, true), "the block holds this run's N and σ_P and its command",
     block)
-- a file without the markers is refused and left as it was
local fill = dofile("scripts/fill_block.lua")
T.writefile(out .. "/plain.md", "no markers here\n")
local okf, msg = pcall(fill, out .. "/plain.md", "demo", "x")
T.ok(not okf and tostring(msg):find("demo:begin", 1, true) and T.readfile(out .. "/plain.md") == "no markers here\n",
     "fill_block refuses a file without the markers and leaves it", tostring(msg))
os.execute("rm -rf " .. out)
T.done()
