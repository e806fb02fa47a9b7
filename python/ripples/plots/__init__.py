"""Figures of ripples output, made with matplotlib without pyplot: every function takes a run (a
`ripples.Results` or the path of a run folder) or one or more sweep/dispersion folders, and returns
a `Figures`, a dict {file name: matplotlib Figure} with `.numbers` (what they show) and `.text`
(what the command line prints); `figs.save(folder)` writes the PNG files.

    transport(run)                     Figs. S3a, S4, S5a: profiles near the bed, hop lengths, flux share
    transport_sweep(folder, threshold=None)  Figs. S2, 2b, S3b,c of a sweep or threshold folder
    wind_profiles(run)                 q_s(t), the mean wind, the stresses, the volume fraction
    grains_wind(run, snapshot=None, window=None, zmax=60)   Fig. 1
    spacetime(run, change=False, lowpass=0)                  Fig. S1
    emergence(run, ...)                Figs. 1 and S1
    ripple(run, rebin=1)               Figs. 4 and 3b (the growth-rate split) of a rippled bed
    ripple_winds(runs, rebin=1)        Fig. 4 over several winds
    dispersion(*folders)               Fig. 3 of `ripples dispersion` folders
    wind_scaling(*folders)             Figs. 2 and S7, one dispersion folder a wind

Command line: python3 -m ripples.plots NAME DIR [-o OUT] (python3 -m ripples.plots -h).
"""
import importlib

# The figure functions, by module: imported when first used, so that `ripples.plots.fits` alone (numpy
# only) does not load matplotlib.
_MODULES = {"transport": "_transport", "transport_sweep": "_transport", "write_fits": "_transport",
            "wind_profiles": "_wind", "grains_wind": "_emergence", "spacetime": "_emergence",
            "emergence": "_emergence", "ripple": "_ripple", "ripple_winds": "_ripple",
            "dispersion": "_dispersion", "wind_scaling": "_scaling", "Figures": "figures", "NoData": "figures"}
__all__ = list(_MODULES)


def __getattr__(name):
    if name in _MODULES:
        return getattr(importlib.import_module(f".{_MODULES[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(list(globals()) + __all__)
