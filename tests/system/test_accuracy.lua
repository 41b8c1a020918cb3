-- The speed-against-error study runs in its quick form, and what it measures holds:
-- the strong error falls with dt for both integrators, and Heun beats Euler at equal dt.
local T = require "check"
local build = os.getenv("TSIM_TEST_BUILD") or "build"
local dir = os.tmpname()
os.remove(dir)
local p = io.popen(("%s/tsim scripts/accuracy.lua --quick --out %s 2>&1"):format(build, dir))
local out = p:read("a")
T.ok(p:close(), "accuracy --quick runs", out)
local rows = {}
local f = io.open(dir .. "/accuracy.csv")
T.ok(f ~= nil, "accuracy --quick writes its CSV")
if f then
  f:read("l")
  for line in f:lines() do
    local kind, integ, dt, err = line:match("^(%w+),(%w+),([%d%.e%-]+),([%d%.e%-+]+),")
    rows[#rows + 1] = { kind = kind, integ = integ, dt = tonumber(dt), err = tonumber(err) }
  end
  f:close()
end
local function strong(integ, dt)
  for _, r in ipairs(rows) do if r.kind == "strong" and r.integ == integ and r.dt == dt then return r.err end end
end
T.ok(strong("euler", 2) and strong("euler", 2) < strong("euler", 10), "Euler strong error falls with dt")
T.ok(strong("heun", 2) and strong("heun", 2) < strong("heun", 10), "Heun strong error falls with dt")
T.ok(strong("heun", 10) < strong("euler", 10), "Heun is more accurate than Euler at dt = 10 s")
T.ok(out:find("heun%s+orders 1%.9") or out:find("heun%s+orders 2%.%d"), "Heun shows order ~2 on the closed form", out)
local png = io.open(dir .. "/accuracy.png", "rb")
T.ok(png ~= nil, "accuracy --quick draws its figure")
if png then png:close() end
-- the report's code runs in quick mode too (into DIR, not docs/): its text is whole
local md = T.readfile(dir .. "/accuracy.md") or ""
T.ok(md:find("## Reading the numbers, and the defaults", 1, true) and md:find("**Defaults (kept):**", 1, true)
     and md:find("4 replicas", 1, true), "accuracy --quick writes its report to DIR/accuracy.md", md:sub(1, 300))
T.ok(not md:find("%%[sdfg]") and not md:find("slope —", 1, true), "the report has no unfilled field", md:sub(1, 300))
os.execute("rm -rf " .. dir)
T.done()
