#!/usr/bin/python3
"""The dispersion relation of the ripple instability (Duran, Claudin & Andreotti 2014, Fig. 3) from
one or more `ripples dispersion` folders, one per wind (docs/ripples.md). Run with Debian's python3.

  plot_dispersion.py DIR [DIR ...] [-o FIGDIR]

Each DIR holds dispersion.toml (written by `ripples dispersion`) and the sine-bed runs of the sweep
(and the runs of the folders it names in [with], from `ripples dispersion --with`).
Writes into FIGDIR (default the first DIR):
  fig3a_dispersion.png   sigma(k) of every mode with its fits' own error (with --seeds, each bed's too)
                         and, as a wide pale bar, its error all told, with the floor the beds'
                         roughness sets on it (roughness_floor in bed_analysis.hpp), the fit
                         sigma = a phi_b k - b q_s k^2,
                         the most unstable k* (when the fit has a maximum), the other form
                         sigma = A k^2 - B k^4 (dispersion.toml's [k2_k4], dotted, with both chi2)
                         and, when the folder was
                         made with --flat-bed, the k of the pattern that emerged from a flat bed
  fig3b_contributions.png  the growth rate split into the grains in reptation and in saltation
                         (erosion minus deposition of each population at the bed level, projected on
                         the mode: /diagnostics/summary/split of each run), against k
and prints the numbers it draws.

The figures are ripples.plots' (python/ripples/plots/): `python3 -m ripples.plots dispersion ...` makes
the same.
"""
import argparse

import ripples_figures  # noqa: F401 (makes ripples importable: python/ripples)
from ripples.plots.cli import run_dispersion, sys_exit_on_no_data


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dirs", nargs="+")
    ap.add_argument("-o", "--out")
    a = ap.parse_args()
    with sys_exit_on_no_data():
        run_dispersion(a.dirs, a.out)


if __name__ == "__main__":
    main()
