"""ParaView's two XDMF readers (legacy "XDMF Reader" and Xdmf3, both variants) on the
sidecars tsim writes, with relative and absolute paths: times, points, positions,
radius and species against tsim's values.  Run by tests/system/test_viewers_paraview.sh
(make test-viewers) as: pvpython --force-offscreen-rendering THIS DIR"""
import os
import shutil
import sys

from paraview import servermanager
from paraview.simple import XDMFReader, Xdmf3ReaderS, Xdmf3ReaderT
from vtk.numpy_interface import dataset_adapter as dsa
import numpy as np

D = sys.argv[1]
failed = 0


def ok(cond, name, detail=""):
    global failed
    print(("ok - " if cond else "not ok - ") + name + ("" if cond else f": {detail}"))
    sys.stdout.flush()
    failed += not cond


ref = {"time": [], "cell": []}
for line in open(os.path.join(D, "ref.txt")):
    k, *v = line.split()
    if k == "n":
        n = int(v[0])
    else:
        ref[k].append([float(x) for x in v])
times = [t[0] for t in ref["time"]]
cells = np.array(ref["cell"])
species, radius, pos = cells[:, 0], cells[:, 1], cells[:, 2:5]

# relative: the pair moved together to another folder; absolute: the sidecar alone
rel = os.path.join(D, "moved")
os.makedirs(rel)
shutil.copy(os.path.join(D, "run.h5"), rel)
shutil.copy(os.path.join(D, "run.xdmf"), rel)
absd = os.path.join(D, "elsewhere")
os.makedirs(absd)
shutil.copy(os.path.join(D, "abs.xdmf"), absd)
os.chdir("/")
cases = [("relative", os.path.join(rel, "run.xdmf")), ("absolute", os.path.join(absd, "abs.xdmf"))]
readers = [("legacy XDMF Reader", lambda p: XDMFReader(FileNames=[p])),
           ("Xdmf3ReaderS", lambda p: Xdmf3ReaderS(FileName=[p])),
           ("Xdmf3ReaderT", lambda p: Xdmf3ReaderT(FileName=[p]))]
for kind, path in cases:
    for rname, make in readers:
        what = f"{rname}, {kind} path"
        try:
            r = make(path)
            r.UpdatePipelineInformation()
            ts = list(r.TimestepValues)
            ok(np.allclose(ts, times, rtol=1e-15, atol=0), f"{what}: frame times", ts)
            r.UpdatePipeline(ts[-1])
            d = dsa.WrapDataObject(servermanager.Fetch(r))
            ok(d.GetNumberOfPoints() == n, f"{what}: {n} points", d.GetNumberOfPoints())
            p = np.array(d.Points)
            ok(p.shape == pos.shape and np.array_equal(p, pos), f"{what}: positions of the last frame bitwise")
            ok(np.array_equal(np.array(d.PointData["radius"]), radius), f"{what}: radius")
            ok(np.array_equal(np.array(d.PointData["species"]), species), f"{what}: species")
        except Exception as e:  # a reader that fails is a failed check, not a crash
            ok(False, f"{what}: opens", repr(e))
sys.exit(1 if failed else 0)
