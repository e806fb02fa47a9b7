"""Transport figures of the paper (Duran, Claudin & Andreotti 2014, SI Figs. S2-S5 and Fig. 2b):
one run (Figs. S3a, S4, S5a) and a sweep or threshold folder (Figs. S2, 2b, S3b, S3c).
docs/transport.md. Fluxes in d sqrt(g d), u in sqrt(g d)."""
import os

import numpy as np
from scipy.optimize import curve_fit

from ..results import finished_runs, read_toml, transport_summary
from .figures import Figures, NoData, as_folder, as_results
from .fits import weighted_line
from .style import layout, subplots


def fit_stretched_exponential(l, psi, err):
    """psi_s(l) = phi_s / l_s exp(-sqrt(l / l_s)) by weighted least squares; returns phi_s, l_s and errors."""
    ok = (psi > 0) & (err > 0)
    model = lambda l, phi_s, l_s: phi_s / l_s * np.exp(-np.sqrt(l / l_s))  # noqa: E731
    p, cov = curve_fit(model, l[ok], psi[ok], p0=(np.sum(psi[ok]) * 10, 30), sigma=err[ok], absolute_sigma=True,
                       maxfev=20000)
    chi2 = float(np.sum(((psi[ok] - model(l[ok], *p)) / err[ok]) ** 2))
    return p, np.sqrt(np.diag(cov)), chi2, int(ok.sum()) - 2, model


def fit_power_law(l, psi, err, lo=10.0, hi=1000.0):
    """psi_b(l) = C (d / l)^alpha over [lo, hi] d: a weighted straight line in log-log."""
    ok = (psi > 0) & (err > 0) & (l >= lo) & (l <= hi)
    if ok.sum() < 4:
        raise ValueError(f"only {int(ok.sum())} bins with hops of {lo:g}-{hi:g} d: too few for a power law")
    fit = weighted_line(np.log(l[ok]), np.log(psi[ok]), err[ok] / psi[ok])
    return np.exp(fit.intercept), -fit.slope, fit.errors[1], fit.chi2, fit.dof


def _hop_axes(ax, which, title):
    """A panel of Fig. S4: psi_which(l) on log-log axes."""
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"hop length $\ell/d$")
    ax.set_ylabel(rf"$\psi_{which}(\ell)$  [$\sqrt{{g d}}/d$]")
    ax.set_title(title)
    ax.legend(fontsize=8)


