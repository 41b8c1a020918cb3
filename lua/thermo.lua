-- tsim.thermo — the run log: a LAMMPS-like thermo table of a run (t:run, t:shear,
-- t:age and the programmes), on stdout (`thermo = every`) and in a file
-- (`log = path`).  The protocol driver (lua/protocol.lua) opens it, offers it every
-- sample and closes it; docs/api.md ("The run log") describes the columns.
--
--   local th = thermo.open{ fn = "tissue:shear", thermo = 0.01, log = "run.log", overwrite = false,
--                           append = false, n = t:n(), clock = tsim.clock, raise = raise }
--   thermo.sample(th, t, { strain = γ, time = s, coord = γ, sigma = σ, stats = stats })
--   thermo.close(th, stats)
local TH = {}

local COLS = { "Step", "Time", "Strain", "Stress", "N1", "Energy", "Contacts", "MaxStab", "ns/cell-step" }
local HEAD_FMT = "%10s %13s %12s %13s %13s %13s %9s %9s %12s"
local ROW_FMT = "%10d %13s %12s %13s %13s %13s %9d %9s %12s"
local UNITS = "# tsim thermo: Time s, Strain 1 (of this call), Stress Pa (-sigma_xy), N1 Pa (sigma_yy - sigma_xx, "
  .. "first normal stress difference), Energy pJ (Hertz elastic), Contacts (overlapping pairs), "
  .. "MaxStab (largest stability number so far), ns/cell-step (wall time per cell and step since the previous row)"

-- A number as the table writes it: %.6g, and NaN as "nan" (C's printf may print "-nan").
local function num(v)
  if v ~= v then return "nan" end
  if v == math.huge then return "inf" end
  if v == -math.huge then return "-inf" end
  return ("%.6g"):format(v)
end
TH.num = num

local function fail(th, what, err)
  th.raise(("%s: log '%s': %s failed: %s"):format(th.fn, th.path, what, tostring(err)))
end

-- Write one line to the table's sinks; a failed write of the log file is an error here.
local function emit(th, line)
  if th.stdout then io.stdout:write(line, "\n") end
  if th.file then
    local ok, err = th.file:write(line, "\n")
    if ok then ok, err = th.file:flush() end
    if not ok then fail(th, "writing", err) end
  end
end

-- The log file: an existing one is refused unless overwrite (a resumed run appends).
local function open_log(th, o)
  local path = o.log
  if not o.append and not o.overwrite then
    local f = io.open(path, "r")
    if f then
      f:close()
      th.raise(("%s: log '%s' exists (give overwrite = true to replace it)"):format(o.fn, path))
    end
  end
  local f, err = io.open(path, o.append and "a" or "w")
  if not f then th.raise(("%s: log '%s': cannot open: %s"):format(o.fn, path, tostring(err))) end
  th.file = f
end

--- th = thermo.open(o): nil unless o.thermo or o.log.  o: fn, thermo (interval in the
-- unit of the call's `every`), log, overwrite, append, n (cells), clock, raise (raises a
-- message at the user's line; default error).
function TH.open(o)
  if not o.thermo and not o.log then return nil end
  local th = { fn = o.fn, every = o.thermo, next = 0, n = o.n, clock = o.clock, stdout = o.thermo ~= nil,
               path = o.log, rows = 0, headed = false, raise = o.raise or function(m) error(m, 0) end }
  if o.log then open_log(th, o) end
  return th
end

local function header(th)
  emit(th, UNITS)
  emit(th, HEAD_FMT:format(table.unpack(COLS)))
  th.headed = true
end

-- Is a row due at coordinate coord (strain or time since the call's start)?
local function due(th, coord)
  if not th.every then return true end
  local tol = 1e-9 * th.every
  if coord + tol < th.next then return false end
  th.next = (math.floor(coord / th.every + 1e-9) + 1) * th.every
  return true
end

--- thermo.sample(th, t, s): a row when one is due.  s: coord, strain, time, sigma,
-- stats (the run's accumulated stats), energy and contacts (computed if absent).
function TH.sample(th, t, s)
  if not th or not due(th, s.coord) then return end
  if not th.headed then header(th) end
  local now, step = th.clock(), t:step()
  local cost = 0 / 0
  if th.last_step and step > th.last_step then
    cost = (now - th.last_wall) / ((step - th.last_step) * th.n) * 1e9
  end
  th.last_step, th.last_wall = step, now
  th.first_step, th.first_wall = th.first_step or step, th.first_wall or now
  local sg = s.sigma
  local e = s.energy or t:energy()
  local c = s.contacts or t:contacts()
  emit(th, ROW_FMT:format(step, num(s.time), num(s.strain), num(-sg.xy), num(sg.yy - sg.xx), num(e), c,
                          num(s.stats.max_stability or 0), num(cost)))
  th.rows = th.rows + 1
end

--- thermo.close(th, stats[, failed]): LAMMPS's closing line (log parsers look for it)
-- and the file closed.  After a failure only the file is closed.
function TH.close(th, stats, failed)
  if not th then return end
  if not failed and th.headed then
    local wall = th.first_wall and th.clock() - th.first_wall or 0
    emit(th, ("Loop time of %s s for %d steps with %d cells"):format(num(wall), stats and stats.steps or 0, th.n))
  end
  if th.file then
    local f = th.file
    th.file = nil
    local ok, err = f:close()
    if not ok and not failed then fail(th, "closing", err) end
  end
end

return TH
