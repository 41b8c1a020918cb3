-- tsim.sweep_journal — the journal of a sweep, <output>.journal (docs/sweeps.md):
-- every finished task appended as one record, so a killed sweep started again
-- skips what is done and slices can be merged.
--
--   encode_record(rec) -> text;  parse_journal(text) -> records, bytes of whole records
--   read_journal(path) -> records, good bytes, file size  (nil if no file)
--   open_journal(fn, path, header, resume) -> journal, records found (on resume)
--   journal:add(rec), journal:sync(), journal:close() (also a to-be-closed value)
local tsim = require "tsim"
local serialize = require "tsim.serialize"
local U = require "tsim.sweep_util"
local P = tsim.proc
local clock, warn, raise = U.clock, U.warn, U.raise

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

-- ok, or an error "what: err" at the user's line
local function check(what, ok, err)
  if not ok then raise(what .. ": " .. tostring(err)) end
  return ok
end

local Journal = {}
Journal.__index = Journal
-- A record is written at once (write(2): it survives a SIGKILL of the sweep) and
-- fsync'ed if the last fsync is 0.1 s old, else at the next record or at close (a
-- machine crash loses at most the last 0.1 s of records; a torn one is detected).
function Journal:sync()
  if self.dirty then
    check("tsim.sweep: fsync of the journal '" .. self.path .. "'", P.fsync(self.fd))
    self.dirty, self.synced = false, clock()
  end
end
function Journal:add(rec)
  check("tsim.sweep: writing the journal '" .. self.path .. "'", P.write(self.fd, encode_record(rec)))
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
        raise(("%s: '%s' is not a tsim sweep journal; remove it or choose another output"):format(fn, path))
      end
      if h.signature ~= header.signature or serialize.dump(h.slice or false) ~= serialize.dump(header.slice or false) then
        raise(("%s: the journal '%s' belongs to a different sweep (its parameters, replicas, seed or slice differ);" ..
               " delete it, or pass resume = false to start over"):format(fn, path))
      end
      for i = 2, #recs do found[#found + 1] = recs[i] end
      if good < size then
        warn(fn, ("journal '%s': dropped %d bytes of an unfinished record at its end (a killed run)"):format(path, size - good))
        check(fn .. ": truncating the journal '" .. path .. "'", P.truncate(path, good))
      end
      local fd = check(fn .. ": opening the journal '" .. path .. "'", P.open_append(path))
      return setmetatable({ fd = fd, path = path }, Journal), found
    end
  end
  os.remove(path)
  local fd, err = P.open_append(path)
  if not fd then raise(fn .. ": cannot create the journal: " .. tostring(err)) end
  local j = setmetatable({ fd = fd, path = path }, Journal)
  j:add(header)
  return j, found
end

return {
  parse_journal = parse_journal,
  read_journal = read_journal,
  encode_record = encode_record,
  open_journal = open_journal,
  Journal = Journal,
}
