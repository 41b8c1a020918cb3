"""plot_common — helpers shared by scripts/paper/plot_*.py (matplotlib, h5py).

Each plot script reads the HDF5 file its figure-family script wrote (datasets under
/tsim/analysis, one unit attribute each) and writes one PNG per panel group.
"""
import argparse
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

BASE = "tsim/analysis/"


def args(desc):
    ap = argparse.ArgumentParser(description=desc)
    ap.add_argument("h5", help="the family's HDF5 file (e.g. out/paper/yielding.h5)")
    ap.add_argument("--out", default=None, help="directory for the PNGs (default: beside the file)")
    a = ap.parse_args()
    if a.out is None:
        a.out = os.path.dirname(os.path.abspath(a.h5))
    os.makedirs(a.out, exist_ok=True)
    return a


class Data:
    """Read access to /tsim/analysis: d.arr('phi/1/stress'), d.num('phi/1/phi'), d.has(...)."""

    def __init__(self, path):
        self.f = h5py.File(path, "r")
        self.mode = self.param("mode") or "?"

    def param(self, key):
        k = "parameters/" + key
        if k not in self.f:
            return None
        v = self.f[k][()]
        return v.decode() if isinstance(v, bytes) else v

    def has(self, p):
        return (BASE + p) in self.f

    def arr(self, p):
        return np.asarray(self.f[BASE + p][()], dtype=float)

    def num(self, p, default=np.nan):
        if not self.has(p):
            return default
        a = self.arr(p)
        return float(a.reshape(-1)[0])

    def count(self, p):
        """number of integer-named children 1..k of group p"""
        if not self.has(p):
            return 0
        k = 0
        while self.has(f"{p}/{k + 1}"):
            k += 1
        return k


def colours(n, cmap="viridis"):
    cm = plt.get_cmap(cmap)
    return [cm(x) for x in np.linspace(0.05, 0.9, max(n, 1))]


def save(fig, out, name, mode):
    fig.suptitle(f"tsim, {mode} mode ({os.path.splitext(name)[0]})", fontsize=8)
    fig.tight_layout()
    path = os.path.join(out, name)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print("figure", path)
    return path


def sci(x):
    if not np.isfinite(x):
        return "nan"
    e = int(np.floor(np.log10(abs(x)))) if x != 0 else 0
    m = x / 10 ** e
    if abs(m - 1) < 1e-6:
        return f"$10^{{{e}}}$"
    return f"${m:.0f}\\times10^{{{e}}}$"


def die(msg):
    print("plot: " + msg, file=sys.stderr)
    sys.exit(1)


def pos(p):
    """p with non-positive entries as NaN (empty histogram bins on log axes)"""
    p = np.asarray(p, dtype=float).copy()
    p[p <= 0] = np.nan
    return p
