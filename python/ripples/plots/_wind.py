"""A quick look at a wind run: q_s(t), the mean wind, the stresses and the volume fraction."""
from .figures import Figures, NoData, as_results
from .style import GREY, layout, subplots

HEIGHT = "(z - Z(x)) / d"


def wind_profiles(run):
    """Four panels of a run with the wind (a Results or its folder): the flux q_s(t), and the
    time-averaged wind speed, shear stresses (grain-borne and fluid, over rho_f u_*^2) and volume
    fraction against the height of the wind's column, z - Z(x) (the bed-following coordinate: Z(x)
    is the bed's deviation from its mean elevation, so the bed surface, the dotted line, stays near
    its initial height). One figure, "wind_profiles.png"."""
    res = as_results(run)
    pm = res.profiles_mean
    if pm is None:
        raise NoData(f"{res.run_h5}: no /profiles_mean (wind off, or the run ended before output.average_start)")
    ts, p, a = res.timeseries, res.profiles, res.attrs
    t, q = ts["time"], ts["q_s"]
    z = p["z"]  # the column's nodes, at z - Z(x)
    tau0 = a["rho_f"] * a["u_star"] ** 2
    fig, ax = subplots(1, 4, figsize=(16, 4.5))
    ax[0].plot(t, q)
    ax[0].set(xlabel="t / sqrt(d/g)", ylabel="q_s / (d sqrt(g d))", title="flux")
    ax[1].semilogy(pm["u"], z)
    ax[1].set(xlabel="u / sqrt(g d)", ylabel=HEIGHT, ylim=(max(z[0], 1), z[-1]), title="mean wind")
    ax[2].plot(pm["tau_p"] / tau0, z, label="tau_p")
    ax[2].plot(pm["tau_f"] / tau0, z, label="tau_f")
    ax[2].set(xlabel="stress / (rho_f u_*^2)", ylabel=HEIGHT, ylim=(z[0], z[0] + 60), title="shear stresses")
    ax[2].legend()
    ax[3].plot(pm["phi"], p["phi_z"])  # binned in z - Z(x) too
    ax[3].set(xlabel="volume fraction", ylabel=HEIGHT, ylim=(0, 40), title="grains")
    for a_ in ax:
        a_.grid(alpha=0.3)
    bed_surface = res.read("diagnostics/bed_surface")
    if bed_surface is not None:  # the initial bed surface
        for a_ in ax[1:]:
            a_.axhline(float(bed_surface[0]), color=GREY, ls=":", lw=1)
    start = p["time"][-int(a["profiles_mean_samples"])]
    fig.suptitle(f"s = {a['density_ratio']:g}, R = {a['reynolds']:g}, u_* = {a['u_star']:g} sqrt(g d); "
                 f"profiles averaged from t = {start:g}")
    figs = Figures()
    figs.add("wind_profiles.png", layout(fig), note="wrote {path}", dpi=80)
    figs.numbers.update(average_start=float(start), samples=int(a["profiles_mean_samples"]))
    return figs
