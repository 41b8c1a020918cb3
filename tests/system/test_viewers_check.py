#!/usr/bin/python3
"""Checks of tests/system/test_viewers.lua: each file tsim wrote, opened by the tool a
user would use, against the values tsim printed (DIR/ref.txt).  TAP lines; exit 1 on
any failure.  usage: PYTHONPATH=python test_viewers_check.py DIR"""
import os
import re
import sys

import numpy as np

D = sys.argv[1]
failed = 0


def ok(cond, name, detail=""):
    global failed
    if cond:
        print(f"ok - {name}")
    else:
        failed += 1
        print(f"not ok - {name}: {detail}")
    sys.stdout.flush()


# ---- what tsim printed
ref = {"type": {}, "cell": [], "frame_time": []}
for line in open(os.path.join(D, "ref.txt")):
    k, *v = line.split()
    if k == "type":
        ref["type"][int(v[0])] = v[1]
    elif k == "cell":
        ref["cell"].append([float(x) for x in v])
    elif k == "frame_time":
        ref["frame_time"].append(float(v[0]))
    else:
        ref[k] = float(v[0])
cells = np.array(ref["cell"])
species = cells[:, 0].astype(int)
radius, pos, unwrapped = cells[:, 1], cells[:, 2:5], cells[:, 5:8]
n, nframes, L, offset = int(ref["n"]), int(ref["nframes"]), ref["box"], ref["offset"]
names = np.array([ref["type"][s] for s in species])
contacts = int(ref["contacts"])
tilt = offset - L * np.floor(offset / L + 0.5)
if tilt >= 0.5 * L:
    tilt -= L
lattice = np.array([[L, 0, 0], [tilt, L, 0], [0, 0, L]])
times = np.array(ref["frame_time"])
# the positions as the XYZ and the dump write them: wrapped into the sheared cell
# (x - tilt*y/L in [0, L); the engine's are in the orthogonal box), by whole L in x
in_cell = pos.copy()
in_cell[:, 0] -= L * np.floor((pos[:, 0] - tilt * pos[:, 1] / L) / L)
ok(np.any(in_cell[:, 0] != pos[:, 0]), "setup: some cells lie outside the sheared cell in the box (the wrap bites)")
rmax = radius.max()
print(f"# {n} cells, {contacts} contacts (t:contacts()), L = {L:.6g} um, offset {offset:.6g} um, tilt {tilt:.6g} um")
ok(abs(tilt) > 1e-6 and abs(tilt - offset) > 1e-6, "setup: the tilt is wrapped (offset past L/2)",
   f"offset {offset} tilt {tilt}")


def count_contacts(pairs, dist):
    """Pairs i<j with distance below r_i + r_j."""
    i, j = pairs[:, 0], pairs[:, 1]
    keep = i < j
    return int(np.sum(dist[keep] < radius[i[keep]] + radius[j[keep]]))


# ---- H5MD through python/tsim_h5.py (numpy only)
import h5py
import tsim_h5

run = tsim_h5.load(os.path.join(D, "run.h5"))
ok(run.layout == 2 and run.nframes == nframes, "tsim_h5.load: layout 2, every frame", (run.layout, run.nframes))
ok(np.array_equal(run.positions[-1], pos), "tsim_h5.load: positions of the last frame bitwise")
ok(np.array_equal(run.time, times), "tsim_h5.load: frame times bitwise")
ok(np.array_equal(run.edges[-1], lattice), "tsim_h5.load: box/edges is the sheared lattice (tilt wrapped)",
   run.edges[-1])
ok(list(run.types) == list(names) and np.array_equal(run.radius, radius), "tsim_h5.load: type names and radii")
ok(np.allclose(run.unwrapped(-1), unwrapped, rtol=0, atol=1e-9 * L),
   "H5MD unwrapping R = r + image.edges equals t:unwrapped()",
   np.abs(run.unwrapped(-1) - unwrapped).max())
ok(any(run.image[-1][:, 1] != 0), "some cells have y-images (the unwrapping test bites)")
with h5py.File(os.path.join(D, "run.h5")) as f:
    ok(f["h5md/author"].attrs["name"] == b"Test Author", "author from t:shear{ author = }")
    ok(f["particles/cells/position/step"] == f["particles/cells/box/edges/step"] and
       f["particles/cells/image/time"] == f["particles/cells/position/time"],
       "step/time of box/edges and image are hard links to position's")
    ok(f["h5md/modules/units"].attrs["system"] == b"SI", "h5md/modules/units present")
    ok(f["parameters/rate"].attrs["unit"] == b"s-1" and f["parameters/types/1/eta"].attrs["unit"] == b"uN s um-2",
       "units in the module's grammar (s-1, uN s um-2)")
    st = f["tsim/provenance/steps"]
    kinds = [f[f"tsim/provenance/steps/{k}/kind"][()].decode() for k in sorted(st, key=int)]
    ok(kinds == ["tissue", "assign", "relax"], "provenance: tissue, assign, relax recorded", kinds)
    ok(abs(f["tsim/provenance/steps/1/mean_radius"][()] - radius.mean()) < 1e-12 * L,
       "provenance: mean radius of the preparation")
    ok(b"test_viewers" in f["tsim/provenance/script/path"][()] and
       b"t:shear" in f["tsim/provenance/script/text"][()], "provenance: the script's path and text")
    ok(f["tsim"].attrs["git_commit"] not in (b"",), "provenance: git commit recorded")
