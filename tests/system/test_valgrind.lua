-- valgrind memcheck is clean on a short scenario (tissue, geometry algebra, relax,
-- age, Heun shear with HDF5 output and frames, a D²min observer, checkpoint and
-- restore, a histogram).  Skipped when valgrind is missing or under the ASan build.
local T = require "check"
local build = os.getenv("TSIM_TEST_BUILD") or "build"
-- It runs build-vg/tsim (make valgrind-build: -O1, the portable build; valgrind 3.19
-- hides AVX-512 from the program, so the dispatcher runs the avx2 kernels under it),
-- which `make test` builds.
local has = os.execute("command -v valgrind >/dev/null 2>&1")
local exe = io.open("build-vg/tsim", "rb")
if exe then exe:close() end
if not has or build:find("asan") or not exe then
  print("ok - valgrind memcheck # skip: " .. (not has and "valgrind not installed" or
        (build:find("asan") and "sanitizer build" or "build-vg/tsim not built (make valgrind-build)")))
  T.done()
end
local out = os.tmpname()
local cmd = ("valgrind -q --error-exitcode=3 --leak-check=full --show-leak-kinds=definite " ..
             "--errors-for-leak-kinds=definite build-vg/tsim tests/fixtures/valgrind_scene.lua %s 2>&1"):format(out)
local p = io.popen(cmd)
local text = p:read("a")
local ok, _, code = p:close()
T.ok(ok, "valgrind memcheck reports no errors and no definite leaks (exit " .. tostring(code) .. ")", text)
T.ok(text:find("^%d+%s+%d+%s+%d+"), "the scenario ran to its end", text)
os.remove(out)
T.done()
