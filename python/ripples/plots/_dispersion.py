"""The dispersion relation of the ripple instability (Duran, Claudin & Andreotti 2014, Fig. 3) from
one or more `ripples dispersion` folders, one a wind (docs/ripples.md)."""
import math
import os

import numpy as np

from ..results import dispersion as read_dispersion
from ..results import dispersion_folders, growth_and_split, read_toml, sine_bed_runs, wind_label
from .figures import Figures, NoData, as_folder
from .style import WIND_COLOURS as COLOURS
from .style import layout, subplots


def parts(p, key):
    """The (fit, roughness floor) parts of a point's error in dispersion.toml (`ripples dispersion`
    writes them beside it; each adds in quadrature to the error), or (error, nan) for a file from
    before 2026-12-20 (refit it with `ripples dispersion ... --fit-only`)."""
    e = p.get(key, [math.nan, math.nan])[1]
    return tuple(p.get(key + "_parts", [e, math.nan]))


def load(folder):
    """A dispersion folder's dispersion.toml with its finished sine-bed runs (d["runs"], by k) and
    its wind's label (d["label"])."""
    path = as_folder(folder)
    d = read_dispersion(path)
    runs = []
    # the folder's own runs and those of the folders its fit took with --with (paths relative to it)
    for run in sine_bed_runs(dispersion_folders(path, d)):
        if not os.path.exists(os.path.join(run, "summary.toml")):
            continue
        c = read_toml(os.path.join(run, "config.toml"))
        g, split = growth_and_split(run)
        m, w = c["bed"]["wavenumber_mode"], c["wind"]
        runs.append({"k": 2 * math.pi * m / c["domain"]["lx"], "split": split, "u_star": w["u_star"], "sigma": g[0],
                     "u_th": w["u_threshold"], "ratio": w.get("u_star_over_threshold", 0.0), "wind": w})
    if not runs:
        raise NoData(f"{path}: no finished runs")
    runs.sort(key=lambda r: r["k"])  # the folders are numbered in --modes order, the lines go by k
    d["runs"] = runs
    # the forcing as u_*/u_th (given so, wind.u_star is then 0 in the configuration), else u_*
    d["label"] = wind_label(runs[0]["wind"], u_star_format=".3g")
    return d


def _finish(figs, name, fig, ax, ylabel, title):
    """Axes against k from 0 with the zero line, then the figure into figs."""
    ax.axhline(0, color="0.5", lw=0.8)
    ax.set_xlabel("k d")
    ax.set_ylabel(ylabel)
    ax.set_xlim(left=0)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
    figs.add(name, layout(fig), note="wrote {path}", dpi=150)


