#!/usr/bin/python3
"""plot_nonaffine — figures of scripts/paper/nonaffine.lua (paper Fig. D2minProps a–i).

usage: plot_nonaffine.py OUT/nonaffine.h5 [--out DIR]
writes nonaffine_abc.png (D²min maps in an xy slab at γ = 0.2 for three Δt),
nonaffine_def.png (⟨D²min⟩(γ), Q(γ), χ4(γ)), nonaffine_g.png (strains of the χ4 and stress
maxima), nonaffine_hi.png (P(D²min) at five strains and the scaled collapse with the GMM).
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import numpy as np  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402
from plot_common import Data, args, colours, pos, save, sci  # noqa: E402


def main():
    a = args(__doc__)
    d = Data(a.h5)

    # ---------------------------------------------------------------- a–c maps
    nl = int(d.num("map/nlag", 0))
    if nl:
        L = d.num("map/box")
        z0 = 0.5 * L
        allv = np.concatenate([d.arr(f"map/{k}/d2min") for k in range(1, nl + 1)])
        allv = allv[allv > 0]
        norm = LogNorm(vmin=max(np.percentile(allv, 1), 1e-4), vmax=np.percentile(allv, 99.5))
        fig, ax = plt.subplots(1, nl, figsize=(4.6 * nl + 0.8, 4.6))
        ax = np.atleast_1d(ax)
        for k in range(1, nl + 1):
            g = f"map/{k}/"
            x, y, z, R, v = (d.arr(g + s) for s in ("x", "y", "z", "R", "d2min"))
            dz = np.abs(z - z0)
            m = dz < R
            circles = [Circle((xi, yi), np.sqrt(ri * ri - dzi * dzi)) for xi, yi, ri, dzi in
                       zip(x[m], y[m], R[m], dz[m])]
            pc = PatchCollection(circles, cmap="inferno", norm=norm, edgecolor="k", linewidth=0.2)
            pc.set_array(np.clip(v[m], norm.vmin, None))
            ax[k - 1].add_collection(pc)
            ax[k - 1].set_xlim(0, L)
            ax[k - 1].set_ylim(0, L)
            ax[k - 1].set_aspect("equal")
            ax[k - 1].set_xlabel("x (µm)")
            if k == 1:  # the panels share y; one label, so it cannot run into a neighbour
                ax[k - 1].set_ylabel("y (µm)")
            else:
                ax[k - 1].tick_params(labelleft=False)
            ax[k - 1].set_title(f"({'abc'[k - 1] if k <= 3 else k}) Δt = {d.num(g + 'lag'):g} s, "
                                f"⟨D²min⟩ = {np.mean(v):.3g} µm²", fontsize=9)
        cb = fig.colorbar(pc, ax=list(ax), shrink=0.85)
        cb.set_label("D²min(t, Δt) (µm²)")
        fig.suptitle(f"tsim, {d.mode} mode: slab |z − L/2| < R_i at γ = 0.2", fontsize=8)
        path = os.path.join(a.out, "nonaffine_abc.png")
        fig.savefig(path, dpi=110)
        plt.close(fig)
        print("figure", path)

    # ---------------------------------------------------------------- d–f
    nr = int(d.num("nrates", 0))
    cs = colours(nr, "plasma")
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.4))
    for k in range(1, nr + 1):
        g = f"rate/{k}/"
        rate = d.num(g + "rate")
        gam = d.arr(g + "strains") if d.has(g + "strains") else d.arr("strains")
        m, se = d.arr(g + "d2min_mean"), d.arr(g + "d2min_se")
        ax[0].errorbar(gam, m, yerr=se, fmt="o-", ms=2.5, lw=0.8, color=cs[k - 1], label=f"γ̇ = {sci(rate)} s⁻¹")
        if (k == 1 or k == nr) and d.has(g + "line/a"):
            xx = np.linspace(0.5 * gam.max(), gam.max(), 10)
            ax[0].plot(xx, d.num(g + "line/a") + d.num(g + "line/b") * xx, "-", color="r" if k == 1 else "b", lw=1.2)
        ax[1].plot(gam, d.arr(g + "Q"), "o-", ms=2.5, lw=0.8, color=cs[k - 1], label=f"γ̇ = {sci(rate)}")
        ax[2].plot(gam, d.arr(g + "chi4"), "o-", ms=2.5, lw=0.8, color=cs[k - 1], label=f"γ̇ = {sci(rate)}")
    ax[0].set_xlabel("γ"); ax[0].set_ylabel("⟨D²min(0, Δt)⟩ (µm²)"); ax[0].set_title("(d) ⟨D²min⟩ vs the unstrained state")
    ax[0].legend(fontsize=7)
    ax[1].set_xlabel("γ"); ax[1].set_ylabel("Q(γ)"); ax[1].set_title("(e) Q(γ), D_c² = 20 µm²")
    ax[2].set_xlabel("γ"); ax[2].set_ylabel("χ4(γ)"); ax[2].set_title("(f) χ4(γ) = N(⟨Q²⟩ − ⟨Q⟩²)")
    ax[2].legend(fontsize=7)
    save(fig, a.out, "nonaffine_def.png", d.mode)

    # ---------------------------------------------------------------- g
    fig, ax = plt.subplots(1, 1, figsize=(6, 4.4))
    rr = d.arr("peaks/rate")
    gc, gs = d.arr("peaks/strain_chi4"), d.arr("peaks/strain_sigma")
    gce = np.array([d.num(f"rate/{k}/strain_chi4_max_se", 0) for k in range(1, nr + 1)])
    gse = np.array([d.num(f"rate/{k}/stress/strain_p_se", 0) for k in range(1, nr + 1)])
    ax.errorbar(rr, gc, yerr=gce, fmt="o-", capsize=2, label="γ at χ4 max")
    ends = np.array([d.arr(f"rate/{k}/strains").max() if d.has(f"rate/{k}/strains") else np.nan for k in range(1, nr + 1)])
    lb = np.isclose(gc, ends)
    if lb.any():
        ax.plot(rr[lb], gc[lb], "^", ms=10, mfc="none", color="C0", label="χ4 still rising at the end (lower bound)")
    ax.errorbar(rr, gs, yerr=gse, fmt="s-", capsize=2, label="γ at σ max")
    ax.set_xscale("log"); ax.set_xlabel("γ̇ (s⁻¹)"); ax.set_ylabel("strain"); ax.legend(fontsize=8, loc="upper left")
    ax.set_title("(g) strains of the χ4 and stress maxima; inset lines: all rates (blue), γ̇ ≥ 10⁻⁵ (red)", fontsize=8)
    ins = ax.inset_axes([0.6, 0.12, 0.37, 0.37])
    ins.errorbar(gs, gc, xerr=gse, yerr=gce, fmt="o", ms=3, capsize=1)
    if d.has("peaks/line/a"):
        xx = np.linspace(gs.min(), gs.max(), 10)
        ins.plot(xx, d.num("peaks/line/a") + d.num("peaks/line/b") * xx, "b-", lw=1)
    if d.has("peaks/line_fast/a"):
        fast = rr >= 1e-5 * (1 - 1e-9)
        xx = np.linspace(gs[fast].min(), gs[fast].max(), 10)
        ins.plot(xx, d.num("peaks/line_fast/a") + d.num("peaks/line_fast/b") * xx, "r--", lw=1)
    ins.set_xlabel("γ(σ max)", fontsize=7); ins.set_ylabel("γ(χ4 max)", fontsize=7); ins.tick_params(labelsize=6)
    save(fig, a.out, "nonaffine_g.png", d.mode)

    # ---------------------------------------------------------------- h, i
    npd = int(d.num("npd", 0))
    cp = colours(npd, "viridis")
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.4))
    for j in range(1, npd + 1):
        g = f"pd/{j}/"
        gm = d.num(g + "strain")
        ax[0].plot(d.arr(g + "x"), pos(d.arr(g + "p")), "o-", ms=3, lw=0.8, color=cp[j - 1], label=f"γ = {gm:g}")
        ax[1].plot(d.arr(g + "xs"), pos(d.arr(g + "ps")), "o", ms=3, color=cp[j - 1], label=f"γ = {gm:g}")
    if d.has("gmm/x"):
        ax[1].plot(d.arr("gmm/x"), d.arr("gmm/p"), "r-", lw=1.5, label="GMM (K = 2, ln x)")
    for x in ax:
        x.set_xscale("log"); x.set_yscale("log"); x.legend(fontsize=7)
    ax[0].set_xlabel("D²min (µm²)"); ax[0].set_ylabel("P(D²min) (µm⁻²)")
    ax[0].set_title("(h) P(D²min(0, Δt)) at five strains, γ̇ = 10⁻⁵ s⁻¹")
    ax[1].set_xlabel("D²min/⟨D²min⟩"); ax[1].set_ylabel("P(D²min/⟨D²min⟩)")
    ax[1].set_title("(i) scaled collapse")
    ymax = max(np.max(d.arr(f"pd/{j}/ps")) for j in range(1, npd + 1)) if npd else 1
    ax[1].set_ylim(1e-4 * ymax, 3 * ymax)
    save(fig, a.out, "nonaffine_hi.png", d.mode)


if __name__ == "__main__":
    main()
