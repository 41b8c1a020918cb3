"""tsim_h5 — open a tsim H5MD file (docs/output.md) from Python.

    import sys; sys.path.insert(0, "python")      # or PYTHONPATH=python
    import tsim_h5
    run = tsim_h5.load("run.h5")                  # numpy arrays, no MDAnalysis needed
    run.positions[k], run.edges[k], run.time[k], run.type_names, run.radius
    run.observables["shear_stress"].value, run.unwrapped(k)

    d = tsim_h5.read_dump("frames.dump")          # a LAMMPS text dump (with ITEM: TIME or not)
    ud = tsim_h5.dump_universe("frames.dump")     # ... as an MDAnalysis Universe, with times

    u = tsim_h5.universe("run.h5")                # an MDAnalysis Universe
    u.atoms.types, u.atoms.radii, u.dimensions    # the sheared lattice as a triclinic box
    u.trajectory.ts.data["shear_stress"]          # observables at the frame's step

Reads every layout tsim has written (/tsim layout_version 1 and 2).  Lengths in um,
time in s, stress in Pa; MDAnalysis is told not to convert anything (it has no
micrometre), so its positions and box are in um too, whatever it calls its unit.
Needs h5py and numpy; universe() also MDAnalysis (Debian: python3-mdanalysis).
"""
import h5py
import numpy as np

PARTICLES = "particles/cells"


def _s(v):
    if isinstance(v, (bytes, np.bytes_)):
        return v.decode("utf-8", "replace")
    if isinstance(v, np.ndarray) and v.shape == ():
        return _s(v[()])
    return v


def lattice(L, tilt):
    """The box of the Lees-Edwards image lattice: rows a = (L,0,0), b = (tilt,L,0), c = (0,0,L)."""
    return np.array([[L, 0.0, 0.0], [tilt, L, 0.0], [0.0, 0.0, L]])


def wrap_tilt(offset, L):
    """The offset as the lattice tilt in [-L/2, L/2), as tsim writes it."""
    t = offset - L * np.floor(offset / L + 0.5)
    return np.where(t >= 0.5 * L, t - L, t)


class Series:
    """An H5MD time series: step, time, value (and the value's unit)."""

    def __init__(self, g):
        n = min(g["step"].shape[0], g["time"].shape[0], g["value"].shape[0])
        self.step = g["step"][:n]
        self.time = g["time"][:n]
        self.value = g["value"][:n]
        a = g["value"].attrs
        self.unit = _s(a["unit"]) if "unit" in a else _s(a.get("tsim_unit", ""))

    def at_step(self, step):
        """The sample taken at exactly this step, or None."""
        k = np.searchsorted(self.step, step)
        if k < len(self.step) and self.step[k] == step:
            return self.value[k]
        return None


