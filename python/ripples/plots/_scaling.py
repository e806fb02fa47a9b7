"""The ripples' scaling with the wind (Duran, Claudin & Andreotti 2014, Figs. 2 and S7) from one
`ripples dispersion` folder a wind (docs/ripples.md): what it takes from each folder and the fits
it prints are those of scripts/plot_wind_scaling.py's help."""
import math
import os

import numpy as np

from ..results import dispersion as read_dispersion
from ..results import read_toml, sine_bed_runs, wind_ratio
from .figures import Figures, NoData, as_folder
from .fits import weighted_line
from .style import BLUE, GREY, ORANGE, WIND_COLOURS, layout, subplots


def folder_wind_ratio(path):
    """u*/u_th of the folder's runs (all runs of a dispersion folder share the wind)."""
    for run in sine_bed_runs([path]):
        cfg = os.path.join(run, "config.toml")
        if os.path.isfile(cfg):
            ratio = wind_ratio(read_toml(cfg)["wind"])
            if ratio is not None:
                return ratio
    raise NoData(f"{path}: no run with a config.toml that gives u_* and u_th")


def load(folder):
    path = as_folder(folder)
    d = read_dispersion(path)
    pts = d.get("point", [])
    if len(pts) < 3:
        raise NoData(f"{path}/dispersion.toml: {len(pts)} points, at least 3 needed")
    k = np.array([p["k"] for p in pts])
    sig = np.array([p["sigma"][0] for p in pts])
    i = int(np.argmax(sig))
    order = np.sort(k)
    j = int(np.searchsorted(order, k[i]))
    # the discrete maximum's range: half-way (in k) to the neighbouring measured modes
    k_lo = 0.5 * (order[j - 1] + order[j]) if j > 0 else order[j] / 2
    k_hi = 0.5 * (order[j] + order[j + 1]) if j + 1 < len(order) else order[j] * 1.5
    q, qe = d["q_s"]
    phi, phie = d["erosion_rate"]
    r = {"dir": path, "ratio": folder_wind_ratio(path), "q_s": q, "q_s_err": qe, "phi_b": phi, "phi_b_err": phie,
         "L": q / phi, "L_err": q / phi * math.hypot(qe / q, phie / phi),
         "lam_mode": 2 * math.pi / k[i], "lam_mode_lo": 2 * math.pi / k_hi, "lam_mode_hi": 2 * math.pi / k_lo,
         "sigma_max": sig[i], "sigma_max_err": pts[i]["sigma"][1], "has_maximum": d["has_maximum"],
         "lam_fit": d["lambda_max"][0] if d["has_maximum"] else math.nan,
         "lam_fit_err": d["lambda_max_scaled_error"] if d["has_maximum"] else math.nan}
    o = d.get("k2_k4", {})  # the other form's most unstable wavelength (`ripples dispersion` since 2026-12-20)
    ok = o.get("has_maximum", False)
    r["lam_k4"], r["lam_k4_err"] = (o["lambda_max"][0], o["lambda_max"][1]) if ok else (math.nan, math.nan)
    if "speed" in pts[i]:
        r["c"], r["c_err"] = pts[i]["speed"]
    else:
        r["c"], r["c_err"] = math.nan, math.nan
    # Fig. S7 from every sine bed's mode: c lambda with lambda = 2 pi / k exact, its error that of c
    # (the fit's and the roughness floor's: speeds at the floor weigh little)
    r["s7"] = [(2 * math.pi / p["k"] * p["speed"][0], 2 * math.pi / p["k"] * p["speed"][1], 2 * math.pi / p["k"])
               for p in pts if "speed" in p]
    return r


