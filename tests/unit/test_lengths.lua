-- test_lengths — no function longer than the project's limit (C 80 lines, Lua 100;
-- scripts/dev/check_lengths.sh) unless it is on the allow-list
-- scripts/dev/long_functions.txt of the ones still being split; an entry that is no
-- longer long fails too, so the list only shrinks.
local T = require "check"
local p = assert(io.popen("sh scripts/dev/check_lengths.sh 2>&1; echo \"exit $?\"", "r"))
local out = p:read("a")
p:close()
local allowed, nallowed, badlines = {}, 0, {}
for line in io.lines("scripts/dev/long_functions.txt") do
  if line:match("%S") and not line:match("^%s*#") then
    local file, name = line:match("^(%S+)%s+(%S+)%s*$")
    if file then allowed[file .. " " .. name], nallowed = true, nallowed + 1
    else badlines[#badlines + 1] = line end
  end
end
T.ok(#badlines == 0, "long_functions.txt: every line reads FILE NAME", table.concat(badlines, "; "))
T.ok(out:match("exit (%d+)%s*$") == "0", "check_lengths.sh ran", out)
local seen, new = {}, {}
local offenders = 0
for file, line, name, n in out:gmatch("([^\n:]+):(%d+) (%S+) (%d+)\n") do
  offenders = offenders + 1
  seen[file .. " " .. name] = true
  if not allowed[file .. " " .. name] then new[#new + 1] = ("%s:%s %s (%s lines)"):format(file, line, name, n) end
end
T.ok(#new == 0, "no function over the limit except the allow-listed ones",
  "split them (C <= 80 lines, Lua <= 100; the allow-list is for old code only): " .. table.concat(new, ", "))
local stale = {}
for key in pairs(allowed) do if not seen[key] then stale[#stale + 1] = key end end
table.sort(stale)
T.ok(#stale == 0, "every allow-listed function is still long",
  "short now, remove from scripts/dev/long_functions.txt: " .. table.concat(stale, ", "))
print(("# %d functions over the limit, %d on the allow-list"):format(offenders, nallowed))
T.done()
