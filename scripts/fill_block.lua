-- fill_block — replace the generated block NAME of a text file: the lines between
--   <!-- NAME:begin ... -->   and   <!-- NAME:end -->
-- (each marker alone on its line; the markers stay, what is between them is
-- replaced).  The docs quote generated numbers this way, so a rerun of the generator
-- reproduces the text: make demo fills README.md's "demo" block (scripts/demo.lua
-- --readme), make accuracy docs/accuracy.md's "accuracy" block (scripts/accuracy.lua).
--   tsim scripts/fill_block.lua FILE NAME SOURCE    the block becomes SOURCE's text
--   local fill = dofile("scripts/fill_block.lua"); fill(file, name, text)
-- A file without exactly one begin and one end marker, in that order, is an error
-- naming the file and the markers; the file is then left as it was.
local function fill(path, name, text)
  local f = assert(io.open(path, "rb"))
  local old = f:read("a")
  f:close()
  local lines, first, last = {}, {}, {}
  for line in (old:sub(-1) == "\n" and old or old .. "\n"):gmatch("([^\n]*)\n") do
    lines[#lines + 1] = line
    if line:find("^<!%-%- " .. name:gsub("%p", "%%%0") .. ":begin[ %-]") then first[#first + 1] = #lines end
    if line == "<!-- " .. name .. ":end -->" then last[#last + 1] = #lines end
  end
  if #first ~= 1 or #last ~= 1 or last[1] < first[1] then
    error(("fill_block: %s must hold one line '<!-- %s:begin -->' and, after it, one line '<!-- %s:end -->' "
      .. "(found %d and %d)"):format(path, name, name, #first, #last), 0)
  end
  local out = {}
  for i = 1, first[1] do out[#out + 1] = lines[i] end
  out[#out + 1] = (text:gsub("\n+$", ""))
  for i = last[1], #lines do out[#out + 1] = lines[i] end
  local tmp = path .. ".tmp"
  local w = assert(io.open(tmp, "wb"))
  w:write(table.concat(out, "\n"), "\n")
  w:close()
  assert(os.rename(tmp, path))
end

local path, name, source = ...
if path == nil then return fill end
if not (name and source) then error("usage: tsim scripts/fill_block.lua FILE NAME SOURCE", 0) end
local s = assert(io.open(source, "rb"))
local text = s:read("a")
s:close()
fill(path, name, text)
print(("filled block '%s' of %s from %s"):format(name, path, source))
