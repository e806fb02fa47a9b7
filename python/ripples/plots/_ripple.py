"""Ripple figures of the paper (Duran, Claudin & Andreotti 2014, Figs. 3b and 4) from runs on a
rippled bed with the growth-rate split (docs/ripples.md): what moves the sand along a ripple."""
import math

import numpy as np

from ..results import ripple_split, wind_label
from .figures import Figures, NoData, as_results
from .style import BLUE, BROWN, GREEN, GREY, ORANGE, PURPLE, layout, subplots


def load(run):
    """The split of a run (ripple_split) with its wind's label; NoData when it has none."""
    res = as_results(run)
    r = ripple_split(res.path)
    if r is None:
        raise NoData(f"{res.path}/run.h5 has no /diagnostics/summary/split (no followed mode, or < 3 blocks)")
    r["label"] = wind_label(res.config["wind"])
    r["path"] = res.path
    return r


def normalised(v, e):
    m = np.mean(v)
    return (v / m, e / abs(m)) if m != 0 else (v * np.nan, e * np.nan)


def fold(xi, v, e, wavelength, rebin=1):
    """Folds a profile over L = m wavelengths onto one wavelength (mean of the m copies), then
    merges rebin adjacent bins (means; the errors as of independent bins)."""
    m = int(round((xi[-1] + xi[0]) / wavelength))
    if m > 1:
        n = len(xi) // m
        xi, v, e = xi[:n], v[: n * m].reshape(m, n).mean(0), np.sqrt((e[: n * m].reshape(m, n) ** 2).mean(0) / m)
    k = rebin
    if k > 1:
        n = len(xi) // k
        xi, v, e = (xi[: n * k].reshape(n, k).mean(1), v[: n * k].reshape(n, k).mean(1),
                    np.sqrt((e[: n * k].reshape(n, k) ** 2).sum(1)) / k)
    return xi / wavelength, v, e


def _check_rebin(rebin):
    if rebin < 1:
        raise ValueError(f"--rebin {rebin}: must be at least 1")


def flux_modulation(r, figs, rebin=1):
    """Fig. 4 of one run, "fig4_flux_modulation.png", into figs; r from load."""
    fr, sp = r["frame"], r["split"]
    wavelength = sp["mode"][1]
    xi = fr["xi"]
    bed_x, bed, _ = fold(xi, fr["bed"], fr["bed_error"], wavelength, rebin)
    amp = np.max(np.abs(bed))
    fig, axes = subplots(1, 2, figsize=(11, 4.2), sharex=True)
    panels = [
        (axes[0], "(a) vertical flux through the bed level", [
            ("deposition_reptation", "reptation, landing", GREEN, "-"),
            ("erosion_reptation", "reptation, take-off", GREEN, "--"),
            ("deposition_saltation", "saltation, landing", ORANGE, "-"),
            ("erosion_saltation", "saltation, take-off", ORANGE, "--")]),
        (axes[1], "(b) horizontal flux at the bed level", [
            ("hop_flux_reptation", "reptation hops", GREEN, "-"),
            ("hop_flux_saltation", "saltation hops", ORANGE, "-"),
            ("flux_below", "grains below the level", BLUE, "-")])]
    for ax, title, series in panels:
        for key, label, colour, style in series:
            x, v, e = fold(xi, fr[key], fr[key + "_error"], wavelength, rebin)
            if np.mean(v) == 0:
                figs.say(f"  {key}: zero (no such hops at this level)")
                continue
            v, e = normalised(v, e)
            ax.errorbar(x, v, yerr=e, color=colour, ls=style, marker="o", ms=3, capsize=2, label=label)
            figs.say(f"  {key}: mean {np.mean(fr[key]):.4g}, modulation {np.min(v):.2f} .. {np.max(v):.2f}")
        ax.axhline(1, color="k", lw=0.6)
        ax.set_title(title, fontsize=10)
        ax.set_xlabel(r"$\xi/\lambda$ (crest at 0, wind to the right)")
        ax.set_ylabel("over its mean along x")
        tw = ax.twinx()
        tw.plot(bed_x, bed / amp, color=GREY, lw=2, label=r"bed $Z/A$")
        tw.set_ylim(-3, 3)
        tw.set_ylabel(r"$Z/A$", color=GREY)
        h1, l1 = ax.get_legend_handles_labels()
        h2, l2 = tw.get_legend_handles_labels()
        ax.legend(h1 + h2, l1 + l2, fontsize=7, loc="upper right")
    fig.suptitle(f"Fig. 4: flux along the ripple, level z = {sp['mode'][2]:.2f} d, lambda = {wavelength:.0f} d, "
                 f"{sp['mode'][3]:.0f} blocks, A = {amp:.2f} d", fontsize=10)
    figs.add("fig4_flux_modulation.png", layout(fig), note="  {path}", dpi=120)


