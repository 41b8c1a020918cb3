-- tsim.help — the documentation of the Lua API at the prompt (docs/cli.md).
--
--   help()                 lists the API: every documented call, by section
--   help(tsim.tissue)      the documentation of that call (a function or table of tsim,
--   help(t.shear)          a tissue method, a tissue itself)
--   help "shear"           the same by name: "t:shear", "tsim.analysis.d2min", or a
--                          last part ("shear", "d2min"); a part of a name lists matches
--
-- The text is docs/api.md, docs/analysis.md, docs/sweeps.md and docs/output.md as
-- built into the binary (scripts/help_docs.sh -> tsim.help_docs): a call documented
-- by a heading gets that section (with its subsections), a call in a table whose
-- first column is `call` gets its row.  The prompt sets the global `help` to this
-- module (callable: help(x); help.text(x) returns the text); a script may use
-- `local help = require "tsim.help"`.
local H = {}

-- ------------------------------------------------------------------ the index
local index      -- key -> { title =, text = {lines}, doc =, section = }
local sections   -- { { doc =, title =, keys = {...} } } in page order

local function trim(s) return (s:gsub("^%s+", ""):gsub("%s+$", "")) end

-- The call names in a piece of markdown: the start of each `...` span that names a
-- function of tsim or a tissue method ("tsim.tissue{ n, ... }" -> "tsim.tissue").
local function call_names(s)
  local out = {}
  for span in s:gmatch("`([^`]+)`") do
    local name = span:match("^([%a_][%w_]*[.:][%w_.:]*[%w_])")
    if name and (name:find("^tsim%.") or name:find("^t:")) then out[#out + 1] = name end
  end
  return out
end

-- Split a table row "| a | b |" into trimmed cells; a "|" inside `...` or written
-- "\|" stays in its cell.
local function cells(line)
  local body = line:match("^%s*|(.*)|%s*$")
  if not body then return nil end
  local row, cur, code, i = {}, {}, false, 1
  while i <= #body do
    local c = body:sub(i, i)
    if c == "\\" and body:sub(i + 1, i + 1) == "|" then
      cur[#cur + 1] = "|"
      i = i + 1
    elseif c == "`" then
      code = not code
      cur[#cur + 1] = c
    elseif c == "|" and not code then
      row[#row + 1] = trim(table.concat(cur))
      cur = {}
    else
      cur[#cur + 1] = c
    end
    i = i + 1
  end
  row[#row + 1] = trim(table.concat(cur))
  return row
end

-- entry.kind: "heading" (a section naming the call) before "row" (a row of a call
-- table) before "mention"; the same kind twice (two forms of tsim.tissue): both.
local rank = { heading = 3, row = 2, mention = 1 }
local function add(key, entry)
  local old = index[key]
  if old and rank[old.kind] == rank[entry.kind] then
    if old.title ~= entry.title then
      old.text[#old.text + 1] = ""
      old.text[#old.text + 1] = "## " .. entry.title
      for _, l in ipairs(entry.text) do old.text[#old.text + 1] = l end
    end
  elseif not old or rank[entry.kind] > rank[old.kind] then
    local text = {}
    for i, l in ipairs(entry.text) do text[i] = l end
    index[key] = { title = entry.title, text = text, doc = entry.doc, section = entry.section, kind = entry.kind }
  end
end

local function lines_of(text)
  local out = {}
  for l in (text .. "\n"):gmatch("([^\n]*)\n") do out[#out + 1] = l end
  while out[#out] == "" do out[#out] = nil end
  while out[1] == "" do table.remove(out, 1) end
  return out
end

local function build()
  if index then return end
  index, sections = {}, {}
  local ok, docs = pcall(require, "tsim.help_docs")
  if not ok or type(docs) ~= "table" then docs = {} end
  local group -- the section of level 1 or 2 the entries are listed under
  local mentioned = {}
  for i, s in ipairs(docs) do
    if s.level <= 2 or not group or group.doc ~= s.doc then
      group = { doc = s.doc, title = s.title ~= "" and s.title or s.doc, keys = {},
                prefix = s.title:match("`([%w_.]+)%.%*`") }
      sections[#sections + 1] = group
    end
    mentioned[#mentioned + 1] = { s = s, group = group }
    -- a heading naming calls: the section and its subsections
    local names = s.level > 0 and call_names(s.title) or {}
    if #names > 0 then
      local text = lines_of(s.text)
      for j = i + 1, #docs do
        local d = docs[j]
        if d.level <= s.level then break end
        text[#text + 1] = ""
        text[#text + 1] = ("#"):rep(d.level - s.level + 1) .. " " .. d.title
        for _, l in ipairs(lines_of(d.text)) do text[#text + 1] = l end
      end
      for _, n in ipairs(names) do
        add(n, { title = s.title, text = text, doc = s.doc, section = group.title, kind = "heading" })
        group.keys[#group.keys + 1] = n
      end
    end
    -- tables whose first column is "call": one entry per row
    local header
    for line in (s.text .. "\n"):gmatch("([^\n]*)\n") do
      local row = line:find("^%s*|") and cells(line)
      if not row then
        header = nil
      elseif not header then
        header = row
      elseif not row[1]:find("^%-+$") and (header[1] == "call" or header[1] == "function") then
        local text = {}
        for k = 2, #row do
          if row[k] ~= "" then
            local h = header[k] ~= "" and header[k] or nil
            text[#text + 1] = (h and (h .. ": ") or "") .. row[k]
          end
        end
        local names = call_names(row[1])
        local prefix = group.prefix
        if #names == 0 and prefix then -- "| `line` | ..." under "Fits — `tsim.fit.*`"
          for bare in row[1]:gmatch("`([%a_][%w_]*)`") do names[#names + 1] = prefix .. "." .. bare end
        end
        for _, n in ipairs(names) do
          add(n, { title = row[1], text = text, doc = s.doc, section = group.title, kind = "row" })
          group.keys[#group.keys + 1] = n
        end
      end
    end
  end
  -- a call only mentioned in a section's text (or its examples): the first such
  -- section, a page's introduction (level 0 or 1) only if no other mentions it
  for pass = 1, 2 do
    for _, m in ipairs(mentioned) do
      local s = m.s
      if pass == 2 or s.level >= 2 then
        for n in (s.title .. "\n" .. s.text):gmatch("tsim%.[%a_][%w_.]*[%w_]") do
          if not index[n] then
            add(n, { title = s.title, text = lines_of(s.text), doc = s.doc, section = m.group.title,
                     kind = "mention" })
            m.group.keys[#m.group.keys + 1] = n
          end
        end
      end
    end
  end
end

-- ------------------------------------------------------------------ values -> names
-- The name of a value of the API: "tsim.tissue", "t:shear", "tsim.analysis" ...
local function name_of(v)
  local tsim = require "tsim"
  if v == tsim then return "tsim" end
  local mt = getmetatable(v)
  if type(mt) == "table" and mt.__name == "tsim.Tissue" then return "t" end
  if type(tsim._Tissue) == "table" then
    for k, f in pairs(tsim._Tissue) do if f == v then return "t:" .. k end end
  end
  local seen = {}
  local function walk(t, prefix, depth)
    if seen[t] or depth > 3 then return nil end
    seen[t] = true
    local keys = {}
    for k in pairs(t) do if type(k) == "string" then keys[#keys + 1] = k end end
    table.sort(keys)
    for _, k in ipairs(keys) do
      if rawget(t, k) == v and k:sub(1, 1) ~= "_" then return prefix .. "." .. k end
    end
    for _, k in ipairs(keys) do
      local x = rawget(t, k)
      if type(x) == "table" and k:sub(1, 1) ~= "_" then
        local found = walk(x, prefix .. "." .. k, depth + 1)
        if found then return found end
      end
    end
  end
  return walk(tsim, "tsim", 1)
end

-- ------------------------------------------------------------------ text
-- Markdown made plain for a terminal: no backticks or bold marks; tables aligned.
local function plain(s) return (s:gsub("`", ""):gsub("%*%*", "")) end

local function width(s) return utf8.len(s) or #s end

local function render(lines)
  local out, i = {}, 1
  while i <= #lines do
    if lines[i]:find("^%s*|") and cells(lines[i]) then
      local rows = {}
      while i <= #lines and lines[i]:find("^%s*|") do
        local r = cells(plain(lines[i]))
        if r and not (r[1] or ""):find("^%-+$") then rows[#rows + 1] = r end
        i = i + 1
      end
      local w = {}
      for _, r in ipairs(rows) do
        for k, c in ipairs(r) do w[k] = math.min(math.max(w[k] or 0, width(c)), 40) end
      end
      for _, r in ipairs(rows) do
        local parts = {}
        for k, c in ipairs(r) do
          parts[k] = k < #r and (c .. (" "):rep(math.max(0, w[k] - width(c)))) or c
        end
        out[#out + 1] = "  " .. trim(table.concat(parts, "  "))
      end
    elseif lines[i]:find("^```") then -- a code block's fence
      i = i + 1
    else
      out[#out + 1] = plain(lines[i])
      i = i + 1
    end
  end
  return table.concat(out, "\n")
end

local function entry_text(key)
  local e = index[key]
  return ("%s\n(%s, %s)\n\n%s\n"):format(plain(e.title), e.doc, plain(e.section), render(e.text))
end

-- Keys whose last part (after the last "." or ":") is name, or that contain it.
local function matches(name)
  local last, part = {}, {}
  for k in pairs(index) do
    if k:match("[.:]([%w_]+)$") == name then last[#last + 1] = k end
    if k:find(name, 1, true) then part[#part + 1] = k end
  end
  table.sort(last)
  table.sort(part)
  return last, part
end

local function wrap(words, indent, cols)
  local lines, cur = {}, indent
  for _, w in ipairs(words) do
    if #cur > #indent and #cur + 2 + #w > cols then
      lines[#lines + 1] = cur
      cur = indent
    end
    cur = cur .. (#cur > #indent and "  " or "") .. w
  end
  if #cur > #indent then lines[#lines + 1] = cur end
  return table.concat(lines, "\n")
end

local function overview(prefix)
  local out = {}
  if not prefix then
    out[1] = "tsim " .. tostring(require("tsim").version) .. " — the Lua API (help \"name\" or help(value) for one call;"
    out[2] = "docs/api.md, docs/analysis.md, docs/sweeps.md, docs/output.md have it all)"
  else
    out[1] = "documented calls of " .. prefix .. ":"
  end
  local shown = {}
  for _, s in ipairs(sections) do
    local keys = {}
    for _, k in ipairs(s.keys) do
      if not shown[k] and (not prefix or k:sub(1, #prefix + 1) == prefix .. "." or k:sub(1, #prefix + 1) == prefix .. ":") then
        keys[#keys + 1] = k
        shown[k] = true
      end
    end
    if #keys > 0 then
      out[#out + 1] = ""
      out[#out + 1] = plain(s.title) .. " (" .. s.doc .. ")"
      out[#out + 1] = wrap(keys, "  ", 78)
    end
  end
  if #out == 1 then return nil end
  return table.concat(out, "\n") .. "\n"
end

--- H.text(x) -> the help text for x (see the top of this file), and whether it was found.
function H.text(x)
  build()
  if next(index) == nil then
    return "no documentation is built into this tsim (see docs/ in the source tree)\n", false
  end
  if x == nil then return overview(nil), true end
  local key = x
  if type(x) ~= "string" then
    key = name_of(x)
    if not key then
      return ("no documentation for this %s: help() lists the API\n"):format(type(x)), false
    end
    if key == "tsim" then return overview(nil), true end
    if key == "t" then return overview("t"), true end
  end
  key = (trim(key):gsub("[%s({].*$", ""))
  if index[key] then return entry_text(key), true end
  local last, part = matches(key)
  if #last >= 1 and #last <= 3 then
    local t = {}
    for _, k in ipairs(last) do t[#t + 1] = entry_text(k) end
    return table.concat(t, "\n"), true
  end
  local o = overview(key)
  if o then return o, true end
  local list = #last > 0 and last or part
  if #list > 0 then
    return ("'%s' names several calls: %s\n"):format(key, table.concat(list, ", ")), true
  end
  return ("no documentation for '%s': help() lists the API\n"):format(key), false
end

--- H.help(x): print H.text(x).
function H.help(x)
  io.write((H.text(x)))
  io.flush()
end

--- H.keys(): the documented names, sorted (for tests and completion).
function H.keys()
  build()
  local ks = {}
  for k in pairs(index) do ks[#ks + 1] = k end
  table.sort(ks)
  return ks
end

-- help itself (typed without a call) says how to use it
return setmetatable(H, {
  __call = function(_, x) return H.help(x) end,
  __tostring = function()
    return 'help() lists the API; help "shear" or help(tsim.tissue) shows the documentation of one call'
  end,
})