d = np.linalg.norm
# independent minimum image in the lattice (brute force over the 27 neighbouring images)
shifts = np.array([[a, b, c] for a in (-1, 0, 1) for b in (-1, 0, 1) for c in (-1, 0, 1)]) @ lattice
cnt = 0
for i in range(n):
    dv = pos[i + 1:] - pos[i]
    ny = np.rint(dv[:, 1] / L)
    dv -= ny[:, None] * lattice[1]
    dv[:, 0] -= L * np.rint(dv[:, 0] / L)
    dv[:, 2] -= L * np.rint(dv[:, 2] / L)
    best = np.min(np.linalg.norm(dv[:, None, :] + shifts[None, :, :], axis=2), axis=1)
    cnt += int(np.sum(best < radius[i] + radius[i + 1:]))
ok(cnt == contacts, "numpy brute force in the box/edges lattice finds t:contacts() contacts", (cnt, contacts))

# ---- H5MD through MDAnalysis (tsim_h5.universe)
import MDAnalysis as mda
from MDAnalysis.lib.distances import self_capped_distance
from MDAnalysis.lib.mdamath import triclinic_box

u = tsim_h5.universe(os.path.join(D, "run.h5"))
ok(u.trajectory.n_frames == nframes, "MDAnalysis (H5MD): every frame", u.trajectory.n_frames)
ts = u.trajectory[nframes - 1]
ok(np.allclose(ts.positions, pos, rtol=0, atol=1e-5 * L), "MDAnalysis (H5MD): positions")
ok(np.allclose(ts.dimensions, triclinic_box(*lattice), rtol=1e-6), "MDAnalysis (H5MD): the tilted box",
   ts.dimensions)
ok(abs(ts.time - times[-1]) <= 1e-9 * times[-1], "MDAnalysis (H5MD): time", ts.time)
ok(list(u.atoms.types) == list(names) and np.allclose(u.atoms.radii, radius), "MDAnalysis (H5MD): types, radii")
ok(abs(ts.data["shear_stress"] - ref["shear_stress"]) <= 1e-12 * abs(ref["shear_stress"]),
   "MDAnalysis (H5MD): ts.data observable at the frame's step", ts.data["shear_stress"])
p, dd = self_capped_distance(ts.positions.astype(np.float64), 2 * rmax, box=ts.dimensions)
ok(count_contacts(p, dd) == contacts, "MDAnalysis (H5MD): its distance search finds t:contacts() contacts",
   (count_contacts(p, dd), contacts))

# ---- extended XYZ through ASE
import ase.io
from ase.neighborlist import neighbor_list

fr = ase.io.read(os.path.join(D, "frames.xyz"), index=":")
ok(len(fr) == nframes, "ASE (XYZ): every frame", len(fr))
a = fr[-1]
ok(np.allclose(a.positions, in_cell, rtol=1e-9, atol=1e-9 * L), "ASE (XYZ): positions, in the sheared cell")
sa = np.linalg.solve(np.array(a.cell).T, a.positions.T).T  # fractional coordinates
ok(np.all(sa >= -1e-12) and np.all(sa < 1 + 1e-12), "ASE (XYZ): every cell inside the cell (fractional in [0, 1))")
ok(np.array_equal(np.array(a.cell), lattice), "ASE (XYZ): the tilted cell", np.array(a.cell))
ok(list(a.arrays["type"]) == list(names) and np.allclose(a.arrays["radius"], radius, rtol=1e-9),
   "ASE (XYZ): types (names) and radii")
ok(list(a.arrays["type_id"]) == list(species), "ASE (XYZ): type_id = species")
info0 = fr[0].info.get("tsim_info", "")
ok("| tissue " in info0 and "| relax " in info0 and "polydispersity=" in info0 and "commit " in info0,
   "ASE (XYZ): the first frame's tsim_info carries the provenance", info0[:200])
ok(abs(a.info["Time"] - times[-1]) <= 1e-12 * times[-1], "ASE (XYZ): time", a.info["Time"])
i, j, dist = neighbor_list("ijd", a, 2 * rmax)
ok(count_contacts(np.c_[i, j], dist) == contacts, "ASE (XYZ): neighbor_list finds t:contacts() contacts",
   count_contacts(np.c_[i, j], dist))

