-- tsim.sweep_journal alone: the record format (length and FNV-1a checksum worked
-- out here independently), parsing whole and torn journals, writing, resuming.
local T = require "check"
local J = require "tsim.sweep_journal"
local serialize = require "tsim.serialize"

-- FNV-1a, 64 bits (offset basis 0xcbf29ce484222325, prime 0x100000001b3)
local function fnv1a(s)
  local h = 0xcbf29ce484222325
  for i = 1, #s do h = (h ~ s:byte(i)) * 0x100000001b3 end
  return ("%016x"):format(h)
end
T.ok(fnv1a("") == "cbf29ce484222325" and fnv1a("a") == "af63dc4c8601ec8c", "FNV-1a reference values")

local rec = { k = 3, ok = true, result = { x = 1.5 }, wall = 0.25 }
local text = J.encode_record(rec)
local len, sum, payload = text:match("^(%d+) (%x+)\n(.*)\n$")
T.ok(len and tonumber(len) == #payload and sum == fnv1a(payload), "record: '<bytes> <fnv1a>\\n<payload>\\n'", text)
local back = serialize.load(payload, "=t")
T.ok(back.k == 3 and back.result.x == 1.5 and back.wall == 0.25, "the payload is the serialized record")

local a, b, c = J.encode_record{ journal = "tsim.sweep", signature = "S" }, J.encode_record{ k = 1, ok = true },
                J.encode_record{ k = 2, ok = false, error = "boom" }
local recs, good = J.parse_journal(a .. b .. c)
T.ok(#recs == 3 and good == #(a .. b .. c) and recs[3].error == "boom", "three whole records")
recs, good = J.parse_journal(a .. b .. c:sub(1, #c - 5))
T.ok(#recs == 2 and good == #(a .. b), "a torn last record is dropped; good = bytes of the whole ones")
local bad = c:gsub("^(%d+) (%x)", "%1 " .. (c:match("^%d+ (%x)") == "0" and "1" or "0"))
recs, good = J.parse_journal(a .. bad .. b)
T.ok(#recs == 1 and good == #a, "a record with a wrong checksum ends the journal there")

-- write, read back, resume
local dir = os.tmpname()
os.remove(dir)
local path = dir .. ".journal"
local header = { journal = "tsim.sweep", signature = "sig-1", units = { x = "Pa" } }
do
  local j <close> = J.open_journal("tsim.sweep", path, header, false)
  j:add{ k = 1, ok = true, result = { x = 1 }, wall = 0 }
  j:add{ k = 2, ok = true, result = { x = 2 }, wall = 0 }
end
local r2, good2, size2 = J.read_journal(path)
T.ok(#r2 == 3 and r2[1].signature == "sig-1" and r2[3].result.x == 2 and good2 == size2, "written and read back")
do
  local j, found = J.open_journal("tsim.sweep", path, header, true)
  T.ok(#found == 2 and found[1].k == 1 and found[2].k == 2, "resume: the records after the header")
  j:add{ k = 3, ok = true, result = { x = 3 }, wall = 0 }
  j:close()
end
T.ok(#J.read_journal(path) == 4, "resume appends")
-- a torn tail (a killed run) is cut off on resume
local f = assert(io.open(path, "ab"))
f:write("123 abc\npartial")
f:close()
local _, goodt, sizet = J.read_journal(path)
T.ok(goodt < sizet, "a torn tail is detected")
do
  local j, found = J.open_journal("tsim.sweep", path, header, true)
  j:close()
  T.ok(#found == 3, "resume after a torn tail: the whole records")
end
local _, goodc, sizec = J.read_journal(path)
T.ok(goodc == sizec and goodc == goodt, "... and the tail is truncated away")
-- another sweep's journal: an error at the caller's line
local line = debug.getinfo(1, "l").currentline + 1
local ok, err = pcall(function() return J.open_journal("tsim.sweep", path, { journal = "tsim.sweep", signature = "other" }, true) end)
T.ok(not ok and tostring(err):find("^tests/unit/test_sweep_journal%.lua:" .. line .. ": tsim%.sweep: the journal")
     and tostring(err):find("belongs to a different sweep", 1, true), "a different sweep's journal is refused", err)
f = assert(io.open(path, "wb"))
f:write(J.encode_record{ something = "else" })
f:close()
ok, err = pcall(J.open_journal, "tsim.sweep", path, header, true)
T.ok(not ok and tostring(err):find("is not a tsim sweep journal", 1, true), "a file that is no journal is refused", err)
-- resume = false starts over
do
  local j, found = J.open_journal("tsim.sweep", path, header, false)
  j:close()
  T.ok(#found == 0 and #J.read_journal(path) == 1, "resume = false: a new journal with the header only")
end
T.ok(J.read_journal(dir .. ".none") == nil, "no file: nil")
os.remove(path)
T.done()
