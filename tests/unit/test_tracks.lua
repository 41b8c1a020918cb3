-- test_tracks — microscopy tracks as TrackMate and trackpy write them
-- (tests/fixtures/tracks_trackmate.csv, tracks_trackpy.csv, written by hand: the same
-- three tracks with a gap, a spot without a track, POSITION_Z = 0): which column fed
-- which field, 2D from a constant coordinate, MSD and F_s over tracks with gaps against
-- values computed by hand and by brute force here, drift removal, refused files.
local T = require "check"
local A = tsim.analysis

local fix = "tests/fixtures/"
local tm = A.read_tracks(fix .. "tracks_trackmate.csv")
T.ok(tm.format == "trackmate" and tm.columns.id == "TRACK_ID" and tm.columns.frame == "FRAME"
  and tm.columns.x == "POSITION_X" and tm.columns.time == "POSITION_T",
  "trackmate: TRACK_ID (not the spot ID) feeds the id, FRAME the frame, POSITION_T the time")
T.ok(tm.header_rows == 3 and tm.untracked == 1 and tm.n_records == 10,
  "trackmate: its 3 extra header rows skipped, the spot without a track skipped and counted")
T.ok(tm.dim == 2 and tm.dropped == "z" and tm.coordinates[1] == "x" and tm.coordinates[2] == "y",
  "trackmate: POSITION_Z = 0 everywhere -> 2D (x, y)")
T.ok(tm.times[1] == 0 and tm.times[4] == 7.5, "trackmate: frame times from POSITION_T")
local tp = A.read_tracks(fix .. "tracks_trackpy.csv")
T.ok(tp.format == "trackpy" and tp.columns.id == "particle" and tp.columns.x == "x" and tp.columns.y == "y"
  and tp.dim == 2 and tp.times == nil, "trackpy: particle, frame, x, y (y before x, an unnamed index column)")

-- by hand (docs: track 0 at frames 0-3, track 1 missing frame 1, track 2 from frame 1)
local hand_first = { [0] = { 0, 2 }, [1] = { 1, 1 }, [2] = { 3, 2 }, [3] = { 9, 2 } }
local hand_all = { [0] = { 0, 10 }, [1] = { 14 / 6, 6 }, [2] = { 2.5, 4 }, [3] = { 9, 2 } }
for _, case in ipairs{ { tm, "trackmate", 2.5 }, { tp, "trackpy", 1 } } do
  local t, name, dt = case[1], case[2], case[3]
  local m = A.msd{ tracks = t }
  local ok = #m.t == 4
  for i = 1, #m.t do
    local h = hand_first[m.lag[i]]
    ok = ok and math.abs(m.msd[i] - h[1]) < 1e-12 and m.count[i] == h[2] and m.t[i] == dt * m.lag[i]
  end
  T.ok(ok, name .. ": MSD with gaps, first origin = hand values, counts per lag")
  m = A.msd{ tracks = t, origins = "all" }
  ok = #m.t == 4
  for i = 1, #m.t do
    local h = hand_all[m.lag[i]]
    ok = ok and math.abs(m.msd[i] - h[1]) < 1e-12 and m.count[i] == h[2]
  end
  T.ok(ok, name .. ": MSD with gaps, all origins = hand values (14/6 at lag 1 over 6 pairs)")
end

-- brute force: the records as plain tables, drift and MSD/F_s recomputed here
local recs = {}   -- recs[frame][id] = {x, y}
for _, fr in ipairs(tm.frame) do
  recs[fr.frame] = {}
  for i, id in ipairs(fr.ids) do recs[fr.frame][id] = { fr.points[i].x, fr.points[i].y } end
end
local D = { [0] = { 0, 0 } }
for f = 1, 3 do
  local s, n = { 0, 0 }, 0
  for id, p in pairs(recs[f]) do
    local q = recs[f - 1][id]
    if q then s[1], s[2], n = s[1] + p[1] - q[1], s[2] + p[2] - q[2], n + 1 end
  end
  D[f] = { D[f - 1][1] + s[1] / n, D[f - 1][2] + s[2] / n }
