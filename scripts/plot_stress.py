#!/usr/bin/python3
"""plot_stress — shear stress (Pa) against strain from tsim HDF5 files, as a PNG.

usage: scripts/plot_stress.py FILE [FILE ...] [--out stress_strain.png]
                              [--label NAME ...] [--series NAME] [--mean] [--title TEXT]

Each file is one curve.  Labels: --label (once per file, in order), else the string
parameter /parameters/label, else the file name.  Files whose writer did not finish
(/tsim complete = 0) are plotted up to their last flushed sample and marked
"(incomplete)" in the legend.

Stress: the first of these observables that the file has (or --series NAME):
  /observables/shear_stress   the shear stress −σ_xy, plotted as is
  /observables/stress_xy      σ_xy, plotted negated (−σ_xy)
  /observables/stress         the tensor, −σ_xy plotted: 6 components in tsim's order
                              xx yy zz xy xz yz, or 9 row-major (xx xy xz yx ...); a
                              "components" attribute on value (e.g. "xx yy zz xy xz yz")
                              overrides the order
Units are converted to Pa ("Pa", "kPa", "MPa", "uN/um^2" are understood).  For
repulsive contacts σ_xy < 0 under forward shear, so −σ_xy is the positive shear stress
of a stress–strain curve.

Strain: /observables/strain (matched to the stress samples by step), else the frame
series /particles/cells/lees_edwards/strain interpolated in step.

--mean adds the mean over all files (± one standard deviation, shaded) on the strain
range they share.  Runs under /usr/bin/python3 with h5py, numpy and matplotlib.
"""
import argparse
import os
import sys

try:
    import h5py
    import numpy as np
except ImportError as exc:  # pragma: no cover
    sys.exit(f"plot_stress: needs h5py and numpy for {sys.executable}: {exc}")

TO_PA = {"Pa": 1.0, "kPa": 1e3, "MPa": 1e6, "uN/um^2": 1e6, "uN um-2": 1e6, "uN/um2": 1e6}


class PlotError(Exception):
    pass


def as_str(v):
    if isinstance(v, (bytes, np.bytes_)):
        return v.decode("utf-8", "replace")
    if isinstance(v, np.ndarray) and v.shape == ():
        return as_str(v[()])
    return v if isinstance(v, str) else None


def read_series(g):
    """(step, time, value) of a time-dependent group, cut to the shortest of the three."""
    try:
        step, value = g["step"], g["value"]
    except KeyError as exc:
        raise PlotError(f"{g.name} is not a time series (no step/value)") from exc
    n = min(step.shape[0], value.shape[0])
    time = None
    if "time" in g:
        n = min(n, g["time"].shape[0])
        time = g["time"][:n]
    return step[:n], time, value[:n]


def stress_of(f, name=None):
    """(step, shear stress in Pa, description) from the observables of f."""
    obs = f.get("observables")
    if obs is None:
        raise PlotError("no /observables group (no stress was recorded)")
    names = [name] if name else ["shear_stress", "stress_xy", "stress"]
    for nm in names:
        if nm not in obs:
            continue
        g = obs[nm]
        step, _, v = read_series(g)
        unit = as_str(g["value"].attrs.get("unit"))
        if unit not in TO_PA:
            raise PlotError(f"/observables/{nm}: unit {unit!r} is not a stress unit "
                            f"(expected one of {', '.join(TO_PA)})")
        v = np.asarray(v, dtype=float) * TO_PA[unit]
        comps = as_str(g["value"].attrs.get("components"))
        if v.ndim == 2 and v.shape[1] in (6, 9):
            names = comps.split() if comps else (
                ["xx", "yy", "zz", "xy", "xz", "yz"] if v.shape[1] == 6 else
                ["xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"])
            if len(names) != v.shape[1] or "xy" not in names:
                raise PlotError(f"/observables/{nm}: components {comps!r} do not name xy "
                                f"among {v.shape[1]} columns")
            return step, -v[:, names.index("xy")], f"-{nm}[xy]"
        if v.ndim == 2 and v.shape[1] == 1:
            v = v[:, 0]
        if v.ndim != 1:
            raise PlotError(f"/observables/{nm}: value shape {v.shape} is neither a scalar "
                            "series nor 6 or 9 stress components")
        if nm.endswith("_xy"):
            return step, -v, f"-{nm}"
        return step, v, nm
    if name:
        raise PlotError(f"no series /observables/{name}")
    raise PlotError("none of /observables/shear_stress, stress_xy, stress found "
                    "(name the series with --series)")


