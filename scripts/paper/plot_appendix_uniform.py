#!/usr/bin/python3
"""plot_appendix_uniform — figures of scripts/paper/appendix_uniform.lua (the paper's
Appendix figures for the uniform tissue).

usage: plot_appendix_uniform.py OUT/appendix_<part>.h5 [more files] [--out DIR]
parts and their PNGs:
  sizes    appendix_sizes.png      (Fig. syssize: rows N = 500, 1000, 5000)
  noshear  appendix_noshear.png    (Fig. woshearDynaprop)
  poly     appendix_poly.png       (Fig. Polydiseffect)
  steady   appendix_steady.png     (Fig. SSrelaxStress) and appendix_viscosity.png (Fig. distVisSS)
  abp      appendix_abp.png        (Fig. ABPDataPlot)
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import numpy as np  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
from plot_common import Data, colours, pos, save, sci  # noqa: E402


def curves_panel(ax, d, base, nk, cs, label_of):
    for k in range(1, nk + 1):
        g = f"{base}/{k}"
        s, m, se = d.arr(g + "/strain"), d.arr(g + "/stress"), d.arr(g + "/sem")
        ax.plot(s, m, color=cs[k - 1], lw=1, label=label_of(k))
        if len(se) == len(s):
            ax.fill_between(s, m - se, m + se, color=cs[k - 1], alpha=0.2, lw=0)
    ax.set_xlabel("strain γ")
    ax.set_ylabel("−σxy (Pa)")
    ax.legend(fontsize=6)


def hb_panel(ax, d, g, colour, label):
    r, sp, se = d.arr(g + "rates"), d.arr(g + "sigma"), d.arr(g + "sigma_se")
    ax.errorbar(r, sp, yerr=se, fmt="o", color=colour, ms=4, capsize=2, label=label)
    xx = np.logspace(np.log10(r.min()) - 0.3, np.log10(r.max()) + 0.3, 100)
    if d.has(g + "hb04/sigma0"):
        ax.plot(xx, d.num(g + "hb04/sigma0") + d.num(g + "hb04/K") * xx ** 0.4, "-", color=colour, lw=1)
    ax.set_xscale("log")
    ax.set_xlabel("γ̇ (s⁻¹)")


def collapse_panel(ax, d, groups, cs, labels):
    """σ/σ0 against τ_c γ̇ with 1 + x^0.4 for curves with σ0 > 0; if none has σ0 > 0, the same
    HB relation written as (σ − σ0)/K = γ̇^0.4 (defined for any σ0) for every curve"""
    xs = []
    pos0 = [(g, c, lab) for g, c, lab in zip(groups, cs, labels)
            if d.has(g + "hb04/tau_c") and d.num(g + "hb04/sigma0") > 0]
    if pos0:
        for g, c, lab in pos0:
            s0 = d.num(g + "hb04/sigma0")
            x = d.num(g + "hb04/tau_c") * d.arr(g + "rates")
            xs += list(x)
            ax.plot(x, d.arr(g + "sigma") / s0, "o", color=c, ms=4, label=lab)
        xx = np.logspace(np.log10(min(xs)) - 0.3, np.log10(max(xs)) + 0.3, 100)
        ax.plot(xx, 1 + xx ** 0.4, "k-", lw=1, label="1 + x^0.4")
        ax.set_xlabel("τ_c γ̇")
        ax.set_ylabel("σ / σ0")
    else:
        for g, c, lab in zip(groups, cs, labels):
            if not d.has(g + "hb04/K"):
                continue
            r = d.arr(g + "rates")
            xs += list(r)
            ax.plot(r, (d.arr(g + "sigma") - d.num(g + "hb04/sigma0")) / d.num(g + "hb04/K"), "o", color=c, ms=4, label=lab)
        if xs:
            xx = np.logspace(np.log10(min(xs)) - 0.3, np.log10(max(xs)) + 0.3, 100)
            ax.plot(xx, xx ** 0.4, "k-", lw=1, label="γ̇^0.4")
        ax.set_xlabel("γ̇ (s⁻¹) [σ0 < 0 for all: (σ − σ0)/K]")
        ax.set_ylabel("(σ − σ0)/K")
    if xs:
        ax.set_xscale("log"); ax.set_yscale("log")
        if any(labels):
            ax.legend(fontsize=6)


def sizes(d, out):
    ns = int(d.num("nsize", 0))
    fig, ax = plt.subplots(ns, 3, figsize=(14, 3.8 * ns), squeeze=False)
    for js in range(1, ns + 1):
        n = int(d.num(f"size/{js}/n"))
        nphi = int(d.num(f"size/{js}/nphi"))
        phis = [d.num(f"size/{js}/phi/{j}/phi") for j in range(1, nphi + 1)]
        j76 = int(np.argmin([abs(p - 0.76) for p in phis])) + 1
        nk = d.count(f"size/{js}/phi/{j76}/rate")
        cr = colours(nk, "plasma")
        curves_panel(ax[js - 1, 0], d, f"size/{js}/phi/{j76}/rate", nk, cr,
                     lambda k: f"γ̇ = {sci(d.num(f'size/{js}/phi/{j76}/rate/{k}/rate'))}")
        ax[js - 1, 0].set_title(f"N = {n}: ⟨σ⟩(γ), φ = {phis[j76 - 1]:.2f}")
        cp = colours(nphi)
        groups = [f"size/{js}/phi/{j}/" for j in range(1, nphi + 1)]
        for j, g in enumerate(groups):
            hb_panel(ax[js - 1, 1], d, g, cp[j], f"φ = {phis[j]:.2f}")
        ax[js - 1, 1].set_ylabel("σ_P (Pa)"); ax[js - 1, 1].legend(fontsize=6)
        ax[js - 1, 1].set_title(f"N = {n}: σ_P(φ, γ̇), HB n = 0.4")
        collapse_panel(ax[js - 1, 2], d, groups, cp, [f"φ = {p:.2f}" for p in phis])
        ax[js - 1, 2].set_title(f"N = {n}: collapse")
    save(fig, out, "appendix_sizes.png", d.mode)


def noshear(d, out):
    fig, ax = plt.subplots(2, 2, figsize=(10, 8))
    for row, name, sym, unit in ((0, "phi", "φ", ""), (1, "mu", "µ", " µm/√s")):
        n = int(d.num("n" + name, 0))
        cs = colours(n, "viridis" if name == "phi" else "coolwarm")
        for j in range(1, n + 1):
            g = f"{name}/{j}/"
            t, m, fs = d.arr(g + "t"), d.arr(g + "msd"), d.arr(g + "fs")
            lab = f"{sym} = {d.num(g + 'value'):g}{unit}"
            ax[row, 0].plot(t[t > 0], m[t > 0], "-", color=cs[j - 1], label=lab)
            ax[row, 1].plot(t[t > 0], fs[t > 0], "-", color=cs[j - 1], label=lab)
        ax[row, 0].set_xscale("log"); ax[row, 0].set_yscale("log")
        ax[row, 0].set_xlabel("t (s)"); ax[row, 0].set_ylabel("Δr²(t) (µm²)"); ax[row, 0].legend(fontsize=7)
        ax[row, 1].set_xscale("log"); ax[row, 1].set_xlabel("t (s)"); ax[row, 1].set_ylabel("F_s(k, t)")
        ax[row, 1].axhline(np.exp(-1), color="gray", lw=0.6, ls=":")
        ax[row, 1].legend(fontsize=7)
    ax[0, 0].set_title("(a) MSD without shear over φ"); ax[0, 1].set_title("(b) F_s(k, t) over φ, k = 2π/r_max")
    ax[1, 0].set_title("(c) MSD over µ (φ = 0.77)"); ax[1, 1].set_title("(d) F_s(k, t) over µ")
    save(fig, out, "appendix_noshear.png", d.mode)


def poly(d, out):
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.4))
    n = int(d.num("nsigma", 0))
    cs = colours(n)
    for j in range(1, n + 1):
        g = f"sigma/{j}/"
        sg = d.num(g + "value")
        s, m = d.arr(g + "stress/strain"), d.arr(g + "stress/stress")
        ax[0].plot(s, m, color=cs[j - 1], lw=1, label=f"Σ = {100 * sg:g} %")
        ax[1].plot(d.arr(g + "d2/x"), pos(d.arr(g + "d2/p")), "o-", ms=3, lw=0.8, color=cs[j - 1], label=f"Σ = {100 * sg:g} %")
    ax[0].set_xlabel("strain γ"); ax[0].set_ylabel("−σxy (Pa)"); ax[0].set_title("(a) ⟨σ⟩(γ) over Σ, γ̇ = 10⁻⁵ s⁻¹")
    ax[0].legend(fontsize=7)
    ax[1].set_xscale("log"); ax[1].set_yscale("log"); ax[1].set_xlabel("D²min (µm²)"); ax[1].set_ylabel("P(D²min) (µm⁻²)")
    ax[1].set_title("(b) P(D²min) over Σ (γ = 0.2, Δt = 100 s)"); ax[1].legend(fontsize=7)
    nl = int(d.num("nlag", 0))
    cl = colours(nl, "plasma")
    for k in range(1, nl + 1):
        g = f"lag/{k}/"
        ax[2].plot(d.arr(g + "d2/x"), pos(d.arr(g + "d2/p")), "o-", ms=3, lw=0.8, color=cl[k - 1],
                   label=f"Δt = {d.num(g + 'value'):g} s")
    ax[2].set_xscale("log"); ax[2].set_yscale("log"); ax[2].set_xlabel("D²min (µm²)"); ax[2].set_ylabel("P(D²min) (µm⁻²)")
    ax[2].set_title("(c) P(D²min) over Δt (γ = 0.2)"); ax[2].legend(fontsize=7)
    save(fig, out, "appendix_poly.png", d.mode)


def steady(d, out, h5path):
    nphi = int(d.num("nphi", 0))
    phis = [d.num(f"phi/{j}/phi") for j in range(1, nphi + 1)]
    j77 = int(np.argmin([abs(p - 0.77) for p in phis])) + 1
    nr = int(d.num(f"phi/{j77}/nrate"))
    cr = colours(nr, "plasma")
    cp = colours(nphi)
    fig, ax = plt.subplots(2, 3, figsize=(15, 8.5))
    # (a) MSD and (d) F_s over γ̇ at φ = 0.77, with the zero-shear curve if appendix_noshear.h5 is beside
    ref = os.path.join(os.path.dirname(os.path.abspath(h5path)), "appendix_noshear.h5")
    z = None
    if os.path.exists(ref):
        dn = Data(ref)
        for j in range(1, int(dn.num("nphi", 0)) + 1):
            if abs(dn.num(f"phi/{j}/value") - phis[j77 - 1]) < 1e-6:
                z = (dn.arr(f"phi/{j}/t"), dn.arr(f"phi/{j}/msd"), dn.arr(f"phi/{j}/fs"))
    for k in range(1, nr + 1):
        g = f"phi/{j77}/rate/{k}/"
        t, m, fs = d.arr(g + "t"), d.arr(g + "msd"), d.arr(g + "fs")
        lab = f"γ̇ = {sci(d.num(g + 'rate'))}"
        ax[0, 0].plot(t[t > 0], m[t > 0], "-", color=cr[k - 1], label=lab)
        ax[1, 0].plot(t[t > 0], fs[t > 0], "-", color=cr[k - 1], label=lab)
    if z is not None:
        ax[0, 0].plot(z[0][z[0] > 0], z[1][z[0] > 0], "r-", lw=2, label="γ̇ = 0")
        ax[1, 0].plot(z[0][z[0] > 0], z[2][z[0] > 0], "k:", lw=2, label="γ̇ = 0")
    ax[0, 0].set_xscale("log"); ax[0, 0].set_yscale("log"); ax[0, 0].set_xlabel("t (s)"); ax[0, 0].set_ylabel("Δr²(t) (µm²)")
    ax[0, 0].set_title(f"(a) MSD in steady shear, φ = {phis[j77 - 1]:.2f}"); ax[0, 0].legend(fontsize=6)
    ax[1, 0].set_xscale("log"); ax[1, 0].set_xlabel("t (s)"); ax[1, 0].set_ylabel("F_s(k, t)")
    ax[1, 0].axhline(np.exp(-1), color="gray", lw=0.6, ls=":")
    ax[1, 0].set_title("(d) F_s(k, t) in steady shear"); ax[1, 0].legend(fontsize=6)
    positive = set()  # panels with at least one point to draw on log axes
    for j in range(1, nphi + 1):
        g = f"phi/{j}/"
        rr = d.arr(g + "sss/rates")
        D, eta, tau = d.arr(g + "D"), d.arr(g + "eta"), d.arr(g + "tau_alpha")
        lab = f"φ = {phis[j - 1]:.2f}"
        for axx, y, key in ((ax[0, 1], 1 / D, "pl_Dinv"), (ax[0, 2], eta, "pl_eta"), (ax[1, 1], tau, "pl_tau")):
            ok = np.isfinite(y) & (y > 0)
            l2 = lab
            if d.has(g + key + "/beta"):
                b = d.num(g + key + "/beta")
                l2 += f", exp {b:.2f}"
                xx = np.logspace(np.log10(rr.min()), np.log10(rr.max()), 20)
                axx.plot(xx, d.num(g + key + "/a") * xx ** b, "-", color=cp[j - 1], lw=0.8)
            if ok.any():
                positive.add(id(axx))
            axx.plot(rr[ok], y[ok], "o", color=cp[j - 1], ms=4, label=l2)
        hb_panel(ax[1, 2], d, g + "sss/", cp[j - 1], lab)
    for axx, yl, t in ((ax[0, 1], "D⁻¹ (s/µm²)", "(b) D⁻¹ vs γ̇ (power law, all rates)"),
                       (ax[0, 2], "η = σ_SS/γ̇ (Pa s)", "(c) η vs γ̇ (power law, 3 fastest)"),
                       (ax[1, 1], "τ_α (s)", "(e) τ_α vs γ̇ (power law, 3 fastest)")):
        axx.set_xlabel("γ̇ (s⁻¹)"); axx.set_ylabel(yl); axx.set_title(t)
        if id(axx) in positive:
            axx.set_xscale("log"); axx.set_yscale("log"); axx.legend(fontsize=6)
        else:  # e.g. τ_α beyond the measured window at every rate (a glass)
            axx.text(0.5, 0.5, "no finite value\n(beyond the measured window)", ha="center", va="center",
                     transform=axx.transAxes)
    ax[1, 2].set_ylabel("σ_SS (Pa)"); ax[1, 2].set_title("(f) σ_SS with HB n = 0.4; inset collapse"); ax[1, 2].legend(fontsize=6)
    ins = ax[1, 2].inset_axes([0.6, 0.1, 0.37, 0.37])
    collapse_panel(ins, d, [f"phi/{j}/sss/" for j in range(1, nphi + 1)], cp, [""] * nphi)
    ins.tick_params(labelsize=6)
    if ins.get_legend():
        ins.get_legend().remove()
    ins.xaxis.label.set_size(7); ins.yaxis.label.set_size(7)
    save(fig, out, "appendix_steady.png", d.mode)

    # viscosity distributions
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.4))
    kmid = min(3, nr)
    for j in range(1, nphi + 1):
        g = f"phi/{j}/rate/{kmid}/eta_hist/"
        x, p = d.arr(g + "x"), d.arr(g + "p")
        ax[0].plot(x, p, "o", ms=3, color=cp[j - 1], label=f"φ = {phis[j - 1]:.2f}")
        if d.has(g + "sd"):
            xx = np.linspace(x.min(), x.max(), 200)
            A, mu, sd = d.num(g + "A"), d.num(g + "mean"), d.num(g + "sd")
            ax[0].plot(xx, A * np.exp(-(xx - mu) ** 2 / (2 * sd * sd)), "-", color=cp[j - 1], lw=1)
    ax[0].set_xlabel("η (Pa s)"); ax[0].set_ylabel("P(η)")
    ax[0].set_title(f"(a) P(η) over φ, γ̇ = {sci(d.num(f'phi/1/rate/{kmid}/rate'))} s⁻¹"); ax[0].legend(fontsize=7)
    for k in range(1, nr + 1):
        g = f"phi/{j77}/rate/{k}/eta_hist/"
        x, p = d.arr(g + "x"), d.arr(g + "p")
        em = np.mean(d.arr(f"phi/{j77}/rate/{k}/eta_samples"))
        ax[1].plot(x - em, p, "o", ms=3, color=cr[k - 1], label=f"γ̇ = {sci(d.num(f'phi/{j77}/rate/{k}/rate'))}")
        if d.has(g + "sd"):
            xx = np.linspace(x.min(), x.max(), 200)
            A, mu, sd = d.num(g + "A"), d.num(g + "mean"), d.num(g + "sd")
            ax[1].plot(xx - em, A * np.exp(-(xx - mu) ** 2 / (2 * sd * sd)), "-", color=cr[k - 1], lw=1)
    ax[1].set_xlabel("η − ⟨η⟩ (Pa s)"); ax[1].set_ylabel("P(η − ⟨η⟩)")
    ax[1].set_yscale("log"); ax[1].set_title(f"(b) P(η − ⟨η⟩) over γ̇, φ = {phis[j77 - 1]:.2f}"); ax[1].legend(fontsize=7)
    save(fig, out, "appendix_viscosity.png", d.mode)


def abp(d, out):
    fig, ax = plt.subplots(2, 3, figsize=(15, 8.5))
    nv, nd = int(d.num("nv0", 0)), int(d.num("nDr", 0))
    cv, cd = colours(nv, "viridis"), colours(nd, "coolwarm")

    def rate_index(base, target):
        nk = d.count(base + "/rate")
        rates = [d.num(f"{base}/rate/{k}/rate") for k in range(1, nk + 1)]
        return int(np.argmin([abs(np.log(r / target)) for r in rates])) + 1, rates

    for j in range(1, nv + 1):
        k5, rates = rate_index(f"v0/{j}", 5e-5)
        g = f"v0/{j}/rate/{k5}"
        ax[0, 0].plot(d.arr(g + "/strain"), d.arr(g + "/stress"), color=cv[j - 1], lw=1, label=f"v0 = {d.num(f'v0/{j}/value'):g} µm/s")
        hb_panel(ax[0, 2], d, f"v0/{j}/", cv[j - 1], f"v0 = {d.num(f'v0/{j}/value'):g}")
    ax[0, 0].set_title("(a) ⟨σ⟩(γ) over v0, D_r = 10⁻³ s⁻¹, γ̇ ≈ 5×10⁻⁵ s⁻¹")
    ax[0, 0].set_xlabel("strain γ"); ax[0, 0].set_ylabel("−σxy (Pa)"); ax[0, 0].legend(fontsize=6)
    if nv:
        nk = d.count("v0/1/rate")
        cr = colours(nk, "plasma")
        curves_panel(ax[0, 1], d, "v0/1/rate", nk, cr, lambda k: f"γ̇ = {sci(d.num(f'v0/1/rate/{k}/rate'))}")
        ax[0, 1].set_title(f"(b) ⟨σ⟩(γ) over γ̇, v0 = {d.num('v0/1/value'):g} µm/s")
    ax[0, 2].set_ylabel("σ_P (Pa)"); ax[0, 2].set_title("(c) σ_P(v0, γ̇), HB n = 0.4"); ax[0, 2].legend(fontsize=6)
    collapse_panel(ax[1, 0], d, [f"v0/{j}/" for j in range(1, nv + 1)], cv, [f"v0 = {d.num(f'v0/{j}/value'):g}" for j in range(1, nv + 1)])
    ax[1, 0].set_title("(d) collapse over v0")
    for j in range(1, nd + 1):
        k5, _ = rate_index(f"Dr/{j}", 5e-5)
        g = f"Dr/{j}/rate/{k5}"
        ax[1, 1].plot(d.arr(g + "/strain"), d.arr(g + "/stress"), color=cd[j - 1], lw=1, label=f"D_r = {sci(d.num(f'Dr/{j}/value'))} s⁻¹")
        hb_panel(ax[1, 2], d, f"Dr/{j}/", cd[j - 1], f"D_r = {sci(d.num(f'Dr/{j}/value'))}")
    ax[1, 1].set_title("(e) ⟨σ⟩(γ) over D_r, v0 = 10⁻³ µm/s, γ̇ ≈ 5×10⁻⁵")
    ax[1, 1].set_xlabel("strain γ"); ax[1, 1].set_ylabel("−σxy (Pa)"); ax[1, 1].legend(fontsize=6)
    ax[1, 2].set_ylabel("σ_P (Pa)"); ax[1, 2].set_title("(f) σ_P(D_r, γ̇)"); ax[1, 2].legend(fontsize=6)
    save(fig, out, "appendix_abp.png", d.mode)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("files", nargs="+")
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    for path in a.files:
        out = a.out or os.path.dirname(os.path.abspath(path))
        os.makedirs(out, exist_ok=True)
        d = Data(path)
        part = (d.param("results") or os.path.basename(path)).replace("appendix_", "").replace(".h5", "")
        {"sizes": lambda: sizes(d, out), "noshear": lambda: noshear(d, out), "poly": lambda: poly(d, out),
         "steady": lambda: steady(d, out, path), "abp": lambda: abp(d, out),
         # the slow steady rates (issue 20) are numbers in appendix_steady_slow.h5/.json, no figure
         "steady_slow": lambda: print("appendix_steady_slow: no figure (see its .json)")}[part]()


if __name__ == "__main__":
    main()
