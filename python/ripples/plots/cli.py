"""The command line of ripples.plots: python3 -m ripples.plots NAME DIR [...] [-o OUT].

Each run_* function writes the figures of one command and prints what it draws, as the figure
scripts (scripts/plot_*.py) always have; main parses the command line."""
import argparse
import contextlib
import os
import sys

from ..results import NotARun, Results
from ._dispersion import dispersion
from ._emergence import grains_wind, spacetime
from ._ripple import load as load_split
from ._ripple import ripple, ripple_winds
from ._scaling import wind_scaling
from ._transport import transport, transport_sweep, write_fits
from ._wind import wind_profiles
from .figures import NoData


@contextlib.contextmanager
def sys_exit_on_no_data():
    """What the figures cannot be made of (NoData, a folder that is not a run, a missing file) ends
    the program with its message and exit status 1, without a traceback."""
    try:
        yield
    except (NoData, NotARun, OSError) as e:
        sys.exit(str(e))


def run_transport(folder, out=None, threshold=None, mode=None):
    """mode "run" (one run folder: Figs. S3a, S4, S5a), "sweep" (a sweep or threshold folder: Figs.
    S2, 2b, S3b,c) or None (a folder with run.h5 is a run). Figures and fits.toml in out (default
    folder/figures); prints the fits."""
    if mode is None:
        mode = "run" if os.path.isfile(os.path.join(folder, "run.h5")) else "sweep"
    out = out or os.path.join(folder, "figures")
    figs = transport(folder) if mode == "run" else transport_sweep(folder, threshold)
    figs.report(out)
    fits = figs.numbers["fits"]
    write_fits(out, fits)
    for k, v in fits.items():
        print(f"{k}: {v}")
    print(f"figures in {out}/")
    return figs


def run_wind_profiles(path, out=None):
    """One figure of a run with the wind; out: a .png path, or a folder for wind_profiles.png
    (default: RUN_profiles.png beside run.h5)."""
    res = Results(path)
    if out is None:
        png = (path if path.endswith(".h5") else res.run_h5).replace(".h5", "_profiles.png")
    elif out.endswith(".png"):
        png = out
    else:
        png = os.path.join(out, "wind_profiles.png")
    figs = wind_profiles(res)
    if os.path.dirname(png):
        os.makedirs(os.path.dirname(png), exist_ok=True)
    figs.report(paths={"wind_profiles.png": png})
    return figs


def run_emergence(folder, out=None, snapshot=None, window=None, zmax=60.0, change=False, lowpass=0.0,
                  only=None):
    """Fig. 1 and Fig. S1 (only: "fig1" or "figS1" for one of them) in out (default folder/figures)."""
    res = Results(folder)
    out = out or os.path.join(folder, "figures")
    os.makedirs(out, exist_ok=True)
    if only in (None, "fig1"):
        grains_wind(res, snapshot, window, zmax).report(out)
    if only in (None, "figS1"):
        spacetime(res, change, lowpass).report(out)


def run_ripple(folders, out=None, rebin=1):
    """Figs. 4 and 3b of each folder (in out with one folder, else in each folder/figures), and with
    several folders fig4_winds.png in out (default the first folder's figures)."""
    if rebin < 1:
        raise NoData(f"--rebin {rebin}: must be at least 1")
    splits = []
    for d in folders:
        fig_dir = os.path.join(d, "figures") if (out is None or len(folders) > 1) else out
        os.makedirs(fig_dir, exist_ok=True)
        r = load_split(d)
        splits.append(r)
        ripple(d, rebin).report(fig_dir)
    if len(splits) > 1:
        fig_dir = out or os.path.join(folders[0], "figures")
        ripple_winds(splits, rebin).report(fig_dir)


def run_dispersion(folders, out=None):
    """Fig. 3a and 3b (against k) of dispersion folders, in out (default the first folder)."""
    out = out or folders[0]
    os.makedirs(out, exist_ok=True)
    dispersion(*folders).report(out)


def run_wind_scaling(folders, out=None):
    """Figs. 2 and S7 of one dispersion folder a wind, in out (default the first folder's figures)."""
    figs = wind_scaling(*folders)
    figs.report(out or os.path.join(folders[0], "figures"))


# The command line ---------------------------------------------------------------------------

