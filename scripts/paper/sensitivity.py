#!/usr/bin/env python3
"""The sensitivity table (scripts/paper/sensitivity.sh): headline numbers of the paper
scripts' JSON summaries in OUT/r<R>/ for each mean radius R, as a markdown table.

    /usr/bin/python3 scripts/paper/sensitivity.py OUT
"""
import glob
import json
import math
import os
import sys


def load(d, name):
    p = os.path.join(d, name + ".json")
    if not os.path.exists(p):
        return None
    with open(p) as f:
        return json.load(f)


def pm(v, e, p=3):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "–"
    if e is None or (isinstance(e, float) and math.isnan(e)):
        return f"{v:.{p}g}"
    return f"{v:.{p}g} ± {e:.2g}"


def get(d, *path):
    for k in path:
        if d is None:
            return None
        if isinstance(k, int):
            d = d[k] if isinstance(d, list) and len(d) > k else None
        else:
            d = d.get(k) if isinstance(d, dict) else None
    return d


def row_phi(y, phi=0.77):
    for r in (y or {}).get("sigma_p", []):
        if abs(r.get("phi", 0) - phi) < 1e-6:
            return r
    return None


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "out/sensitivity"
    dirs = sorted(glob.glob(os.path.join(out, "r*")), key=lambda p: float(os.path.basename(p)[1:]))
    cols = [float(os.path.basename(d)[1:]) for d in dirs]
    rows = []

    def add(label, f):
        rows.append((label, [f(d) for d in dirs]))

    def y(d):
        return load(d, "yielding")

    add("HB n free, φ = 0.77 (3 rates, dof 0)", lambda d: pm(get(row_phi(y(d)), "hb_free", "n"),
                                                           get(row_phi(y(d)), "hb_free", "se", "n")))
    add("σ_P⁰ (Pa), HB n = 0.4, φ = 0.77", lambda d: pm(get(row_phi(y(d)), "hb_n04", "sigma0"),
                                                      get(row_phi(y(d)), "hb_n04", "se", "sigma0")))
    add("σ_P⁰ (Pa), HB n = 0.4, φ = 0.72", lambda d: pm(get(row_phi(y(d), 0.72), "hb_n04", "sigma0"),
                                                      get(row_phi(y(d), 0.72), "hb_n04", "se", "sigma0")))

    def beta(d):
        br = get(y(d), "E", "by_rate", 0)
        ph = get(br, "phis", 0)
        return pm(get(ph, "power_free", "beta"), get(ph, "power_free", "se", "beta"))

    add("β of σ_P = a E^β (γ̇ = 1e-4, E = 0.5–2 E0)", beta)

    def alpha_ref(d):
        f = load(d, "forms")
        return pm(get(f, "reference", "xna", "alpha"), get(f, "reference", "xna", "alpha_se"))

    add("α of P(x_NA), reference scene (γ̇ = 1e-5, Δt = 100 s)", alpha_ref)

    def alpha_range(d):
        f = load(d, "forms")
        r = get(f, "alpha_range")
        return "–" if not r else f"{r[0]:.2f} … {r[1]:.2f}"

    add("α over all series of forms.lua", alpha_range)

    def kappa(key):
        def f(d):
            a = load(d, "appendix_steady")
            ph = get(a, "phi")
            if not ph:
                return "–"
            r = ph[-1]
            return pm(get(r, key, "beta"), get(r, key, "beta_se"))
        return f

    add("steady: exponent of D⁻¹(γ̇), φ = 0.77", kappa("pl_Dinv"))
    add("steady: exponent of η(γ̇), φ = 0.77", kappa("pl_eta"))

    def trend(name, key, field, scale=1.0):
        def f(d):
            j = load(d, name)
            v, e = get(j, key, field), get(j, key, field + "_se")
            if v is None:
                return "–"
            return pm(v * scale, None if e is None else e * scale)
        return f

    add("N_p: dσ_P/dN_p (10⁻³ Pa per cell)", trend("random_subset", "trend_np", "dsigma_p", 1e3))
    add("N_p: d⟨D²min⟩/dN_p (10⁻³ µm² per cell)", trend("random_subset", "trend_np", "dd2min", 1e3))
    add("N_p: d peak/dN_p (10⁻³ µm⁻² per cell)", trend("random_subset", "trend_np", "dpeak", 1e3))
    add("R_s: dσ_P/dR_s (10⁻³ Pa/µm)", trend("stiff_sphere", "trend_rs", "dsigma_p", 1e3))
    add("R_s: d⟨D²min⟩/dR_s (10⁻³ µm)", trend("stiff_sphere", "trend_rs", "dd2min", 1e3))
    add("R_s: d peak/dR_s (10⁻³ µm⁻³)", trend("stiff_sphere", "trend_rs", "dpeak", 1e3))

    print("| quantity | " + " | ".join(f"R̄ = {c:g} µm" for c in cols) + " |")
    print("|---|" + "---|" * len(cols))
    for label, vals in rows:
        print(f"| {label} | " + " | ".join(vals) + " |")


if __name__ == "__main__":
    main()