# ---- LAMMPS dump through MDAnalysis and ASE
dump = os.path.join(D, "frames.dump")
text = open(dump).read()
dump_times = [float(m.group(1)) for m in re.finditer(r"ITEM: TIME\n(\S+)\nITEM: TIMESTEP\n", text)]
ok(np.allclose(dump_times, times, rtol=1e-15), "dump: ITEM: TIME before each ITEM: TIMESTEP", dump_times)
ok(text.startswith("ITEM: UNITS\nlength:um time:s\nITEM: TIME\n") and text.count("ITEM: UNITS") == 1,
   "dump: ITEM: UNITS once, first")
ok(all(re.fullmatch(r"ITEM: TIMESTEP", l) for l in re.findall(r"ITEM: TIMESTEP.*", text)),
   "dump: nothing after ITEM: TIMESTEP (LAMMPS's reader wants the keyword alone)")
# MDAnalysis's DumpReader needs ITEM: TIMESTEP first: the run's twin with dump_time = false
plain = open(os.path.join(D, "plain.dump")).read()
ok(plain == re.sub(r"ITEM: (UNITS|TIME)\n[^\n]*\n", "", text),
   "dump_time = false: the same file without the ITEM: UNITS and ITEM: TIME blocks")
dump_plain = os.path.join(D, "plain.dump")
ud = mda.Universe(dump_plain, format="LAMMPSDUMP")
ok(ud.trajectory.n_frames == nframes, "MDAnalysis (dump): every frame", ud.trajectory.n_frames)
ts = ud.trajectory[nframes - 1]
ok(np.allclose(ts.positions, in_cell, rtol=0, atol=1e-5 * L), "MDAnalysis (dump): positions, in the sheared cell")
ok(np.allclose(ts.dimensions, triclinic_box(*lattice), rtol=1e-6), "MDAnalysis (dump): the tilted box",
   ts.dimensions)
ok(list(ud.atoms.types) == [str(s + 1) for s in species], "MDAnalysis (dump): types = species + 1")
ok(ts.data["step"] == int(ref["step"]), "MDAnalysis (dump): step")
p, dd = self_capped_distance(ts.positions.astype(np.float64), 2 * rmax, box=ts.dimensions)
ok(count_contacts(p, dd) == contacts, "MDAnalysis (dump): its distance search finds t:contacts() contacts",
   (count_contacts(p, dd), contacts))
# the default dump (with ITEM: UNITS/TIME) through tsim_h5.dump_universe
uu = tsim_h5.dump_universe(dump)
ok(uu.trajectory.n_frames == nframes, "tsim_h5.dump_universe (dump with UNITS/TIME): every frame", uu.trajectory.n_frames)
tu = uu.trajectory[nframes - 1]
ok(np.allclose(tu.positions, in_cell, rtol=0, atol=1e-5 * L) and np.array_equal(tu.positions, ts.positions),
   "tsim_h5.dump_universe: positions in the cell, the same as MDAnalysis's DumpReader on the twin")
ok(np.allclose(tu.dimensions, ts.dimensions, rtol=1e-6) and tu.data["step"] == int(ref["step"]),
   "tsim_h5.dump_universe: the tilted box and the step", tu.dimensions)
ok(np.allclose([t.time for t in uu.trajectory], times, rtol=1e-15), "tsim_h5.dump_universe: ts.time from ITEM: TIME (s)")
ok(list(uu.atoms.types) == [str(s + 1) for s in species] and np.allclose(uu.atoms.radii, radius, rtol=1e-9),
   "tsim_h5.dump_universe: types = species + 1, radii")
tu = uu.trajectory[nframes - 1]  # (the loop above left the trajectory at frame 0)
p, dd = self_capped_distance(tu.positions.astype(np.float64), 2 * rmax, box=tu.dimensions)
ok(count_contacts(p, dd) == contacts, "tsim_h5.dump_universe: MDAnalysis's distance search finds t:contacts() contacts",
   (count_contacts(p, dd), contacts))
rd = tsim_h5.read_dump(dump)
ok(rd["units"] == "length:um time:s" and np.allclose(rd["positions"][-1], in_cell, rtol=1e-9, atol=1e-9 * L)
   and np.allclose(rd["edges"][-1], lattice, rtol=0, atol=1e-12 * L), "tsim_h5.read_dump: units, positions, edges")
fa = ase.io.read(dump, format="lammps-dump-text", index=":")
ok(len(fa) == nframes, "ASE (dump): every frame", len(fa))
a = fa[-1]
ok(np.allclose(a.positions, in_cell, rtol=1e-9, atol=1e-9 * L), "ASE (dump, with UNITS and TIME): positions")
ok(np.allclose(np.array(a.cell), lattice, rtol=0, atol=1e-12 * L), "ASE (dump): the tilted cell", np.array(a.cell))
ok(list(a.numbers) == list(species + 1), "ASE (dump): types as numbers = species + 1")
i, j, dist = neighbor_list("ijd", a, 2 * rmax)
ok(count_contacts(np.c_[i, j], dist) == contacts, "ASE (dump): neighbor_list finds t:contacts() contacts",
   count_contacts(np.c_[i, j], dist))
sys.exit(1 if failed else 0)