def growth_split(r, figs):
    """Fig. 3b of one run, "fig3b_growth_split.png", into figs; r from load."""
    sp, lv = r["split"], r["levels"]
    names = [("sigma_reptation", "reptation", GREEN), ("sigma_saltation", "saltation", ORANGE),
             ("sigma_below", "below the level", BLUE), ("sigma_total", "sum", "k"),
             ("sigma_bed_below", "bed below the level", "0.6"), ("sigma_rest", "rest above the level", "0.8"),
             ("sigma_profile", "profile (grains)", PURPLE)]
    fig, axes = subplots(1, 2, figsize=(12, 4.4))
    ax = axes[0]
    vals = [sp[k] for k, _, _ in names] + [r["bed_growth"]]
    labels = [l for _, l, _ in names] + ["profile (bed recorder)"]
    colours = [c for _, _, c in names] + [BROWN]
    ax.bar(range(len(vals)), [v[0] for v in vals], yerr=[v[1] for v in vals], color=colours, capsize=3)
    ax.set_xticks(range(len(vals)))
    ax.set_xticklabels(labels, rotation=35, ha="right", fontsize=8)
    ax.axhline(0, color="k", lw=0.6)
    ax.set_ylabel(r"$\sigma$ [$\sqrt{g/d}$]")
    ax.set_title(f"(a) split at the bed level z = {sp['mode'][2]:.2f} d (mode {sp['mode'][0]:.0f})", fontsize=10)
    for (k, l, _), v in zip(names, vals):
        figs.say(f"  {k:16s} {v[0]:+.4g} +- {v[1]:.2g}")
    figs.say(f"  bed recorder     {r['bed_growth'][0]:+.4g} +- {r['bed_growth'][1]:.2g}")
    ax = axes[1]
    z = lv["z"]
    for k, l, c in names[:5]:
        ax.errorbar(z, lv[k], yerr=lv[k + "_error"], color=c, marker="o", ms=3, capsize=2, label=l)
    g = r["bed_growth"]
    ax.axhspan(g[0] - g[1], g[0] + g[1], color=BROWN, alpha=0.3, label="growth rate (bed recorder)")
    ax.axvline(sp["mode"][2], color="k", ls=":", lw=0.8)
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("hop level z [d]")
    ax.set_ylabel(r"$\sigma$ [$\sqrt{g/d}$]")
    ax.set_title("(b) the split at every level (dotted: the bed level)", fontsize=10)
    ax.legend(fontsize=7)
    figs.add("fig3b_growth_split.png", layout(fig), note="  {path}", dpi=120)


def ripple(run, rebin=1):
    """Figs. 4 and 3b of one run on a rippled bed with the split (a Results or its folder):
    "fig4_flux_modulation.png" (landing and take-off rates and the hop fluxes of reptation and
    saltation along one wavelength, crest at 0) and "fig3b_growth_split.png" (the growth rate split
    by population, at the bed level and at every hop level). rebin merges that many x bins.
    numbers["split"]: the split read (ripple_split)."""
    _check_rebin(rebin)
    r = load(run)
    figs = Figures()
    figs.say(f"{r['path']}: Fig. 4 (bed level, frame of the mode):")
    flux_modulation(r, figs, rebin)
    figs.say("Fig. 3b (growth-rate split):")
    growth_split(r, figs)
    figs.numbers["split"] = r
    return figs


def ripple_winds(runs, rebin=1):
    """The paper's Fig. 4 over several runs (the same mode at several winds), "fig4_winds.png":
    (a) the landing rates of reptation and saltation at the bed level over their means, one marker a
    wind; (b) the normalised bed profiles Z/A with their sinusoidal fits (the first harmonic)."""
    _check_rebin(rebin)
    rs = [r if isinstance(r, dict) else load(r) for r in runs]
    figs = Figures()
    figs.say("Fig. 4 at every wind:")
    markers = ["s", "o", "^", "D", "v"]
    fig, axes = subplots(1, 2, figsize=(11, 4.2))
    for n, r in enumerate(rs):
        fr, sp = r["frame"], r["split"]
        wavelength = sp["mode"][1]
        mk = markers[n % len(markers)]
        for key, name, colour in (("deposition_reptation", "reptation", GREEN), ("deposition_saltation", "saltation", ORANGE)):
            x, v, e = fold(fr["xi"], fr[key], fr[key + "_error"], wavelength, rebin)
            if np.mean(v) == 0:
                continue
            v, e = normalised(v, e)
            axes[0].errorbar(x, v, yerr=e, color=colour, marker=mk, ms=4, mfc="none", ls="-", lw=0.8, capsize=2,
                             label=f"{name}, {r['label']}")
            figs.say(f"  {r['label']} {key}: modulation {np.min(v):.2f} .. {np.max(v):.2f}")
        x, bed, _ = fold(fr["xi"], fr["bed"], fr["bed_error"], wavelength, rebin)
        # the first harmonic of the folded profile: Z = A cos(2 pi x + phase)
        c1, s1 = 2 * np.mean(bed * np.cos(2 * np.pi * x)), 2 * np.mean(bed * np.sin(2 * np.pi * x))
        amp = math.hypot(c1, s1)
        axes[1].plot(x, bed / amp, marker=mk, ms=4, mfc="none", ls="none", color=GREY, label=f"{r['label']}, A = {amp:.2f} d")
        xs = np.linspace(x[0], x[-1], 200)
        axes[1].plot(xs, (c1 * np.cos(2 * np.pi * xs) + s1 * np.sin(2 * np.pi * xs)) / amp, color="k", lw=0.8)
        figs.say(f"  {r['label']}: lambda = {wavelength:.0f} d, first-harmonic amplitude {amp:.3f} d, "
                 f"rms off the sinusoid {np.sqrt(np.mean((bed - c1 * np.cos(2 * np.pi * x) - s1 * np.sin(2 * np.pi * x)) ** 2)) / amp:.2f} A")
    axes[0].axhline(1, color="k", lw=0.6, label="uniform rain")
    axes[0].set_title("(a) landing rate through the bed level, over its mean", fontsize=10)
    axes[0].set_ylabel("over its mean along x")
    axes[1].set_title("(b) normalised bed profile Z/A (lines: sinusoidal fits)", fontsize=10)
    axes[1].set_ylabel("Z / A")
    for ax in axes:
        ax.set_xlabel(r"$\xi/\lambda$ (crest at 0, wind to the right)")
        ax.legend(fontsize=7)
    figs.add("fig4_winds.png", layout(fig), note="  {path}", dpi=120)
    return figs