def strain_at(f, step):
    """Strain at the given steps."""
    obs = f.get("observables")
    sources = []
    if obs is not None and "strain" in obs:
        sources.append(obs["strain"])
    le = "particles/cells/lees_edwards/strain"
    if le in f:
        sources.append(f[le])
    for g in sources:
        s, _, v = read_series(g)
        v = np.asarray(v, dtype=float).reshape(len(v), -1)[:, 0]
        if len(s) == 0:
            continue
        if len(s) == len(step) and np.array_equal(s, step):
            return v
        if len(s) == 1:
            if np.all(step == s[0]):
                return np.full(len(step), v[0])
            continue
        order = np.argsort(s, kind="stable")
        s, v = np.asarray(s)[order], v[order]
        if step.min() < s[0] or step.max() > s[-1]:
            print(f"plot_stress: warning: {f.filename}: strain extrapolated beyond the steps "
                  f"{s[0]}..{s[-1]} of {g.name}", file=sys.stderr)
        return np.interp(step, s, v)
    raise PlotError("no strain: neither /observables/strain nor "
                    "/particles/cells/lees_edwards/strain has samples")


def load(path, series=None):
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise PlotError(f"cannot open as HDF5: {exc}") from exc
    with f:
        complete = None
        if "tsim" in f and "complete" in f["tsim"].attrs:
            complete = int(np.asarray(f["tsim"].attrs["complete"])) == 1
        step, stress, what = stress_of(f, series)
        if len(step) == 0:
            raise PlotError(f"the stress series has no samples ({what})")
        step = np.asarray(step)
        strain = strain_at(f, step)
        label = None
        if "parameters/label" in f:
            v = f["parameters/label"][()]
            label = as_str(v)
    return {"strain": strain, "stress": stress, "what": what, "complete": complete,
            "label": label or os.path.basename(path)}


def mean_curve(curves, npts=200):
    lo = max(float(np.min(c["strain"])) for c in curves)
    hi = min(float(np.max(c["strain"])) for c in curves)
    if not hi > lo:
        raise PlotError("--mean: the files share no strain range")
    grid = np.linspace(lo, hi, npts)
    ys = []
    for c in curves:
        order = np.argsort(c["strain"], kind="stable")
        ys.append(np.interp(grid, c["strain"][order], c["stress"][order]))
    ys = np.array(ys)
    return grid, ys.mean(axis=0), ys.std(axis=0)


def main(argv=None):
    ap = argparse.ArgumentParser(description="Plot shear stress (Pa) against strain from tsim HDF5 files.")
    ap.add_argument("files", nargs="+", metavar="FILE")
    ap.add_argument("--out", "-o", default="stress_strain.png", help="output PNG (default %(default)s)")
    ap.add_argument("--label", "-l", action="append", default=[],
                    help="curve label, once per file in order (default: /parameters/label or the file name)")
    ap.add_argument("--series", help="stress observable to plot (default: shear_stress, stress_xy or stress)")
    ap.add_argument("--mean", action="store_true", help="add the mean (± std) over the files")
    ap.add_argument("--title", default=None)
    a = ap.parse_args(argv)
    if a.label and len(a.label) != len(a.files):
        ap.error(f"{len(a.label)} labels for {len(a.files)} files (give one --label per file, or none)")

    curves = []
    for i, path in enumerate(a.files):
        try:
            c = load(path, a.series)
        except PlotError as exc:
            print(f"plot_stress: {path}: {exc}", file=sys.stderr)
            return 1
        if a.label:
            c["label"] = a.label[i]
        if c["complete"] is False:
            c["label"] += " (incomplete)"
            print(f"plot_stress: warning: {path} is incomplete (its writer did not finish); "
                  "plotting the samples it has", file=sys.stderr)
        curves.append(c)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.6), dpi=120)
    for c in curves:
        ax.plot(c["strain"], c["stress"], lw=1.2, label=c["label"])
    if a.mean and len(curves) > 0:
        try:
            g, m, s = mean_curve(curves)
        except PlotError as exc:
            print(f"plot_stress: {exc}", file=sys.stderr)
            return 1
        ax.fill_between(g, m - s, m + s, color="0.5", alpha=0.25, lw=0)
        ax.plot(g, m, color="k", lw=2.2, label=f"mean of {len(curves)}")
    ax.set_xlabel("strain γ")
    ax.set_ylabel("shear stress −σ$_{xy}$ (Pa)")
    if a.title:
        ax.set_title(a.title)
    ax.axhline(0, color="0.8", lw=0.8, zorder=0)
    ax.legend(frameon=False, fontsize="small")
    fig.tight_layout()
    try:
        fig.savefig(a.out)
    except OSError as exc:
        print(f"plot_stress: cannot write {a.out}: {exc}", file=sys.stderr)
        return 1
    print(f"plot_stress: wrote {a.out} ({len(curves)} curve{'s' if len(curves) != 1 else ''})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
