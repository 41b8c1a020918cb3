-- test_thermo — the run log (lua/thermo.lua): `thermo = every` prints a LAMMPS-like
-- table on stdout (header once, a row at each multiple of `every` in the call's unit,
-- the closing "Loop time" line), `log = path` the same into a file, refused when it
-- exists; the H5MD observables energy and contacts; the Hertz energy and contact count
-- of the first row against a brute-force sum over all pairs written here.
local T = require "check"
local build = os.getenv("TSIM_TEST_BUILD") or "build"
local dir = T.tmpdir()
local out = T.capture(("%s/tsim tests/fixtures/thermo_scene.lua %s 2>&1"):format(build, T.q(dir)))

-- the table on stdout and in the log
local function table_of(text)
  local heads, rows, loop = 0, {}, nil
  for line in text:gmatch("[^\n]+") do
    if line:match("^%s*Step%s+Time%s+Strain%s+Stress%s+N1%s+Energy%s+Contacts%s+MaxStab%s+ns/cell%-step%s*$") then
      heads = heads + 1
    elseif line:match("^Loop time of ") then loop = line
    elseif line:match("^%s*%d") then
      local row = {}
      for w in line:gmatch("%S+") do row[#row + 1] = w == "nan" and 0 / 0 or tonumber(w) end
      rows[#rows + 1] = row
    end
  end
  return heads, rows, loop
end
local heads, rows, loop = table_of(out)
T.ok(heads == 1, "stdout: the header is printed once", out:sub(1, 400))
T.ok(#rows == 6, "stdout: a row at strain 0, 0.01, ..., 0.05 (6 rows)", #rows)
local cols_ok, strains_ok = true, true
for k, row in ipairs(rows) do
  if #row ~= 9 then cols_ok = false end
  if math.abs(row[3] - 0.01 * (k - 1)) > 1e-9 then strains_ok = false end
end
T.ok(cols_ok, "stdout: every row has the 9 columns as numbers (nan for the first cost)")
T.ok(strains_ok, "stdout: the rows' strains are the multiples of thermo = 0.01")
T.ok(rows[1] and rows[1][9] ~= rows[1][9] and rows[2] and rows[2][9] > 0,
     "stdout: ns/cell-step is nan on the first row, > 0 after it")
T.ok(loop and loop:match("for 50 steps with 200 cells"), "stdout: LAMMPS's closing 'Loop time' line", loop)
local log = T.readfile(dir .. "/run.log") or ""
local lh, lrows = table_of(log)
local same = lh == 1 and #lrows == #rows
for k = 1, math.min(#rows, #lrows) do
  for c = 1, 8 do if lrows[k][c] ~= rows[k][c] then same = false end end
end
T.ok(same, "the log file holds the same table as stdout (but for the wall-time column)")

-- the rows agree with the run's own samples (every 0.005: rows are samples 1, 3, 5, ...)
local res = {}
for line in (T.readfile(dir .. "/results.txt") or ""):gmatch("[^\n]+") do
  local v = {}
  for w in line:gmatch("%S+") do v[#v + 1] = tonumber(w) end
  res[#res + 1] = v
end
local agree = #res == 11
for k, row in ipairs(rows) do
  local s = res[2 * k - 1]
  if not s or row[1] ~= s[1] or math.abs(row[4] - s[3]) > 1e-5 * math.abs(s[3]) + 1e-12
     or math.abs(row[5] - s[4]) > 1e-5 * math.abs(s[4]) + 1e-12 or math.abs(row[6] - s[5]) > 1e-5 * s[5]
     or row[7] ~= s[6] then agree = false end
end
T.ok(agree, "the rows' step, stress, N1 = σyy − σxx, energy and contacts are those of the samples")

-- H5MD: energy and contacts observables, one per sample
local f = tsim.h5.open(dir .. "/run.h5")
local en, co = f:series("energy"), f:series("contacts")
local h5ok = #en.value == 11 and #co.value == 11
for k = 1, 11 do
  if not res[k] or en.value[k] ~= res[k][5] or co.value[k] ~= res[k][6] or en.step[k] ~= res[k][1] then h5ok = false end
end
T.ok(h5ok, "H5MD /observables/energy and /observables/contacts hold every sample (r.energy, r.contacts)")
f:close()

-- brute force: the Hertz energy and the contacts of the relaxed state (strain 0)
local t = tsim.tissue{ n = 200, phi = 0.75, seed = 5 }
t:relax{}
local p, R, L = t:positions(), t:radii(), t:box()
local ct = t:types()[1]
local c = 1 / (0.75 * 2 * (1 - ct.nu ^ 2) / ct.E)
local U, nc = 0, 0
for i = 1, #p do
  for j = i + 1, #p do
    local d = { p[i].x - p[j].x, p[i].y - p[j].y, p[i].z - p[j].z }
    for a = 1, 3 do d[a] = d[a] - L * math.floor(d[a] / L + 0.5) end
    local h = R[i] + R[j] - math.sqrt(d[1] ^ 2 + d[2] ^ 2 + d[3] ^ 2)
    if h > 0 then
      nc = nc + 1
      U = U + 0.4 * c * h ^ 2.5 / math.sqrt(1 / R[i] + 1 / R[j])
    end
  end
end
T.close(res[1] and res[1][5], U, 1e-10, "the first sample's energy is the brute-force Hertz sum (pJ)")
T.ok(res[1] and res[1][6] == nc, "the first sample's contacts are the brute-force count of overlaps", nc)

-- the log is never overwritten
T.raises(function() t:shear{ rate = 1e-4, strain = 0.001, log = dir .. "/run.log" } end,
         { "test_thermo.lua:", "tissue:shear", "run.log", "exists", "overwrite = true" }, "an existing log is refused, at the user's line")
T.ok((T.readfile(dir .. "/run.log") or "") == log, "... and left as it was")
local r = t:age{ time = 100, thermo = 50, log = dir .. "/run.log", overwrite = true }
local _, arows = table_of(T.readfile(dir .. "/run.log") or "")
T.ok(r and #arows == 3, "t:age{ thermo = 50 s } over 100 s: rows at 0, 50 and 100 s, replacing the log with overwrite", #arows)
-- t:run (seconds)
local P = tsim.protocol
t:run(P.rest{ time = 200 }, { every = 50, thermo = 100, log = dir .. "/run2.log" })
local _, rrows = table_of(T.readfile(dir .. "/run2.log") or "")
T.ok(#rrows == 3, "t:run{ thermo = 100 s } over 200 s: 3 rows", #rrows)
-- the prompt shows the table too (tsim -i fed the lines)
local lines = "t = tsim.tissue{ n = 50, phi = 0.6 }\n" ..
              "r = t:shear{ rate = 1e-4, strain = 0.002, every = 0.001, thermo = 0.001 }\n0/0\n"
T.writefile(dir .. "/in.txt", lines)
local rep = T.capture(("%s/tsim -i < %s 2>&1"):format(build, T.q(dir .. "/in.txt")))
local rh, rr = table_of(rep)
T.ok(rh == 1 and #rr == 3 and rep:find("\nnan\n", 1, true), "the prompt shows the table (3 rows) and a NaN as nan", rep:sub(1, 600))
os.execute("rm -rf " .. T.q(dir))
T.done()
