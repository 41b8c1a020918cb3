#!/usr/bin/python3
"""plot_phase.py — draw a phase diagram written by tsim.phase_diagram as a heat map PNG.

usage: plot_phase.py FILE.h5 [--field NAME] [-o OUT.png] [--se] [--log-x] [--log-y]
                     [--title TEXT] [--cmap NAME]

Reads /tsim/phase/<NAME>/{x, y, mean, se, n} (and the axis names from
/parameters/phase/<NAME>/{x, y, field}).  Without --field, the first (or only) phase
diagram in the file is drawn.  Cells without data (n = 0) are left blank; each cell
is labelled with its value.  --se draws the standard error instead of the mean.
Parameter grids need not be evenly spaced: cells are drawn between midpoints.
"""
import argparse
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def text(ds):
    v = ds[()]
    return v.decode() if isinstance(v, bytes) else str(v)


def edges(v, log):
    v = np.asarray(v, dtype=float)
    if len(v) == 1:
        return np.array([v[0] * 0.5, v[0] * 1.5]) if log else np.array([v[0] - 0.5, v[0] + 0.5])
    w = np.log(v) if log else v
    mid = (w[1:] + w[:-1]) / 2
    e = np.concatenate([[w[0] - (mid[0] - w[0])], mid, [w[-1] + (w[-1] - mid[-1])]])
    return np.exp(e) if log else e


def names(f):
    out = []
    if "/tsim/phase" not in f:
        return out

    def visit(name, obj):
        if isinstance(obj, h5py.Group) and "mean" in obj and "x" in obj:
            out.append(name)
    f["/tsim/phase"].visititems(visit)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("file")
    ap.add_argument("--field", help="the phase diagram's name (default: the first one)")
    ap.add_argument("-o", "--output", help="PNG path (default: FILE-phase-NAME.png)")
    ap.add_argument("--se", action="store_true", help="draw the standard error")
    ap.add_argument("--log-x", action="store_true")
    ap.add_argument("--log-y", action="store_true")
    ap.add_argument("--title")
    ap.add_argument("--cmap", default="viridis")
    a = ap.parse_args(argv)
    with h5py.File(a.file, "r") as f:
        avail = names(f)
        if not avail:
            sys.exit("plot_phase.py: %s has no /tsim/phase group (write one with tsim.phase_diagram)" % a.file)
        name = a.field or avail[0]
        if name not in avail:
            sys.exit("plot_phase.py: no phase diagram '%s' in %s (there are: %s)" % (name, a.file, ", ".join(avail)))
        g = f["/tsim/phase/" + name]
        x, y = g["x"][:], g["y"][:]
        z = (g["se"] if a.se else g["mean"])[:, :]
        n = g["n"][:, :]
        unit = g["mean"].attrs.get("unit", b"1")
        unit = unit.decode() if isinstance(unit, bytes) else str(unit)
        xunit = g["x"].attrs.get("unit", b"1")
        xunit = xunit.decode() if isinstance(xunit, bytes) else str(xunit)
        yunit = g["y"].attrs.get("unit", b"1")
        yunit = yunit.decode() if isinstance(yunit, bytes) else str(yunit)
        p = "/parameters/phase/" + name
        xname = text(f[p + "/x"]) if p + "/x" in f else "x"
        yname = text(f[p + "/y"]) if p + "/y" in f else "y"
        field = text(f[p + "/field"]) if p + "/field" in f else name
        fixed = []
        if p + "/fixed" in f:
            for k, ds in f[p + "/fixed"].items():
                fixed.append("%s = %s" % (k, text(ds)))
    zm = np.ma.masked_where(n == 0, z)
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    mesh = ax.pcolormesh(edges(x, a.log_x), edges(y, a.log_y), zm, cmap=a.cmap, shading="flat")
    if a.log_x:
        ax.set_xscale("log")
    if a.log_y:
        ax.set_yscale("log")
    cb = fig.colorbar(mesh, ax=ax)
    what = ("s.e. of " if a.se else "mean ") + field
    cb.set_label(what + ("" if unit == "1" else " (%s)" % unit))
    lo, hi = (float(zm.min()), float(zm.max())) if zm.count() else (0.0, 1.0)
    for j in range(len(y)):
        for i in range(len(x)):
            if n[j, i] > 0:
                frac = (z[j, i] - lo) / (hi - lo) if hi > lo else 0.5
                ax.text(x[i], y[j], "%.3g" % z[j, i], ha="center", va="center", fontsize=8,
                        color="white" if frac < 0.5 else "black")
    ax.set_xlabel(xname + ("" if xunit == "1" else " (%s)" % xunit))
    ax.set_ylabel(yname + ("" if yunit == "1" else " (%s)" % yunit))
    title = a.title or ("%s over %s and %s" % (what, xname, yname))
    if fixed and not a.title:
        title += " at " + ", ".join(fixed)
    ax.set_title(title, fontsize=10)
    out = a.output or "%s-phase-%s.png" % (a.file.rsplit(".", 1)[0], name.replace("/", "_"))
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
