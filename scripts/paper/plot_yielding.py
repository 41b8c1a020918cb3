#!/usr/bin/python3
"""plot_yielding — figures of scripts/paper/yielding.lua (paper Fig. YieldingTrans a–j).

usage: plot_yielding.py OUT/yielding.h5 [--out DIR]
writes yielding_abc.png (stress–strain, σ_P(φ, γ̇) with HB fits, HB collapse),
yielding_def.png (σ_P linear in φ, P and Q, second collapse), yielding_gh.png (µ),
yielding_ij.png (E, a·E^β).
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import numpy as np  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
from plot_common import Data, args, colours, save, sci  # noqa: E402


def main():
    a = args(__doc__)
    d = Data(a.h5)
    nphi = int(d.num("nphi", 0))
    phis = [d.num(f"phi/{j}/phi") for j in range(1, nphi + 1)]
    j77 = int(np.argmin([abs(p - 0.77) for p in phis])) + 1 if phis else None

    # ---------------------------------------------------------------- a, b, c
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.4))
    if j77:
        nk = d.count(f"phi/{j77}/rate")
        cs = colours(nk, "plasma")
        for k in range(1, nk + 1):
            g = f"phi/{j77}/rate/{k}"
            s, m, se = d.arr(g + "/strain"), d.arr(g + "/stress"), d.arr(g + "/sem")
            rate = d.num(g + "/rate")
            ax[0].plot(s, m, color=cs[k - 1], lw=1, label=f"γ̇ = {sci(rate)} s⁻¹")
            if len(se) == len(s):
                ax[0].fill_between(s, m - se, m + se, color=cs[k - 1], alpha=0.2, lw=0)
            ax[0].plot([d.num(g + "/strain_p")], [d.num(g + "/sigma_p")], "o", color=cs[k - 1], ms=4)
        ax[0].set_title(f"(a) ⟨σ⟩(γ), φ = {phis[j77 - 1]:.2f}")
    ax[0].set_xlabel("strain γ")
    ax[0].set_ylabel("shear stress −σxy (Pa)")
    ax[0].legend(fontsize=7)

    cs = colours(nphi)
    ins = ax[1].inset_axes([0.62, 0.1, 0.35, 0.35])
    s0x, s0y, s0e = [], [], []
    for j in range(1, nphi + 1):
        g = f"phi/{j}/"
        r, sp, se = d.arr(g + "rates"), d.arr(g + "sigma_p"), d.arr(g + "sigma_p_se")
        ax[1].errorbar(r, sp, yerr=se, fmt="o", color=cs[j - 1], ms=4, capsize=2, label=f"φ = {phis[j - 1]:.2f}")
        xx = np.logspace(np.log10(r.min()) - 0.3, np.log10(r.max()) + 0.3, 100)
        if d.has(g + "hb04/sigma0"):
            s0, K = d.num(g + "hb04/sigma0"), d.num(g + "hb04/K")
            ax[1].plot(xx, s0 + K * xx ** 0.4, "-", color=cs[j - 1], lw=1)
            s0x.append(phis[j - 1]); s0y.append(s0); s0e.append(d.num(g + "hb04/sigma0_se", 0))
        if d.has(g + "hbfree/n"):
            s0f, Kf, nf = d.num(g + "hbfree/sigma0"), d.num(g + "hbfree/K"), d.num(g + "hbfree/n")
            ax[1].plot(xx, s0f + Kf * xx ** nf, ":", color=cs[j - 1], lw=1)
    ax[1].set_xscale("log")
    ax[1].set_xlabel("γ̇ (s⁻¹)")
    ax[1].set_ylabel("σ_P (Pa)")
    ax[1].set_title("(b) σ_P(φ, γ̇); HB n = 0.4 (—), n free (···)")
    ax[1].legend(fontsize=6, loc="upper left")
    if s0x:
        ins.errorbar(s0x, s0y, yerr=s0e, fmt="o", ms=3, color="k")
        if d.has("sigma0_line/a"):
            xx = np.linspace(min(s0x), max(s0x), 10)
            ins.plot(xx, d.num("sigma0_line/a") + d.num("sigma0_line/b") * xx, "r-", lw=1)
        ins.set_xlabel("φ", fontsize=7)
        ins.set_ylabel("σ_P⁰ (Pa)", fontsize=7)
        ins.tick_params(labelsize=6)

    ax[1].set_yscale("log")
    ax[1].set_ylim(bottom=5e-3)
    # (c) the HB collapse: σ_P/σ0 against τ_c γ̇ needs σ0 > 0; the same relation written as
    # (σ_P − σ0)/K = γ̇^0.4 is defined for any σ0 and is what is shown when no σ0 > 0
    pos0 = [j for j in range(1, nphi + 1) if d.has(f"phi/{j}/hb04/tau_c") and d.num(f"phi/{j}/hb04/sigma0") > 0]
    xs_all = []
    if pos0:
        for j in pos0:
            g = f"phi/{j}/"
            s0, tc = d.num(g + "hb04/sigma0"), d.num(g + "hb04/tau_c")
            r, sp = d.arr(g + "rates"), d.arr(g + "sigma_p")
            x = tc * r
            xs_all += list(x)
            ax[2].plot(x, sp / s0, "o", color=cs[j - 1], ms=4, label=f"φ = {phis[j - 1]:.2f}")
        xx = np.logspace(np.log10(min(xs_all)) - 0.3, np.log10(max(xs_all)) + 0.3, 100)
        ax[2].plot(xx, 1 + xx ** 0.4, "k-", lw=1, label="1 + x^0.4")
        ax[2].set_xlabel("τ_c γ̇"); ax[2].set_ylabel("σ_P / σ_P⁰")
        ax[2].set_title("(c) HB collapse (φ with σ_P⁰ > 0)")
    else:
        for j in range(1, nphi + 1):
            g = f"phi/{j}/"
            if not d.has(g + "hb04/K"):
                continue
            s0, K = d.num(g + "hb04/sigma0"), d.num(g + "hb04/K")
            r, sp = d.arr(g + "rates"), d.arr(g + "sigma_p")
            xs_all += list(r)
            ax[2].plot(r, (sp - s0) / K, "o", color=cs[j - 1], ms=4, label=f"φ = {phis[j - 1]:.2f}")
        if xs_all:
            xx = np.logspace(np.log10(min(xs_all)) - 0.3, np.log10(max(xs_all)) + 0.3, 100)
            ax[2].plot(xx, xx ** 0.4, "k-", lw=1, label="γ̇^0.4")
        ax[2].set_xlabel("γ̇ (s⁻¹)"); ax[2].set_ylabel("(σ_P − σ_P⁰)/K")
        ax[2].set_title("(c) HB collapse as (σ_P − σ_P⁰)/K = γ̇^0.4\n(σ_P⁰ < 0 at every φ: τ_c undefined)", fontsize=9)
    ax[2].set_xscale("log"); ax[2].set_yscale("log")
    ax[2].legend(fontsize=6)
    save(fig, a.out, "yielding_abc.png", d.mode)

    # ---------------------------------------------------------------- d, e, f
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.4))
    if d.has("linear_phi/rate"):
        rr, P, Q = d.arr("linear_phi/rate"), d.arr("linear_phi/P"), d.arr("linear_phi/Q")
        Pse, Qse = d.arr("linear_phi/P_se"), d.arr("linear_phi/Q_se")
        cr = colours(len(rr), "plasma")
        ph = np.array(phis)
        for k, rate in enumerate(rr):
            sp = np.array([d.arr(f"phi/{j}/sigma_p")[k] for j in range(1, nphi + 1)])
            se = np.array([d.arr(f"phi/{j}/sigma_p_se")[k] for j in range(1, nphi + 1)])
            ax[0].errorbar(ph, sp, yerr=se, fmt="o", color=cr[k], ms=4, capsize=2, label=f"γ̇ = {sci(rate)}")
            xx = np.linspace(ph.min(), ph.max(), 10)
            ax[0].plot(xx, P[k] + Q[k] * xx, "-", color=cr[k], lw=1)
            ax[2].plot(ph, (sp - P[k]) / Q[k], "o", color=cr[k], ms=4, label=f"γ̇ = {sci(rate)}")
        ax[1].errorbar(rr, P, yerr=Pse, fmt="o-", color="C0", ms=4, capsize=2)
        ax[1].set_xscale("log")
        ins = ax[1].inset_axes([0.55, 0.55, 0.4, 0.4])
        ins.errorbar(rr, Q, yerr=Qse, fmt="s-", color="C3", ms=3, capsize=2)
        ins.set_xscale("log")
        ins.set_ylabel("Q(γ̇) (Pa)", fontsize=7)
        ins.tick_params(labelsize=6)
        xx = np.linspace(ph.min(), ph.max(), 10)
        ax[2].plot(xx, xx, "k-", lw=1, label="f(x) = x")
    ax[0].set_xlabel("φ"); ax[0].set_ylabel("σ_P (Pa)"); ax[0].set_title("(d) σ_P = P(γ̇) + φ Q(γ̇)")
    ax[0].legend(fontsize=6)
    ax[1].set_xlabel("γ̇ (s⁻¹)"); ax[1].set_ylabel("P(γ̇) (Pa)"); ax[1].set_title("(e) P(γ̇); inset Q(γ̇)")
    ax[2].set_xlabel("φ"); ax[2].set_ylabel("(σ_P − P)/Q"); ax[2].set_title("(f) collapse")
    ax[2].legend(fontsize=6)
    save(fig, a.out, "yielding_def.png", d.mode)

    # ---------------------------------------------------------------- g, h
    nhb = int(d.num("nhbmu", 0))
    fig, ax = plt.subplots(1, 3 if nhb else 2, figsize=(15 if nhb else 10, 4.2))
    nmu = int(d.num("nmu", 0))
    cm = colours(nmu, "coolwarm")
    mus, sps, ses = [], [], []
    for j in range(1, nmu + 1):
        g = f"mu/{j}"
        mu = d.num(g + "/mu")
        s, m = d.arr(g + "/strain"), d.arr(g + "/stress")
        ax[0].plot(s, m, color=cm[j - 1], lw=1, label=f"µ = {mu:g} µm/√s")
        mus.append(mu); sps.append(d.num(g + "/sigma_p")); ses.append(d.num(g + "/sigma_p_se", 0))
    ax[0].set_xlabel("strain γ"); ax[0].set_ylabel("−σxy (Pa)"); ax[0].set_title("(g) ⟨σ⟩(γ) over µ, γ̇ = 8×10⁻⁵ s⁻¹")
    ax[0].legend(fontsize=7)
    ax[1].errorbar(mus, sps, yerr=ses, fmt="o-", ms=4, capsize=2)
    ax[1].set_xlabel("µ (µm/√s)"); ax[1].set_ylabel("σ_P (Pa)"); ax[1].set_title("(h) σ_P(µ)")
    if nhb:
        ch = ["C0", "C2", "C3", "C4", "C5", "C6"][:nhb + 1]
        groups = [(f"hbmu/{j}/", d.num(f"hbmu/{j}/mu")) for j in range(1, nhb + 1)]
        if j77:
            groups.append((f"phi/{j77}/", 0.045))
        for q, (g, mu) in enumerate(groups):
            r, sp, se = d.arr(g + "rates"), d.arr(g + "sigma_p"), d.arr(g + "sigma_p_se")
            r, sp, se = r[:len(se)], sp[:len(se)], se
            lab = f"µ = {mu:g}"
            if d.has(g + "hb04/sigma0"):
                lab += f", σ0(n=0.4) = {d.num(g + 'hb04/sigma0'):.2f} Pa"
            ax[2].errorbar(r, sp, yerr=se, fmt="o", color=ch[q], ms=4, capsize=2, label=lab)
            xx = np.logspace(np.log10(r.min()) - 0.2, np.log10(r.max()) + 0.2, 100)
            if d.has(g + "hb04/sigma0"):
                ax[2].plot(xx, d.num(g + "hb04/sigma0") + d.num(g + "hb04/K") * xx ** 0.4, "-", color=ch[q], lw=1)
            if d.has(g + "hbfree/n"):
                ax[2].plot(xx, d.num(g + "hbfree/sigma0") + d.num(g + "hbfree/K") * xx ** d.num(g + "hbfree/n"), ":",
                           color=ch[q], lw=1)
        ax[2].set_xscale("log"); ax[2].set_yscale("log"); ax[2].set_ylim(bottom=5e-3)
        ax[2].set_xlabel("γ̇ (s⁻¹)"); ax[2].set_ylabel("σ_P (Pa)")
        ax[2].set_title("(not in the paper) σ_P(γ̇) at φ = 0.77 over µ; HB n = 0.4 (—), free (···)", fontsize=8)
        ax[2].legend(fontsize=6)
    save(fig, a.out, "yielding_gh.png", d.mode)

    # ---------------------------------------------------------------- i, j
    nEr = int(d.num("nErate", 0))
    nEp, nE = int(d.num("nEphi", 0)), int(d.num("nE", 0))
    fig, ax = plt.subplots(1, 1 + max(nEr, 1), figsize=(5.2 * (1 + max(nEr, 1)), 4.2))
    ce = colours(nE, "viridis")
    cp = colours(nEp, "plasma")
    for k in range(1, nEr + 1):
        rate = d.num(f"E/{k}/rate")
        axj = ax[k]
        ins = axj.inset_axes([0.12, 0.55, 0.33, 0.38])
        for jp in range(1, nEp + 1):
            g = f"E/{k}/{jp}/"
            phi = d.num(g + "phi")
            if k == 1 and jp == nEp:
                for je in range(1, nE + 1):
                    gg = f"E/{k}/{jp}/{je}"
                    ax[0].plot(d.arr(gg + "/strain"), d.arr(gg + "/stress"), color=ce[je - 1], lw=1,
                               label=f"E = {d.num(gg + '/E') / 1e-3:g} E0")
                ax[0].set_title(f"(i) ⟨σ⟩(γ) over E, φ = {phi:.2f}, γ̇ = {sci(rate)} s⁻¹")
            E, sp, se = d.arr(g + "E"), d.arr(g + "sigma_p"), d.arr(g + "sigma_p_se")
            lab = f"φ = {phi:.2f}"
            if d.has(g + "fit_free/beta"):
                lab += f", β = {d.num(g + 'fit_free/beta'):.2f}±{d.num(g + 'fit_free/beta_se'):.2f}"
            axj.errorbar(E / 1e-3, sp, yerr=se, fmt="o", color=cp[jp - 1], ms=4, capsize=2, label=lab)
            xx = np.logspace(np.log10(E.min()), np.log10(E.max()), 50)
            if d.has(g + "fit_075/a"):
                a75 = d.num(g + "fit_075/a")
                axj.plot(xx / 1e-3, a75 * xx ** 0.75, "-", color=cp[jp - 1], lw=1)
                ins.plot(E ** 0.75, sp / a75, "o", color=cp[jp - 1], ms=3)
            if d.has(g + "fit_free/a"):
                axj.plot(xx / 1e-3, d.num(g + "fit_free/a") * xx ** d.num(g + "fit_free/beta"), ":", color=cp[jp - 1], lw=1)
        axj.set_xscale("log"); axj.set_yscale("log")
        axj.set_xlabel("E / E0 (E0 = 10⁻³ MPa)"); axj.set_ylabel("σ_P (Pa)")
        axj.set_title(f"({'j' if k == 1 else 'j′'}) σ_P(E), γ̇ = {sci(rate)}: a E^(3/4) (—), β free (···)", fontsize=9)
        axj.legend(fontsize=6, loc="lower right")
        e75 = np.linspace(0, ins.get_xlim()[1], 10)
        ins.plot(e75, e75, "k-", lw=0.8)
        ins.set_xlabel("E^(3/4)", fontsize=7); ins.set_ylabel("σ_P/a", fontsize=7); ins.tick_params(labelsize=5)
    ax[0].set_xlabel("strain γ"); ax[0].set_ylabel("−σxy (Pa)")
    ax[0].legend(fontsize=7)
    save(fig, a.out, "yielding_ij.png", d.mode)


if __name__ == "__main__":
    main()
