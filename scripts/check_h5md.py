#!/usr/bin/python3
"""check_h5md — validate a tsim output file: H5MD structure, units, the `complete` marker.

usage: scripts/check_h5md.py [--allow-incomplete] [--quiet] FILE...

Exit code 0 when every file passes, 1 otherwise (2 for bad usage).  For each file one
line "check_h5md: OK: ..." or "check_h5md: FAIL: <file>: <problem>" (one line per
problem); warnings go to stderr as "check_h5md: warning: ...".

An incomplete file (`/tsim` attribute complete = 0: the writer was killed, crashed or
closed without complete = true) fails unless --allow-incomplete is given; the structure
is checked either way (a killed writer's time series may be torn: lengths of
step/time/value may then differ by the samples written after the last flush).

The layout is described in docs/output.md.
"""
import argparse
import re
import sys

try:
    import h5py
    import numpy as np
except ImportError as exc:  # pragma: no cover
    print(f"check_h5md: FAIL: needs h5py and numpy for {sys.executable}: {exc}")
    sys.exit(1)

PARTICLES = "particles/cells"
# A unit string of H5MD's units module: factors separated by one space, each a symbol
# with an optional signed integer power, at most one number, first ("um+2 s-1", "60 s").
_FACTOR = r"[A-Za-z]+(?:[+-][1-9][0-9]*)?"
UNIT_RE = re.compile(rf"^(?:[0-9]+(?:\.[0-9]+)?(?: {_FACTOR})*|{_FACTOR}(?: {_FACTOR})*)$")


def as_str(v):
    """An attribute value as str (h5py gives str for variable-length, bytes for fixed)."""
    if isinstance(v, (bytes, np.bytes_)):
        return v.decode("utf-8", "replace")
    if isinstance(v, np.ndarray) and v.shape == ():
        return as_str(v[()])
    return v if isinstance(v, str) else None


