-- check — the tiny test harness for tsim's Lua tests (tests/lua/test_*.lua).
-- Each check prints "ok - name" or "not ok - name: detail"; tests/run_all.sh counts
-- them.  A test file ends with `T.done()`, which exits non-zero on any failure.
local T = { failed = 0, count = 0 }

local function report(ok, name, detail)
  T.count = T.count + 1
  if ok then
    print("ok - " .. name)
  else
    T.failed = T.failed + 1
    print("not ok - " .. name .. ": " .. tostring(detail or "failed"))
  end
  io.stdout:flush()
  return ok
end

function T.ok(cond, name, detail) return report(not not cond, name, detail) end

-- |got - want| <= rel * max(|want|, floor)
function T.close(got, want, rel, name, floor)
  floor = floor or 1e-300
  if type(got) ~= "number" or got ~= got then
    return report(false, name, "got " .. tostring(got) .. " want " .. tostring(want))
  end
  local scale = math.max(math.abs(want), floor)
  local err = math.abs(got - want) / scale
  return report(err <= rel, name,
    string.format("got %.17g want %.17g rel.err %.3g > %.3g", got, want, err, rel))
end

function T.near(got, want, tol, name)
  if type(got) ~= "number" or got ~= got then
    return report(false, name, "got " .. tostring(got))
  end
  local err = math.abs(got - want)
  return report(err <= tol, name,
    string.format("got %.17g want %.17g abs.err %.3g > %.3g", got, want, err, tol))
end

-- fn() must raise an error whose message contains every plain-text pattern given.
function T.raises(fn, patterns, name)
  local ok, msg = pcall(fn)
  if ok then return report(false, name, "no error raised") end
  msg = tostring(msg)
  if type(patterns) == "string" then patterns = { patterns } end
  for _, p in ipairs(patterns or {}) do
    if not msg:find(p, 1, true) then
      return report(false, name, "message lacks '" .. p .. "': " .. msg)
    end
  end
  return report(true, name)
end

function T.done()
  os.exit(T.failed == 0 and 0 or 1)
end

return T