def transport(run):
    """The transport figures of one run with the wind and the diagnostics (a Results or its folder):
    fig_s3a_profiles.png (volume fraction, vertical flux and collisions against the height above the
    maximum of phi), fig_s4_hop_lengths.png (psi_s and psi_b with their fits), fig_s5a_flux_share.png
    (the share of the flux in hops shorter than L). numbers["fits"]: the fits; numbers["summary"]:
    the transport summary they come from."""
    res = as_results(run)
    r = transport_summary(res.path)
    if not np.any(r["psi_upper"] > 0) or not np.any(r["psi_bed"] > 0):
        raise NoData(f"plot_transport: {res.path}: no hops were recorded at the bed or 5 d above it (the run moved no "
                     f"sand: q_s = {float(r['q_s'][0]):.3g}; below the static threshold a bed at rest needs a spin-up, "
                     "docs/wind.md)")
    figs = Figures()
    fits = {}
    zb = float(r["z_bed"][0])
    z = r["z"] - zb
    rate = float(r["erosion_rate"][0])
    # Fig. S3a: volume fraction / phi_b, phi / phi_b(rate), P_coll against z (z = 0 at the maximum of phi).
    fig, ax = subplots(figsize=(5, 5))
    ax.plot(r["volume_fraction"] / r["phi_b"], z, label=r"volume fraction $\phi/\phi_b$")
    ax.errorbar(r["phi"] / rate, z, xerr=r["phi_error"] / rate, fmt="-", lw=1, label=r"vertical flux $\varphi/\varphi_b$")
    pc = r["p_coll"]
    ax.plot(pc / pc.max(), z, label=r"collisions $P_{coll}/\max P_{coll}$")
    ax.set_ylim(-8, 25)
    ax.set_xlim(0, 1.3)
    ax.axhline(0, color="grey", lw=0.5)
    ax.set_xlabel("rescaled quantity (-)")
    ax.set_ylabel(r"height above the maximum of $\varphi$, $z/d$")
    ax.set_title(f"Fig. S3a  $u_*$ = {r['u_star']:.3g} $\\sqrt{{gd}}$, s = {r['density_ratio']:.4g}")
    ax.legend(fontsize=8, loc="upper right")
    figs.add("fig_s3a_profiles.png", layout(fig), dpi=130)
    # Fig. S4: hop length distributions at z = 5 d (psi_s) and at the bed (psi_b).
    le = r["length_edges"]
    lc = np.sqrt(le[1:] * le[:-1])
    ps, pse = r["psi_upper"], r["psi_upper_error"]
    fig, axs = subplots(1, 2, figsize=(10, 4.2))
    ok = ps > 0
    axs[0].errorbar(lc[ok], ps[ok], yerr=pse[ok], fmt="o", ms=3, label="ripples")
    try:
        (phi_s, l_s), (ephi_s, el_s), chi2, dof, model = fit_stretched_exponential(lc, ps, pse)
        ll = np.logspace(0, 3.5, 200)
        axs[0].plot(ll, model(ll, phi_s, l_s), "r-",
                    label=rf"$\varphi_s/\ell_s\,e^{{-\sqrt{{\ell/\ell_s}}}}$, $\ell_s$ = {l_s:.1f} $\pm$ {el_s:.1f} d")
        fits["psi_s"] = dict(l_s=[l_s, el_s], phi_s=[phi_s, ephi_s], chi2=chi2, dof=dof)
    except (RuntimeError, ValueError, TypeError) as e:
        figs.warn(f"psi_s fit failed: {e}")
    _hop_axes(axs[0], "s", f"Fig. S4a  at z = {float(r['levels_used'][1]) - zb:.1f} d above the bed")
    pb, pbe = r["psi_bed"], r["psi_bed_error"]
    ok = pb > 0
    axs[1].errorbar(lc[ok], pb[ok], yerr=pbe[ok], fmt="o", ms=3, label="ripples")
    try:
        C, alpha, ealpha, chi2, dof = fit_power_law(lc, pb, pbe)
        ll = np.logspace(1, 3, 50)
        axs[1].plot(ll, C * ll ** -alpha, "r-", label=rf"$C (d/\ell)^\alpha$, $\alpha$ = {alpha:.2f} $\pm$ {ealpha:.2f}")
        fits["psi_b"] = dict(alpha=[alpha, ealpha], C=C, C_over_phi_b=C / rate, chi2=chi2, dof=dof,
                             range_d=[10.0, 1000.0])
    except (np.linalg.LinAlgError, ValueError) as e:
        figs.warn(f"psi_b fit failed: {e}")
        axs[1].text(0.05, 0.05, f"no fit: {e}", transform=axs[1].transAxes, fontsize=7)
    _hop_axes(axs[1], "b", f"Fig. S4b  at the bed (z = {float(r['levels_used'][0]) - zb:+.2f} d)")
    figs.add("fig_s4_hop_lengths.png", layout(fig), dpi=130)
    # Fig. S5a: share of the flux carried by hops shorter than L, from psi_s (q = int l psi dl).
    w = lc * ps * np.diff(le)
    share = np.cumsum(w) / np.sum(w)
    fig, ax = subplots(figsize=(5, 4))
    ax.plot(le[1:], share, "o", ms=3, label=r"ripples, from $\psi_s$")
    if "psi_s" in fits:
        l_s = fits["psi_s"]["l_s"][0]
        ll = np.logspace(-1, 4, 400)
        dens = ll * np.exp(-np.sqrt(ll / l_s))
        cum = np.concatenate([[0], np.cumsum(0.5 * (dens[1:] + dens[:-1]) * np.diff(ll))])
        ax.plot(ll, cum / cum[-1], "r-", label=rf"stretched exponential, $\ell_s$ = {l_s:.1f} d")
    ax.set_xscale("log")
    ax.set_xlabel(r"$L/d$")
    ax.set_ylabel(r"$q(\ell < L)/q$")
    ax.set_title("Fig. S5a")
    ax.legend(fontsize=8)
    figs.add("fig_s5a_flux_share.png", layout(fig), dpi=130)
    figs.numbers.update(fits=fits, summary=r)
    return figs


