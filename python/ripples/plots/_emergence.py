"""Fig. 1 and Fig. S1 of the paper (Duran, Claudin & Andreotti 2014) from one run with the wind
(docs/ripples.md): the grains over the wind, and the bed in space and time."""
import numpy as np
from matplotlib.collections import EllipseCollection
from mpl_toolkits.axes_grid1 import make_axes_locatable

from .figures import Figures, NoData, as_results
from .style import BED_MAP, BLUE, GRAIN_MAP, GREEN, ORANGE, RED, WIND_MAP, layout, subplots


def config_value(res, section, key):
    """A number of the run's effective configuration."""
    try:
        return float(res.config[section][key])
    except KeyError:
        raise KeyError(f"{section}.{key} not in the run's configuration") from None


def _add(figs, name, fig, note):
    """Fig. 1 and S1 are laid out and written at 150 dpi, cropped to what is drawn."""
    figs.add(name, layout(fig), note=note, dpi=150, bbox_inches="tight")


def grains_wind(run, snapshot=None, window=None, zmax=60.0):
    """Fig. 1, "fig1_grains_wind.png": the grains of snapshot (an index, default the last) in the
    window (x0, x1) of x (default the whole box, or its first 400 d if it is longer) up to zmax,
    coloured by their speed, over a background coloured by the wind speed u(z - Z(x)) of the
    nearest profile, with the wind profile beside them."""
    res = as_results(run)
    snaps = res.snapshots
    if not len(snaps):
        raise NoData("run.h5 has no snapshots (output.snapshot_interval = 0): no Fig. 1")
    if snapshot is not None and not -len(snaps) <= snapshot < len(snaps):
        raise NoData(f"no snapshot {snapshot}: the run has {len(snaps)} (0..{len(snaps) - 1})")
    g = snaps[-1 if snapshot is None else snapshot]
    name = snaps.names[g.index]
    t = g.time
    pos, dia, vel = g.position, g.diameter, g.velocity
    lx = config_value(res, "domain", "lx")
    x0, x1 = window if window else (0.0, min(lx, 400.0))
    # The profile nearest in time, and Z(x) of the bed recorder at that time.
    p, b = res.profiles, res.bed
    if p is None or b is None:
        raise NoData(f"{res.run_h5}: no wind profiles or bed elevation (the wind is off): no Fig. 1")
    pt = p["time"]
    k = int(np.argmin(abs(pt - t)))
    z, u = p["z"], p["u"][k]
    bt = b["time"]
    kb = int(np.argmin(abs(bt - t)))
    bx, bz = b["x"], b["Z"][kb]
    sel = (pos[:, 0] >= x0 - 1) & (pos[:, 0] <= x1 + 1) & (pos[:, 2] <= zmax + 1)
    zlo = max(0.0, float(pos[sel, 2].min()) - 1) if sel.any() else 0.0
    xs = np.linspace(x0, x1, 800)
    zs = np.linspace(zlo, zmax, 400)
    zb = np.interp(xs, bx, bz, period=lx)
    # u at height z - Z(x): the column is solved in the bed-following coordinate.
    U = np.interp(zs[:, None] - zb[None, :], z, u, left=0.0)
    fig, ax = subplots(figsize=(13, 4.2))
    im = ax.imshow(U, origin="lower", extent=(x0, x1, zlo, zmax), aspect="equal", cmap=WIND_MAP,
                   vmin=0, vmax=float(np.nanmax(U)) if np.isfinite(U).any() else 1)
    speed = np.hypot(vel[sel, 0], vel[sel, 2])
    ec = EllipseCollection(dia[sel], dia[sel], 0, units="xy", offsets=pos[sel][:, [0, 2]],
                           offset_transform=ax.transData, cmap=GRAIN_MAP, edgecolors="0.2", linewidths=0.2)
    ec.set_array(np.minimum(speed, np.percentile(speed, 99) if speed.size else 1))
    ax.add_collection(ec)
    ax.set_xlim(x0, x1)
    ax.set_ylim(zlo, zmax)
    ax.set_xlabel("x / d")
    ax.set_ylabel("z / d")
    ax.set_title(f"t = {t:.1f} sqrt(d/g): grains (colour: speed) over the wind speed u(z - Z(x))")
    # The colour bar and the profile beside the grains, as tall as they are at equal aspect.
    divider = make_axes_locatable(ax)
    cax = divider.append_axes("right", size="1.5%", pad=0.08)
    fig.colorbar(im, cax=cax, label="u / sqrt(g d)")
    axp = divider.append_axes("right", size="12%", pad=0.9, sharey=ax)
    m = (z >= zlo) & (z <= zmax)
    axp.plot(u[m], z[m], color=BLUE)
    axp.tick_params(labelleft=True)
    axp.set_xlabel("u / sqrt(g d)")
    axp.set_title("wind profile", fontsize=9)
    figs = Figures()
    u_top = np.interp(zmax, z, u)
    _add(figs, "fig1_grains_wind.png", fig,
         f"{{path}}: snapshot {name} at t = {t:.2f}, {int(sel.sum())} grains in x = [{x0:.0f}, {x1:.0f}] d, "
         f"profile at t = {pt[k]:.2f}, u({zmax:.0f} d) = {u_top:.2f} sqrt(g d)")
    figs.numbers.update(snapshot=g.index, time=t, grains=int(sel.sum()), window=(x0, x1), profile_time=float(pt[k]),
                        u_top=float(u_top))
    return figs


