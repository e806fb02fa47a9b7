#!/usr/bin/python3
"""Quick look at a wind run: q_s(t), the mean wind, the stresses and the volume fraction.

    /usr/bin/python3 scripts/plot_wind_profiles.py out/run.h5 [out.png]

Heights are those of the wind's column, z - Z(x): the bed-following coordinate, in which Z(x) is
the bed's deviation from its mean elevation, so that the bed surface stays near its initial
height (the dotted line) and the column starts wind.column_depth below it.

The figures are ripples.plots' (python/ripples/plots/): `python3 -m ripples.plots wind-profiles ...` makes
the same.
"""
import sys

import ripples_figures  # noqa: F401 (makes ripples importable: python/ripples)
from ripples.plots.cli import run_wind_profiles, sys_exit_on_no_data

if len(sys.argv) < 2 or sys.argv[1] in ("-h", "--help"):
    sys.exit(__doc__.strip())
path = sys.argv[1]
with sys_exit_on_no_data():
    run_wind_profiles(path, sys.argv[2] if len(sys.argv) > 2 else path.replace(".h5", "_profiles.png"))
