-- test_digests — the results are bitwise those of scripts/dev/digests.base.txt:
-- scripts/dev/digests.sh runs a few representative scenes with the built tsim and
-- prints a digest of each dataset; any difference fails, with the differing lines.
-- Run with the kernel the CPU picks and again with TSIM_SIMD=scalar (the reference
-- kernels): whole runs, outputs included, are the same bits on both paths.
-- On an intended change of results: sh scripts/dev/digests.sh ./tsim >
-- scripts/dev/digests.base.txt, in its own commit that says why (docs/architecture.md).
local T = require "check"
local build = os.getenv("TSIM_TEST_BUILD") or "build"
local base = assert(T.readfile("scripts/dev/digests.base.txt"), "no scripts/dev/digests.base.txt")
local want_lines = {}
for l in base:gmatch("[^\n]+") do want_lines[#want_lines + 1] = l end
T.ok(#want_lines > 10, "digests.base.txt lists the datasets", #want_lines .. " lines")

local function compare(env, label)
  local errf = os.tmpname()
  local got = T.capture(env .. "sh scripts/dev/digests.sh " .. T.q(build .. "/tsim") .. " 2>" .. T.q(errf))
  local stderr = T.readfile(errf) or ""
  os.remove(errf)
  local got_lines, have, wanted, missing, extra = {}, {}, {}, {}, {}
  for l in got:gmatch("[^\n]+") do got_lines[#got_lines + 1] = l; have[l] = true end
  for _, l in ipairs(want_lines) do
    wanted[l] = true
    if not have[l] then missing[#missing + 1] = l end
  end
  for _, l in ipairs(got_lines) do
    if not wanted[l] then extra[#extra + 1] = l end
  end
  T.ok(#missing == 0 and #extra == 0 and #got_lines == #want_lines,
    ("digests (%s): %d datasets bitwise as in scripts/dev/digests.base.txt"):format(label, #want_lines),
    ("expected but not produced:\n  %s\nproduced instead:\n  %s"):format(
      table.concat(missing, "\n  "), table.concat(extra, "\n  ")) .. (stderr ~= "" and ("\nstderr:\n" .. stderr) or ""))
end
compare("", "kernel " .. tsim.simd())
if tsim.simd() ~= "scalar" then compare("TSIM_SIMD=scalar ", "kernel scalar") end
T.done()
