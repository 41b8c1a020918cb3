-- tsim.prepare — the glass preparation that scripts share (docs/api.md, "Preparation";
-- measured in docs/results/uniform.md, "Preparation").
--
--   local t, info = tsim.prepare{ n = 1000, phi = 0.77, seed = 3, age = 1e5, cache = "out/cache" }
--
-- Builds tsim.tissue{ n, phi, radius, polydispersity, type, seed }, relaxes it
-- (t:relax{ method = relax_method, max_iter = relax_iter }; FIRE 2.0 by default),
-- then ages it for `age` seconds of the
-- active dynamics without shear (t:age{ time = age, dt = dt }): the paper's
-- "glass-like" initial state (Methods; Appendix "Glass-like dynamics in the absence of
-- shear").  With `cache = DIR` the prepared state is kept as a checkpoint in DIR and
-- reused, bitwise, by any later call with the same parameters.
local specs = require "tsim.specs"
return function(M)
  local options = M.options

  local spec = {
    n = { kind = "integer", required = true, min = 1 },
    phi = { kind = "number", min = 0, max = 1, min_open = true, max_open = true },
    radius = { kind = "number", min = 0, min_open = true, unit = "um" },
    polydispersity = { kind = "number", min = 0, max = 0.3 },
    type = { kind = "any" },
    seed = { kind = "integer", default = 1, min = 0 },
    age = { kind = "number", default = 1e5, min = 0, unit = "s" },
    dt = specs.dt,
    relax_iter = { kind = "integer", default = 20000, min = 0 },
    relax_method = { kind = "string", default = "fire", choices = { "fire", "cg", "fire1" } },
    cache = { kind = "any" },
    outputs = { kind = "table" },     -- checked (tsim.check_output) before any work
  }

  local type_fields = { "name", "E", "nu", "mu", "eta", "eta_spread", "v0", "Dr" }

  -- the cache key: every parameter of the preparation, the radii and box they gave
  -- (so the tissue defaults are part of the key without being repeated here) and the
  -- engine version; a short FNV-1a hash of it names the file, the key sits beside it
  local function cache_key(o, t)
    local s = { ("n=%d"):format(o.n), ("seed=%d"):format(o.seed), ("age=%.17g"):format(o.age),
                ("dt=%.17g"):format(o.dt), ("relax_iter=%d"):format(o.relax_iter), "relax_method=" .. o.relax_method,
                ("box=%.17g"):format(t:box()) }
    local rs, s1, s2 = t:radii(), 0.0, 0.0
    for i = 1, #rs do s1, s2 = s1 + rs[i], s2 + rs[i] * rs[i] end
    s[#s + 1] = ("radii=%.17g/%.17g"):format(s1, s2)
    for _, k in ipairs(type_fields) do
      local v = o.type[k]
      s[#s + 1] = k .. "=" .. (type(v) == "number" and ("%.17g"):format(v) or tostring(v))
    end
    s[#s + 1] = "v=" .. tostring(M.version)
    local key = table.concat(s, ",")
    local x = 2166136261
    for i = 1, #key do x = ((x ~ key:byte(i)) * 16777619) & 0xffffffff end
    return ("prep_n%d_s%d_%08x"):format(o.n, o.seed, x), key
  end

  local function read(path)
    local f = io.open(path, "r")
    if not f then return nil end
    local s = f:read("a")
    f:close()
    return s
  end

  --- tsim.prepare{ n, phi, radius, polydispersity, type, seed, age = t_w, dt, relax_iter, relax_method, cache = DIR,
  --                outputs = { output = "run.h5", xyz = ..., frames = ... } }
  -- (outputs: the files the script writes next, checked first: tsim.check_output)
  -- -> tissue, info = { cached, wall (s), relax (t:relax's result, nil if cached),
  --                     age (s), path (checkpoint, nil without cache), key }
  function M.prepare(opts)
    local o = options.check("tsim.prepare", opts, spec)
    if o.type == nil then o.type = M.celltype{} end
    if not tostring(o.type):match("^celltype '") then
      error("tsim.prepare: field 'type' must be a CellType (tsim.celltype{...}), got " .. type(o.type), 2)
    end
    if o.cache ~= nil and o.cache ~= false and type(o.cache) ~= "string" then
      error("tsim.prepare: field 'cache' must be a directory (string) or false, got " .. type(o.cache), 2)
    end
    if o.outputs then M.check_output(o.outputs) end
    local w0 = M.clock()
    local t = M.tissue{ n = o.n, phi = o.phi, radius = o.radius, polydispersity = o.polydispersity,
                        type = o.type, seed = o.seed }
    local path, key
    if type(o.cache) == "string" then
      local name
      name, key = cache_key(o, t)
      os.execute("mkdir -p '" .. o.cache .. "'")
      path = o.cache .. "/" .. name .. ".ckpt"
      if read(path .. ".key") == key then
        local ok, r = pcall(M.restore, path)
        if ok and r then
          t:close()
          return r, { cached = true, wall = M.clock() - w0, age = o.age, path = path, key = key }
        end
      end
    end
    local rel = t:relax{ max_iter = o.relax_iter, method = o.relax_method }
    if o.relax_iter > 0 and not rel.converged then
      io.stderr:write(("tsim.prepare: t:relax stopped at relax_iter = %d with max|F| = %.3g uN > ftol = %.3g uN (info.relax.converged is false)\n")
        :format(o.relax_iter, rel.max_force, rel.ftol))
    end
    if o.age > 0 then t:age{ time = o.age, dt = o.dt } end
    if path then
      -- the key is written after the checkpoint, so a run stopped in between leaves
      -- no key that points at a half-written state
      os.remove(path .. ".key")
      t:checkpoint(path)
      local f = io.open(path .. ".key", "w")
      if f then f:write(key); f:close() end
    end
    return t, { cached = false, wall = M.clock() - w0, relax = rel, age = o.age, path = path, key = key }
  end
end
