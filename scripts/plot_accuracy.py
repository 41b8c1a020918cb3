#!/usr/bin/python3
"""Error against cost (log-log) from scripts/accuracy.lua's CSV."""
import argparse
import csv

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

ap = argparse.ArgumentParser(description=__doc__)
ap.add_argument("csv")
ap.add_argument("--out", required=True)
a = ap.parse_args()
rows = list(csv.DictReader(open(a.csv)))
fig, axes = plt.subplots(1, 2, figsize=(10, 4))
for ax, kind, title in ((axes[0], "strong", "(i) strong error, µ = 0"), (axes[1], "weak", "(ii) weak error, µ = 0.045")):
    for integ, mark in (("euler", "o-"), ("heun", "s-"), ("adaptive", "^-")):
        # the reference itself (error exactly 0) has no place on a log axis
        # unresolved weak errors (within two bars of 0) are drawn at their upper bound
        # with a downward arrow
        def val(r):
            up = r.get("upper", "")
            return float(up) if up else float(r["error"])
        pts = [r for r in rows if r["kind"] == kind and r["integrator"] == integ and val(r) > 0]
        if not pts:
            continue
        x = [float(r["force_evals"]) for r in pts]
        y = [max(val(r), 1e-16) for r in pts]
        up = [bool(r.get("upper", "")) for r in pts]
        e = [0.3 * yi if u else float(r["errbar"]) for r, yi, u in zip(pts, y, up)]
        ax.errorbar(x, y, yerr=e if kind == "weak" else None, uplims=up if kind == "weak" else None,
                    fmt=mark, label=integ, capsize=2)
        for r, xi, yi in zip(pts, x, y):
            ax.annotate("%g s" % float(r["dt"]), (xi, yi), fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("cost: force evaluations per run (weak: per replica)")
    ax.set_ylabel("relative error of the stress-strain curve" if kind == "strong" else "curve bias (arrows: upper bounds)")
    ax.set_title(title)
    ax.legend()
fig.tight_layout()
fig.savefig(a.out, dpi=120)
print("plot_accuracy: wrote", a.out)