COMMANDS = {
    # name: (what, paper figures)
    "transport": "a run folder: Figs. S3a, S4, S5a; a sweep or threshold folder: Figs. S2, 2b, S3b,c",
    "wind-profiles": "q_s(t), the mean wind, the stresses and the volume fraction of a run",
    "emergence": "Fig. 1 (grains over the wind) and Fig. S1 (the bed in space and time) of a run",
    "ripple": "Figs. 4 and 3b (the split) of runs on a rippled bed",
    "dispersion": "Fig. 3 (sigma(k) and its split by population) of dispersion folders",
    "wind-scaling": "Figs. 2 and S7 of one dispersion folder a wind",
}
# The paper's figure names: the command that makes each (and, for Figs. 1 and S1, only that figure).
ALIASES = {
    "fig1": ("emergence", "fig1"), "figS1": ("emergence", "figS1"),
    "fig2": ("wind-scaling", None), "figS7": ("wind-scaling", None),
    "fig3": ("dispersion", None), "fig4": ("ripple", None),
    "fig2b": ("transport", "sweep"), "figS2": ("transport", "sweep"), "figS3": ("transport", None),
    "figS4": ("transport", "run"), "figS5": ("transport", "run"),
}


def parser():
    ap = argparse.ArgumentParser(
        prog="python3 -m ripples.plots",
        description="Figures of ripples output, as PNG files, and the numbers they draw. Lengths in d, "
                    "times in sqrt(d/g), velocities in sqrt(g d).",
        epilog="paper figures: " + ", ".join(f"{a} = {c}" for a, (c, _) in ALIASES.items()))
    sub = ap.add_subparsers(dest="name", required=True, metavar="NAME")

    def command(name, help_):
        return sub.add_parser(name, help=help_, description=help_)

    def transport_args(p):
        p.add_argument("dir", help="a run folder, or a sweep or threshold folder")
        p.add_argument("--threshold", help="threshold.toml for a sweep (default: DIR/threshold.toml)")
        p.add_argument("-o", "--out", help="figure folder (default DIR/figures)")

    def emergence_args(p):
        p.add_argument("dir", help="a run folder with snapshots")
        p.add_argument("-o", "--out", help="figure folder (default DIR/figures)")
        p.add_argument("--snapshot", type=int, help="Fig. 1's snapshot (default the last)")
        p.add_argument("--window", type=float, nargs=2, metavar=("X0", "X1"), help="Fig. 1's stretch of x [d]")
        p.add_argument("--zmax", type=float, default=60.0, help="top of Fig. 1 [d] (default 60)")
        p.add_argument("--change", action="store_true", help="Fig. S1 (a) colours Z(x, t) - Z(x, 0)")
        p.add_argument("--lowpass", type=float, default=0.0, metavar="LAMBDA",
                       help="Fig. S1 (a) without the modes shorter than LAMBDA [d]")

    def folders_args(p, what, default):
        p.add_argument("dirs", nargs="+", metavar="DIR", help=what)
        p.add_argument("-o", "--out", help=f"figure folder (default {default})")

    def ripple_args(p):
        folders_args(p, "run folders with the split", "each DIR/figures")
        p.add_argument("--rebin", type=int, default=1, help="merge this many adjacent x bins after folding")

    adders = {"transport": transport_args, "emergence": emergence_args, "ripple": ripple_args,
              "dispersion": lambda p: folders_args(p, "dispersion folders, one a wind", "the first DIR"),
              "wind-scaling": lambda p: folders_args(p, "dispersion folders, one a wind", "the first DIR/figures")}
    for name, help_ in COMMANDS.items():
        p = command(name, help_)
        if name == "wind-profiles":
            p.add_argument("dir", help="a run folder, or its run.h5")
            p.add_argument("-o", "--out", help="a .png file, or a folder (default: RUN_profiles.png beside run.h5)")
        else:
            adders[name](p)
        p.set_defaults(command=name, variant=None)
    for alias, (name, variant) in ALIASES.items():
        p = command(alias, f"{COMMANDS[name]} ({name})")
        adders[name](p)
        p.set_defaults(command=name, variant=variant)
    return ap


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    names = {n.lower(): n for n in list(COMMANDS) + list(ALIASES)}
    if argv and argv[0].lower() in names:  # figs1 = figS1
        argv[0] = names[argv[0].lower()]
    a = parser().parse_args(argv)
    with sys_exit_on_no_data():
        if a.command == "transport":
            run_transport(a.dir, a.out, a.threshold, a.variant)
        elif a.command == "wind-profiles":
            run_wind_profiles(a.dir, a.out)
        elif a.command == "emergence":
            run_emergence(a.dir, a.out, a.snapshot, a.window, a.zmax, a.change, a.lowpass, a.variant)
        elif a.command == "ripple":
            run_ripple(a.dirs, a.out, a.rebin)
        elif a.command == "dispersion":
            run_dispersion(a.dirs, a.out)
        elif a.command == "wind-scaling":
            run_wind_scaling(a.dirs, a.out)
    return 0
