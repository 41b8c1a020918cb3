#!/usr/bin/python3
"""plot_forms — figures of scripts/paper/forms.lua (paper Fig. FunctionalForms a–d and
Appendix Fig. D2minDist a–f).

usage: plot_forms.py OUT/forms.h5 [--out DIR]
writes forms_ab.png (GMM fits of P(D²min) over γ and over µ), forms_cd.png (P(x_NA) over E
with stretched exponentials; P(D²min) over E with the two limiting forms) and
forms_dist.png (P(x_NA) and P(D²min) over φ, µ and γ̇ with their fits).
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import numpy as np  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
from plot_common import Data, args, colours, pos, save, sci  # noqa: E402

E0 = 1e-3


def label(name, v):
    if name == "E":
        return f"E = {v:g} E0"
    if name == "phi":
        return f"φ = {v:.2f}"
    if name == "mu":
        return f"µ = {v:g}"
    if name == "rate":
        return f"γ̇ = {sci(v)}"
    return f"{name} = {v:g}"


def xna_panel(ax, d, name, title):
    n = int(d.num("n" + name, 0))
    cs = colours(n, "viridis")
    for j in range(1, n + 1):
        g = f"{name}/{j}/xna/"
        v = d.num(f"{name}/{j}/value")
        x, p = d.arr(g + "x"), d.arr(g + "p")
        lab = label(name, v)
        if d.has(g + "alpha"):
            A, B, al = d.num(g + "A"), d.num(g + "B"), d.num(g + "alpha")
            lab += f", α = {al:.2f}±{d.num(g + 'alpha_se'):.2f}"
            xx = np.linspace(x.min(), x.max(), 200)
            ax.plot(xx, A * np.exp(-B * np.abs(xx) ** al), "-", color=cs[j - 1], lw=1)
        ax.plot(x, pos(p), "o", ms=3, color=cs[j - 1], label=lab)
    ax.set_yscale("log")
    ax.set_xlabel("x_NA (µm)")
    ax.set_ylabel("P(x_NA) (µm⁻¹)")
    ax.set_title(title)
    ax.legend(fontsize=6)
    lo = min(np.nanmin(pos(d.arr(f"{name}/{j}/xna/p"))) for j in range(1, n + 1)) if n else 1e-3
    ax.set_ylim(bottom=max(lo * 0.5, 1e-5))


def d2_panel(ax, d, name, title, forms=True, gmm=False, logx=False):
    n = int(d.num("n" + name, 0))
    cs = colours(n, "viridis")
    for j in range(1, n + 1):
        g = f"{name}/{j}/"
        v = d.num(g + "value") if d.has(g + "value") else d.num(g + "strain")
        xk, pk = ("d2/xl", "d2/pl") if logx else ("d2/x", "d2/p")
        x, p = d.arr(g + xk), d.arr(g + pk)
        ax.plot(x, pos(p), "o", ms=3, color=cs[j - 1], label=label(name, v) if name != "gamma" else f"γ = {v:g}")
        if gmm and d.has(g + "gmm/x"):
            ax.plot(d.arr(g + "gmm/x"), d.arr(g + "gmm/p"), "-", color=cs[j - 1], lw=1)
        if forms and d.has(g + "small/C1"):
            xs = np.linspace(x[x > 0].min(), 1.5 * d.num(g + "small/xmax"), 50)
            C1, Ng = d.num(g + "small/C1"), d.num(g + "small/Ng")
            ax.plot(xs, C1 * xs ** (Ng / 2 - 1), "-", color="g", lw=1)
        if forms and d.has(g + "large/C2"):
            xl = np.linspace(0.7 * d.num(g + "large/xmin"), x.max(), 50)
            C2, D, al = d.num(g + "large/C2"), d.num(g + "large/D"), d.num(g + "large/alpha")
            ax.plot(xl, C2 * np.exp(-D * xl ** (al / 2)), "-", color="b", lw=1)
    ax.set_yscale("log")
    if logx:
        ax.set_xscale("log")
    ax.set_xlabel("D²min (µm²)")
    ax.set_ylabel("P(D²min) (µm⁻²)")
    ax.set_title(title)
    ax.legend(fontsize=6)
    allp = [np.nanmax(pos(d.arr(f"{name}/{j}/" + ("d2/pl" if logx else "d2/p")))) for j in range(1, n + 1)]
    if allp:
        ax.set_ylim(1e-4 * max(allp), 3 * max(allp))


def main():
    a = args(__doc__)
    d = Data(a.h5)

    fig, ax = plt.subplots(1, 2, figsize=(11, 4.4))
    d2_panel(ax[0], d, "gamma", "(a) P(D²min(0, Δt)) over γ, GMM (K = 2) lines", forms=False, gmm=True, logx=True)
    d2_panel(ax[1], d, "mu", "(b) P(D²min) over µ (γ = 0.2, Δt = 100 s), GMM lines", forms=False, gmm=True, logx=True)
    save(fig, a.out, "forms_ab.png", d.mode)

    fig, ax = plt.subplots(1, 2, figsize=(11, 4.4))
    xna_panel(ax[0], d, "E", "(c) P(x_NA) over E, A exp(−B|x|^α)")
    d2_panel(ax[1], d, "E", "(d) P(D²min) over E: C1 x^{Ng/2−1} (green), C2 exp(−D x^{α/2}) (blue)")
    save(fig, a.out, "forms_cd.png", d.mode)

    fig, ax = plt.subplots(3, 2, figsize=(11, 12))
    xna_panel(ax[0, 0], d, "phi", "(a) P(x_NA) over φ")
    d2_panel(ax[0, 1], d, "phi", "(b) P(D²min) over φ with the limiting forms")
    xna_panel(ax[1, 0], d, "mu", "(c) P(x_NA) over µ")
    d2_panel(ax[1, 1], d, "mu", "(d) P(D²min) over µ with the limiting forms")
    xna_panel(ax[2, 0], d, "rate", "(e) P(x_NA) over γ̇ (Δt = 500 s)")
    d2_panel(ax[2, 1], d, "rate", "(f) P(D²min) over γ̇ (Δt = 500 s)")
    save(fig, a.out, "forms_dist.png", d.mode)


if __name__ == "__main__":
    main()
