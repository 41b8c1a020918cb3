#!/usr/bin/python3
"""Figures of the paper's heterogeneous-tissue families from the summary HDF5 files
written by scripts/paper/{random_subset,stiff_sphere,slow_sphere}.lua.

    /usr/bin/python3 scripts/paper/plot_hetero.py random_subset out/paper/random_subset.h5 --out out/paper
    /usr/bin/python3 scripts/paper/plot_hetero.py stiff_sphere  out/paper/stiff_sphere.h5  --out out/paper
    /usr/bin/python3 scripts/paper/plot_hetero.py slow_sphere   out/paper/slow_sphere.h5   --out out/paper

Units: stress Pa (shear stress -sigma_xy), D2min um^2, P(D2min) 1/um^2.
Error bars/bands: stress curves, sem over replicas; sigma_P, bootstrap over replicas
(common.lua C.peak); the peak of P(D2min), jackknife over replicas; <D2min>, sem of
the replica means (hetero_common.lua).
"""
import argparse
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

A = "tsim/analysis/"


def param(f, key, default=None):
    k = "parameters/" + key
    if k not in f:
        return default
    v = f[k][()]
    return v.decode() if isinstance(v, bytes) else v


def group(f, key):
    return f[A + key]


def curve(f, key):
    g = group(f, key)
    return g["strain"][:], g["stress"][:], g["sem"][:], g["smoothed"][:]


def pdf(f, key, cls):
    g = group(f, key)
    c = f[A + "hist_centres"][:]
    if "pdf/" + cls not in g:
        return None, None
    return c, g["pdf/" + cls][:]


def num(f, path, default=np.nan):
    if A + path not in f:
        return default
    return float(np.asarray(f[A + path][()]).reshape(-1)[0])


def arr(f, path):
    return np.asarray(f[A + path][()], dtype=float)


def title_note(f):
    return "tsim, %s mode, N=%d" % (param(f, "mode", "?"), int(num(f, "n", 0)))


def save(fig, out, name):
    path = os.path.join(out, name)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    print("figure " + path)


def stress_panel(ax, f, keys, labels, cmap="viridis"):
    cols = plt.get_cmap(cmap)(np.linspace(0, 0.9, len(keys)))
    for key, lab, c in zip(keys, labels, cols):
        s, m, e, sm = curve(f, key)
        ax.plot(s, m, color=c, lw=0.5, alpha=0.5)
        ax.plot(s, sm, color=c, label=lab + r", $\sigma_P$=%.2f" % num(f, key + "/sigma_p"))
        ax.fill_between(s, m - e, m + e, color=c, alpha=0.2, lw=0)
    ax.set_xlabel(r"strain $\gamma$")
    ax.set_ylabel(r"shear stress $-\sigma_{xy}$ (Pa)")
    ax.legend(fontsize=6)


def pdf_panel(ax, f, keys, labels, cls="all", cmap="viridis"):
    cols = plt.get_cmap(cmap)(np.linspace(0, 0.9, len(keys)))
    for key, lab, c in zip(keys, labels, cols):
        x, p = pdf(f, key, cls)
        if x is None:
            continue
        ax.plot(x, p, color=c, label=lab)
    ax.set_xlabel(r"$D^2_{min}$ ($\mu$m$^2$)")
    ax.set_ylabel(r"$P(D^2_{min})$ ($\mu$m$^{-2}$)")
    ax.legend(fontsize=7)


