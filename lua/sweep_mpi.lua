-- tsim.sweep_mpi — a sweep over MPI ranks (an MPI=1 build under mpirun; tsim.mpi,
-- src/lua/l_mpi.c; docs/sweeps.md).
--
--   mpi_context() -> { rank =, size =, send =, recv =, ... } under mpirun with more
--     than one rank, else nil (an error if started by mpirun without MPI support)
--   run_mpi(fn, ctx, run, todo, on_record, progress, mpi): rank 0 hands out tasks
--     as ranks ask (dynamic scheduling) and gets their records; the other ranks run
--     them.
local tsim = require "tsim"
local serialize = require "tsim.serialize"
local U = require "tsim.sweep_util"
local pool = require "tsim.sweep_pool"
local raise = U.raise
local exec_task, encode_record = pool.exec_task, pool.encode_record

local TAG_READY, TAG_TASK, TAG_RESULT = 1, 2, 3
local function run_mpi(fn, ctx, run, todo, on_record, progress, mpi)
  local rank, size = mpi.rank, mpi.size
  if rank ~= 0 then
    -- one core per rank (as for forked workers), unless TSIM_THREADS says otherwise
    if not os.getenv("TSIM_THREADS") then pcall(tsim.threads, 1) end
    mpi.send(0, TAG_READY, "")
    while true do
      local _, _, msg = mpi.recv(0, TAG_TASK)
      if msg == "stop" then break end
      local k = math.tointeger(tonumber(msg))
      local rec = exec_task(ctx, run, k, false)
      local payload = encode_record(rec)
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
  local mpi = tsim.mpi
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
      raise(("tsim.sweep: started by mpirun with %d ranks, but this tsim was built without MPI (build it with" ..
             " make MPI=1); otherwise every rank would run the whole sweep"):format(n))
    end
  end
  return nil
end

return { run_mpi = run_mpi, mpi_context = mpi_context }
