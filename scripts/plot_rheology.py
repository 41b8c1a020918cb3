#!/usr/bin/python3
"""plot_rheology.py — a rheometer's figures from tsim's tables (docs/rheometer.md).

    /usr/bin/python3 scripts/plot_rheology.py [--amplitude amp.h5] [--frequency freq.h5]
        [--flow flow.h5] [--tests rheo.h5] -o rheology.png

Inputs are the HDF5 tables written by tsim.rheometer.amplitude_sweep / frequency_sweep /
flow_curve (field `tables`) and by tsim.rheometer.save (relaxation, creep, aqs,
avalanches).  Panels (those with data): G'/G'' against the strain amplitude and against
the angular frequency with error bars (standard errors over replicas); Lissajous–
Bowditch cycles, elastic (stress against strain) and viscous (stress against strain
rate) projections; G(t) and J(t) on log axes; the flow curve with its Herschel–Bulkley
fit; AQS stress against strain with the drops marked; the drop-size distribution.
"""
import argparse
import sys

import h5py
import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def group(path, name):
    """The datasets of /tsim/rheometer/<name> of path as a dict of arrays (None if absent)."""
    if not path:
        return None
    f = h5py.File(path, "r")
    g = f.get("/tsim/rheometer/" + name)
    if g is None:
        return None
    out = {}

    def visit(k, v):
        if isinstance(v, h5py.Dataset):
            out[k] = np.array(v[()])

    g.visititems(visit)
    return out


def lissajous(tab):
    """{index: (time, strain, stress)} of the Lissajous cycles in a sweep table."""
    cyc = {}
    for k in tab:
        if k.startswith("lissajous/") and k.endswith("/strain"):
            i = int(k.split("/")[1])
            cyc[i] = (tab["lissajous/%d/time" % i], tab["lissajous/%d/strain" % i], tab["lissajous/%d/stress" % i])
    return dict(sorted(cyc.items()))


