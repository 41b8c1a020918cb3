"""tsim_h5 — open a tsim H5MD file (docs/output.md) from Python.

    import sys; sys.path.insert(0, "python")      # or PYTHONPATH=python
    import tsim_h5
    run = tsim_h5.load("run.h5")                  # numpy arrays, no MDAnalysis needed
    run.positions[k], run.edges[k], run.time[k], run.type_names, run.radius
    run.observables["shear_stress"].value, run.unwrapped(k)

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
