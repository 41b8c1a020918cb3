-- test_full_disk — faults of the world: a run whose output meets a full disk (a tmpfs
-- of 600 KiB, mounted when the test runs as root) or a file size limit (ulimit -f,
-- always) stops at the failed write with the operating system's reason naming the
-- file, exits normally (no crash in HDF5's exit handler), and leaves a valid file of
-- what was written before: H5MD (opened by tsim's reader and by h5py, marked
-- incomplete), XYZ and LAMMPS dump frames, checkpoints (nothing replaced) and the run
-- log.  Scenes: tests/fixtures/full_disk_scene.lua.
local T = require "check"
local build = os.getenv("TSIM_TEST_BUILD") or "build"
local tsim_bin = build .. "/tsim"

local function sh(cmd) local ok = os.execute(cmd .. " >/dev/null 2>&1"); return ok == true end

-- Run the scene of kind in dir (the shell prefix sets a limit); output and exit status.
local function scene(prefix, kind, dir)
  local cmd = ("%s exec %s tests/fixtures/full_disk_scene.lua %s %s 2>&1"):format(prefix, tsim_bin, kind, T.q(dir))
  local p = io.popen("sh -c " .. T.q(cmd))
  local out = p:read("a")
  local ok, how, code = p:close()
  return out, ok, how, code
end

local function h5py_opens(path)
  if not sh("/usr/bin/python3 -c 'import h5py'") then return nil end
  return sh(("/usr/bin/python3 -c 'import h5py,sys; f=h5py.File(sys.argv[1],\"r\"); " ..
             "assert f[\"particles/cells/position/value\"].shape[0] >= 1; assert int(f[\"tsim\"].attrs[\"complete\"]) == 0' %s"):format(T.q(path)))
end

-- The checks of one kind after its run; reason: the OS message expected.
local function check_kind(label, prefix, kind, dir, reason)
  local out, ok, how, code = scene(prefix, kind, dir)
  local msg = out:match("ERR ([^\n]*)") or ""
  T.ok(ok and how == "exit", ("%s %s: the process exits normally"):format(label, kind), ("%s %s: %s"):format(how, code, out:sub(1, 300)))
  T.ok(msg:find(reason, 1, true) and msg:find(dir, 1, true), ("%s %s: the run stops with '%s' naming the file"):format(label, kind, reason), out:sub(1, 300))
  T.ok(msg:find("full_disk_scene.lua:%d+: tissue:shear: "), ("%s %s: ... at the user's line, naming the user's call first"):format(label, kind), msg)
  if kind == "h5md" then
    local okr, f = pcall(tsim.h5.open, dir .. "/run.h5")
    local info = okr and f:info() or {}
    if okr then f:close() end -- an open file would keep its blocks on the tmpfs
    T.ok(okr and info.nframes >= 1 and not (info.complete == true or info.complete == 1),
         ("%s h5md: tsim's reader opens the file: %s frames, incomplete"):format(label, tostring(info.nframes)), tostring(f))
    local py = h5py_opens(dir .. "/run.h5")
    if py == nil then print("# skip: no h5py for the independent reader")
    else T.ok(py, label .. " h5md: h5py opens the file, with frames, complete = 0") end
    T.ok(msg:find("marked incomplete", 1, true), label .. " h5md: the message says the file is kept incomplete", msg)
  elseif kind == "xyz" or kind == "dump" then
    local s = T.readfile(dir .. "/run." .. kind) or ""
    local per = kind == "xyz" and 4002 or 4009 -- lines per frame
    local _, lines = s:gsub("\n", "")
    T.ok(lines >= per, ("%s %s: the frames before the failure are in the file (%d lines)"):format(label, kind, lines))
  elseif kind == "checkpoint" then
    T.ok(msg:find("nothing replaced", 1, true), label .. " checkpoint: 'nothing replaced'", msg)
    local ls = T.capture("ls " .. T.q(dir))
    T.ok(not ls:find("%.tmp"), label .. " checkpoint: no temporary file left behind", ls)
    if ls:find("run.ckpt", 1, true) then -- an earlier one was written: it is whole
      local okr, t = pcall(tsim.restore, dir .. "/run.ckpt")
      T.ok(okr and t:n() == 5000, label .. " checkpoint: the one written before the failure restores", tostring(t))
      if okr then t:close() end
    end
  end
  sh("rm -f " .. T.q(dir) .. "/*")
end

-- 1. a file size limit: no root needed (600 KiB per file; 200 KiB for a checkpoint)
local dir = T.tmpdir()
for _, kind in ipairs{ "h5md", "xyz", "dump", "checkpoint", "log" } do
  local blocks = kind == "checkpoint" and 400 or kind == "log" and 4 or 1200 -- 512-byte blocks (POSIX sh)
  check_kind("ulimit -f", ("trap '' XFSZ; ulimit -f %d;"):format(blocks), kind, dir, "File too large")
end
os.execute("rm -rf " .. T.q(dir))

-- 2. a full disk: a tmpfs of 600 KiB (root only)
local mnt = T.tmpdir()
if sh("mount -t tmpfs -o size=600k tmpfs " .. T.q(mnt)) then
  for _, kind in ipairs{ "h5md", "xyz", "dump", "checkpoint" } do
    check_kind("tmpfs 600k", "", kind, mnt, "No space left on device")
  end
  -- the log: a disk already full (a filler takes every block)
  sh("dd if=/dev/zero of=" .. T.q(mnt .. "/filler") .. " bs=4096")
  check_kind("tmpfs full", "", "log", mnt, "No space left on device")
  sh("umount " .. T.q(mnt))
else
  print("# skip: cannot mount a tmpfs (not root): the full-disk cases were not run")
end
os.execute("rm -rf " .. T.q(mnt))
T.done()
