-- tsim.specs — the option specs that several calls share, written once (issue 22):
-- the run fields of t:shear, t:run and t:age, the time step, the integrator with the
-- names the engine accepts.  A spec is a table for options.check (lua/options.lua):
-- field = { kind, default, min, max, choices, unit, ... }.
--
--   local specs = require "tsim.specs"
--   specs.dt, specs.integrator, specs.stability, specs.noise   one field's spec each
--   specs.integrators, specs.stability_policies                 the allowed names
--   specs.run_fields                                            the run fields (below)
--   specs.with(a, b, ...)      a new spec: the fields of a, b, ... (later ones win)
--   specs.pick(spec, names)    a new spec: only the named fields of spec
--   specs.run_spec_with(extra) specs.with(specs.run_fields, extra)
--
-- For the rheometer (lua/rheometer.lua), which runs t:run for the user and passes
-- dt, noise and integrator on: `dt = specs.dt, noise = specs.noise, integrator =
-- specs.integrator` (or specs.with(common, specs.pick(specs.run_fields, { "dt",
-- "noise", "integrator" }))).  A bad integrator name then fails at the call, with
-- the allowed names; note that specs.integrator has the default "euler", so the
-- checked options carry integrator = "euler" where they had nil (the engine's
-- default is the same, so runs are unchanged).
--
-- The spec tables are shared, never changed: with() and pick() copy the field
-- lists, not the field specs.
local M = {}

-- the engine's names (read_run_params in src/lua/l_tissue.c; tests/unit/test_options.lua
-- checks that the two lists agree)
M.integrators = { "euler", "heun", "adaptive" }
M.stability_policies = { "substep", "error", "ignore" }

M.dt = { kind = "number", default = 10, min = 0, min_open = true, unit = "s" }
M.integrator = { kind = "string", default = "euler", choices = M.integrators }
M.stability = { kind = "string", default = "substep", choices = M.stability_policies }
M.stability_limit = { kind = "number", default = 1.8, min = 0, min_open = true }
M.tolerance = { kind = "number", min = 0, unit = "um" }
M.noise = { kind = "boolean", default = true }

-- the run options of t:shear, t:run (lua/protocol.lua adds its own) and, a part of
-- them, t:age
M.run_fields = {
  dt = M.dt,
  integrator = M.integrator,
  stability = M.stability,
  stability_limit = M.stability_limit,
  tolerance = M.tolerance,
  noise_grid = { kind = "number", min = 0, unit = "s" },
  observe = { kind = "function" },
  observers = { kind = "table" },
  output = { kind = "string" },
  overwrite = { kind = "boolean", default = false },
  frames = { kind = "integer", min = 1 },
  xyz = { kind = "string" },
  dump = { kind = "string" },
  wrap = { kind = "string", choices = { "cell", "box" } },  -- xyz/dump positions: into the sheared cell | the box
  dump_time = { kind = "boolean" },                         -- dump: ITEM: UNITS / ITEM: TIME (default true)
  author = { kind = "string" },
  log = { kind = "string" },                                -- the run log's file (lua/thermo.lua)
  progress = { kind = "boolean" },
  noise = M.noise,
  checkpoint = { kind = "string" },
  checkpoint_every = { kind = "integer", min = 1 },
}

--- with(a, b, ...): a new spec with the fields of every argument (a later one wins)
function M.with(...)
  local spec = {}
  for i = 1, select("#", ...) do
    for k, v in pairs((select(i, ...))) do spec[k] = v end
  end
  return spec
end

--- pick(spec, names): a new spec with the named fields of spec only
function M.pick(spec, names)
  local out = {}
  for _, k in ipairs(names) do
    out[k] = assert(spec[k], "tsim.specs.pick: no field " .. tostring(k))
  end
  return out
end

--- run_spec_with(extra): the run fields and the given ones
function M.run_spec_with(extra) return M.with(M.run_fields, extra) end

return M
