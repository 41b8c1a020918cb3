-- tsim.observe — analysis observers attached to a protocol: they ask for the steps
-- they need (plan) and are called there (at), so a run stores only the reference
-- frames its analyses need.
--
--   local d = tsim.observe.d2min{ strains = {0.1, 0.2}, lag = 100 }      -- Δt = 100 s
--   local r = t:shear{ rate = 1e-5, strain = 0.3, observers = { d } }
--   d.results[1].d2min[i], d.results[1].mean, d.results[1].strain
return function(M)
  local options = M.options
  local O = {}
  M.observe = O

  local function step_of(strain, info)
    return math.floor(strain / (info.rate * info.dt) + 0.5)
  end

  local d2min_spec = {
    strains = { kind = "table", required = true },
    lag = { kind = "number", min = 0, min_open = true, unit = "s" },
    cutoff = { kind = "number", min = 0, min_open = true, unit = "um" },
    select = { kind = "any" },
    keep = { kind = "boolean", default = true },
  }

  --- tsim.observe.d2min{ strains = {γ1, ...}, lag = Δt (s) | nil, cutoff = µm, select = geometry }
  -- D²min of every cell at each strain γk (since the start of the shear), between
  -- the configuration at γk and the one Δt earlier (lag), or the unstrained one
  -- at the start of the shear (no lag) — the paper's D²min(t, Δt) and D²min(0, Δt).
  -- Positions are unwrapped; the Lees–Edwards images are carried consistently.
  -- results[k] = { strain, lag, d2min (per cell, NaN if invalid), valid, nonaffine,
  --                values (valid cells), na_x, na_y, na_z, mean, cutoff, n_valid,
  --                selected (cell indices if select was given) }
  function O.d2min(opts)
    local o = options.check("tsim.observe.d2min", opts, d2min_spec)
    for i, g in ipairs(o.strains) do
      if type(g) ~= "number" or g < 0 or g ~= g then
        error(("tsim.observe.d2min: strains[%d] must be a number >= 0, got %s"):format(i, tostring(g)), 2)
      end
    end
    if #o.strains == 0 then error("tsim.observe.d2min: field 'strains' must not be empty", 2) end
    local obs = { kind = "d2min", results = {}, options = o }
    local refs, jobs = {}, {}
    function obs:plan(info)
      local steps = {}
      refs, jobs = {}, {}
      for k, g in ipairs(o.strains) do
        local cur = step_of(g, info)
        if cur > info.steps then
          error(("tsim.observe.d2min: strain %g is beyond the shear's end (%g)"):format(g, info.steps * info.rate * info.dt), 0)
        end
        local ref = o.lag and (cur - math.floor(o.lag / info.dt + 0.5)) or 0
        if ref < 0 then
          error(("tsim.observe.d2min: strain %g minus lag %g s is before the start of the shear"):format(g, o.lag), 0)
        end
        refs[ref] = true
        jobs[cur] = jobs[cur] or {}
        table.insert(jobs[cur], { index = k, ref = ref, strain = g })
        steps[#steps + 1] = ref
        steps[#steps + 1] = cur
      end
      return steps
    end
    local stored = {}
    function obs:at(t, ev)
      if refs[ev.offset] then
        stored[ev.offset] = { pos = t:unwrapped(), offset = t:offset(), strain = t:strain() }
      end
      for _, job in ipairs(jobs[ev.offset] or {}) do
        local ref = stored[job.ref]
        local d = M.analysis.d2min{ ref = ref.pos, cur = t:unwrapped(), cutoff = o.cutoff, box = t:box(),
                                    offset = ref.offset, strain = t:strain() - ref.strain }
        if o.select then
          local sel = t:select(o.select)
          local vals, sum = {}, 0
          for _, i in ipairs(sel) do
            if d.valid[i] then vals[#vals + 1] = d.d2min[i]; sum = sum + d.d2min[i] end
          end
          d.values, d.selected = vals, sel
          d.mean = #vals > 0 and sum / #vals or 0 / 0
        else
          local sum = 0
          for _, v in ipairs(d.values) do sum = sum + v end
          d.mean = #d.values > 0 and sum / #d.values or 0 / 0
        end
        d.strain, d.lag = job.strain, o.lag
        if not o.keep then d.J = nil end
        self.results[job.index] = d
      end
      -- drop references no later job needs
      for step in pairs(stored) do
        local needed = false
        for cur, js in pairs(jobs) do
          if cur > ev.offset then for _, j in ipairs(js) do if j.ref == step then needed = true end end end
        end
        if not needed then stored[step] = nil end
      end
    end
    return obs
  end

  local frames_spec = {
    strains = { kind = "table" },
    every = { kind = "number", min = 0, min_open = true, unit = "strain" },
  }
  --- tsim.observe.frames{ every = Δγ | strains = {...} }: keeps unwrapped positions
  -- (and y for the affine correction) at those strains, for MSD/F_s after the run.
  -- frames[k] = positions, times[k], strain[k]
  function O.frames(opts)
    local o = options.check("tsim.observe.frames", opts, frames_spec)
    if (o.every == nil) == (o.strains == nil) then error("tsim.observe.frames: give exactly one of 'every' or 'strains'", 2) end
    local obs = { kind = "frames", frames = {}, times = {}, strain = {} }
    function obs:plan(info)
      local steps = {}
      if o.every then
        local per = math.max(1, step_of(o.every, info))
        for k = 0, info.steps, per do steps[#steps + 1] = k end
      else
        for _, g in ipairs(o.strains) do steps[#steps + 1] = step_of(g, info) end
      end
      return steps
    end
    function obs:at(t, ev)
      local k = #self.frames + 1
      self.frames[k], self.times[k], self.strain[k] = t:unwrapped(), t:time(), ev.strain
    end
    return obs
  end
end
