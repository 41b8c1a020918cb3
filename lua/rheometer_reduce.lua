-- tsim.rheometer_reduce — reductions of a programme's table (docs/rheometer.md): the
-- amplitude sweep's linear limit and G′ = G″ crossover with errors, and the CSV table
-- (one row of names, one of units, then one row per point).  Pure functions of the
-- table; the CSV writer refuses an existing file unless overwrite.

-- errors by first-order propagation: f(x) with x[i] ± s[i] taken independent (the
-- points of a sweep are different tissues, or with ramp = true the same ones, where
-- this is an approximation: docs/rheometer.md), central differences of half an se
local function propagate(f, x, s)
  local v = 0
  for i = 1, #x do
    if s[i] == s[i] and s[i] > 0 then
      local up, dn = {}, {}
      for j = 1, #x do up[j], dn[j] = x[j], x[j] end
      up[i], dn[i] = x[i] + 0.5 * s[i], x[i] - 0.5 * s[i]
      local d = f(up) - f(dn)
      v = v + d * d
    elseif s[i] ~= s[i] then
      return 0 / 0
    end
  end
  return math.sqrt(v)
end

-- where y crosses level between the points a and b, interpolated in ln γ
local function log_cross(ga, gb, ya, yb, level)
  local u = (level - ya) / (yb - ya)
  return math.exp(math.log(ga) + u * (math.log(gb) - math.log(ga)))
end

-- the points in increasing amplitude
local function order(tab)
  local idx = {}
  for k = 1, #tab.amplitude do idx[k] = k end
  table.sort(idx, function(a, b) return tab.amplitude[a] < tab.amplitude[b] end)
  return idx
end

--- linear_limit(tab): the strain where G′ first falls 5 % below its small-amplitude
-- plateau (G′ at the smallest amplitude), interpolated in ln γ0 between the points that
-- bracket 0.95 G′_plateau; { strain, strain_se } or { note } when G′ never falls so far.
local function linear_limit(tab)
  local idx = order(tab)
  local G, S = tab.storage, tab.storage_se
  local p = idx[1]
  for j = 2, #idx do
    local a, b = idx[j - 1], idx[j]
    if G[b] < 0.95 * G[p] then
      local ga, gb = tab.amplitude[a], tab.amplitude[b]
      local f = function(x) return log_cross(ga, gb, x[2], x[3], 0.95 * x[1]) end
      local x, s = { G[p], G[a], G[b] }, { S[p], S[a], S[b] }
      if a == p then f = function(y) return log_cross(ga, gb, y[1], y[2], 0.95 * y[1]) end; x, s = { G[a], G[b] }, { S[a], S[b] } end
      return { strain = f(x), strain_se = propagate(f, x, s), plateau = G[p], plateau_se = S[p] }
    end
  end
  return { note = "G' stays within 5 % of its value at the smallest amplitude: no linear limit in the range swept" }
end

--- crossover(tab): the first amplitude where G′ − G″ changes sign (G″ overtakes G′),
-- interpolated in ln γ0; the stress there σ0 = γ0 |G*|; { strain, strain_se, stress,
-- stress_se } or { note }.
local function crossover(tab)
  local idx = order(tab)
  local G, H, SG, SH = tab.storage, tab.loss, tab.storage_se, tab.loss_se
  for j = 2, #idx do
    local a, b = idx[j - 1], idx[j]
    local da, db = G[a] - H[a], G[b] - H[b]
    if da > 0 and db <= 0 then
      local ga, gb = tab.amplitude[a], tab.amplitude[b]
      local function at(x) return log_cross(ga, gb, x[1] - x[2], x[3] - x[4], 0) end
      local function stress(x)
        local g = at(x)
        local u = (math.log(g) - math.log(ga)) / (math.log(gb) - math.log(ga))
        local Gc, Hc = x[1] + u * (x[3] - x[1]), x[2] + u * (x[4] - x[2])
        return g * math.sqrt(Gc * Gc + Hc * Hc)
      end
      local x, s = { G[a], H[a], G[b], H[b] }, { SG[a], SH[a], SG[b], SH[b] }
      return { strain = at(x), strain_se = propagate(at, x, s), stress = stress(x), stress_se = propagate(stress, x, s) }
    end
  end
  return { note = "G' stays above G'' (or below it) over the amplitudes swept: no crossover" }
end

local function csv_cell(v)
  if type(v) == "number" then
    if v ~= v then return "nan" end
    return ("%.17g"):format(v)
  end
  local s = tostring(v)
  if s:find('[,"\n]') then s = '"' .. s:gsub('"', '""') .. '"' end
  return s
end

--- write_csv(fn, path, tab, cols, units, overwrite): the columns of tab present, a row
-- of names, a row of units, a row per point ("nan" where no value or error exists)
local function write_csv(fn, path, tab, cols, units, overwrite)
  if not overwrite then
    local e = io.open(path, "r")
    if e then e:close(); error(("%s: field 'tables_csv': '%s' exists (overwrite = true replaces it)"):format(fn, path), 0) end
  end
  local use, n = {}, 0
  for _, c in ipairs(cols) do
    if type(tab[c]) == "table" and #tab[c] > 0 then use[#use + 1] = c; n = math.max(n, #tab[c]) end
  end
  local rows = { {}, {} }
  for i, c in ipairs(use) do rows[1][i], rows[2][i] = c, units[c] or units[(c:gsub("_se$", ""))] or "1" end
  for k = 1, n do
    local r = {}
    for i, c in ipairs(use) do r[i] = tab[c][k] == nil and 0 / 0 or tab[c][k] end
    rows[#rows + 1] = r
  end
  local tmp = path .. ".tmp"
  local f, err = io.open(tmp, "w")
  if not f then error(("%s: cannot write '%s': %s"):format(fn, path, tostring(err)), 0) end
  for _, r in ipairs(rows) do
    local out = {}
    for i, v in ipairs(r) do out[i] = csv_cell(v) end
    f:write(table.concat(out, ","), "\n")
  end
  f:close()
  local ok, e2 = os.rename(tmp, path)
  if not ok then error(("%s: cannot write '%s': %s"):format(fn, path, tostring(e2)), 0) end
  return path
end

return { linear_limit = linear_limit, crossover = crossover, write_csv = write_csv, propagate = propagate }