end
local k = 0.7
local function brute(L)
  local sm, sf, n = 0, 0, 0
  for a = 0, 3 - L do
    for id, p in pairs(recs[a]) do
      local q = recs[a + L][id]
      if q then
        local dx = (q[1] - D[a + L][1]) - (p[1] - D[a][1])
        local dy = (q[2] - D[a + L][2]) - (p[2] - D[a][2])
        sm, sf, n = sm + dx * dx + dy * dy, sf + (math.cos(k * dx) + math.cos(k * dy)) / 2, n + 1
      end
    end
  end
  return sm / n, sf / n, n
end
local m = A.msd{ tracks = tm, origins = "all", drift = true }
local f = A.isf{ tracks = tm, origins = "all", drift = true, k = k, mode = "axes" }
local worst = 0
for i = 1, #m.t do
  local bm, bf, bn = brute(m.lag[i])
  worst = math.max(worst, math.abs(m.msd[i] - bm), math.abs(f.fs[i] - bf), math.abs(m.count[i] - bn))
end
T.near(worst, 0, 1e-12, "drift = true: MSD, F_s (axes) and counts = brute force with the mean displacement per frame removed")
T.ok(math.abs(m.drift[4][1] - D[3][1]) < 1e-12 and math.abs(m.drift[4][2] - D[3][2]) < 1e-12, "drift: the cumulative drift reported per frame")

-- a pure drift (every track moves by the same vector each frame) leaves MSD = 0
local path = os.tmpname()
local fh = io.open(path, "w")
fh:write("particle,frame,x,y\n")
for fr = 0, 5 do
  for id = 1, 4 do
    if not (id == 2 and fr == 3) then fh:write(string.format("%d,%d,%g,%g\n", id, fr, 10 * id + 1.5 * fr, -0.5 * fr)) end
  end
end
fh:close()
local pd = A.read_tracks(path)
local m0 = A.msd{ tracks = pd, origins = "all", drift = true }
local m1 = A.msd{ tracks = pd, origins = "all" }
T.near(math.max(table.unpack(m0.msd)), 0, 1e-12, "drift = true: a uniform drift gives MSD = 0")
T.close(m1.msd[2], 1.5 ^ 2 + 0.5 ^ 2, 1e-12, "drift = false: the same tracks give |v|^2 at lag 1")

-- refused: ambiguous and missing columns, with the column list
fh = io.open(path, "w"); fh:write("TRACK_ID,FRAME,x,POSITION_X,y\n1,0,1,1,2\n"); fh:close()
T.raises(function() A.read_tracks(path) end, { "ambiguous", "'x'", "POSITION_X", "the columns are", "'TRACK_ID'" },
  "read_tracks: ambiguous x columns refused, columns listed")
fh = io.open(path, "w"); fh:write("particle,frame,x,mass\n1,0,1,1\n"); fh:close()
T.raises(function() A.read_tracks(path) end, { "no column for 'y'", "'mass'" }, "read_tracks: missing y refused, columns listed")
fh = io.open(path, "w"); fh:write("TRACK_ID,FRAME,POSITION_X,POSITION_Y,POSITION_T\n1,0,1,1,0\n2,0,1,1,0.5\n"); fh:close()
T.raises(function() A.read_tracks(path) end, { "frame 0 has two times" }, "read_tracks: inconsistent frame times refused")
os.remove(path)
T.raises(function() A.msd{ frames = { { { x = 0, y = 0 } }, { { x = 0, y = 0 }, { x = 1, y = 1 } } } } end,
  { "frames[1] has 1", "tracks = tsim.analysis.read_tracks" }, "msd{frames}: unequal frames point to tracks =")
T.raises(function() A.msd{ tracks = tm, rate = 1 } end, { "rate" }, "msd{tracks}: frame-only fields refused")
T.raises(function() A.isf{ tracks = tm } end, { "'k'" }, "isf{tracks}: k or r_max required")
T.done()
