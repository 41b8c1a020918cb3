-- A resumable shear scene used by test_restart.lua.
-- usage: tsim restart_scene.lua CKPT OUT.h5 [KILL_AT_SAMPLE]
local ckpt, out, kill_at = arg[1], arg[2], tonumber(arg[3])
local t = tsim.resumable(ckpt, function()
  local t = tsim.tissue{ n = 300, phi = 0.77, seed = 21 }
  t:relax()
  t:age{ steps = 50, dt = 10 }
  return t
end)
local r = t:shear{ rate = 1e-4, strain = 0.4, dt = 10, every = 0.01, output = out, overwrite = true,
                   frames = 4, xyz = out .. ".xyz", checkpoint = ckpt, checkpoint_every = 5,
                   observe = function(_, s)
                     if kill_at and s.index == kill_at then os.execute("kill -9 $PPID") end
                   end }
local pos = t:positions()
print(tsim.serialize.dump{ stress = r.stress, strain = r.strain, last = pos[#pos], first = pos[1], time = t:time() })