def slab(ax, f, key, names, colours, labels):
    """cells cut by the plane z = L/2, drawn as the circles of the cut, coloured by class"""
    x, y, z, R = (arr(f, key + "/" + c) for c in ("x", "y", "z", "radius"))
    cls = arr(f, key + "/class").astype(int)
    L = num(f, key + "/box")
    dz = np.abs(z - 0.5 * L)
    patches, cs = [], []
    for i in np.nonzero(dz < R)[0]:
        patches.append(Circle((x[i], y[i]), np.sqrt(R[i] ** 2 - dz[i] ** 2)))
        nm = names[cls[i] - 1] if 0 < cls[i] <= len(names) else "?"
        cs.append(colours.get(nm, "grey"))
    ax.add_collection(PatchCollection(patches, facecolor=cs, edgecolor="k", linewidth=0.3))
    ax.set_xlim(0, L)
    ax.set_ylim(0, L)
    ax.set_aspect("equal")
    ax.set_xlabel(r"x ($\mu$m)")
    ax.set_ylabel(r"y ($\mu$m)")
    for nm in names:
        ax.plot([], [], "o", color=colours[nm], label=labels.get(nm, nm))
    ax.legend(fontsize=7, loc="upper right", framealpha=0.9)
    return L


def heat(ax, fig, M, E, xs, ys, xlabel, ylabel, clabel):
    Mm = np.ma.masked_invalid(M)
    im = ax.imshow(Mm, origin="lower", cmap="viridis", aspect="auto",
                   extent=(-0.5, len(xs) - 0.5, -0.5, len(ys) - 0.5))
    mid = np.nanmean(M)
    for j in range(len(ys)):
        for i in range(len(xs)):
            if np.isfinite(M[j, i]):
                t = "%.3g" % M[j, i]
                if np.isfinite(E[j, i]) and E[j, i] > 0:
                    t += "\n\u00b1%.2g" % E[j, i]
                ax.text(i, j, t, ha="center", va="center", fontsize=7,
                        color="w" if M[j, i] < mid else "k")
    ax.set_xticks(range(len(xs)))
    ax.set_xticklabels(["%.4g" % v for v in xs])
    ax.set_yticks(range(len(ys)))
    ax.set_yticklabels(["%.4g" % v for v in ys])
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    fig.colorbar(im, ax=ax, label=clabel)


def phase_maps(f, out, name, xlabel, ylabel):
    mu = arr(f, "phase/mu")
    mask = arr(f, "phase/mask") > 0
    S = np.where(mask, arr(f, "phase/sigma_p"), np.nan)
    Se = np.where(mask, arr(f, "phase/sigma_p_se"), np.nan)
    P = np.where(mask, arr(f, "phase/pdf_peak"), np.nan)
    Pe = np.where(mask, arr(f, "phase/pdf_peak_se"), np.nan)
    fig, axs = plt.subplots(1, 2, figsize=(10, 4.2))
    heat(axs[0], fig, S, Se, mu, mu, xlabel, ylabel, r"$\sigma_P$ (Pa)")
    heat(axs[1], fig, P, Pe, mu, mu, xlabel, ylabel, r"max of $P(D^2_{min})$ ($\mu$m$^{-2}$)")
    axs[0].set_title(r"(f) yield stress $\sigma_P$", fontsize=9)
    axs[1].set_title(r"(h) peak of $P(D^2_{min})$, all cells", fontsize=9)
    fig.suptitle(title_note(f) + "; raw grid (not interpolated), errors: bootstrap / jackknife over replicas",
                 fontsize=8)
    fig.tight_layout()
    save(fig, out, name + "_phase.png")


def trends(f, out, name, x, xlabel, prefix, note):
    fig, axs = plt.subplots(1, 3, figsize=(12, 3.6))
    for ax, q, lab in zip(axs, ("sigma_p", "d2min_mean", "pdf_peak"),
                          (r"$\sigma_P$ (Pa)", r"$\langle D^2_{min}\rangle$ ($\mu$m$^2$)",
                           r"max $P(D^2_{min})$ ($\mu$m$^{-2}$)")):
        y, e = arr(f, prefix + "/" + q), arr(f, prefix + "/" + q + "_se")
        ax.errorbar(x, y, yerr=e, marker="o", capsize=3)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(lab)
    fig.suptitle(note, fontsize=8)
    fig.tight_layout()
    save(fig, out, name + "_trends.png")


