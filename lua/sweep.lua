-- tsim.sweep — ensembles, parameter sweeps and phase diagrams (docs/sweeps.md).
--
--   tsim.ensemble{ replicas =, seed =, run = function(seed, i) return result end, ... }
--   tsim.sweep{ params = { phi = {...}, rate = {...} }, replicas =, seed =,
--               run = function(p, seed, i) return result end, output = "sweep.h5", ... }
--   tsim.phase_diagram{ sweep = s, x = "mu_np", y = "mu_rest", field = "sigma_P" }
--   tsim.merge("out.h5", "slice1.h5", "slice2.h5", ...)        (tsim --merge ...)
--   tsim.task_seed(seed, k)
--
-- Tasks (point p, replica r) are numbered k = (p - 1) * replicas + r.  Each task's seed
-- is the k-th output of splitmix64 seeded with the sweep seed, shifted right by 12 bits
-- (task_seed below), so results do not depend on the number of workers or the order
-- they finish in.  Tasks run in worker processes forked from the caller (tsim.proc, in
-- src/lua/l_proc.c), or over MPI ranks in an MPI=1 build under mpirun (tsim.mpi,
-- src/lua/l_mpi.c).  Every finished task is appended to `<output>.journal` (one
-- serialized record with its length and checksum, fsync'ed), so a killed sweep started
-- again skips what is done; the HDF5 output is written from the journal's records, in
-- task order, at the end.
--
-- Installed by lua/init.lua: this module returns a function taking the module table.
local serialize = require "tsim.serialize"
local options = require "tsim.options"

return function(M)
  local P = M.proc

  -- ------------------------------------------------------------------ seeds
  local GOLDEN = 0x9E3779B97F4A7C15 -- wraps to a 64-bit integer (Lua 5.4 hex literals)
  local function mix64(z)
    z = (z ~ (z >> 30)) * 0xBF58476D1CE4E5B9
    z = (z ~ (z >> 27)) * 0x94D049BB133111EB
    return z ~ (z >> 31)
  end
  --- tsim.task_seed(seed, k): splitmix64 output k (state = seed + k * 0x9E3779B97F4A7C15,
  -- mixed), shifted right by 12: an integer in [0, 2^52).
  local function task_seed(seed, k)
    return mix64(seed + k * GOLDEN) >> 12
  end

  -- ------------------------------------------------------------------ helpers
  local function name_ok(s)
    return type(s) == "string" and #s > 0 and #s <= 64 and s:find("^[%w_.+-]+$") ~= nil and s ~= "." and s ~= ".."
  end

  local function fmt_value(v)
    if math.type(v) == "float" then return ("%.6g"):format(v) end
    return tostring(v)
  end

  local function params_text(names, p)
    local parts = {}
    for _, n in ipairs(names) do parts[#parts + 1] = n .. " = " .. fmt_value(p[n]) end
    return table.concat(parts, ", ")
  end

  local function copy(t)
    local c = {}
    for k, v in pairs(t) do c[k] = v end
    return c
  end

  local function file_exists(path)
    local f = io.open(path, "rb")
    if f then f:close() return true end
    return false
  end

  local function warn(fn, msg)
    io.stderr:write(fn, ": ", msg, "\n")
    io.stderr:flush()
  end

  local function clock() return M.clock and M.clock() or os.time() end

  -- ------------------------------------------------------------------ results
  -- A result is a table of numbers, arrays of numbers, and nested tables of those.
  -- check_result returns nil if fine, else the reason.
  local function classify(t)
    -- "array" (all values numbers at keys 1..n, or empty) or "group"
    local n = #t
    local count = 0
    for k, v in pairs(t) do
      count = count + 1
      if not (math.type(k) == "integer" and k >= 1 and k <= n and type(v) == "number") then return "group" end
    end
    if count ~= n then return "group" end
    return "array"
  end

  local function check_value(v, path, depth)
    local tv = type(v)
    if tv == "number" then
      if v ~= v or v == math.huge or v == -math.huge then
        return ("field '%s' is not finite (%s)"):format(path, tostring(v))
      end
      return nil
    end
    if tv ~= "table" then
      return ("field '%s' is a %s (a result holds numbers, arrays of numbers and tables of those)"):format(path, tv)
    end
    if depth > 16 then return ("field '%s' is nested too deeply"):format(path) end
    if classify(v) == "array" then
      for i = 1, #v do
        local x = v[i]
        if x ~= x or x == math.huge or x == -math.huge then
          return ("field '%s'[%d] is not finite (%s)"):format(path, i, tostring(x))
        end
      end
      return nil
    end
    for k, x in pairs(v) do
      local kp
      if math.type(k) == "integer" and k >= 1 then kp = tostring(k)
      elseif name_ok(k) then kp = k
      else
        return ("field '%s' has a key %s (keys are names of [A-Za-z0-9_.+-] or positive integers)"):format(
          path, type(k) == "string" and ("'" .. k .. "'") or tostring(k))
      end
      local err = check_value(x, path == "" and kp or (path .. "/" .. kp), depth + 1)
      if err then return err end
    end
    return nil
  end

  local function check_result(r)
    if type(r) ~= "table" then
      return ("run returned %s; it must return a table of numbers and arrays of numbers"):format(
        r == nil and "nothing" or ("a " .. type(r)))
    end
    if next(r) ~= nil and classify(r) == "array" then
      return "run returned an array; return a table of named fields, e.g. { curve = {...} }"
    end
    local err = check_value(r, "", 0)
    return err and ("result " .. err) or nil
  end

  -- Flatten a result into fields[path] = { keys = {...}, value = number | array }.
  local function flatten(r, out, keys, prefix)
    for k, v in pairs(r) do
      local kk = copy(keys)
      kk[#kk + 1] = k
      local path = prefix == "" and tostring(k) or (prefix .. "/" .. tostring(k))
      if type(v) == "table" and classify(v) == "group" then
        flatten(v, out, kk, path)
      else
        out[path] = { keys = kk, value = v }
      end
    end
    return out
  end

  local function set_nested(t, keys, v)
    for i = 1, #keys - 1 do
      local k = keys[i]
      if t[k] == nil then t[k] = {} end
      t = t[k]
    end
    t[keys[#keys]] = v
  end

  local function sorted_keys(t)
    local ks = {}
    for k in pairs(t) do ks[#ks + 1] = k end
    table.sort(ks)
    return ks
  end

  -- Mean and standard error (std with n - 1, over sqrt(n); 0 when n < 2), summing in
  -- replica order.
  local function mean_se(xs)
    local n = #xs
    local s = 0
    for i = 1, n do s = s + xs[i] end
    local m = s / n
    if n < 2 then return m, 0.0 end
    local q = 0
    for i = 1, n do local d = xs[i] - m; q = q + d * d end
    return m, math.sqrt(q / (n - 1) / n)
  end

  -- Statistics of one point from its successful results (replica order).
  local function point_stats(results)
    local flats = {}
    for i, r in ipairs(results) do flats[i] = flatten(r, {}, {}, "") end
    local paths = {}
    for _, fl in ipairs(flats) do for path, f in pairs(fl) do paths[path] = paths[path] or f.keys end end
    local st = { mean = {}, se = {}, count = {}, fields = {}, truncated = {}, notes = {} }
    for _, path in ipairs(sorted_keys(paths)) do
      local vals, nnum, ntab = {}, 0, 0
      for _, fl in ipairs(flats) do
        local f = fl[path]
        if f then
          vals[#vals + 1] = f.value
          if type(f.value) == "number" then nnum = nnum + 1 else ntab = ntab + 1 end
        end
      end
      local keys = paths[path]
      if nnum > 0 and ntab > 0 then
        st.notes[#st.notes + 1] = ("field '%s' is a number in some replicas and an array in others: no statistics"):format(path)
      elseif nnum > 0 then
        local m, se = mean_se(vals)
        st.fields[path] = { kind = "scalar", mean = m, se = se, n = #vals, keys = keys }
        set_nested(st.mean, keys, m)
        set_nested(st.se, keys, se)
        set_nested(st.count, keys, #vals)
      else
        local short, long = math.huge, 0
        for _, a in ipairs(vals) do short = math.min(short, #a); long = math.max(long, #a) end
        local ma, sa = {}, {}
        local col = {}
        for j = 1, short do
          for i, a in ipairs(vals) do col[i] = a[j] end
          ma[j], sa[j] = mean_se(col)
        end
        st.fields[path] = { kind = "array", mean = ma, se = sa, n = #vals, keys = keys, length = short,
                            longest = long }
        if short ~= long then
          st.truncated[path] = { shortest = short, longest = long }
          st.notes[#st.notes + 1] = ("field '%s': arrays of lengths %d..%d, statistics over the first %d entries"):format(
            path, short, long, short)
        end
        set_nested(st.mean, keys, ma)
        set_nested(st.se, keys, sa)
        set_nested(st.count, keys, #vals)
      end
    end
    return st
  end

  -- ------------------------------------------------------------------ the task list
  -- ctx: everything that defines the sweep (kind, seed, replicas, names, points, grid),
  -- reconstructible from its signature (merge needs nothing else).
  local function make_ctx(kind, seed, replicas, names, points, grid)
    local ctx = { kind = kind, seed = seed, replicas = replicas, names = names, points = points, grid = grid }
    ctx.signature = serialize.dump{ version = 1, kind = kind, seed = seed, replicas = replicas, names = names,
                                    points = points, grid = grid or false }
    ctx.ntasks = #points * replicas
    ctx.width = #tostring(math.max(ctx.ntasks, 1))
    return ctx
  end

  local function ctx_from_signature(sig, where)
    local ok, s = pcall(serialize.load, sig, "=" .. where)
    if not ok or type(s) ~= "table" or s.version ~= 1 then
      error(("tsim.merge: '%s' does not hold a tsim sweep signature"):format(where), 0)
    end
    return make_ctx(s.kind, s.seed, s.replicas, s.names, s.points, s.grid or nil)
  end

  local function task_of(ctx, k)
    local p = (k - 1) // ctx.replicas + 1
    local r = (k - 1) % ctx.replicas + 1
    return { index = k, point = p, replica = r, seed = task_seed(ctx.seed, k), params = ctx.points[p] }
  end

  local function grid_points(fn, params, level)
    if type(params) ~= "table" then error(fn .. ": field 'params' must be a table { name = {values...} }", level) end
    local names = sorted_keys(params)
    for _, n in ipairs(names) do
      if not name_ok(n) then
        error(("%s: parameter name '%s' must be 1..64 characters of [A-Za-z0-9_.+-]"):format(fn, tostring(n)), level)
      end
    end
    if #names == 0 then error(fn .. ": field 'params' is empty (use tsim.ensemble for replicas only)", level) end
    local grid = {}
    for _, n in ipairs(names) do
      local v = params[n]
      if type(v) ~= "table" then v = { v } end
      if #v == 0 then error(("%s: parameter '%s' has no values"):format(fn, n), level) end
      for i = 1, #v do
        local x = v[i]
        local tx = type(x)
        if not (tx == "number" or tx == "string" or tx == "boolean") then
          error(("%s: parameter '%s' value %d is a %s (numbers, strings or booleans)"):format(fn, n, i, tx), level)
        end
        if tx == "number" and (x ~= x or x == math.huge or x == -math.huge) then
          error(("%s: parameter '%s' value %d is not finite"):format(fn, n, i), level)
        end
      end
      grid[n] = copy(v)
    end
    -- cartesian product, the first name (in sorted order) varying slowest
    local points = { {} }
    for _, n in ipairs(names) do
      local nxt = {}
      for _, base in ipairs(points) do
        for _, x in ipairs(grid[n]) do
          local q = copy(base)
          q[n] = x
          nxt[#nxt + 1] = q
        end
      end
      points = nxt
    end
    return names, points, grid
  end

  local function explicit_points(fn, pts, level)
    if type(pts) ~= "table" or #pts == 0 then error(fn .. ": field 'points' must be a non-empty array of parameter tables", level) end
    local names, seen = {}, {}
    for i, p in ipairs(pts) do
      if type(p) ~= "table" then error(("%s: points[%d] must be a table of parameters"):format(fn, i), level) end
      for k, x in pairs(p) do
        if not name_ok(k) then error(("%s: points[%d] has a bad parameter name '%s'"):format(fn, i, tostring(k)), level) end
        local tx = type(x)
        if not (tx == "number" or tx == "string" or tx == "boolean") then
          error(("%s: points[%d].%s is a %s (numbers, strings or booleans)"):format(fn, i, k, tx), level)
        end
        if not seen[k] then seen[k] = true; names[#names + 1] = k end
      end
    end
    table.sort(names)
    for i, p in ipairs(pts) do
      for _, n in ipairs(names) do
        if p[n] == nil then error(("%s: points[%d] lacks parameter '%s' (every point needs all of them)"):format(fn, i, n), level) end
      end
    end
    local points = {}
    for i, p in ipairs(pts) do points[i] = copy(p) end
    return names, points
  end

  -- ------------------------------------------------------------------ journal
  -- Records: "<bytes> <fnv1a>\n<payload>\n", payload = serialize.dump(record).  The
  -- first record is the header { journal = "tsim.sweep", signature =, slice = }.
  local function parse_journal(text)
    local recs, pos, good = {}, 1, 0
    while pos <= #text do
      local a, b, len, sum = text:find("^(%d+) (%x+)\n", pos)
      if not a then break end
      len = tonumber(len)
      local payload = text:sub(b + 1, b + len)
      if #payload < len or text:sub(b + len + 1, b + len + 1) ~= "\n" or P.fnv1a(payload) ~= sum then break end
      local ok, rec = pcall(serialize.load, payload, "=journal")
      if not ok or type(rec) ~= "table" then break end
      recs[#recs + 1] = rec
      pos = b + len + 2
      good = pos - 1
    end
    return recs, good
  end

  local function read_journal(path)
    local f = io.open(path, "rb")
    if not f then return nil end
    local text = f:read("a")
    f:close()
    local recs, good = parse_journal(text)
    return recs, good, #text
  end

  local function encode_record(rec)
    local payload = serialize.dump(rec)
    return ("%d %s\n%s\n"):format(#payload, P.fnv1a(payload), payload)
  end

  local function check(ok, err, what)
    if not ok then error(what .. ": " .. tostring(err), 0) end
    return ok
  end

  local Journal = {}
  Journal.__index = Journal
  -- A record is written at once (write(2): it survives a SIGKILL of the sweep) and
  -- fsync'ed if the last fsync is 0.1 s old, else at the next record or at close (a
  -- machine crash loses at most the last 0.1 s of records; a torn one is detected).
  function Journal:sync()
    if self.dirty then
      check(P.fsync(self.fd), nil, "tsim.sweep: fsync of the journal '" .. self.path .. "'")
      self.dirty, self.synced = false, clock()
    end
  end
  function Journal:add(rec)
    check(P.write(self.fd, encode_record(rec)), nil, "tsim.sweep: writing the journal '" .. self.path .. "'")
    self.dirty = true
    if clock() - (self.synced or -1) >= 0.1 then self:sync() end
  end
  function Journal:close()
    if self.fd then
      local ok, err = pcall(self.sync, self)
      P.close(self.fd)
      self.fd = nil
      if not ok then error(err, 0) end
    end
  end
  Journal.__close = Journal.close

  -- Open (and on resume read) the journal; returns the journal and the records found.
  local function open_journal(fn, path, header, resume)
    local found = {}
    if resume then
      local recs, good, size = read_journal(path)
      if recs then
        local h = recs[1]
        if not h or h.journal ~= "tsim.sweep" then
          error(("%s: '%s' is not a tsim sweep journal; remove it or choose another output"):format(fn, path), 0)
        end
        if h.signature ~= header.signature or serialize.dump(h.slice or false) ~= serialize.dump(header.slice or false) then
          error(("%s: the journal '%s' belongs to a different sweep (its parameters, replicas, seed or slice differ);" ..
                 " delete it, or pass resume = false to start over"):format(fn, path), 0)
        end
        for i = 2, #recs do found[#found + 1] = recs[i] end
        if good < size then
          warn(fn, ("journal '%s': dropped %d bytes of an unfinished record at its end (a killed run)"):format(path, size - good))
          check(P.truncate(path, good))
        end
        local fd = check(P.open_append(path), nil, fn .. ": opening the journal")
        return setmetatable({ fd = fd, path = path }, Journal), found
      end
    end
    os.remove(path)
    local fd, err = P.open_append(path)
    if not fd then error(fn .. ": cannot create the journal: " .. tostring(err), 0) end
    local j = setmetatable({ fd = fd, path = path }, Journal)
    j:add(header)
    return j, found
  end

  -- ------------------------------------------------------------------ running tasks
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

  -- Local pool of forked workers.  on_record(rec) is called in the parent as tasks
  -- finish (in completion order).
  local function child_main(ctx, run, fd)
    -- one core per worker process: the workers already fill the cores
    if type(M.threads) == "function" then pcall(M.threads, 1) end
    while true do
      local msg = P.recv(fd)
      if not msg then return end
      local k = math.tointeger(tonumber(msg))
      if not k then return end
      local rec = exec_task(ctx, run, k, false)
      local ok, payload = pcall(serialize.dump, rec)
      if not ok then payload = serialize.dump{ k = k, ok = false, error = "cannot serialize the result: " .. tostring(payload), wall = rec.wall } end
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
      if not pid then error(fn .. ": cannot start a worker: " .. tostring(fd), 0) end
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

  -- MPI: rank 0 hands out tasks as ranks ask (dynamic scheduling), gathers the records,
  -- and broadcasts them so that every rank returns the same table.
  local TAG_READY, TAG_TASK, TAG_RESULT = 1, 2, 3
  local function run_mpi(fn, ctx, run, todo, on_record, progress, mpi)
    local rank, size = mpi.rank, mpi.size
    if rank ~= 0 then
      -- one core per rank (as for forked workers), unless TSIM_THREADS says otherwise
      if type(M.threads) == "function" and not os.getenv("TSIM_THREADS") then pcall(M.threads, 1) end
      mpi.send(0, TAG_READY, "")
      while true do
        local _, _, msg = mpi.recv(0, TAG_TASK)
        if msg == "stop" then break end
        local k = math.tointeger(tonumber(msg))
        local rec = exec_task(ctx, run, k, false)
        local ok, payload = pcall(serialize.dump, rec)
        if not ok then payload = serialize.dump{ k = k, ok = false, error = "cannot serialize the result: " .. tostring(payload), wall = rec.wall } end
        io.stdout:flush()
        mpi.send(0, TAG_RESULT, payload)
      end
      return
    end
    local qh, stopped = 1, 0
    while stopped < size - 1 do
      local src, tag, msg = mpi.recv_any(0.25)
      if src then
        if tag == TAG_RESULT then
          on_record(serialize.load(msg, "=rank " .. src))
        end
        if qh <= #todo then
          mpi.send(src, TAG_TASK, tostring(todo[qh]))
          qh = qh + 1
        else
          mpi.send(src, TAG_TASK, "stop")
          stopped = stopped + 1
        end
      end
      progress()
    end
  end

  local function mpi_context()
    local mpi = M.mpi
    if mpi and mpi.launched() then
      local rank, size = mpi.init()
      if size > 1 then return { rank = rank, size = size, send = mpi.send, recv = mpi.recv, recv_any = mpi.recv_any,
                                bcast = mpi.bcast, abort = mpi.abort } end
      return nil
    end
    if not mpi then
      local r = tonumber(os.getenv("OMPI_COMM_WORLD_RANK") or os.getenv("PMI_RANK") or os.getenv("PMIX_RANK") or "")
      local n = tonumber(os.getenv("OMPI_COMM_WORLD_SIZE") or os.getenv("PMI_SIZE") or "")
      if r and n and n > 1 then
        error(("tsim.sweep: started by mpirun with %d ranks, but this tsim was built without MPI (build it with" ..
               " make MPI=1); otherwise every rank would run the whole sweep"):format(n), 0)
      end
    end
    return nil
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

  -- ------------------------------------------------------------------ output
  local function unit_of(units, name) return (units and units[name]) or "1" end

  local function record_map(records)
    local byk = {}
    for _, r in ipairs(records) do byk[r.k] = r end
    return byk
  end

  -- Build the returned table (and what the writer needs) from the records.
  local function assemble(ctx, byk, slice)
    local s = { kind = ctx.kind, seed = ctx.seed, replicas = ctx.replicas, names = ctx.names, grid = ctx.grid,
                ntasks = ctx.ntasks, points = {}, tasks = {}, failed = {}, slice = slice }
    for p, params in ipairs(ctx.points) do
      s.points[p] = { index = p, params = copy(params), replicas = {}, replica = {}, seeds = {}, tasks = {}, failed = {} }
    end
    for k = 1, ctx.ntasks do
      local t = task_of(ctx, k)
      local r = byk[k]
      local pt = s.points[t.point]
      pt.tasks[#pt.tasks + 1] = k
      t.params = copy(t.params)
      if r then
        t.ok, t.wall = r.ok, r.wall
        if r.ok then
          t.result = r.result
          pt.replicas[#pt.replicas + 1] = r.result
          pt.replica[#pt.replica + 1] = t.replica
          pt.seeds[#pt.seeds + 1] = t.seed
        else
          t.error, t.signal = r.error, r.signal
          s.failed[#s.failed + 1] = t
          pt.failed[#pt.failed + 1] = t
        end
      else
        t.ok = nil -- not run (another slice)
      end
      s.tasks[k] = t
    end
    for _, pt in ipairs(s.points) do
      local st = point_stats(pt.replicas)
      pt.n = #pt.replicas
      pt.mean, pt.se, pt.count, pt.stats = st.mean, st.se, st.count, st.fields
      if next(st.truncated) then pt.truncated = st.truncated end
      if #st.notes > 0 then pt.notes = st.notes end
    end
    return s
  end

  local function pad(ctx, k) return ("%0" .. ctx.width .. "d"):format(k) end

  local function param_column(f, base, name, values, units)
    -- numbers as they are; strings and booleans as 1-based indices into
    -- /parameters/<base>/values/<name>/<j>
    local numeric = true
    for _, v in ipairs(values) do if type(v) ~= "number" then numeric = false end end
    if numeric then return values, unit_of(units, name) end
    local idx, col = {}, {}
    local list = {}
    for _, v in ipairs(values) do
      local key = type(v) .. ":" .. tostring(v)
      if not idx[key] then list[#list + 1] = v; idx[key] = #list end
    end
    for i, v in ipairs(list) do f:param(("sweep/values/%s/%d"):format(name, i), type(v) == "boolean" and v or tostring(v)) end
    for i, v in ipairs(values) do col[i] = idx[type(v) .. ":" .. tostring(v)] end
    return col, "1"
  end

  local function write_phase(f, ph)
    local base = "/tsim/phase/" .. ph.name
    f:param("phase/" .. ph.name .. "/field", ph.field)
    f:param("phase/" .. ph.name .. "/x", ph.xname)
    f:param("phase/" .. ph.name .. "/y", ph.yname)
    for n, v in pairs(ph.fixed or {}) do f:param("phase/" .. ph.name .. "/fixed/" .. n, v) end
    f:dataset(base .. "/x", ph.xunit, ph.x)
    f:dataset(base .. "/y", ph.yunit, ph.y)
    f:dataset(base .. "/mean", ph.unit, ph.mean)
    f:dataset(base .. "/se", ph.unit, ph.se)
    f:dataset(base .. "/n", "1", ph.n)
  end

  local function write_output(fn, path, ctx, s, units, phases)
    if not M.h5 then error(fn .. ": HDF5 output is not available in this build", 0) end
    local tmp = path .. ".tmp"
    local f <close> = M.h5.create{ path = tmp, overwrite = true }
    local T, Pn = ctx.ntasks, #ctx.points
    f:param("sweep/kind", ctx.kind)
    f:param("sweep/seed", ctx.seed, "1")
    f:param("sweep/replicas", ctx.replicas, "1")
    f:param("sweep/points", Pn, "1")
    f:param("sweep/tasks", T, "1")
    f:param("sweep/names", table.concat(ctx.names, ","))
    f:param("sweep/seed_rule", "task k = (point - 1) * replicas + replica; seed_k = splitmix64 output k of the sweep seed >> 12")
    f:param("sweep/nfailed", #s.failed, "1")
    f:param("tsim_version", M.version or "?")
    if s.slice then
      f:param("sweep/slice/task", s.slice.task, "1")
      f:param("sweep/slice/tasks", s.slice.tasks, "1")
    end
    -- parameters of every point and of every task
    for _, n in ipairs(ctx.names) do
      local pv, tv = {}, {}
      for p, q in ipairs(ctx.points) do pv[p] = q[n] end
      for k = 1, T do tv[k] = ctx.points[s.tasks[k].point][n] end
      local col, u = param_column(f, "sweep", n, pv, units)
      f:dataset("/tsim/sweep/points/params/" .. n, u, col)
      col, u = param_column(f, "sweep", n, tv, units)
      f:dataset("/tsim/sweep/tasks/params/" .. n, u, col)
      if ctx.grid then
        col, u = param_column(f, "sweep", n, ctx.grid[n], units)
        f:dataset("/tsim/sweep/grid/" .. n, u, col)
      end
    end
    local tp, tr, ts, tst, wall = {}, {}, {}, {}, {}
    local scalar_fields = {}
    for k = 1, T do
      local t = s.tasks[k]
      tp[k], tr[k], ts[k] = t.point, t.replica, t.seed
      tst[k] = t.ok == true and 1 or t.ok == false and 0 or -1
      wall[k] = t.wall or 0.0
      if t.ok then
        for fpath, fl in pairs(flatten(t.result, {}, {}, "")) do
          local v = fl.value
          f:dataset("/tsim/sweep/task/" .. pad(ctx, k) .. "/" .. fpath, unit_of(units, fpath),
                    type(v) == "number" and { v } or v)
          if type(v) == "number" then
            if scalar_fields[fpath] == nil then scalar_fields[fpath] = {} end
            if scalar_fields[fpath] then scalar_fields[fpath][k] = v end
          else
            scalar_fields[fpath] = false
          end
        end
      elseif t.ok == false then
        local b = "sweep/failed/" .. pad(ctx, k) .. "/"
        f:param(b .. "error", t.error or "?")
        if t.signal then f:param(b .. "signal", t.signal, "1") end
      end
    end
    f:dataset("/tsim/sweep/tasks/point", "1", tp)
    f:dataset("/tsim/sweep/tasks/replica", "1", tr)
    f:dataset("/tsim/sweep/tasks/seed", "1", ts)
    f:dataset("/tsim/sweep/tasks/status", "1", tst)
    for _, fpath in ipairs(sorted_keys(scalar_fields)) do
      local byk = scalar_fields[fpath]
      if byk then
        local col = {}
        for k = 1, T do col[k] = byk[k] or 0.0 end
        f:dataset("/tsim/sweep/tasks/result/" .. fpath, unit_of(units, fpath), col)
      end
    end
    -- statistics per point
    local np, tables = {}, {}
    for p, pt in ipairs(s.points) do
      np[p] = pt.n
      local base = "/tsim/sweep/point/" .. pad({ width = #tostring(Pn) }, p) .. "/"
      for _, fpath in ipairs(sorted_keys(pt.stats)) do
        local st = pt.stats[fpath]
        local u = unit_of(units, fpath)
        if st.kind == "scalar" then
          f:dataset(base .. "mean/" .. fpath, u, { st.mean })
          f:dataset(base .. "se/" .. fpath, u, { st.se })
          if tables[fpath] == nil then tables[fpath] = {} end
          if tables[fpath] then tables[fpath][p] = st end
        else
          f:dataset(base .. "mean/" .. fpath, u, st.mean)
          f:dataset(base .. "se/" .. fpath, u, st.se)
          if st.length ~= st.longest then f:dataset(base .. "length/" .. fpath, "1", { st.length, st.longest }) end
          tables[fpath] = false
        end
        f:dataset(base .. "n/" .. fpath, "1", { st.n })
      end
    end
    f:dataset("/tsim/sweep/points/n", "1", np)
    for _, fpath in ipairs(sorted_keys(tables)) do
      local byp = tables[fpath]
      if byp then
        local m, se, n = {}, {}, {}
        for p = 1, Pn do
          local st = byp[p]
          m[p], se[p], n[p] = st and st.mean or 0.0, st and st.se or 0.0, st and st.n or 0
        end
        local u = unit_of(units, fpath)
        f:dataset("/tsim/sweep/points/mean/" .. fpath, u, m)
        f:dataset("/tsim/sweep/points/se/" .. fpath, u, se)
        f:dataset("/tsim/sweep/points/count/" .. fpath, "1", n)
      end
    end
    for _, ph in ipairs(phases or {}) do write_phase(f, ph) end
    -- timing metadata (differs from run to run; everything else does not)
    f:dataset("/tsim/sweep/timing/wall", "s", wall)
    f:close{ complete = true }
    local ok, err = os.rename(tmp, path)
    if not ok then error(fn .. ": cannot move the output into place: " .. tostring(err), 0) end
  end

  -- ------------------------------------------------------------------ the driver
  local common_spec = {
    replicas = { kind = "integer", default = 1, min = 1, max = 1e8 },
    seed = { kind = "integer", default = 1, min = 0, max = 2 ^ 53 - 1 },
    run = { kind = "function", required = true },
    workers = { kind = "integer", min = 0, max = 4096 },
    output = { kind = "string" },
    resume = { kind = "boolean", default = true },
    overwrite = { kind = "boolean", default = false },
    progress = { kind = "boolean" },
    units = { kind = "table" },
    slice = { kind = "table" },
    quiet = { kind = "boolean", default = false },
  }
  local sweep_spec = copy(common_spec)
  sweep_spec.params = { kind = "table" }
  sweep_spec.points = { kind = "table" }

  local function slice_output(path, sl)
    local base, ext = path:match("^(.*)(%.[hH]5)$")
    if base then return ("%s.task%dof%d%s"):format(base, sl.task, sl.tasks, ext) end
    return ("%s.task%dof%d"):format(path, sl.task, sl.tasks)
  end

  local function check_slice(fn, sl)
    if sl == nil then return nil end
    local I, N = math.tointeger(sl.task), math.tointeger(sl.tasks)
    if not I or not N or N < 1 or I < 1 or I > N then
      error(("%s: slice must be { task = I, tasks = N } with 1 <= I <= N, got task = %s, tasks = %s"):format(
        fn, tostring(sl.task), tostring(sl.tasks)), 0)
    end
    if N == 1 then return nil end
    return { task = I, tasks = N }
  end

  local function drive(fn, kind, o, ctx)
    local slice = check_slice(fn, o.slice or M.slice)
    local mpi = mpi_context()
    local master = not mpi or mpi.rank == 0
    local output = o.output
    if output and slice then output = slice_output(output, slice) end
    local journal_path = output and (output .. ".journal")
    local header = { journal = "tsim.sweep", signature = ctx.signature, slice = slice, units = o.units }
    local records, journal = {}, nil
    local function body()
      local found = {}
      if master and output then
        if not o.overwrite and file_exists(output) and not file_exists(journal_path) then
          error(("%s: '%s' exists and has no journal beside it (not this sweep's); pass overwrite = true to replace it"):format(fn, output), 0)
        end
        journal, found = open_journal(fn, journal_path, header, o.resume)
      end
      -- what is done already (failed tasks are tried again)
      local byk = {}
      for _, r in ipairs(found) do
        if type(r.k) == "number" and r.k >= 1 and r.k <= ctx.ntasks then byk[r.k] = r end
      end
      local todo = {}
      for k = 1, ctx.ntasks do
        local mine = not slice or (k - 1) % slice.tasks == slice.task - 1
        if mine and not (byk[k] and byk[k].ok) then todo[#todo + 1] = k end
      end
      local skipped = 0
      for _, r in pairs(byk) do if r.ok then skipped = skipped + 1 end end
      if master and skipped > 0 and not o.quiet then
        warn(fn, ("resuming '%s': %d finished tasks from the journal, %d to run"):format(output, skipped, #todo))
      end
      local want = o.progress
      if want == nil then want = M.isatty and M.isatty(2) or false end
      local state, progress, done = progress_meter(fn, master and want, #todo, skipped)
      local function on_record(rec)
        byk[rec.k] = rec
        if journal then journal:add(rec) end
        state.done = state.done + 1
        if not rec.ok then state.failed = state.failed + 1 end
        if not rec.ok and not o.quiet then
          local t = task_of(ctx, rec.k)
          local where = #ctx.names > 0 and (params_text(ctx.names, t.params) .. ", ") or ""
          if want then io.stderr:write("\n") end
          warn(fn, ("task %d of %d (%sreplica %d, seed %d) failed: %s"):format(rec.k, ctx.ntasks, where, t.replica,
               t.seed, tostring(rec.error)))
        end
      end
      if mpi then
        run_mpi(fn, ctx, o.run, todo, on_record, progress, mpi)
      else
        local nw = o.workers
        if nw == nil then nw = P and P.ncpu() or 0 end
        if not P then nw = 0 end
        run_local(fn, ctx, o.run, todo, math.min(nw, #todo), on_record, progress, o.quiet)
      end
      done()
      if journal then journal:close() end
      for _, r in pairs(byk) do records[#records + 1] = r end
      table.sort(records, function(a, b) return a.k < b.k end)
    end
    if mpi then
      local ok, err = pcall(body)
      if not ok then
        io.stderr:write(fn, ": rank ", mpi.rank, ": ", tostring(err), "\n")
        io.stderr:flush()
        mpi.abort(1)
      end
      -- every rank returns the same table
      local text = mpi.bcast(mpi.rank == 0 and serialize.dump(records) or nil)
      records = serialize.load(text, "=records")
    else
      local ok, err = pcall(body)
      if journal then journal:close() end
      if not ok then error(err, 0) end
    end
    local s = assemble(ctx, record_map(records), slice)
    s.output = output
    s.journal = journal_path
    s._ctx, s._units, s._phases, s._master = ctx, o.units, {}, master
    if master and output then write_output(fn, output, ctx, s, o.units, s._phases) end
    if master and #s.failed > 0 and not o.quiet then
      warn(fn, ("%d of %d tasks failed (listed in the result's .failed%s)"):format(#s.failed, ctx.ntasks,
           output and (" and under /parameters/sweep/failed in " .. output) or ""))
    end
    return s
  end

  --- tsim.sweep{ params = { name = {values...}, ... } | points = { {name = v, ...}, ... },
  --              replicas = 1, seed = 1, run = function(p, seed, i) ... end, workers =,
  --              output =, resume = true, overwrite = false, progress =, units = {} }
  function M.sweep(opts)
    local fn = "tsim.sweep"
    local o = options.check(fn, opts, sweep_spec)
    if (o.params == nil) == (o.points == nil) then error(fn .. ": give exactly one of 'params' (a grid) or 'points' (a list)", 2) end
    if o.units ~= nil then
      for k, v in pairs(o.units) do
        if type(k) ~= "string" or type(v) ~= "string" then error(fn .. ": field 'units' maps names to unit strings", 2) end
      end
    end
    local names, points, grid
    if o.params then names, points, grid = grid_points(fn, o.params, 3)
    else names, points = explicit_points(fn, o.points, 3) end
    local ctx = make_ctx("sweep", o.seed, o.replicas, names, points, grid)
    return drive(fn, "sweep", o, ctx)
  end

  --- tsim.ensemble{ replicas =, seed = 1, run = function(seed, i) ... end, workers =, output =, ... }
  -- -> { replicas = {results}, mean =, se =, count =, n =, seeds =, failed =, tasks =, ... }
  function M.ensemble(opts)
    local fn = "tsim.ensemble"
    local o = options.check(fn, opts, common_spec)
    local ctx = make_ctx("ensemble", o.seed, o.replicas, {}, { {} }, nil)
    local s = drive(fn, "ensemble", o, ctx)
    local pt = s.points[1]
    s.mean, s.se, s.count, s.n, s.stats = pt.mean, pt.se, pt.count, pt.n, pt.stats
    s.truncated, s.notes = pt.truncated, pt.notes
    s.replica, s.seeds = pt.replica, pt.seeds
    s.replicas = pt.replicas
    s.nreplicas = ctx.replicas
    return s
  end

  -- ------------------------------------------------------------------ phase diagrams
  local phase_spec = {
    sweep = { kind = "table", required = true },
    x = { kind = "string", required = true },
    y = { kind = "string", required = true },
    field = { kind = "string", required = true },
    fixed = { kind = "table" },
    name = { kind = "string" },
    output = { kind = "string" },
    write = { kind = "boolean", default = true },
  }

  --- tsim.phase_diagram{ sweep = s, x = "mu_np", y = "mu_rest", field = "sigma_P",
  --                      fixed = { rate = 1e-5 }, output = path, name = field }
  -- -> { x = {...}, y = {...}, mean = {{...} rows over y}, se =, n =, field, xname, yname }
  -- Written to /tsim/phase/<name>/{x, y, mean, se, n} of the sweep's output (rewritten
  -- with everything it had), or of `output` if given.
  function M.phase_diagram(opts)
    local fn = "tsim.phase_diagram"
    local o = options.check(fn, opts, phase_spec)
    local s = o.sweep
    local ctx = s._ctx
    if not ctx or ctx.kind ~= "sweep" then error(fn .. ": field 'sweep' must be the table tsim.sweep returned", 2) end
    if not ctx.grid then error(fn .. ": the sweep must be a grid (params = {...}), not a list of points", 2) end
    for _, a in ipairs{ "x", "y" } do
      if not ctx.grid[o[a]] then
        error(("%s: field '%s' = '%s' is not a parameter of the sweep (%s)"):format(fn, a, o[a], table.concat(ctx.names, ", ")), 2)
      end
      for _, v in ipairs(ctx.grid[o[a]]) do
        if type(v) ~= "number" then error(("%s: parameter '%s' has non-numeric values"):format(fn, o[a]), 2) end
      end
    end
    if o.x == o.y then error(fn .. ": x and y must be different parameters", 2) end
    local fixed = {}
    for _, n in ipairs(ctx.names) do
      if n ~= o.x and n ~= o.y then
        local v = o.fixed and o.fixed[n]
        if v == nil then
          if #ctx.grid[n] == 1 then v = ctx.grid[n][1]
          else error(("%s: the sweep has a third parameter '%s': choose its value with fixed = { %s = ... }"):format(fn, n, n), 2) end
        end
        local found = false
        for _, g in ipairs(ctx.grid[n]) do if g == v then found = true end end
        if not found then error(("%s: fixed.%s = %s is not one of its values in the sweep"):format(fn, n, tostring(v)), 2) end
        fixed[n] = v
      end
    end
    local xs, ys = copy(ctx.grid[o.x]), copy(ctx.grid[o.y])
    local mean, se, cnt = {}, {}, {}
    local found_field = false
    for j = 1, #ys do mean[j], se[j], cnt[j] = {}, {}, {} end
    for _, pt in ipairs(s.points) do
      local q = pt.params
      local ok = true
      for n, v in pairs(fixed) do if q[n] ~= v then ok = false end end
      if ok then
        local i, j
        for a, v in ipairs(xs) do if v == q[o.x] then i = a end end
        for b, v in ipairs(ys) do if v == q[o.y] then j = b end end
        local st = pt.stats[o.field]
        if st and st.kind ~= "scalar" then
          error(("%s: field '%s' is an array; a phase diagram needs a number per replica"):format(fn, o.field), 2)
        end
        if st then found_field = true end
        mean[j][i] = st and st.mean or 0.0
        se[j][i] = st and st.se or 0.0
        cnt[j][i] = st and st.n or 0
      end
    end
    if not found_field then
      error(("%s: no replica has a result field '%s'"):format(fn, o.field), 2)
    end
    local name = o.name or o.field
    for part in name:gmatch("[^/]+") do
      if not name_ok(part) then error(("%s: name '%s' must be of [A-Za-z0-9_.+-] (and '/')"):format(fn, name), 2) end
    end
    local units = s._units or {}
    local ph = { name = name, field = o.field, xname = o.x, yname = o.y, x = xs, y = ys, mean = mean, se = se, n = cnt,
                 fixed = next(fixed) and fixed or nil, unit = unit_of(units, o.field), xunit = unit_of(units, o.x),
                 yunit = unit_of(units, o.y) }
    if o.write and s._master ~= false then
      if o.output then
        local f <close> = M.h5.create{ path = o.output, overwrite = true }
        f:param("tsim_version", M.version or "?")
        write_phase(f, ph)
        f:close{ complete = true }
        ph.output = o.output
      elseif s.output then
        local kept = {}
        for _, q in ipairs(s._phases) do if q.name ~= name then kept[#kept + 1] = q end end
        kept[#kept + 1] = ph
        s._phases = kept
        write_output(fn, s.output, ctx, s, s._units, kept)
        ph.output = s.output
      end
    end
    return ph
  end

  -- ------------------------------------------------------------------ merge
  --- tsim.merge(output, input1, input2, ...) or tsim.merge{ output =, inputs = {...}, partial = false }
  -- Combines the slices of a sweep (tsim script.lua --task I --tasks N) into the file a
  -- full run writes.  Each input is a slice's .h5 (its journal <input>.journal is read)
  -- or the journal itself.  The merged journal is written beside the output.
  function M.merge(a, ...)
    local fn = "tsim.merge"
    local o
    if type(a) == "table" then
      o = options.check(fn, a, { output = { kind = "string", required = true }, inputs = { kind = "table", required = true },
                                 partial = { kind = "boolean", default = false }, units = { kind = "table" },
                                 quiet = { kind = "boolean", default = false } })
    else
      o = { output = a, inputs = { ... }, partial = false }
      if type(a) ~= "string" then error("usage: tsim.merge(output, slice1, slice2, ...)", 2) end
    end
    if #o.inputs == 0 then error(fn .. ": no input files (usage: tsim --merge out.h5 slice1.h5 slice2.h5 ...)", 2) end
    local ctx, sig, byk = nil, nil, {}
    for _, inp in ipairs(o.inputs) do
      if type(inp) ~= "string" then error(fn .. ": inputs must be file names", 2) end
      local jp = inp:find("%.journal$") and inp or (inp .. ".journal")
      local recs, good, size = read_journal(jp)
      if not recs then
        error(("%s: cannot read '%s' (merge reads the journal each slice writes beside its .h5)"):format(fn, jp), 0)
      end
      local h = recs[1]
      if not h or h.journal ~= "tsim.sweep" then error(("%s: '%s' is not a tsim sweep journal"):format(fn, jp), 0) end
      if good < size and not o.quiet then warn(fn, ("'%s' ends in an unfinished record (ignored)"):format(jp)) end
      if sig and h.signature ~= sig then
        error(("%s: '%s' is a slice of a different sweep than '%s' (parameters, replicas or seed differ)"):format(
          fn, jp, o.inputs[1]), 0)
      end
      sig = h.signature
      ctx = ctx or ctx_from_signature(sig, jp)
      if o.units == nil then o.units = h.units end
      for i = 2, #recs do
        local r = recs[i]
        if type(r.k) == "number" and r.k >= 1 and r.k <= ctx.ntasks then
          local old = byk[r.k]
          if not old or (r.ok and not old.ok) then byk[r.k] = r end
        end
      end
    end
    local missing = {}
    for k = 1, ctx.ntasks do if not byk[k] then missing[#missing + 1] = k end end
    if #missing > 0 and not o.partial then
      local list = {}
      for i = 1, math.min(#missing, 10) do list[i] = tostring(missing[i]) end
      error(("%s: %d of %d tasks are in none of the inputs (tasks %s%s); give every slice, or partial = true"):format(
        fn, #missing, ctx.ntasks, table.concat(list, ", "), #missing > 10 and ", ..." or ""), 0)
    end
    local records = {}
    for k = 1, ctx.ntasks do if byk[k] then records[#records + 1] = byk[k] end end
    -- the merged journal: as a full run leaves it (header without slice, records in order)
    local jp = o.output .. ".journal"
    os.remove(jp)
    do
      local j <close> = open_journal(fn, jp, { journal = "tsim.sweep", signature = sig, units = o.units }, false)
      for _, r in ipairs(records) do j:add(r) end
    end
    local s = assemble(ctx, record_map(records), nil)
    s.output, s.journal = o.output, jp
    s._ctx, s._units, s._phases, s._master = ctx, o.units, {}, true
    write_output(fn, o.output, ctx, s, o.units, {})
    if not o.quiet then
      warn(fn, ("%d inputs, %d of %d tasks (%d failed) -> %s"):format(#o.inputs, #records, ctx.ntasks, #s.failed, o.output))
    end
    return s
  end

  M.task_seed = task_seed

  -- The sweep's slice flags among a script's arguments (tsim script.lua ... --task I
  -- --tasks N, or --task=I --tasks=N): removed from `arg` (before the script runs,
  -- so arg and ... do not see them) and stored as M.slice = { task = I, tasks = N }.
  -- Called by the runner (tsim_lua_takeargs in src/lua/host.c) with the global arg.
  -- Errors have no position: they are about the command line.
  function M._take_args(arg)
    local n, out = #arg, 1
    local val, seen = {}, {}
    local i = 1
    while i <= n do
      local a = arg[i]
      local which, v
      if a == "--task" or a == "--tasks" then
        which = a
        if i < n then i = i + 1; v = arg[i] end
      elseif type(a) == "string" and (a:sub(1, 7) == "--task=" or a:sub(1, 8) == "--tasks=") then
        which = a:match("^(%-%-tasks?)=")
        v = a:sub(#which + 2)
      end
      if which then
        local x = type(v) == "string" and v:match("^%s*[+-]?%d+$") and math.tointeger(tonumber(v))
        if not x or x < 1 or x > 1000000000 then
          error(("%s needs a whole number >= 1, got '%s'"):format(which, v or ""), 0)
        end
        val[which], seen[which] = x, true
      else
        arg[out] = a
        out = out + 1
      end
      i = i + 1
    end
    for k = out, n do arg[k] = nil end
    if not seen["--task"] and not seen["--tasks"] then return end
    if not seen["--task"] or not seen["--tasks"] or val["--task"] > val["--tasks"] then
      error("give --task I and --tasks N together, with 1 <= I <= N", 0)
    end
    M.slice = { task = val["--task"], tasks = val["--tasks"] }
  end
end
