#!/usr/bin/python3
"""Ripple figures of the paper (Duran, Claudin & Andreotti 2014, Figs. 3b and 4) from one ripples
run on a rippled bed (docs/ripples.md). Run with Debian's python3 (numpy, matplotlib, h5py).

  plot_ripple.py DIR [DIR ...] [-o FIGDIR] [--rebin K]

DIR/run.h5 must hold /diagnostics/summary/{split, split_levels, ripple_frame} (a run with the
wind, the diagnostics and at least 3 blocks from output.average_start). Writes into FIGDIR
(default DIR/figures):
  fig4_flux_modulation.png   at the bed level, in the frame of the followed mode (crest at xi = 0):
                             (a) the landing (deposition) and take-off (erosion) rates of reptation
                             and saltation through the horizontal line, each over its mean along x;
                             (b) the horizontal flux of each population's hops, over its mean, and
                             the flux below the level; both with the normalised bed profile Z/A
  fig3b_growth_split.png     (a) the growth rate split at the bed level, with errors, beside the
                             rate of the bed below the level and the growth rate of the profile;
                             (b) the split at every hop level
and prints the numbers it draws. Given several DIRs (the same mode at several winds, as in the paper),
each gets its own two figures in DIR/figures, and FIGDIR (default the first DIR's figures) also gets
  fig4_winds.png             the paper's Fig. 4: (a) the landing rates of reptation and saltation at
                             the bed level over their means, one marker per wind; (b) the normalised
                             bed profiles Z/A with their sinusoidal fits (the first harmonic)

The figures are ripples.plots' (python/ripples/plots/): `python3 -m ripples.plots ripple ...` makes
the same.
"""
import argparse

import ripples_figures  # noqa: F401 (makes ripples importable: python/ripples)
from ripples.plots.cli import run_ripple, sys_exit_on_no_data


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dirs", nargs="+")
    ap.add_argument("-o", "--out")
    ap.add_argument("--rebin", type=int, default=1, help="merge this many adjacent x bins after folding")
    a = ap.parse_args()
    with sys_exit_on_no_data():
        run_ripple(a.dirs, a.out, a.rebin)


if __name__ == "__main__":
    main()