class Run:
    """Everything of a tsim file as numpy arrays (read at once; files are small)."""

    def __init__(self, path):
        self.path = path
        with h5py.File(path, "r") as f:
            t = f["tsim"].attrs
            self.complete = int(t["complete"]) == 1
            self.layout = int(t.get("layout_version", 1))
            self.version = _s(t.get("version", ""))
            p = f[PARTICLES]
            self.radius = p["radius"][:] if "radius" in p else None
            sp = p["species"]
            self.species = sp[:].astype(int)
            enum = h5py.check_enum_dtype(sp.dtype)
            if enum:
                names = {v: k for k, v in enum.items()}
            else:  # layout 1: the names are parameters
                names = {}
                for k in range(int(self.species.max()) + 1 if len(self.species) else 0):
                    key = f"parameters/types/{k + 1}/name"
                    names[k] = _s(f[key][()]) if key in f else f"type{k}"
            self.type_names = [names[k] for k in sorted(names)]
            self.types = np.array([names[s] for s in self.species])
            self.nframes = 0
            if "position" in p:
                pos = p["position"]
                le = p["lees_edwards"]
                n = min(pos["value"].shape[0], pos["step"].shape[0], p["box/edges/value"].shape[0],
                        le["offset/value"].shape[0], le["strain/value"].shape[0])
                self.nframes = n
                self.positions = pos["value"][:n]
                self.step = pos["step"][:n]
                self.time = pos["time"][:n]
                self.offset = le["offset/value"][:n, 0]
                self.strain = le["strain/value"][:n, 0]
                e = p["box/edges/value"][:n]
                if e.ndim == 3:
                    self.edges = e
                else:  # layout 1: a vector (L, L, L); the tilt from the offset
                    self.edges = np.array([lattice(e[k, 0], wrap_tilt(self.offset[k], e[k, 0]))
                                           for k in range(n)])
                self.L = self.edges[:, 0, 0]
                self.image = p["image/value"][:n] if "image" in p else None
            self.observables = {}
            if "observables" in f:
                for name, g in f["observables"].items():
                    if isinstance(g, h5py.Group) and "value" in g:
                        self.observables[name] = Series(g)
            self.parameters = {}
            if "parameters" in f:
                def visit(name, obj):
                    if isinstance(obj, h5py.Dataset):
                        v = obj[()]
                        self.parameters[name] = _s(v) if isinstance(v, bytes) else v
                f["parameters"].visititems(visit)

    def images(self, k):
        """H5MD image counts of frame k against the box edges: R = r + image @ edges."""
        if self.image is None:
            return None
        im = self.image[k].astype(float)
        if self.layout >= 2:
            return im
        # layout 1 stored the engine's counts (x against the unbounded strain)
        L, tilt = self.L[k], self.edges[k, 1, 0]
        m = np.rint((self.strain[k] * L - tilt) / L)
        im = im.copy()
        im[:, 0] += m * im[:, 1]
        return im

    def unwrapped(self, k):
        """Positions of frame k in the infinite sheared lattice (as t:unwrapped())."""
        return self.positions[k] + self.images(k) @ self.edges[k]

    def dimensions(self, k):
        """MDAnalysis's box (a, b, c, alpha, beta, gamma) of frame k."""
        from MDAnalysis.lib.mdamath import triclinic_box
        return triclinic_box(*self.edges[k])


def load(path):
    """Read a tsim file into numpy arrays (a Run)."""
    return Run(path)


_reader_class = None


def _reader():
    """An H5MD reader that knows tsim's units (as labels: nothing is converted), takes
    the box from the sheared lattice in every layout, and gives each frame the
    observables sampled at that frame's step (MDAnalysis's own reader gives the sample
    with the frame's index)."""
    global _reader_class
    if _reader_class is not None:
        return _reader_class
    from MDAnalysis.coordinates.H5MD import H5MDReader

    class TsimH5MDReader(H5MDReader):
        format = "TSIMH5"
        _unit_translation = {k: dict(v) for k, v in H5MDReader._unit_translation.items()}
        _unit_translation["length"]["um"] = "nm"     # a label only: convert_units=False
        _unit_translation["velocity"]["um s-1"] = "nm/ps"
        _unit_translation["time"]["s"] = "ps"
        # H5MD's unit attributes are fixed-length ASCII, which h5py returns as bytes
        for _d in _unit_translation.values():
            _d.update({k.encode(): v for k, v in list(_d.items())})

        def __init__(self, filename, **kwargs):
            kwargs["convert_units"] = False
            self._run = Run(filename)
            super().__init__(filename, **kwargs)

        def _read_frame(self, frame):
            ts = super()._read_frame(frame)
            ts.dimensions = self._run.dimensions(frame)
            return ts

        def _copy_to_data(self):
            run = self._run
            k = self._frame
            self.ts.time = run.time[k]
            self.ts.data["step"] = run.step[k]
            self.ts.data["strain"] = run.strain[k]
            self.ts.data["lees_edwards_offset"] = run.offset[k]
            for name, s in run.observables.items():
                v = s.at_step(run.step[k])
                self.ts.data[name] = np.nan if v is None else v

    _reader_class = TsimH5MDReader
    return _reader_class


def universe(path):
    """An MDAnalysis Universe of a tsim file: one atom per cell with types (the type
    names), radii (um), the frames with the triclinic box of the sheared lattice, time
    (s) and the observables at each frame's step in ts.data."""
    import MDAnalysis as mda
    run = Run(path)
    u = mda.Universe.empty(len(run.species), trajectory=False)
    u.add_TopologyAttr("types", run.types)
    u.add_TopologyAttr("names", run.types)
    if run.radius is not None:
        u.add_TopologyAttr("radii", run.radius)
    u.load_new(path, format=_reader())
    return u


