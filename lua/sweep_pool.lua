-- tsim.sweep_pool — running the tasks of a sweep in this process or in a pool of
-- forked workers (tsim.proc, src/lua/l_proc.c), and the progress line.
--
--   exec_task(ctx, run, k, inproc) -> record { k =, ok =, result = | error =, wall = }
--   run_local(fn, ctx, run, todo, nworkers, on_record, progress, quiet)
--     nworkers = 0: in this process; else a pool with dynamic scheduling (a worker
--     asks for the next task when it finishes one); a worker that dies has its task
--     tried once more in a new worker.  on_record(rec) is called in the parent as
--     tasks finish (in completion order).
--   progress_meter(fn, enabled, total, already) -> state, show(), done()
local tsim = require "tsim"
local serialize = require "tsim.serialize"
local U = require "tsim.sweep_util"
local S = require "tsim.sweep_stats"
local G = require "tsim.sweep_grid"
local P = tsim.proc
local copy, clock, warn, raise = U.copy, U.clock, U.warn, U.raise
local check_result, task_of = S.check_result, G.task_of

local function exec_task(ctx, run, k, inproc)
  local t = task_of(ctx, k)
  local t0 = clock()
  local ok, res
  if ctx.kind == "ensemble" then
    ok, res = pcall(run, t.seed, t.replica)
  else
    ok, res = pcall(run, copy(t.params), t.seed, t.replica)
  end
  if not ok and inproc and tostring(res):find("interrupted$") then error(res, 0) end
  if ok then
    local err = check_result(res)
    if err then ok, res = false, err end
  end
  local rec = { k = k, ok = ok, wall = clock() - t0 }
  if ok then rec.result = res else rec.error = tostring(res) end
  return rec
end

-- A task's record as the message a worker sends back (a result that cannot be
-- serialized makes the task fail).
local function encode_record(rec)
  local ok, payload = pcall(serialize.dump, rec)
  if not ok then
    payload = serialize.dump{ k = rec.k, ok = false, error = "cannot serialize the result: " .. tostring(payload),
                              wall = rec.wall }
  end
  return payload
end

-- Local pool of forked workers.  on_record(rec) is called in the parent as tasks
-- finish (in completion order).
local function child_main(ctx, run, fd)
  -- one core per worker process: the workers already fill the cores
  pcall(tsim.threads, 1)
  while true do
    local msg = P.recv(fd)
    if not msg then return end
    local k = math.tointeger(tonumber(msg))
    if not k then return end
    local rec = exec_task(ctx, run, k, false)
    local payload = encode_record(rec)
    io.stdout:flush()
    if not P.send(fd, payload) then return end
  end
end

local function run_local(fn, ctx, run, todo, nworkers, on_record, progress, quiet)
  if nworkers <= 0 then
    for _, k in ipairs(todo) do
      on_record(exec_task(ctx, run, k, true))
      progress()
    end
    return
  end
  -- finalise garbage now, so that no __gc (of an HDF5 file, say) runs in a worker
  collectgarbage("collect")
  collectgarbage("collect")
  local live, byfd = {}, {}
  local pool <close> = setmetatable({}, { __close = function()
    for _, w in pairs(byfd) do
      P.kill(w.pid, "KILL")
      P.close(w.fd)
      P.wait(w.pid)
    end
  end })
  local function spawn()
    local pid, fd = P.spawn()
    if not pid then raise(fn .. ": cannot start a worker: " .. tostring(fd)) end
    if pid == 0 then
      local ok, err = pcall(child_main, ctx, run, fd)
      if not ok then io.stderr:write(fn, ": worker ", P.pid(), ": ", tostring(err), "\n") end
      P.exit(ok and 0 or 3)
    end
    local w = { pid = pid, fd = fd }
    live[#live + 1] = w
    byfd[fd] = w
    return w
  end
  local queue, qh = copy(todo), 1
  local retried = {}
  local left = #todo
  for _ = 1, math.min(nworkers, #todo) do spawn() end
  while left > 0 do
    for _, w in ipairs(live) do
      if not w.k and qh <= #queue then
        w.k = queue[qh]
        qh = qh + 1
        P.send(w.fd, tostring(w.k)) -- a dead worker shows up in poll below
      end
    end
    local fds = {}
    for _, w in ipairs(live) do if w.k then fds[#fds + 1] = w.fd end end
    local ready = P.poll(fds, 0.25)
    for _, fd in ipairs(ready) do
      local w = byfd[fd]
      local msg = P.recv(fd)
      local rec = msg and select(2, pcall(serialize.load, msg, "=worker"))
      if type(rec) == "table" and rec.k == w.k then
        w.k = nil
        left = left - 1
        on_record(rec)
      else
        -- the worker died (killed, crashed, or exited): its task is tried once more
        P.close(fd)
        byfd[fd] = nil
        for i, x in ipairs(live) do if x == w then table.remove(live, i) break end end
        P.kill(w.pid, "KILL") -- (a garbled message from a live worker: end it too)
        local how, code, name = P.wait(w.pid)
        local why = how == "signaled" and ("killed by %s (signal %d)"):format(name, code)
                    or ("exited with status %s"):format(tostring(code))
        local k = w.k
        if k then
          if not retried[k] then
            retried[k] = true
            queue[#queue + 1] = k
            if not quiet then warn(fn, ("task %d: the worker was %s; trying the task once more"):format(k, why)) end
          else
            left = left - 1
            on_record{ k = k, ok = false, error = ("the worker running this task was %s (twice)"):format(why),
                       signal = how == "signaled" and code or nil, wall = 0.0 }
          end
        end
        if left > 0 and #live < math.min(nworkers, left) then spawn() end
      end
    end
    progress()
  end
  -- done: closing a worker's socket ends it
  for _, w in ipairs(live) do
    P.close(w.fd)
    byfd[w.fd] = nil
    P.wait(w.pid)
  end
end


-- ------------------------------------------------------------------ progress
local function clock_text(s)
  s = math.max(0, math.floor(s + 0.5))
  if s >= 3600 then return ("%d:%02d:%02d"):format(s // 3600, s % 3600 // 60, s % 60) end
  return ("%d:%02d"):format(s // 60, s % 60)
end

local function progress_meter(fn, enabled, total, already)
  local state = { done = 0, failed = 0 }
  if not enabled or total == 0 then return state, function() end, function() end end
  local t0, last = clock(), -1
  local function show(final)
    local now = clock()
    if not final and now - last < 0.2 then return end
    last = now
    local el = now - t0
    local rate = el > 0 and state.done / el or 0
    local leftn = total - state.done
    local eta = rate > 0 and leftn / rate or 0
    io.stderr:write(("\r%s: %d/%d tasks%s%s, %.3g tasks/s, elapsed %s, left %s   "):format(
      fn, state.done + already, total + already, already > 0 and (" (" .. already .. " from the journal)") or "",
      state.failed > 0 and (", " .. state.failed .. " failed") or "", rate, clock_text(el),
      rate > 0 and clock_text(eta) or "?"))
    io.stderr:flush()
  end
  local function done() show(true); io.stderr:write("\n"); io.stderr:flush() end
  return state, function() show(false) end, done
end

return {
  exec_task = exec_task,
  encode_record = encode_record,
  run_local = run_local,
  clock_text = clock_text,
  progress_meter = progress_meter,
}
