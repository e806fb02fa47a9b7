#!/usr/bin/python3
"""Fig. 1 and Fig. S1 of the paper (Duran, Claudin & Andreotti 2014) from one ripples run with the
wind (docs/ripples.md). Run with Debian's python3 (numpy, matplotlib, h5py).

  plot_emergence.py DIR [-o FIGDIR] [--snapshot N] [--window X0 X1] [--zmax Z] [--change] [--lowpass L]

Writes into FIGDIR (default DIR/figures):
  fig1_grains_wind.png   the grains of snapshot N (default: the last) in the window [X0, X1] of x
                         (default: the whole box, or its first 400 d if it is longer), over a
                         background coloured by the wind speed u(z - Z(x)) of the nearest profile
                         (the fluid of docs/model.md "Fluid" is a column in the bed-following coordinate), and
                         the wind profile u(z) beside it
  figS1_spacetime.png    (a) the space-time diagram of the bed elevation Z(x, t) - <Z>(t) (with
                         --change, of its variation Z(x, t) - Z(x, 0); with --lowpass L, without the
                         modes shorter than L d);
                         (b) the amplitude of the followed Fourier mode against t, log scale, with
                         the run's exponential fit (growth rate) where it has one, and that of the
                         mode that emerged (the largest power of Z - Z(0) over the last tenth, as
                         `ripples dispersion --flat-bed`); (c) the dominant wavelength against t
and prints what it draws.

The figures are ripples.plots' (python/ripples/plots/): `python3 -m ripples.plots emergence ...` makes
the same.
"""
import argparse

import ripples_figures  # noqa: F401 (makes ripples importable: python/ripples)
from ripples.plots.cli import run_emergence, sys_exit_on_no_data


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dir")
    p.add_argument("-o", "--out")
    p.add_argument("--snapshot", type=int)
    p.add_argument("--window", type=float, nargs=2, metavar=("X0", "X1"))
    p.add_argument("--zmax", type=float, default=60.0, help="top of Fig. 1 [d] (default 60)")
    p.add_argument("--change", action="store_true",
                   help="Fig. S1 (a) colours Z(x, t) - Z(x, 0), the variation of the bed, not Z - <Z>")
    p.add_argument("--lowpass", type=float, default=0.0, metavar="LAMBDA",
                   help="Fig. S1 (a) without the modes shorter than LAMBDA [d] (the grain-scale roughness)")
    args = p.parse_args()
    with sys_exit_on_no_data():
        run_emergence(args.dir, args.out, args.snapshot, args.window, args.zmax, args.change, args.lowpass)


if __name__ == "__main__":
    main()