def random_subset(f, out):
    nps = arr(f, "np_list").astype(int)
    keys = ["np_%d" % k for k in nps]
    labels = [r"$N_p$=%d" % k for k in nps]
    note = title_note(f)
    if A + "config" in f:
        fig, ax = plt.subplots(figsize=(5, 5))
        slab(ax, f, "config", ["Np", "rest"], {"Np": "gold", "rest": "indigo"},
             {"Np": r"$N_p$ (E=0.5E$_0$, $\mu$=0.07)", "rest": r"rest (E=5E$_0$, $\mu$=0.045)"})
        ax.set_title("(a) cross-section z = L/2, $N_p$ = %d; %s" % (int(num(f, "np_pd", 0)), note), fontsize=8)
        fig.tight_layout()
        save(fig, out, "random_subset_config.png")
    fig, ax = plt.subplots(figsize=(5.5, 4))
    stress_panel(ax, f, keys, labels)
    ax.set_title("(b) stress-strain vs $N_p$ (mean, sem band, smoothed); " + note, fontsize=8)
    fig.tight_layout()
    save(fig, out, "random_subset_stress.png")

    trends(f, out, "random_subset", nps, r"$N_p$", "np", note + r"; $\mu_{N_p}$=0.07, $\mu_{rest}$=0.045")

    fig, ax = plt.subplots(figsize=(5.5, 4))
    pdf_panel(ax, f, keys, labels)
    ax.set_xlim(0, 6)
    ax.set_title(r"(d) $P(D^2_{min})$ vs $N_p$ ($\gamma$=0.2, $\Delta t$=100 s); " + note, fontsize=8)
    fig.tight_layout()
    save(fig, out, "random_subset_pdf.png")

    phase_maps(f, out, "random_subset", r"$\mu_{N_p}$ ($\mu$m/$\sqrt{s}$)", r"$\mu_{rest}$ ($\mu$m/$\sqrt{s}$)")

    pl = np.atleast_2d(arr(f, "panels")).astype(int)
    mu = arr(f, "phase/mu")
    fig, axs = plt.subplots(1, len(pl), figsize=(3.3 * len(pl), 3.3), squeeze=False)
    for ax, (i, j) in zip(axs[0], pl):
        key = "pd_%d_%d" % (i, j)
        for cls, c, lab in (("all", "k", "all"), ("Np", "gold", r"$N_p$"), ("rest", "indigo", "rest")):
            x, p = pdf(f, key, cls)
            if x is not None:
                ax.plot(x, p, color=c, label=lab)
        ax.set_xlim(0, 6)
        ax.set_title(r"$\mu_{N_p}$=%.3g, $\mu_{rest}$=%.3g" % (mu[i - 1], mu[j - 1]), fontsize=8)
        ax.set_xlabel(r"$D^2_{min}$ ($\mu$m$^2$)")
        ax.legend(fontsize=7)
    axs[0][0].set_ylabel(r"$P(D^2_{min})$ ($\mu$m$^{-2}$)")
    fig.suptitle("(i-l) $N_p$ = %d; %s" % (int(num(f, "np_pd", 0)), note), fontsize=8)
    fig.tight_layout()
    save(fig, out, "random_subset_panels.png")


