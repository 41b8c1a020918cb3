-- The heterogeneous-tissue figure families of the paper (scripts/paper/random_subset.lua,
-- stiff_sphere.lua, slow_sphere.lua) in quick mode: each runs, writes its HDF5 (every
-- dataset finite, with a unit), JSON summary, text summary and PNGs; sub-steps are
-- counted where stiff cells are present.  Trends are asserted only where quick data show
-- them by a wide margin (all-stiff vs all-soft tissue; slow vs fast cells' D²min).
local T = require "check"
local build = os.getenv("TSIM_TEST_BUILD") or "build"
local out = os.tmpname()
os.remove(out)
os.execute("mkdir -p " .. out)

local function run(cmd)
  local p = io.popen(cmd .. " 2>&1")
  local text = p:read("a")
  local ok = p:close()
  return ok, text
end

-- h5py/json check: every dataset under /tsim/analysis is finite and has a unit; prints
-- the JSON fields the test asserts on as "key value" lines
local checker = [[
import h5py, json, sys, numpy as np
h5, js = sys.argv[1], sys.argv[2]
bad, n = [], 0
with h5py.File(h5, "r") as f:
    print("complete", int(f["tsim"].attrs["complete"]))
    def visit(name, obj):
        global n
        if isinstance(obj, h5py.Dataset) and name.startswith("tsim/analysis/"):
            n += 1
            a = np.asarray(obj[()], dtype=float)
            if not np.all(np.isfinite(a)): bad.append(name)
            if "unit" not in obj.attrs and "tsim_unit" not in obj.attrs: bad.append(name + " (no unit)")
    f.visititems(visit)
print("datasets", n)
print("bad", len(bad), " ".join(bad[:5]))
S = json.load(open(js))
def emit(prefix, v):
    if isinstance(v, dict):
        for k, x in v.items(): emit(prefix + "." + k if prefix else k, x)
    elif isinstance(v, list):
        for i, x in enumerate(v): emit("%s.%d" % (prefix, i + 1), x)
    elif isinstance(v, (int, float)) and not isinstance(v, bool):
        print("J", prefix, repr(float(v)))
    elif v is None:
        print("J", prefix, "nan")
emit("", S)
]]
local cfile = out .. "/check.py"
local cf = assert(io.open(cfile, "w"))
cf:write(checker)
cf:close()

local function check_family(name, pngs)
  local t0 = tsim.clock()
  local ok, text = run(("%s/tsim scripts/paper/%s.lua --quick --out %s"):format(build, name, out))
  local wall = tsim.clock() - t0
  T.ok(ok, name .. " --quick exits 0", text)
  T.ok(text:find("wall time [%d%.]+ s"), name .. " prints its wall time", text)
  T.ok(text:find("extra sub%-steps %d+"), name .. " reports the sub-steps", text)
  io.write(("# %s --quick: %.1f s\n"):format(name, wall))
  local h5, js = out .. "/" .. name .. ".h5", out .. "/" .. name .. ".json"
  local okc, ctext = run(("/usr/bin/python3 %s %s %s"):format(cfile, h5, js))
  T.ok(okc, name .. ": HDF5 and JSON read with h5py/json", ctext)
  T.ok(ctext:find("complete 1"), name .. ": HDF5 marked complete", ctext)
  local nd = tonumber(ctext:match("datasets (%d+)")) or 0
  T.ok(nd > 20, name .. ": HDF5 holds the analysis datasets", ctext)
  T.ok(ctext:find("bad 0"), name .. ": every dataset finite and with a unit", ctext:match("bad [^\n]*"))
  local J = {}
  for k, v in ctext:gmatch("J (%S+) (%S+)") do J[k] = tonumber(v) end
  for _, png in ipairs(pngs) do
    local f = io.open(out .. "/" .. name .. "_" .. png .. ".png", "rb")
    T.ok(f and f:read(8) == "\137PNG\r\n\26\n", name .. " writes " .. name .. "_" .. png .. ".png")
    if f then f:close() end
  end
  local sf = io.open(out .. "/" .. name .. "_summary.txt")
  T.ok(sf ~= nil, name .. " writes its text summary")
  if sf then sf:close() end
  return J
end

local function finite(x) return type(x) == "number" and x == x and x ~= math.huge and x ~= -math.huge end

-- family 4
local J = check_family("random_subset", { "config", "stress", "trends", "pdf", "phase", "panels" })
local k = 1
while J[("np.%d.np"):format(k + 1)] do k = k + 1 end
local first = function(f) return J[("np.1.%s"):format(f)] end
local last = function(f) return J[("np.%d.%s"):format(k, f)] end
T.ok(k >= 3, "random_subset: at least three N_p", k)
T.ok(first("np") == 0 and last("np") == J["settings.n"], "random_subset: N_p from 0 to N",
     tostring(first("np")) .. " " .. tostring(last("np")))
for i = 1, k do
  for _, f in ipairs{ "sigma_p", "d2min_mean", "pdf_peak" } do
    T.ok(finite(J[("np.%d.%s"):format(i, f)]), ("random_subset: np[%d].%s finite"):format(i, f))
  end
end
-- all stiff (E = 5E0, µ = 0.045) against all soft and active (0.5E0, 0.07): σ_P ~5 vs ~0.5 Pa,
-- <D2min> ~0.4 vs ~2.2 µm², peak ~2.4 vs ~0.6 µm⁻² — far beyond quick-mode noise
T.ok(first("sigma_p") > 2 * last("sigma_p"), "random_subset: sigma_P(N_p = 0) > 2 sigma_P(N_p = N)",
     ("%g vs %g"):format(first("sigma_p"), last("sigma_p")))
T.ok(last("d2min_mean") > 2 * first("d2min_mean"), "random_subset: <D2min>(N_p = N) > 2 <D2min>(N_p = 0)",
     ("%g vs %g"):format(last("d2min_mean"), first("d2min_mean")))
T.ok(first("pdf_peak") > 1.5 * last("pdf_peak"), "random_subset: P(D2min) peak falls from N_p = 0 to N_p = N",
     ("%g vs %g"):format(first("pdf_peak"), last("pdf_peak")))
T.ok(first("substeps") > 0 and last("substeps") == 0,
     "random_subset: stiff cells (5E0) trigger sub-steps at dt = 10 s, soft-only tissue none",
     ("%s, %s"):format(tostring(first("substeps")), tostring(last("substeps"))))
T.ok(J["phase.1.sigma_p"] and finite(J["phase.1.sigma_p"]) and finite(J["phase.1.pdf_peak"]),
     "random_subset: phase diagram has finite sigma_P and peak")

-- family 5
J = check_family("stiff_sphere", { "config", "stress", "trends", "pdf", "classes", "phase" })
local nrs = 1
while J[("rs.%d.rs"):format(nrs + 1)] do nrs = nrs + 1 end
T.ok(nrs >= 3, "stiff_sphere: at least three R_s", nrs)
T.ok(J["settings.rs_scale"] and J["settings.rs_scale"] < 1, "stiff_sphere quick: R_s scaled to the smaller box",
     J["settings.rs_scale"])
T.ok(J[("rs.%d.rs_actual"):format(nrs)] < J["settings.box"] / 2, "stiff_sphere: the largest sphere fits in the box (R_s < L/2)")
T.ok((J[("rs.%d.n_core"):format(nrs)] or 0) > 0, "stiff_sphere: the largest sphere holds stiff cells")
for i = 1, nrs do
  for _, f in ipairs{ "sigma_p", "d2min_mean", "pdf_peak" } do
    T.ok(finite(J[("rs.%d.%s"):format(i, f)]), ("stiff_sphere: rs[%d].%s finite"):format(i, f))
  end
end
-- a stiff core (5 E0, 42 % of the cells at the largest R_s) in soft cells (0.5 E0): the
-- yield stress rises and the mean D²min falls (quick mode, R̄ = 4.5, 6.5, 8.5 µm gave σ_P
-- ratios 2.3, 2.0, 1.6 and <D2min> ratios 0.82, 0.84, 0.80; docs/results.md). The rise of
-- the P(D²min) peak is not resolved at quick size and is not checked.
local s0, s1 = J["rs.1.sigma_p"], J[("rs.%d.sigma_p"):format(nrs)]
T.ok(finite(s0) and finite(s1) and s1 > 1.3 * s0, "stiff_sphere: sigma_P(largest R_s) > 1.3 sigma_P(R_s = 0)",
     ("%s vs %s"):format(tostring(s1), tostring(s0)))
local d0, d1 = J["rs.1.d2min_mean"], J[("rs.%d.d2min_mean"):format(nrs)]
T.ok(finite(d0) and finite(d1) and d1 < 0.95 * d0, "stiff_sphere: <D2min>(largest R_s) < 0.95 <D2min>(R_s = 0)",
     ("%s vs %s"):format(tostring(d1), tostring(d0)))
T.ok(J["rs.1.substeps"] == 0 and J[("rs.%d.substeps"):format(nrs)] > 0,
     "stiff_sphere: sub-steps only with the stiff core present")
-- issue 20: the KDE peak height, 1/<D2min> and the neighbours' displacement correlation per R_s
for i = 1, nrs do
  local kp, inv, cn = J[("rs.%d.pdf_peak_kde"):format(i)], J[("rs.%d.inv_d2min_mean"):format(i)], J[("rs.%d.corr_nn"):format(i)]
  T.ok(finite(kp) and kp > 0 and finite(inv) and inv > 0, ("stiff_sphere: rs[%d] KDE peak and 1/<D2min> positive"):format(i))
  T.ok(finite(cn) and cn > -1 and cn < 1, ("stiff_sphere: rs[%d] displacement correlation of neighbours in (-1, 1)"):format(i), cn)
end
T.ok(finite(J["trend_rs_extra.pdf_peak_kde.slope"]), "stiff_sphere: slope of the KDE peak against R_s")

-- family 6
J = check_family("slow_sphere", { "config", "stress", "trends", "pdf", "classes" })
nrs = 1
while J[("rs.%d.rs"):format(nrs + 1)] do nrs = nrs + 1 end
for i = 1, nrs do
  for _, f in ipairs{ "sigma_p", "d2min_mean", "pdf_peak" } do
    T.ok(finite(J[("rs.%d.%s"):format(i, f)]), ("slow_sphere: rs[%d].%s finite"):format(i, f))
  end
end
-- slow cells (µ = 0.045) against fast ones (0.065): D²min over Δt = 100 s is dominated by
-- the active noise (∝ µ²: ratio ≈ 0.48), so the core's mean is clearly lower
local mc, ms = J[("rs.%d.d2min_mean_core"):format(nrs)], J[("rs.%d.d2min_mean_surr"):format(nrs)]
T.ok(finite(mc) and finite(ms) and mc < 0.8 * ms, "slow_sphere: <D2min> of the slow core < 0.8 x the fast surround",
     ("%s vs %s"):format(tostring(mc), tostring(ms)))
T.ok(J["substeps.extra"] == 0, "slow_sphere: E0 everywhere needs no sub-steps at dt = 10 s", J["substeps.extra"])

os.execute("rm -rf " .. out)
T.done()