def _dump_box(rows):
    """LAMMPS's BOX BOUNDS rows (with or without tilts) -> the 3x3 edges (rows a, b, c)."""
    (xlo_b, xhi_b, *xy), (ylo_b, yhi_b, *xz), (zlo, zhi, *yz) = rows
    xy, xz, yz = (xy or [0.0])[0], (xz or [0.0])[0], (yz or [0.0])[0]
    xlo = xlo_b - min(0.0, xy, xz, xy + xz)
    xhi = xhi_b - max(0.0, xy, xz, xy + xz)
    ylo, yhi = ylo_b - min(0.0, yz), yhi_b - max(0.0, yz)
    return np.array([[xhi - xlo, 0.0, 0.0], [xy, yhi - ylo, 0.0], [xz, yz, zhi - zlo]]), np.array([xlo, ylo, zlo])


def read_dump(path):
    """Every frame of a LAMMPS text dump (tsim's, or LAMMPS's own with or without
    `dump_modify units yes time yes`): a dict of numpy arrays — step (nframes,), time
    (nframes,; NaN where a frame has no ITEM: TIME), edges (nframes, 3, 3: rows a, b, c),
    origin (nframes, 3), positions (nframes, n, 3, sorted by id, relative to the
    origin), id and type (n,) and radius (n,) if the dump has that column, units (the
    ITEM: UNITS line or None)."""
    lines = open(path).read().split("\n")
    out = {"step": [], "time": [], "edges": [], "origin": [], "positions": [], "units": None}
    i, time, step, n, box = 0, np.nan, None, None, None
    while i < len(lines):
        key = lines[i].strip()
        if key == "ITEM: UNITS":
            out["units"], i = lines[i + 1].strip(), i + 2
        elif key == "ITEM: TIME":
            time, i = float(lines[i + 1]), i + 2
        elif key == "ITEM: TIMESTEP":
            step, i = int(lines[i + 1]), i + 2
        elif key == "ITEM: NUMBER OF ATOMS":
            n, i = int(lines[i + 1]), i + 2
        elif key.startswith("ITEM: BOX BOUNDS"):
            box, i = _dump_box([[float(x) for x in lines[i + k].split()] for k in (1, 2, 3)]), i + 4
        elif key.startswith("ITEM: ATOMS"):
            cols = key.split()[2:]
            a = np.array([[float(x) for x in lines[i + 1 + k].split()] for k in range(n)]).reshape(n, len(cols))
            c = {name: a[:, j] for j, name in enumerate(cols)}
            order = np.argsort(c["id"], kind="stable")
            out["step"].append(step)
            out["time"].append(time)
            out["edges"].append(box[0])
            out["origin"].append(box[1])
            out["positions"].append(np.c_[c["x"], c["y"], c["z"]][order] - box[1])
            out["id"], out["type"] = c["id"][order].astype(int), c["type"][order].astype(int)
            if "radius" in c:
                out["radius"] = c["radius"][order]
            time, i = np.nan, i + 1 + n
        else:
            i += 1
    for k in ("step", "time", "edges", "origin", "positions"):
        out[k] = np.array(out[k])
    return out


def dump_universe(path):
    """An MDAnalysis Universe of a LAMMPS text dump, which MDAnalysis's own DumpReader
    cannot open when it has ITEM: UNITS / ITEM: TIME (tsim's default): types "1", "2",
    ... (species + 1), radii if present, each frame's triclinic box, ts.time the ITEM: TIME
    value (s; else the frame index) and ts.data["step"]."""
    import MDAnalysis as mda
    from MDAnalysis.coordinates.memory import MemoryReader
    from MDAnalysis.lib.mdamath import triclinic_box

    d = read_dump(path)
    times = np.where(np.isnan(d["time"]), np.arange(len(d["time"]), dtype=float), d["time"])

    class TsimDumpMemoryReader(MemoryReader):
        format = "TSIMDUMPMEMORY"

        def _read_next_timestep(self, ts=None):
            ts = super()._read_next_timestep(ts)
            ts.time = times[ts.frame]
            ts.data["step"] = int(d["step"][ts.frame])
            return ts

    n = d["positions"].shape[1]
    u = mda.Universe.empty(n, trajectory=False)
    u.add_TopologyAttr("types", [str(t) for t in d["type"]])
    u.add_TopologyAttr("ids", d["id"])
    if "radius" in d:
        u.add_TopologyAttr("radii", d["radius"])
    dims = np.array([triclinic_box(*e) for e in d["edges"]])
    u.load_new(d["positions"].astype(np.float32), format=TsimDumpMemoryReader, dimensions=dims, order="fac")
    return u