def sweep_runs(path):
    """The transport summaries of the finished runs of a sweep or threshold folder."""
    runs = [transport_summary(p) for p in finished_runs(path, need_run_h5=True)]
    if not runs:
        raise NoData(f"plot_transport: no finished runs (with summary.toml) under {path}")
    return runs


def transport_sweep(folder, threshold=None):
    """The transport figures of a sweep or threshold folder (a path or a Study): fig_s2_flux.png
    (q_s against u*/u_th with the (u_* - u_th)^2 law), fig_2b_erosion_rate.png (phi_b against
    u*/u_th, linear fit), fig_s3bc_rescaled_flux.png (the rescaled phi(z)). threshold: the
    threshold.toml to take u_th from (default the folder's). numbers["fits"]: the fits;
    numbers["runs"]: the runs' transport summaries."""
    path = as_folder(folder)
    runs = sweep_runs(path)
    if threshold is None and os.path.isfile(os.path.join(path, "threshold.toml")):
        threshold = os.path.join(path, "threshold.toml")
    if threshold is None:
        raise NoData("plot_transport: sweep figures need u_th: give --threshold FILE (from `ripples threshold`)")
    th = read_toml(threshold) if isinstance(threshold, (str, os.PathLike)) else threshold
    uth, euth = th["u_threshold"]
    A = th["prefactor"][0]
    figs = Figures()
    fits = {"u_threshold": [uth, euth], "q_s_prefactor": th["prefactor"]}
    u = np.array([r["u_star"] for r in runs])
    s = np.array([r["density_ratio"] for r in runs])
    q = np.array([r["q_s"][0] for r in runs])
    eq = np.array([r["q_s"][1] for r in runs])
    er = np.array([r["erosion_rate"][0] for r in runs])
    eer = np.array([r["erosion_rate"][1] for r in runs])
    # The scaling laws with free exponents: q_s = A (u_* - u_th)^n and phi_b = B (u_* - u_th)^m, u_th
    # free too, weighted by the block errors (the paper: n = 2, m = 1).
    used = q > 3 * eq
    law = lambda u, c, uth_, n: c * np.clip(u - uth_, 1e-12, None) ** n  # noqa: E731
    for name, y_, ey_, n0 in (("q_s_law", q, eq, 2.0), ("erosion_rate_law", er, eer, 1.0)):
        if used.sum() >= 4:
            try:
                p_, cov_ = curve_fit(law, u[used], y_[used], p0=(y_[used].max() / (u.max() - uth) ** n0, uth, n0),
                                     sigma=ey_[used], absolute_sigma=True, maxfev=20000)
                chi2 = float(np.sum(((y_[used] - law(u[used], *p_)) / ey_[used]) ** 2))
                fits[name] = dict(prefactor=[p_[0], np.sqrt(cov_[0, 0])], u_threshold=[p_[1], np.sqrt(cov_[1, 1])],
                                  exponent=[p_[2], np.sqrt(cov_[2, 2])], chi2=chi2, dof=int(used.sum()) - 3)
            except (RuntimeError, ValueError) as e:
                figs.warn(f"{name} fit failed: {e}")
        # With the paper's exponent and the u_th of threshold.toml: only the prefactor is free.
        fit = weighted_line(np.clip(u[used] - uth, 1e-12, None) ** n0, y_[used], ey_[used], through_zero=True)
        if fit is not None:
            fits[name + "_fixed_exponent"] = dict(exponent=n0, prefactor=[float(fit.slope), float(fit.errors[1])],
                                                  chi2=fit.chi2, dof=fit.dof)
    # Fig. S2: q_s / ((rho_f/rho_p) u_th^3 / g) against u_*/u_th, with the fitted (u_* - u_th)^2 law.
    fig, ax = subplots(figsize=(5, 4))
    ax.errorbar(u / uth, q * s / uth ** 3, yerr=eq * s / uth ** 3, fmt="o", label="ripples")
    x = np.linspace(1, max(u / uth) * 1.05, 100)
    ax.plot(x, A * s[0] / uth * (x - 1) ** 2, "r-", label=rf"$A (u_*-u_{{th}})^2$, $u_{{th}}$ = {uth:.3f} $\pm$ {euth:.3f}")
    ax.set_xlabel(r"$u_*/u_{th}$")
    ax.set_ylabel(r"$q_s \rho_p g / (\rho_f u_{th}^3)$")
    ax.set_title(f"Fig. S2  s = {s[0]:.4g}, R = {runs[0]['reynolds']:.4g}")
    ax.legend(fontsize=8)
    figs.add("fig_s2_flux.png", layout(fig), dpi=130)
    # Fig. 2b: erosion/deposition rate phi_b sqrt(rho_p/rho_f) / u_th against u_*/u_th, linear fit.
    y, ey = er * np.sqrt(s) / uth, eer * np.sqrt(s) / uth
    above = q > 3 * eq
    fig, ax = subplots(figsize=(5, 4))
    ax.errorbar(u / uth, y, yerr=ey, fmt="o", label="ripples")
    fit = weighted_line(u[above] / uth, y[above], np.maximum(ey[above], 1e-12)) if above.sum() >= 2 else None
    if fit is not None:
        a, b = fit.intercept, fit.slope
        xx = np.linspace(1, max(u / uth) * 1.05, 50)
        ax.plot(xx, a + b * xx, "r-", label=f"linear fit: slope {b:.3f} $\\pm$ {fit.errors[1]:.3f}")
        fits["erosion_rate_line"] = dict(intercept=[a, fit.errors[0]], slope=[b, fit.errors[1]], x_intercept=-a / b)
    ax.set_xlabel(r"$u_*/u_{th}$")
    ax.set_ylabel(r"$\varphi_b \sqrt{\rho_p/\rho_f} / u_{th}$")
    ax.set_title("Fig. 2b  erosion/deposition rate")
    ax.legend(fontsize=8)
    figs.add("fig_2b_erosion_rate.png", layout(fig), dpi=130)
    # Fig. S3b,c: phi(z) rescaled by sqrt(rho_f/rho_p)(u_* - u_th) near the bed, by (rho_f/rho_p)(u_* - u_th)^2 higher up.
    fig, axs = subplots(1, 2, figsize=(10, 4.5))
    for r in runs:
        du = r["u_star"] - uth
        if du <= 0 or r["q_s"][0] <= 3 * r["q_s"][1]:
            continue
        z = r["z"] - float(r["z_bed"][0])
        lab = f"$u_*/u_{{th}}$ = {r['u_star'] / uth:.2f}"
        axs[0].plot(r["phi"] * np.sqrt(r["density_ratio"]) / du, z, label=lab)
        axs[1].plot(r["phi"] * r["density_ratio"] / du ** 2, z, label=lab)
    axs[0].set_ylim(-3, 6)
    axs[0].set_xlabel(r"$\varphi \sqrt{\rho_p/\rho_f} / (u_* - u_{th})$")
    axs[0].set_ylabel(r"$z/d$ (0 at the maximum of $\varphi$)")
    axs[0].set_title("Fig. S3b  interfacial layer")
    axs[1].set_ylim(0, 60)
    axs[1].set_xscale("log")
    axs[1].set_xlabel(r"$\varphi (\rho_p/\rho_f) / (u_* - u_{th})^2$  [$1/\sqrt{g d}$]")
    axs[1].set_ylabel(r"$z/d$")
    axs[1].set_title("Fig. S3c  upper transport layer")
    for a in axs:
        a.legend(fontsize=7)
    figs.add("fig_s3bc_rescaled_flux.png", layout(fig), dpi=130)
    figs.numbers.update(fits=fits, runs=runs)
    return figs


def write_fits(out, fits):
    """Writes fits (a dict of numbers, lists and tables of them) as out/fits.toml; returns its path."""
    def fmt(v):
        if isinstance(v, (list, tuple, np.ndarray)):
            return "[" + ", ".join(f"{float(x):.6g}" for x in v) + "]"
        if isinstance(v, (int, np.integer)):
            return str(int(v))
        return f"{float(v):.6g}"
    path = os.path.join(out, "fits.toml")
    with open(path, "w") as fh:
        for name, v in fits.items():
            if isinstance(v, dict):
                fh.write(f"[{name}]\n" + "".join(f"{k} = {fmt(x)}\n" for k, x in v.items()) + "\n")
            else:
                fh.write(f"{name} = {fmt(v)}\n")
    return path
