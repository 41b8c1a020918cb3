-- A cyclic AQS run with the predictor (tsim.protocol.aqs, predict on by default)
-- killed with SIGKILL and resumed from its last checkpoint ends bitwise identical to
-- the uninterrupted run: stresses, energies, iteration counts, the guesses kept.
local T = require "check"
local build = os.getenv("TSIM_TEST_BUILD") or "build"
local dir = T.tmpdir()
local function run(tag, kill) return T.run_scene(build, "tests/fixtures/aqs_restart_scene.lua", dir, tag, kill) end
local ref, ok_ref = run("ref")
T.ok(ok_ref and ref:find("^return"), "uninterrupted cyclic AQS completes", ref)
local r = load(ref)()
local kept = 0
for _, p in ipairs(r.predicted) do kept = kept + (p and 1 or 0) end
T.ok(#r.stress == 81 and kept >= 40, ("the reference run: 81 samples, %d of 80 guesses kept (the predictor is on)"):format(kept))
for _, cut in ipairs{ 13, 27 } do
  local tag = "cut" .. cut
  local _, ok_killed = run(tag, cut)
  T.ok(not ok_killed, ("killed at sample %d"):format(cut))
  local res, ok_res = run(tag)
  T.ok(ok_res and res == ref, ("resumed after a kill at sample %d: bitwise identical results"):format(cut), res:sub(1, 300))
end
os.execute("rm -rf " .. dir)
T.done()