class Checker:
    def __init__(self, path, allow_incomplete):
        self.path = path
        self.allow_incomplete = allow_incomplete
        self.problems = []
        self.warnings = []
        self.complete = None
        self.torn_ok = False
        self.layout = 1

    def fail(self, msg):
        self.problems.append(msg)

    def warn(self, msg):
        self.warnings.append(msg)

    # -- pieces -------------------------------------------------------------------
    def unit_of(self, ds):
        if "unit" not in ds.attrs:
            if "tsim_unit" in ds.attrs:  # a unit H5MD's grammar cannot spell (fractional power)
                return as_str(ds.attrs["tsim_unit"])
            return None
        u = as_str(ds.attrs["unit"])
        if self.layout >= 2 and u is not None and not UNIT_RE.match(u):
            self.fail(f"{ds.name}: unit {u!r} is not in the grammar of H5MD's units module")
        return u

    def want_unit(self, ds, unit):
        u = self.unit_of(ds)
        if u != unit:
            self.fail(f"{ds.name}: unit must be \"{unit}\", got {u!r}")

    def check_header(self, f):
        if "h5md" not in f:
            self.fail("no /h5md group (not an H5MD file)")
            return
        g = f["h5md"]
        v = g.attrs.get("version")
        if v is None or np.asarray(v).shape != (2,) or int(v[0]) != 1:
            self.fail(f"/h5md: attribute version must be [1, minor], got {v!r}")
        for sub, keys in (("author", ("name",)), ("creator", ("name", "version"))):
            if sub not in g:
                self.fail(f"/h5md/{sub}: missing")
                continue
            for k in keys:
                if as_str(g[sub].attrs.get(k)) in (None, ""):
                    self.fail(f"/h5md/{sub}: attribute {k} missing or not a string")
        if "creator" in g and as_str(g["creator"].attrs.get("name")) != "tsim":
            self.warn("/h5md/creator name is not \"tsim\"")

    def check_tsim(self, f):
        if "tsim" not in f or "complete" not in f["tsim"].attrs:
            self.fail("no /tsim group with attribute complete (not a tsim file)")
            return
        c = int(np.asarray(f["tsim"].attrs["complete"]))
        if c not in (0, 1):
            self.fail(f"/tsim: complete must be 0 or 1, got {c}")
        self.complete = c == 1
        self.torn_ok = not self.complete
        if as_str(f["tsim"].attrs.get("version")) in (None, ""):
            self.fail("/tsim: attribute version missing")

    def series(self, g, value_kind="f", unit=None):
        """A time-dependent group; returns (nsamples, value dataset) or (None, None)."""
        name = g.name
        for k in ("step", "value"):
            if k not in g or not isinstance(g[k], h5py.Dataset):
                self.fail(f"{name}: time-dependent group lacks dataset {k}")
                return None, None
        step, value = g["step"], g["value"]
        if step.dtype.kind not in "iu":
            self.fail(f"{name}/step: must be integer, got {step.dtype}")
        if value.dtype.kind != value_kind and not (value_kind == "i" and value.dtype.kind == "u"):
            self.fail(f"{name}/value: must be of kind {value_kind!r}, got {value.dtype}")
        if value.ndim < 1 or value.maxshape[0] is not None:
            self.warn(f"{name}/value: not extensible along the first axis")
        lens = [step.shape[0] if step.ndim else None, value.shape[0]]
        if "time" in g:
            t = g["time"]
            if t.dtype.kind != "f":
                self.fail(f"{name}/time: must be floating point, got {t.dtype}")
            self.want_unit(t, "s")
            lens.append(t.shape[0] if t.ndim else None)
        lens = [x for x in lens if x is not None]
        n = min(lens)
        if len(set(lens)) > 1:
            msg = f"{name}: step/time/value lengths differ {lens}"
            if self.torn_ok:
                self.warn(msg + " (torn by an unfinished write)")
            else:
                self.fail(msg)
        if n > 1 and step.ndim:
            s = step[:n]
            if np.any(np.diff(s) < 0):
                self.warn(f"{name}/step: not non-decreasing")
        if unit is not None:
            self.want_unit(value, unit)
        return n, value

    def check_particles(self, f):
        if "particles" not in f:
            return 0, 0
        if PARTICLES not in f:
            self.fail("/particles exists but has no group cells")
            return 0, 0
        p = f[PARTICLES]
        # box
        if "box" not in p:
            self.fail(f"/{PARTICLES}/box: missing")
        else:
            b = p["box"]
            dim = b.attrs.get("dimension")
            if dim is None or int(np.asarray(dim)) != 3:
                self.fail(f"/{PARTICLES}/box: attribute dimension must be 3, got {dim!r}")
            bnd = b.attrs.get("boundary")
            bnd = [as_str(x) for x in np.atleast_1d(bnd)] if bnd is not None else None
            if bnd is None or len(bnd) != 3 or any(x not in ("periodic", "none") for x in bnd):
                self.fail(f"/{PARTICLES}/box: attribute boundary must be 3 of periodic/none, got {bnd!r}")
            if "edges" not in b:
                self.fail(f"/{PARTICLES}/box/edges: missing")
            elif isinstance(b["edges"], h5py.Group):
                n, v = self.series(b["edges"], "f", "um")
                if self.layout >= 2:  # the 3x3 matrix of the sheared lattice (rows a, b, c)
                    if v is not None and (v.ndim != 3 or v.shape[1:] != (3, 3)):
                        self.fail(f"{v.name}: shape must be (frames, 3, 3), got {v.shape}")
                    elif v is not None and n:
                        e = v[:n]
                        d = e[:, [0, 1, 2], [0, 1, 2]]
                        if np.any(d <= 0):
                            self.fail(f"{v.name}: diagonal must be > 0")
                        off = e.copy()
                        off[:, [0, 1, 2], [0, 1, 2]] = 0
                        off[:, 1, 0] = 0
                        if np.any(off != 0):
                            self.fail(f"{v.name}: only the xy tilt (row b, column x) may be non-zero")
                        if np.any(np.abs(e[:, 1, 0]) > 0.5 * d[:, 0] + 1e-12 * d[:, 0]):
                            self.fail(f"{v.name}: tilt outside [-L/2, L/2)")
                elif v is not None and (v.ndim != 2 or v.shape[1] != 3):
                    self.fail(f"{v.name}: shape must be (frames, 3), got {v.shape}")
                elif v is not None and n and np.any(v[:n] <= 0):
                    self.fail(f"{v.name}: box edges must be > 0")
            else:
                self.want_unit(b["edges"], "um")
        # Lees–Edwards (ESPResSo layout + tsim's strain)
        le_len = {}
        if "lees_edwards" in p:
            le = p["lees_edwards"]
            for k, want in (("shear_direction", 0), ("shear_plane_normal", 1)):
                v = le.attrs.get(k)
                if v is None or int(np.asarray(v)) != want:
                    self.fail(f"{le.name}: attribute {k} must be {want}, got {v!r}")
            for k, kind, unit in (("offset", "f", "um"), ("direction", "i", None),
                                  ("normal", "i", None), ("strain", "f", "1")):
                if k not in le:
                    self.fail(f"{le.name}/{k}: missing")
                    continue
                n, v = self.series(le[k], kind, unit)
                if v is None:
                    continue
                le_len[k] = n
                if v.ndim != 2 or v.shape[1] != 1:
                    self.fail(f"{v.name}: shape must be (frames, 1), got {v.shape}")
                elif k == "direction" and n and np.any(v[:n] != 0):
                    self.fail(f"{v.name}: shear direction must be 0 (x)")
                elif k == "normal" and n and np.any(v[:n] != 1):
                    self.fail(f"{v.name}: shear plane normal must be 1 (y)")
        # positions
        nframes, ncells = 0, 0
        if "position" in p:
            n, v = self.series(p["position"], "f", "um")
            if v is not None:
                if v.ndim != 3 or v.shape[2] != 3:
                    self.fail(f"{v.name}: shape must be (frames, n, 3), got {v.shape}")
                else:
                    nframes, ncells = n, v.shape[1]
                    if n:
                        last = v[n - 1]
                        if not np.all(np.isfinite(last)):
                            self.fail(f"{v.name}: non-finite positions in the last frame")
                        elif "box" in p and "edges" in p["box"] and isinstance(p["box/edges"], h5py.Group):
                            e = p["box/edges/value"]
                            if e.shape[0] >= n:
                                L = e[n - 1] if e.ndim == 2 else np.diag(e[n - 1])
                                tol = 1e-9 * L
                                if np.any(last < -tol) or np.any(last > L + tol):
                                    self.warn(f"{v.name}: last frame has positions outside [0, L]")
                for k in ("box/edges", "lees_edwards/offset", "lees_edwards/strain"):
                    if k in p and isinstance(p[k], h5py.Group):
                        m = min(p[k]["value"].shape[0], p[k]["step"].shape[0])
                        if m != v.shape[0] and not self.torn_ok:
                            self.fail(f"/{PARTICLES}/{k}: {m} samples but {v.shape[0]} position frames")
            if "image" in p:
                n2, im = self.series(p["image"], "i", None)
                if im is not None and v is not None and im.shape[1:] != v.shape[1:]:
                    self.fail(f"{im.name}: shape {im.shape} does not match position {v.shape}")
            if self.layout >= 2 and v is not None:  # H5MD: step and time shared, hard-linked
                for k in ("box/edges", "image"):
                    if k in p and isinstance(p[k], h5py.Group):
                        for s in ("step", "time"):
                            if s in p[k] and p[f"{k}/{s}"].id != p[f"position/{s}"].id:
                                self.fail(f"/{PARTICLES}/{k}/{s}: not a hard link to position/{s}")
        # static per-cell data
        if "species" in p:
            s = p["species"]
            if not isinstance(s, h5py.Dataset) or s.dtype.kind not in "iu" or s.ndim != 1:
                self.fail(f"{s.name}: must be a 1-D integer dataset")
            elif self.layout >= 2 and h5py.check_enum_dtype(s.dtype) is None:
                self.fail(f"{s.name}: must be an enumeration carrying the type names")
            else:
                if ncells and s.shape[0] != ncells:
                    self.fail(f"{s.name}: {s.shape[0]} entries but {ncells} cells per frame")
                ncells = ncells or s.shape[0]
        if "radius" in p:
            r = p["radius"]
            if not isinstance(r, h5py.Dataset) or r.dtype.kind != "f" or r.ndim != 1:
                self.fail(f"{r.name}: must be a 1-D floating-point dataset")
            else:
                self.want_unit(r, "um")
                if ncells and r.shape[0] != ncells:
                    self.fail(f"{r.name}: {r.shape[0]} entries but {ncells} cells")
                if r.shape[0] and np.any(r[()] <= 0):
                    self.fail(f"{r.name}: radii must be > 0")
        return nframes, ncells

    def check_observables(self, f):
        if "observables" not in f:
            return 0
        count = 0
        for name, g in f["observables"].items():
            if not isinstance(g, h5py.Group):
                if self.unit_of(g) is None and g.dtype.kind == "f":
                    self.fail(f"{g.name}: no unit attribute")
                continue
            n, v = self.series(g, "f")
            if v is not None:
                count += 1
                if self.unit_of(v) in (None, ""):
                    self.fail(f"{v.name}: no unit attribute")
        return count

    def check_ascii_attributes(self, f):
        """H5MD: string attributes are fixed-length ASCII (layout 2 on)."""
        def check(name, obj):
            for a in obj.attrs:
                t = obj.attrs.get_id(a).get_type()
                if isinstance(t, h5py.h5t.TypeStringID):
                    if t.is_variable_str() or t.get_cset() != h5py.h5t.CSET_ASCII:
                        self.fail(f"/{name}: attribute {a} is not a fixed-length ASCII string")
        check("", f)
        f.visititems(check)
        if "h5md/modules/units" not in f:
            self.fail("/h5md/modules/units: missing (H5MD's units module)")
        elif as_str(f["h5md/modules/units"].attrs.get("system")) in (None, ""):
            self.fail("/h5md/modules/units: attribute system missing")

    def check_units_everywhere(self, f):
        """Every floating-point dataset carries a non-empty ASCII unit."""
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and obj.dtype.kind == "f":
                u = self.unit_of(obj)
                if u is None or u == "":
                    self.fail(f"/{name}: floating-point dataset without a unit attribute")
                elif not u.isascii():
                    self.fail(f"/{name}: unit {u!r} is not ASCII (write um for µm)")
        f.visititems(visit)

    def run(self):
        try:
            f = h5py.File(self.path, "r")
        except OSError as exc:
            self.fail(f"cannot open as HDF5: {exc}")
            return self.report(0, 0, 0)
        with f:
            if "tsim" in f:
                self.layout = int(np.asarray(f["tsim"].attrs.get("layout_version", 1)))
            self.check_header(f)
            self.check_tsim(f)
            if self.layout >= 2:
                self.check_ascii_attributes(f)
            nframes, ncells = self.check_particles(f)
            nseries = self.check_observables(f)
            self.check_units_everywhere(f)
        if self.complete is False:
            msg = ("incomplete (/tsim complete = 0): the writer did not finish "
                   "(killed, crashed, or closed without complete = true)")
            if self.allow_incomplete:
                self.warn(msg)
            else:
                self.fail(msg)
        return self.report(nframes, ncells, nseries)

    def report(self, nframes, ncells, nseries):
        for w in self.warnings:
            print(f"check_h5md: warning: {self.path}: {w}", file=sys.stderr)
        if self.problems:
            for p in self.problems:
                print(f"check_h5md: FAIL: {self.path}: {p}")
            return False
        state = "complete" if self.complete else "INCOMPLETE"
        print(f"check_h5md: OK: {self.path}: {nframes} frames of {ncells} cells, "
              f"{nseries} observables, {state}")
        return True


def main(argv=None):
    ap = argparse.ArgumentParser(description="Validate tsim H5MD output files.")
    ap.add_argument("files", nargs="+", metavar="FILE")
    ap.add_argument("--allow-incomplete", action="store_true",
                    help="accept files whose writer did not finish (complete = 0)")
    ap.add_argument("--quiet", "-q", action="store_true", help="print only failures")
    a = ap.parse_args(argv)
    ok = True
    for path in a.files:
        c = Checker(path, a.allow_incomplete)
        if a.quiet:
            import io
            import contextlib
            buf = io.StringIO()
            with contextlib.redirect_stdout(buf):
                good = c.run()
            if not good:
                sys.stdout.write(buf.getvalue())
        else:
            good = c.run()
        ok = ok and good
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
