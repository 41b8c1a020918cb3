-- A seeded, bounded fuzz test: random sequences of API calls with random (often
-- bad) arguments.  Every call must either succeed or raise a Lua error with a
-- message; the process must never crash, and the tissue must stay healthy.
local T = require "check"
local rng_state = 12345
local function rnd(n) -- deterministic LCG, 1..n
  rng_state = (rng_state * 6364136223846793005 + 1442695040888963407) & 0x7fffffffffffffff
  return (rng_state >> 33) % n + 1
end
local weird = { 0, -1, 1, 0.5, 1e300, -1e300, 0 / 0, math.huge, -math.huge, 1e-300, 3, 2.5, 1000,
                "x", "euler", true, false, {}, { 1, 2 }, function() end, nil }
local function pick() return weird[rnd(#weird)] end
local function opts(keys)
  local o = {}
  for _, k in ipairs(keys) do if rnd(3) > 1 then o[k] = pick() end end
  if rnd(8) == 1 then o.bogus = 1 end
  return o
end

local A = tsim.celltype{}
local t = tsim.tissue{ n = 40, phi = 0.6, seed = 3 }
t:relax()
local calls = {
  function() return tsim.celltype(opts{ "name", "E", "nu", "mu", "eta", "eta_spread", "v0", "Dr" }) end,
  function() return A:with(opts{ "E", "nu", "mu" }) end,
  function() return tsim.tissue(opts{ "n", "phi", "polydispersity", "radius", "seed", "skin" }) end,
  function() return tsim.tissue{ box = pick(), cells = { { x = pick(), y = 1, z = 1, R = pick() } } } end,
  function() return t:assign(A, tsim.geometry.random(opts{ "count", "fraction", "seed" })) end,
  function() return t:assign(A, tsim.geometry.sphere(opts{ "radius" })) end,
  function() return t:select(tsim.geometry.slab(opts{ "axis", "from", "to" })) end,
  function() return t:advance(opts{ "steps", "dt", "rate", "integrator", "stability", "noise" }) end,
  function() return t:set_strain(pick()) end,
  function() return t:set_skin(pick()) end,
  function() return t:stability(pick()) end,
  function() return t:relax(opts{ "max_iter", "ftol", "max_step" }) end,
  function() return t:shear(opts{ "rate", "strain", "dt", "every", "integrator" }) end,
  function() return t:age(opts{ "time", "steps", "dt" }) end,
  function() return t:set_position(pick(), { x = pick(), y = 1, z = 1 }) end,
  function() return tsim.geometry.union(tsim.geometry.all(), pick()) end,
}
local ok_calls, errors, bad_messages = 0, 0, 0
for _ = 1, 1500 do
  local f = calls[rnd(#calls)]
  -- keep runs short: cap steps and strain requests that happen to be valid and huge
  local ok, msg = pcall(function()
    local co = coroutine.create(f)
    local deadline = tsim.clock() + 0.5
    debug.sethook(co, function() if tsim.clock() > deadline then error("fuzz: call took too long") end end, "", 1000)
    local r = table.pack(coroutine.resume(co))
    if not r[1] then error(r[2], 0) end
  end)
  if ok then ok_calls = ok_calls + 1
  else
    errors = errors + 1
    if type(msg) ~= "string" or #msg < 10 then bad_messages = bad_messages + 1 end
  end
end
T.ok(ok_calls > 50 and errors > 200, ("fuzz: %d calls succeeded, %d raised errors"):format(ok_calls, errors))
T.ok(bad_messages == 0, "every raised error carries a message", bad_messages .. " without")
-- the tissue is still healthy after the fuzzing
local healthy = true
local L = t:box()
for _, p in ipairs(t:positions()) do
  for _, c in ipairs{ p.x, p.y, p.z } do if not (c >= 0 and c < L) then healthy = false end end
end
local s = t:stress()
T.ok(healthy and s.xx == s.xx, "tissue stays inside its box with finite stress after fuzzing")
T.done()
