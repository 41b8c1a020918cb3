-- make bench in its quick form (scripts/bench.sh --quick): it runs, prepares the
-- configurations, times tsim (and LAMMPS when installed) and writes its report with
-- every table.  No timing is asserted: benchmarks are not tests.
local T = require "check"
local B = os.getenv("TSIM_TEST_BUILD") or "build"
local out = os.tmpname()
os.remove(out)
local cmd = ("BENCH_OUT=%q TSIM=%q sh scripts/bench.sh --quick > %q 2>&1"):format(out, B .. "/tsim", out .. ".log")
local t0 = tsim.clock()
local ok = os.execute(cmd)
local wall = tsim.clock() - t0
local function slurp(p)
  local f = io.open(p)
  if not f then return "" end
  local s = f:read("a")
  f:close()
  return s
end
local log = slurp(out .. ".log")
T.ok(ok, "scripts/bench.sh --quick exits 0", log:sub(-2000))
local doc = slurp(out .. "/performance.md")
T.ok(doc:find("# tsim performance", 1, true), "the quick bench writes its report", out)
T.ok(doc:find("| N | 1 thread ns/cell-step", 1, true) and doc:find("| 500 | %d"), "the report has the cost-against-N table")
T.ok(doc:find("| the workload: one type", 1, true) and doc:find("stochastic Heun", 1, true), "the report has the fast-path table")
T.ok(doc:find("resident bytes per cell", 1, true), "the report has the memory table")
T.ok(doc:find("## Every kernel path", 1, true), "the report has the kernel-path table")
for p in tsim.build_info().simd_available:gmatch("[%w]+") do
  T.ok(doc:find("| 500 | " .. p .. " | ", 1, true), "the kernel-path table times the " .. p .. " path")
end
local has_lmp = os.execute("command -v lmp >/dev/null 2>&1 || command -v lmp_serial >/dev/null 2>&1")
if has_lmp then
  T.ok(doc:find("LAMMPS / tsim", 1, true), "with LAMMPS installed the report compares tsim and LAMMPS")
  local frel = tonumber(doc:match("| 500 | 500 | %S+ | %S+ | (%S+) |"))
  T.ok(frel and frel < 1e-10, "LAMMPS's Hertz force equals tsim's on the prepared configuration", tostring(frel))
end
T.ok(not doc:find("quick", 1, true) or doc:find("not meaningful", 1, true), "the quick report says its numbers are not meaningful")
-- a benchmark is not a test: the wall time is reported, not asserted (issue 4)
print(("# the quick bench took %.1f s"):format(wall))
os.execute(("rm -rf %q %q"):format(out, out .. ".log"))
T.done()