def moduli(ax, x, tab, xlabel):
    ax.errorbar(x, tab["storage"], yerr=tab.get("storage_se"), fmt="o-", capsize=3, label="G'")
    ax.errorbar(x, tab["loss"], yerr=tab.get("loss_se"), fmt="s--", capsize=3, label="G''")
    ax.set_xscale("log")
    # log-log, as a rheologist plots moduli; a non-positive modulus (noise at small
    # strain) cannot be shown on a log axis: then linear, and the title says so
    vals = np.concatenate([np.asarray(tab["storage"], float), np.asarray(tab["loss"], float)])
    if np.all(vals[np.isfinite(vals)] > 0):
        ax.set_yscale("log")
    else:
        ax.text(0.02, 0.02, "linear axis: a modulus <= 0", transform=ax.transAxes, fontsize=7)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("modulus (Pa)")
    ax.legend(fontsize=8)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--amplitude")
    ap.add_argument("--frequency")
    ap.add_argument("--flow")
    ap.add_argument("--tests", help="file of tsim.rheometer.save (relaxation, creep, aqs, avalanches)")
    ap.add_argument("-o", "--output", default="rheology.png")
    a = ap.parse_args()
    amp = group(a.amplitude, "amplitude_sweep")
    frq = group(a.frequency, "frequency_sweep")
    flow = group(a.flow, "flow_curve")
    rel = group(a.tests, "relaxation")
    crp = group(a.tests, "creep")
    aqs = group(a.tests, "aqs")
    aval = group(a.tests, "avalanches")
    panels = []
    if amp is not None:
        panels.append(("G', G'' vs amplitude", lambda ax: moduli(ax, amp["amplitude"], amp, "strain amplitude γ0")))
    if frq is not None:
        panels.append(("G', G'' vs frequency", lambda ax: moduli(ax, frq["omega"], frq, "ω (rad/s)")))
    src = amp if amp is not None else frq
    if src is not None and lissajous(src):
        cyc = lissajous(src)
        labels = amp["amplitude"] if amp is not None else frq["omega"]
        lname = "γ0" if amp is not None else "ω"

        def elastic(ax):
            for i, (t, g, s) in cyc.items():
                ax.plot(g, s, label="%s = %.3g" % (lname, labels[i - 1]))
            ax.set_xlabel("strain γ − ⟨γ⟩")
            ax.set_ylabel("stress −σxy (Pa)")
            ax.legend(fontsize=7)

        def viscous(ax):
            for i, (t, g, s) in cyc.items():
                rate = np.gradient(g, t)
                ax.plot(rate, s, label="%s = %.3g" % (lname, labels[i - 1]))
            ax.set_xlabel("strain rate dγ/dt (1/s)")
            ax.set_ylabel("stress −σxy (Pa)")
            ax.legend(fontsize=7)

        panels.append(("Lissajous–Bowditch, elastic", elastic))
        panels.append(("Lissajous–Bowditch, viscous", viscous))
    if rel is not None:
        def relax(ax):
            m = (rel["t"] > 0) & (rel["G"] > 0)
            ax.loglog(rel["t"][m], rel["G"][m], "o-", ms=3)
            ax.set_xlabel("t since the step (s)")
            ax.set_ylabel("G(t) (Pa)")
        panels.append(("relaxation modulus", relax))
    if crp is not None:
        def creep(ax):
            m = (crp["t"] > 0) & (crp["J"] > 0)
            ax.loglog(crp["t"][m], crp["J"][m], "o-", ms=3)
            ax.set_xlabel("t since the start (s)")
            ax.set_ylabel("J(t) (1/Pa)")
        panels.append(("creep compliance", creep))
    if flow is not None:
        def flowc(ax):
            ax.errorbar(flow["rate"], flow["stress"], yerr=flow.get("stress_se"), fmt="o", capsize=3, label="steady stress")
            if "fit/rate" in flow:
                lab = "HB: σ0 = %.3g ± %.2g Pa, n = %.3g ± %.2g" % (flow["fit/sigma0"][0], flow["fit/sigma0_se"][0],
                                                                 flow["fit/n"][0], flow["fit/n_se"][0])
                ax.plot(flow["fit/rate"], flow["fit/stress"], "-", label=lab)
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel("shear rate (1/s)")
            ax.set_ylabel("stress (Pa)")
            ax.legend(fontsize=7)
        panels.append(("flow curve", flowc))
    if aqs is not None:
        def aqsp(ax):
            ax.plot(aqs["strain"], aqs["stress"], "-", lw=1)
            if aval is not None and "strain" in aval:
                idx = aval["index"].astype(int) - 1 if "index" in aval else None
                if idx is not None:
                    ax.plot(aqs["strain"][idx], aqs["stress"][idx], "rv", ms=4, label="drops")
                    ax.legend(fontsize=7)
            ax.set_xlabel("strain γ")
            ax.set_ylabel("stress −σxy (Pa)")
        panels.append(("AQS", aqsp))
    if aval is not None and "size" in aval and len(aval["size"]) > 1:
        def sizes(ax):
            s = aval["size"][aval["size"] > 0]
            bins = np.logspace(np.log10(s.min()), np.log10(s.max()), max(4, min(20, len(s) // 3)) + 1)
            h, e = np.histogram(s, bins=bins, density=True)
            c = np.sqrt(e[1:] * e[:-1])
            m = h > 0
            ax.loglog(c[m], h[m], "o-")
            ax.set_xlabel("drop size Δσ (Pa)")
            ax.set_ylabel("P(Δσ) (1/Pa)")
        panels.append(("stress drops", sizes))
    if not panels:
        sys.exit("plot_rheology.py: no input has rheometer tables (give --amplitude, --frequency, --flow or --tests)")
    nc = min(3, len(panels))
    nr = (len(panels) + nc - 1) // nc
    fig, axes = plt.subplots(nr, nc, figsize=(4.2 * nc, 3.4 * nr), squeeze=False)
    for ax, (title, draw) in zip(axes.flat, panels):
        draw(ax)
        ax.set_title(title, fontsize=9)
    for ax in list(axes.flat)[len(panels):]:
        ax.axis("off")
    fig.tight_layout()
    fig.savefig(a.output, dpi=110)
    print("plot_rheology.py: wrote", a.output, "(%d panels)" % len(panels))


if __name__ == "__main__":
    main()