def sphere_common(f, out, name, core_lab, surr_lab):
    rs = arr(f, "rs_list")
    act = arr(f, "rs_actual")
    scale = num(f, "rs_scale", 1.0)
    keys = ["rs_%d" % k for k in range(1, len(rs) + 1)]
    if abs(scale - 1.0) < 1e-9:
        labels = [r"$R_s$=%.0f $\mu$m" % r for r in rs]
        note = title_note(f) + ", box %.1f $\mu$m" % num(f, "box")
    else:
        labels = [r"$R_s$=%.0f (%.1f) $\mu$m" % (r, a) for r, a in zip(rs, act)]
        note = title_note(f) + ", box %.1f $\mu$m, $R_s$ scaled x%.3f" % (num(f, "box"), scale)
    fig, ax = plt.subplots(figsize=(5.5, 4))
    stress_panel(ax, f, keys, labels, cmap="plasma")
    ax.set_title("(b) stress-strain vs $R_s$; " + note, fontsize=8)
    fig.tight_layout()
    save(fig, out, name + "_stress.png")

    fig, ax = plt.subplots(figsize=(5.5, 4))
    pdf_panel(ax, f, keys, labels, cmap="plasma")
    ax.set_xlim(0, 5)
    ax.set_title(r"(d) $P(D^2_{min})$ vs $R_s$ ($\gamma$=0.2, $\Delta t$=100 s); " + note, fontsize=7)
    ins = ax.inset_axes([0.6, 0.3, 0.35, 0.3])
    y, e = arr(f, "rs/d2min_mean"), arr(f, "rs/d2min_mean_se")
    ins.errorbar(rs, y, yerr=e, marker="o", ms=3, capsize=2)
    ins.set_xlabel(r"$R_s$ ($\mu$m)", fontsize=7)
    ins.set_ylabel(r"$\langle D^2_{min}\rangle$", fontsize=7)
    ins.tick_params(labelsize=6)
    fig.tight_layout()
    save(fig, out, name + "_pdf.png")

    trends(f, out, name, rs, r"$R_s$ ($\mu$m%s)" % ("" if abs(scale - 1) < 1e-9 else ", full-scale"), "rs", note)

    if A + "config" in f:
        fig, ax = plt.subplots(figsize=(5, 5))
        slab(ax, f, "config", ["core", "surr"], {"core": "red", "surr": "royalblue"},
             {"core": core_lab, "surr": surr_lab})
        ax.set_title("(a) cross-section z = L/2 at $R_s$ = %.1f $\u03bc$m\n%s" % (act[-1], note), fontsize=8)
        fig.tight_layout()
        save(fig, out, name + "_config.png")

    kmax = keys[-1]
    fig, ax = plt.subplots(figsize=(5.5, 4))
    for cls, c, lab in (("all", "k", "all"), ("core", "red", core_lab), ("surr", "royalblue", surr_lab)):
        x, p = pdf(f, kmax, cls)
        if x is not None:
            ax.plot(x, p, color=c, label=lab + r" ($R_s$=%.0f)" % rs[-1])
    x, p = pdf(f, keys[0], "all")
    if x is not None:
        ax.plot(x, p, color="grey", ls="--", label=r"$R_s$=%.0f, all cells" % rs[0])
    ax.set_xlim(0, 5)
    ax.set_xlabel(r"$D^2_{min}$ ($\mu$m$^2$)")
    ax.set_ylabel(r"$P(D^2_{min})$ ($\mu$m$^{-2}$)")
    ax.legend(fontsize=7)
    ax.set_title("(c) P(D2min) by class at the largest $R_s$; " + note, fontsize=7)
    fig.tight_layout()
    save(fig, out, name + "_classes.png")


def stiff_sphere(f, out):
    sphere_common(f, out, "stiff_sphere", r"stiff core (5E$_0$)", r"soft surround (0.5E$_0$)")
    if A + "phase/mu" in f:
        phase_maps(f, out, "stiff_sphere", r"$\mu_{core}$ ($\mu$m/$\sqrt{s}$)", r"$\mu_{surr}$ ($\mu$m/$\sqrt{s}$)")


def slow_sphere(f, out):
    sphere_common(f, out, "slow_sphere", r"slow core ($\mu$=0.045)", r"fast surround ($\mu$=0.065)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("kind", choices=["random_subset", "stiff_sphere", "slow_sphere"])
    ap.add_argument("h5")
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    out = a.out or os.path.dirname(a.h5) or "."
    os.makedirs(out, exist_ok=True)
    with h5py.File(a.h5, "r") as f:
        {"random_subset": random_subset, "stiff_sphere": stiff_sphere, "slow_sphere": slow_sphere}[a.kind](f, out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
