-- The one default build on CPUs it was not built on (issue: portable kernels): the
-- program runs under qemu-user as a Haswell (AVX2, no AVX-512) and a Nehalem
-- (SSE4.2 only) CPU with output identical to the native run, picks the kernel that
-- CPU can run, refuses a kernel it cannot (exit 2, never SIGILL), and the kernel
-- tests hold avx2 = scalar under emulation (test_perfpaths in its paths-only mode).
-- Required on x86-64: scripts/install-deps.sh installs qemu-user (make deps).
local T = require "check"
local build = os.getenv("TSIM_TEST_BUILD") or "build"
local tsim_exe = build .. "/tsim"

local function sh(cmd)
  local p = io.popen(cmd .. " 2>&1")
  local out = p:read("a")
  local ok, _, code = p:close()
  return out:gsub("[^\n]*TCG doesn't support[^\n]*\n", ""), ok, code
end

local arch = sh("uname -m"):gsub("%s+", "")
if arch ~= "x86_64" then
  print("ok - qemu runs of the x86-64 paths # SKIP not an x86-64 machine (" .. arch .. "): make test-arm64 is its peer")
  T.done()
end
if not os.execute("command -v qemu-x86_64 >/dev/null 2>&1") then
  print("ok - qemu runs of the x86-64 paths # SKIP (required) qemu-x86_64 not found (sh scripts/install-deps.sh --qemu)")
  T.done()
end
if build:find("asan") or build:find("tsan") then
  print("ok - qemu runs of the x86-64 paths # SKIP sanitizer build (qemu-user cannot host the sanitizers' shadow memory)")
  T.done()
end

local scene = "tests/fixtures/qemu_scene.lua"
local native, ok = sh(tsim_exe .. " " .. scene)
T.ok(ok and native:find("positions"), "the scene runs natively", native)
local body = native:gsub("^kernel [^\n]*\n", "")
for _, c in ipairs{ { "Haswell", "avx2" }, { "Nehalem", "scalar" } } do
  local cpu, want = c[1], c[2]
  local out, ran = sh("qemu-x86_64 -cpu " .. cpu .. " " .. tsim_exe .. " " .. scene)
  T.ok(ran, cpu .. ": the default build runs (no illegal instruction)", out)
  T.ok(out:match("^kernel (%S+)") == want, cpu .. ": the dispatcher picks " .. want, out)
  T.ok(out:gsub("^kernel [^\n]*\n", "") == body, cpu .. ": output identical to the native run", out .. "\nnative:\n" .. native)
  local ver = sh("qemu-x86_64 -cpu " .. cpu .. " " .. tsim_exe .. " --version")
  T.ok(ver:find("kernel: " .. want, 1, true), cpu .. ": tsim --version names the kernel", ver)
end
local refused, ok2, code = sh("TSIM_SIMD=avx512 qemu-x86_64 -cpu Haswell " .. tsim_exe .. " -e 'print(1)'")
T.ok(not ok2 and code == 2 and refused:find("this CPU cannot run it", 1, true),
     "Haswell: TSIM_SIMD=avx512 is refused with a message and exit 2 (not SIGILL)", refused)

-- the kernel tests under emulation: every path the emulated CPU runs against scalar
local kt = build .. "/tests/test_perfpaths"
local out, ran = sh("TSIM_PATHS_ONLY=1 qemu-x86_64 -cpu Haswell " .. kt)
local nok = select(2, ("\n" .. out):gsub("\nok %- avx2[ :]", "\n"))
T.ok(ran and not out:find("not ok") and nok >= 9,
     ("Haswell: test_perfpaths holds avx2 = scalar (%d checks: noise, forces, lists, trajectories)"):format(nok), out)
T.done()
