-- test_digests — the results are bitwise those of scripts/dev/digests.base.txt:
-- scripts/dev/digests.sh runs a few representative scenes with the built tsim and
-- prints a digest of each dataset; any difference fails, with the differing lines.
-- On an intended change of results: sh scripts/dev/digests.sh ./tsim >
-- scripts/dev/digests.base.txt, in its own commit that says why (docs/architecture.md).
local T = require "check"
local build = os.getenv("TSIM_TEST_BUILD") or "build"
local base = assert(T.readfile("scripts/dev/digests.base.txt"), "no scripts/dev/digests.base.txt")
local errf = os.tmpname()
local got = T.capture("sh scripts/dev/digests.sh " .. T.q(build .. "/tsim") .. " 2>" .. T.q(errf))
local stderr = T.readfile(errf) or ""
os.remove(errf)
local want_lines, got_lines = {}, {}
for l in base:gmatch("[^\n]+") do want_lines[#want_lines + 1] = l end
for l in got:gmatch("[^\n]+") do got_lines[#got_lines + 1] = l end
T.ok(#want_lines > 10, "digests.base.txt lists the datasets", #want_lines .. " lines")
local have = {}
for _, l in ipairs(got_lines) do have[l] = true end
local missing, wanted = {}, {}
for _, l in ipairs(want_lines) do
  wanted[l] = true
  if not have[l] then missing[#missing + 1] = l end
end
local extra = {}
for _, l in ipairs(got_lines) do
  if not wanted[l] then extra[#extra + 1] = l end
end
T.ok(#missing == 0 and #extra == 0 and #got_lines == #want_lines,
  ("digests: %d datasets bitwise as in scripts/dev/digests.base.txt"):format(#want_lines),
  ("expected but not produced:\n  %s\nproduced instead:\n  %s"):format(
    table.concat(missing, "\n  "), table.concat(extra, "\n  ")) .. (stderr ~= "" and ("\nstderr:\n" .. stderr) or ""))
T.done()