def report(say, name, fit, xname):
    if fit is None:
        say(f"  {name}: too few points")
        return
    p0, p1, cov, chi2, dof, (e0, e1) = fit
    if cov[0, 0] == 0:
        say(f"  {name} = kappa {xname}: kappa = {p1:.4g} +- {e1:.2g}, chi2 = {chi2:.3g} for {dof} dof")
        return
    # the wind where the line crosses zero, -p0/p1, with its error from the covariance
    x0 = -p0 / p1
    g = np.array([-1 / p1, p0 / p1**2])
    ex0 = math.sqrt(max(g @ cov @ g, 0))
    say(f"  {name} = p0 + p1 {xname}: p1 = {p1:.4g} +- {e1:.2g}, p0 = {p0:.4g} +- {e0:.2g}, "
          f"zero at {xname} = {x0:.3g} +- {ex0:.2g}, chi2 = {chi2:.3g} for {dof} dof")


def draw_line(ax, fit, x, **kw):
    if fit is None:
        return
    xs = np.linspace(min(min(x), 1.0), max(x) * 1.05, 50)
    ax.plot(xs, fit.intercept + fit.slope * xs, **kw)


def second_axis(ax, x, rs, key, fit, ylabel, title):
    """The paper's yellow triangles: r[key] with its error and its line on a right-hand axis."""
    tw = ax.twinx()
    tw.errorbar(x, [r[key] for r in rs], yerr=[r[key + "_err"] for r in rs], fmt="^", color=ORANGE, capsize=3)
    draw_line(tw, fit, x, color=ORANGE, ls="--", lw=0.8)
    tw.set_ylabel(ylabel, color=ORANGE)
    tw.set_ylim(bottom=0)
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title(title, fontsize=9)


