-- Dynamic scheduling check for tests/lua/test_sweep.lua: task 1 costs 100x the others.
--   tsim tests/lua/sweep_dynamic.lua LOG WORKERS
-- Appends "k pid" per task to LOG; with two workers (or two MPI worker ranks) tasks
-- 2..8 must all run on the one that did not take task 1.
local log, workers = arg[1], tonumber(arg[2])
tsim.ensemble{ replicas = 8, seed = 1, workers = workers, quiet = true,
  run = function(seed, i)
    local t0 = tsim.clock()
    while tsim.clock() - t0 < (i == 1 and 0.6 or 0.006) do end
    local f = io.open(log, "a"); f:write(i, " ", tsim.proc.pid(), "\n"); f:close()
    return { i = i }
  end }