def emerged(Z, lx):
    """The mode of largest mean power of Z - Z(t = 0) over the last tenth of the profiles (as
    `ripples dispersion --flat-bed`, emerged_mode in analysis/bed_analysis.hpp) and its amplitude
    2 |change^(m)| at every profile."""
    n = len(Z)
    k = max(1, int(np.ceil(0.1 * (n - 1))))
    spec = np.fft.rfft(Z - Z[0], axis=1) / Z.shape[1]
    top = spec.shape[1] - 1 if Z.shape[1] % 2 == 0 else spec.shape[1]
    power = (np.abs(spec[n - k:]) ** 2).mean(axis=0)
    m = 1 + int(np.argmax(power[1:top]))
    return m, lx / m, 2 * np.abs(spec[:, m])


def spacetime(run, change=False, lowpass=0.0):
    """Fig. S1, "figS1_spacetime.png": (a) the space-time diagram of the bed elevation Z - <Z> (with
    change, Z(x, t) - Z(x, 0); with lowpass L, without the modes shorter than L d); (b) the
    amplitude of the followed mode against t with the run's growth-rate fit, and that of the mode
    that emerged; (c) the dominant wavelength against t."""
    res = as_results(run)
    b, a = res.bed, res.bed_analysis
    if b is None or a is None:
        raise NoData(f"{res.run_h5}: no /bed_elevation (the wind is off): no Fig. S1")
    t, x, Z = b["time"], b["x"], b["Z"]
    if len(t) < 2:
        raise NoData("run.h5 has fewer than two bed profiles: no Fig. S1")
    lx = config_value(res, "domain", "lx")
    dZ = Z - Z[0] if change else Z - Z.mean(axis=1, keepdims=True)
    if lowpass > 0:  # leave out the modes shorter than lowpass (the grain-scale roughness)
        spec = np.fft.rfft(dZ, axis=1)
        spec[:, np.arange(spec.shape[1]) > lx / lowpass] = 0
        dZ = np.fft.irfft(spec, n=dZ.shape[1], axis=1)
    figs = Figures()
    s = a.get("summary", {})
    fig, (ax, axa, axw) = subplots(1, 3, figsize=(14, 4.2), gridspec_kw={"width_ratios": [2.2, 1, 1]})
    lim = float(np.percentile(abs(dZ), 99)) or 1.0
    im = ax.pcolormesh(x, t, dZ, shading="nearest", cmap=BED_MAP, vmin=-lim, vmax=lim)
    what = "Z(x, t) - Z(x, 0)" if change else "Z - <Z>"
    fig.colorbar(im, ax=ax, label=what + (f", wavelengths > {lowpass:g} d" if lowpass > 0 else "") + " (d)")
    ax.set_xlabel("x / d")
    ax.set_ylabel("t / sqrt(d/g)")
    ax.set_title("(a) space-time diagram of the bed")
    at = a["time"]
    amp = a["mode_amplitude"]
    if "followed_mode" in s:
        mode = int(s["followed_mode"][0])
        label = f"|Z^| of mode {mode}"
        if "mode_amplitude" in s:  # a flat bed: the emerged mode at every sample
            amp = s["mode_amplitude"]
    else:  # a run still going: each sample holds its own dominant mode (run/bed_output.cpp)
        mode = None
        label = "|Z^| of each profile's dominant mode (run not finished)"
    axa.semilogy(at, np.maximum(amp, 1e-6), color=BLUE, lw=0.8, label=label)
    axa.semilogy(at, a["amplitude"], color="0.5", lw=0.8, label="sqrt(2) rms(Z)")
    em, elam, eamp = emerged(Z, lx)
    # Z - Z(0) is 0 at t = 0: drawn from the second profile, the axis from a tenth of its first value.
    axa.semilogy(t[1:], np.maximum(eamp[1:], 1e-6), color=RED, lw=0.8,
                 label=f"mode {em} of Z - Z(0) (emerged: {elam:.0f} d)")
    axa.set_ylim(bottom=max(1e-6, 0.1 * float(np.min(np.maximum(eamp[1:], 1e-6)))))
    figs.say(f"emerged mode (largest power of Z - Z(0) over the last tenth): {em}, wavelength {elam:.1f} d, "
             f"amplitude {eamp[-1]:.3g} d at t = {t[-1]:.0f}")
    figs.numbers.update(emerged_mode=em, emerged_wavelength=elam, emerged_amplitude=float(eamp[-1]), followed_mode=mode)
    if "growth_rate" in s:
        sigma, err = s["growth_rate"][:2]
        start = config_value(res, "output", "average_start")
        m = at >= start
        if m.sum() >= 2 and np.isfinite(sigma):
            ref = np.exp(np.mean(np.log(np.maximum(amp[m], 1e-12)) - sigma * at[m]))
            axa.semilogy(at[m], ref * np.exp(sigma * at[m]), "k--", lw=1,
                         label=f"fit: sigma = {sigma:.2g} +- {err:.1g}")
            figs.say(f"growth rate of mode {mode} from t = {start:g}: {sigma:.4g} +- {err:.2g} sqrt(g/d)")
            figs.numbers.update(growth_rate=(float(sigma), float(err)))
    axa.set_xlabel("t / sqrt(d/g)")
    axa.set_ylabel("amplitude (d)")
    axa.set_title("(b) amplitude")
    axa.legend(fontsize=7)
    axw.plot(at, a["wavelength_mode"], color=ORANGE, lw=0.8, label="dominant Fourier mode")
    wa = a["wavelength_autocorrelation"]
    axw.plot(at[wa > 0], wa[wa > 0], ".", color=GREEN, ms=2, label="autocorrelation")
    axw.axhline(elam, color=RED, lw=0.8, ls="--", label="emerged mode of Z - Z(0)")
    axw.set_xlabel("t / sqrt(d/g)")
    axw.set_ylabel("wavelength (d)")
    axw.set_title("(c) wavelength")
    axw.legend(fontsize=7)
    _add(figs, "figS1_spacetime.png", fig,
         f"{{path}}: {len(t)} profiles from t = {t[0]:.1f} to {t[-1]:.1f}, {len(x)} columns; "
         f"last amplitude {a['amplitude'][-1]:.3g} d, last dominant wavelength {a['wavelength_mode'][-1]:.1f} d")
    return figs


def emergence(run, snapshot=None, window=None, zmax=60.0, change=False, lowpass=0.0):
    """Fig. 1 (grains_wind) and Fig. S1 (spacetime) of one run."""
    res = as_results(run)
    figs = grains_wind(res, snapshot, window, zmax)
    return figs.update_from(spacetime(res, change, lowpass))