def wind_scaling(*folders):
    """Figs. 2 and S7 from one dispersion folder a wind (paths or Studies; the runs' configurations
    must give the threshold): "fig2_wind_scaling.png", (a) the wavelength and the transport length
    q_s/phi_b against u*/u_th, (b) the speed and the erosion rate; "figS7_c_lambda.png", c lambda
    against q_s for every mode. Its text: a table and the weighted straight-line fits.
    numbers["winds"]: the folders' values, by wind; numbers["fits"]: the fits against u*/u_th."""
    if not folders:
        raise ValueError("wind_scaling: give at least one dispersion folder")
    rs = sorted((load(p) for p in folders), key=lambda r: r["ratio"])
    figs = Figures()
    say = figs.say

    say("u*/u_th | q_s | phi_b | q_s/phi_b [d] | lambda* fit [d] | lambda of max sigma [d] | sigma max | c [sqrt(g d)]")
    for r in rs:
        fit = (f"{r['lam_fit']:.0f} +- {r['lam_fit_err']:.0f}" if r["has_maximum"] else "no maximum")
        say(f"{r['ratio']:g} | {r['q_s']:.4g} +- {r['q_s_err']:.2g} | {r['phi_b']:.4g} +- {r['phi_b_err']:.2g} | "
              f"{r['L']:.1f} +- {r['L_err']:.1f} | {fit} | {r['lam_mode']:.0f} ({r['lam_mode_lo']:.0f}-"
              f"{r['lam_mode_hi']:.0f}) | {r['sigma_max']:.3g} +- {r['sigma_max_err']:.2g} | "
              f"{r['c']:.3g} +- {r['c_err']:.2g}")
    x = [r["ratio"] for r in rs]
    lam_fit_pts = [(r["ratio"], r["lam_fit"], r["lam_fit_err"]) for r in rs if r["has_maximum"]]
    # the discrete maximum's error: the standard deviation of a uniform distribution over its range
    lam_mode_err = [(r["lam_mode_hi"] - r["lam_mode_lo"]) / math.sqrt(12) for r in rs]
    fits = {
        "lambda* (fit)": weighted_line(*zip(*lam_fit_pts)) if lam_fit_pts else None,
        "lambda (mode of max sigma)": weighted_line(x, [r["lam_mode"] for r in rs], lam_mode_err),
        "q_s/phi_b": weighted_line(x, [r["L"] for r in rs], [r["L_err"] for r in rs]),
        "c": weighted_line(x, [r["c"] for r in rs], [r["c_err"] for r in rs]),
        "phi_b": weighted_line(x, [r["phi_b"] for r in rs], [r["phi_b_err"] for r in rs]),
    }
    say("linear fits against u*/u_th (weighted):")
    for n, f in fits.items():
        report(say, n, f, "u*/u_th")
    # the paper's lambda ~ q_s/phi_b: lambda* = K q_s/phi_b through 0 (lambda*'s errors; q_s/phi_b's are
    # a few per cent beside them)
    lam_L = [(r["L"], r["lam_fit"], r["lam_fit_err"]) for r in rs if r["has_maximum"]]
    report(say, "lambda* (fit)", weighted_line(*zip(*lam_L), through_zero=True) if lam_L else None, "q_s/phi_b")
    # the same for the other form, sigma = A k^2 - B k^4 (dispersion.toml's [k2_k4])
    k4 = [(r["ratio"], r["L"], r["lam_k4"], r["lam_k4_err"]) for r in rs if math.isfinite(r["lam_k4"])]
    fits["lambda_max (A k^2 - B k^4)"] = weighted_line(*zip(*[(a, c, e) for a, _, c, e in k4])) if len(k4) > 1 else None
    report(say, "lambda_max (A k^2 - B k^4)", fits["lambda_max (A k^2 - B k^4)"], "u*/u_th")
    report(say, "lambda_max (A k^2 - B k^4)", weighted_line(*zip(*[(L, c, e) for _, L, c, e in k4]), through_zero=True)
           if k4 else None, "q_s/phi_b")
    say("Fig. S7 (every mode of every wind: c lambda, its error with the roughness floor):")
    for r in rs:
        say(f"  {r['ratio']:g} u_th, q_s = {r['q_s']:.3g}: " + ", ".join(
            f"{lam:.0f} d: {cl:.2f} +- {e:.2f}" for cl, e, lam in r["s7"]))
        report(say, f"    c lambda at {r['ratio']:g} u_th", weighted_line([r["q_s"]] * len(r["s7"]), [v[0] for v in r["s7"]],
                                                           [v[1] for v in r["s7"]], through_zero=True), "q_s")
    s7_q = [r["q_s"] for r in rs for _ in r["s7"]]
    s7_y = [v[0] for r in rs for v in r["s7"]]
    s7_e = [v[1] for r in rs for v in r["s7"]]
    s7 = weighted_line(s7_q, s7_y, s7_e, through_zero=True)
    report(say, "  all winds: c lambda", s7, "q_s")

    fig, (ax1, ax2) = subplots(1, 2, figsize=(10.5, 4))
    ax1.errorbar(x, [r["lam_mode"] for r in rs], yerr=[[r["lam_mode"] - r["lam_mode_lo"] for r in rs],
                 [r["lam_mode_hi"] - r["lam_mode"] for r in rs]], fmt="o", color=BLUE, capsize=3,
                 label="mode of largest sigma (range: to its neighbours)")
    if lam_fit_pts:
        xf, yf, ef = zip(*lam_fit_pts)
        ax1.errorbar(np.array(xf) + 0.05, yf, yerr=ef, fmt="s", mfc="none", color=BLUE, capsize=3,
                     label="lambda* of the fit (scaled errors)")
    if k4:
        ax1.errorbar(np.array([v[0] for v in k4]) - 0.05, [v[2] for v in k4], yerr=[v[3] for v in k4], fmt="v",
                     mfc="none", color=GREY, capsize=3, label="lambda_max of σ = A k² − B k⁴")
        draw_line(ax1, fits["lambda_max (A k^2 - B k^4)"], x, color=GREY, ls=":", lw=1.0)
    draw_line(ax1, fits["lambda (mode of max sigma)"], x, color=BLUE, ls="--", lw=0.8)
    draw_line(ax1, fits["lambda* (fit)"], x, color=BLUE, ls=":", lw=1.2)
    ax1.set_xlabel("u* / u_th")
    ax1.set_ylabel("lambda [d]", color=BLUE)
    ax1.set_xlim(left=0)
    ax1.set_ylim(bottom=0)
    second_axis(ax1, x, rs, "L", fits["q_s/phi_b"], "q_s / phi_b [d]", "(a) wavelength and transport length")

    ax2.errorbar(x, [r["c"] for r in rs], yerr=[r["c_err"] for r in rs], fmt="o", color=BLUE, capsize=3,
                 label="c of the mode of largest sigma")
    draw_line(ax2, fits["c"], x, color=BLUE, ls="--", lw=0.8)
    ax2.set_xlabel("u* / u_th")
    ax2.set_ylabel("c [sqrt(g d)]", color=BLUE)
    ax2.set_xlim(left=0)
    ax2.axhline(0, color=GREY, lw=0.6)
    second_axis(ax2, x, rs, "phi_b", fits["phi_b"], "phi_b [sqrt(g d)]", "(b) speed and erosion/deposition rate")
    figs.add("fig2_wind_scaling.png", layout(fig, w_pad=3), note="wrote {path}", dpi=150)

    fig, (ax, axk) = subplots(1, 2, figsize=(10, 4.2))
    shown = []  # the points of |c| > 2 errors: the axes are scaled to them
    for r, col in zip(rs, WIND_COLOURS):
        # the modes side by side in q_s (all at their wind's q_s), longest on the left
        n = len(r["s7"])
        order = sorted(range(n), key=lambda i: -r["s7"][i][2])
        dx = [0.015 * max(rr["q_s"] for rr in rs) * (j - (n - 1) / 2) for j in range(n)]
        for j, i in enumerate(order):
            cl, e, lam = r["s7"][i]
            big = abs(cl) > 2 * e
            if big:
                shown.append((cl - e, cl + e, r["q_s"]))
            ax.errorbar(r["q_s"] + dx[j], cl, yerr=e, fmt="o" if big else ".", color=col, capsize=2, ms=6 if big else 3,
                        label=f"{r['ratio']:g} u_th" if j == 0 else None)
            ax.annotate(f"{lam:.0f}", (r["q_s"] + dx[j], cl), textcoords="offset points", xytext=(3, 3), fontsize=5)
            axk.errorbar(lam, cl / r["q_s"], yerr=e / r["q_s"], fmt="o" if big else ".", color=col, capsize=2,
                         ms=6 if big else 3, label=f"{r['ratio']:g} u_th" if j == 0 else None)
    if s7 is not None:
        qs = np.linspace(0, max(r["q_s"] for r in rs) * 1.1, 20)
        lab = f"c lambda = ({s7.slope:.2g} ± {s7.errors[1]:.1g}) q_s, χ² = {s7.chi2:.3g} for {s7.dof}"
        ax.plot(qs, s7.slope * qs, color=GREY, ls="--", lw=0.8, label=lab)
        axk.axhline(s7.slope, color=GREY, ls="--", lw=0.8, label=lab)
    if shown:
        lo, hi = min(v[0] for v in shown), max(v[1] for v in shown)
        pad = 0.15 * (hi - min(lo, 0))
        ax.set_ylim(min(lo, 0) - pad, hi + pad)
        klo = min(min(v[0], 0) / v[2] for v in shown)
        khi = max(v[1] / v[2] for v in shown)
        axk.set_ylim(klo - 0.15 * (khi - klo), khi + 0.15 * (khi - klo))
    ax.set_xlabel("q_s [d sqrt(g d)]")
    ax.set_ylabel("c lambda [d sqrt(g d)]")
    ax.set_xlim(left=0)
    ax.axhline(0, color=GREY, lw=0.6)
    ax.legend(fontsize=7)
    ax.set_title("(a) c λ of each sine bed's mode (λ [d] beside it); large: |c| > 2 errors,\n"
                 "to which the axes are scaled (the others, at the roughness floor, may leave them)", fontsize=8)
    axk.set_xscale("log")
    axk.set_xlabel("λ [d]")
    axk.set_ylabel("c λ / q_s")
    axk.axhline(0, color=GREY, lw=0.6)
    axk.legend(fontsize=7)
    axk.set_title("(b) c λ / q_s against the mode's wavelength", fontsize=8)
    figs.add("figS7_c_lambda.png", layout(fig, w_pad=3), note="wrote {path}", dpi=150)
    figs.numbers.update(winds=rs, fits=fits, c_lambda=s7)
    return figs