def dispersion(*folders):
    """Fig. 3 from one or more dispersion folders (paths or Studies, one a wind):
    "fig3a_dispersion.png", sigma(k) of every mode with its errors, the fit sigma = a phi_b k -
    b q_s k^2, the most unstable k*, the other form sigma = A k^2 - B k^4 and, for a folder made
    with --flat-bed, the k that emerged from a flat bed; "fig3b_contributions.png", the growth rate
    split into reptation and saltation against k. numbers["dispersion"]: the folders' data."""
    if not folders:
        raise ValueError("dispersion: give at least one dispersion folder")
    data = [load(p) for p in folders]
    figs = Figures()
    figs.numbers["dispersion"] = data

    fig, ax = subplots(figsize=(10, 4.6))
    lo, hi = 0.0, 0.0  # the points' range, to which the axes are scaled (the lines may leave it)
    for d, col in zip(data, COLOURS):
        k = np.array([p["k"] for p in d["point"]])
        s = np.array([p["sigma"][0] for p in d["point"]])
        e = np.array([p["sigma"][1] for p in d["point"]])
        fit = np.array([parts(p, "sigma")[0] for p in d["point"]])
        lo, hi = min(lo, float(np.min(s - e))), max(hi, float(np.max(s + e)))
        ax.errorbar(k, s, e, fmt="none", color=col, alpha=0.25, lw=7,
                    label="± all told: the fits' and the beds' roughness floor" if col == COLOURS[0] else None)
        ax.errorbar(k, s, fit, fmt="o", color=col, capsize=3, label=f"{d['label']} (± the fits' own)")
        if any(p.get("realisations", 1) > 1 for p in d["point"]):  # each bed's own growth rate
            beds = d.get("run", d["runs"])  # dispersion.toml's [[run]] (since 2026-12-20), else the runs' summaries
            ax.plot([r["k"] for r in beds], [r["sigma"][0] if isinstance(r["sigma"], list) else r["sigma"] for r in beds],
                    "x", color=col, ms=5, alpha=0.6, label="each bed (the point: their mean)")
        pb, q = d["erosion_rate"][0], d["q_s"][0]
        kk = np.linspace(0, 1.1 * k.max(), 200)
        sc = d.get("error_scale", 1.0)
        ax.plot(kk, d["a"][0] * pb * kk - d["b"][0] * q * kk ** 2, "-", color=col, lw=1,
                label=f"a = {d['a'][0]:.2g} ± {d['a'][1] * sc:.1g}, b = {d['b'][0]:.2g} ± {d['b'][1] * sc:.1g}"
                + (f" (errors × sqrt(χ²/dof) = {sc:.2g})" if sc > 1 else ""))
        figs.say(f"{d['label']}: phi_b = {pb:.4g} ± {d['erosion_rate'][1]:.2g}, q_s = {q:.4g} ± {d['q_s'][1]:.2g}, "
                 f"a = {d['a'][0]:.3g} ± {d['a'][1]:.2g}, b = {d['b'][0]:.3g} ± {d['b'][1]:.2g}, "
                 f"chi2 = {d['chi2']:.3g} for {d['dof']} dof")
        if "k2_k4" in d:  # the other form (`ripples dispersion` since 2026-12-20)
            o = d["k2_k4"]
            A, B = o["A"][0], o["B"][0]
            ax.plot(kk, A * kk ** 2 - B * kk ** 4, ":", color=col, lw=1,
                    label=f"σ = A k² − B k⁴ (χ² = {o['chi2']:.3g} for {o['dof']}; the paper's form: {d['chi2']:.3g})")
            figs.say(f"  the other form, sigma = A k^2 - B k^4 (the destabilising term of order k^2, as in the models "
                     f"before the paper): A = {A:.3g} ± {o['A'][1]:.2g}, B = {B:.3g} ± {o['B'][1]:.2g}, chi2 = "
                     f"{o['chi2']:.3g} for {o['dof']} dof, most unstable {o['lambda_max'][0]:.0f} ± {o['lambda_max'][1]:.0f} d"
                     + ("" if o["has_maximum"] else " (no maximum)"))
        for kp, sp, ep, p in zip(k, s, e, d["point"]):
            c = p.get("speed", [math.nan, math.nan])
            (gf, gr), (cf, cr) = parts(p, "sigma"), parts(p, "speed")
            figs.say(f"  k = {kp:.5f} (lambda = {2 * math.pi / kp:.1f} d): sigma = {sp:.3e} ± {ep:.1e} (fit ± {gf:.1e}, "
                     f"roughness floor ± {gr:.1e}; pull {p.get('pull', math.nan):+.2g}), c = {c[0]:.3e} ± {c[1]:.1e} "
                     f"(fit ± {cf:.1e}, floor ± {cr:.1e})")
        if d.get("has_maximum", True):
            ks, eks = d["k_max"]
            ax.axvspan(ks - eks, ks + eks, color=col, alpha=0.12, lw=0)
            ax.axvline(ks, color=col, ls="--", lw=1)
            figs.say(f"  most unstable: k* = {ks:.4f} ± {eks:.4f} (lambda* = {d['lambda_max'][0]:.1f} "
                     f"± {d['lambda_max'][1]:.1f} d)")
        else:
            figs.say("  no most unstable wavelength: the fit has no maximum at k > 0")
        if "flat_bed" in d:
            fb = d["flat_bed"]
            kf = 2 * math.pi / fb["wavelength"]
            ax.axvline(kf, color=col, ls=":", lw=1.5)
            wlo, whi = fb["wavelength_range"]  # (not the axis' lo, hi)
            figs.say(f"  flat bed: mode {fb['mode']} emerged, lambda = {fb['wavelength']:.1f} d ({wlo:.1f} .. {whi:.1f}), "
                     f"amplitude {fb['amplitude']:.3g} d over t = {fb['time'][0]:.0f} .. {fb['time'][1]:.0f}")
    ax.set_ylim(lo - 0.08 * (hi - lo), hi + 0.08 * (hi - lo))
    _finish(figs, "fig3a_dispersion.png", fig, ax, "σ  [(g/d)^1/2]",
            "Dispersion relation: dashed k* of the fit, dotted the flat bed's pattern")

    fig, ax = subplots(figsize=(10, 4.6))
    for d, col in zip(data, COLOURS):
        rows = [(r["k"], r["split"]) for r in d["runs"] if "sigma_reptation" in r["split"]]
        if not rows:
            continue
        k = np.array([r[0] for r in rows])
        for key, fmt, name in [("sigma_reptation", "o-", "reptation"), ("sigma_saltation", "s--", "saltation")]:
            v = np.array([r[1][key][0] for r in rows])
            e = np.array([r[1][key][1] for r in rows])
            ax.errorbar(k, v, e, fmt=fmt, color=col, capsize=3, ms=4, lw=1, label=f"{name}, {d['label']}")
            figs.say(f"{d['label']} {name}: " + ", ".join(f"k {a:.4f}: {b:.2e} ± {c:.1e}" for a, b, c in zip(k, v, e)))
    _finish(figs, "fig3b_contributions.png", fig, ax, "contribution to σ  [(g/d)^1/2]",
            "Growth rate by population at the bed level (erosion − deposition on the mode)")
    return figs
