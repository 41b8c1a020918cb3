-- test_lengths — no function longer than the project's limit (C 80 lines, Lua 100;
-- scripts/dev/check_lengths.sh) unless it is on the allow-list
-- scripts/dev/long_functions.txt of the ones still being split; an entry that is no
-- longer long fails too, so the list only shrinks.
local T = require "check"
local p = assert(io.popen("sh scripts/dev/check_lengths.sh 2>&1; echo \"exit $?\"", "r"))
local out = p:read("a")
p:close()
local allowed, seen = {}, {}
for line in io.lines("scripts/dev/long_functions.txt") do
  if line:match("%S") and not line:match("^%s*#") then
    local file, name = line:match("^(%S+)%s+(%S+)%s*$")
    T.ok(file, "long_functions.txt: line reads FILE NAME", line)
    if file then allowed[file .. " " .. name] = true end
  end
end
local offenders, code = 0, out:match("exit (%d+)%s*$")
T.ok(code == "0", "check_lengths.sh ran", out)
for file, line, name, n in out:gmatch("([^\n:]+):(%d+) (%S+) (%d+)\n") do
  offenders = offenders + 1
  local key = file .. " " .. name
  seen[key] = true
  if not allowed[key] then
    T.ok(false, ("%s:%s %s is %s lines"):format(file, line, name, n),
      "split it (C <= 80 lines, Lua <= 100); the allow-list is for old code only")
  end
end
for key in pairs(allowed) do
  T.ok(seen[key], "allow-listed " .. key .. " is still long",
    "it is short now: remove its line from scripts/dev/long_functions.txt")
end
T.ok(offenders == 0 or next(allowed) ~= nil, "every long function is listed",
  offenders .. " offenders")
print(("# %d functions over the limit, all on the allow-list"):format(offenders))
T.done()
