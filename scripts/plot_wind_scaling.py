#!/usr/bin/python3
"""The ripples' scaling with the wind (Duran, Claudin & Andreotti 2014, Figs. 2 and S7) from one
`ripples dispersion` folder per wind (docs/ripples.md). Run with Debian's python3.

  plot_wind_scaling.py DIR [DIR ...] [-o FIGDIR]

For each DIR (dispersion.toml and its runs) it takes:
  lambda*  the most unstable wavelength of the fit sigma = a phi_b k - b q_s k^2 (lambda_max, with
           the error scaled by sqrt(chi2/dof): dispersion.toml's lambda_max_scaled_error), when the
           fit has a maximum; and the measured mode of largest sigma (the discrete maximum, with half
           the distance in wavelength to its neighbours as its range)
           and of the other form, sigma = A k^2 - B k^4 (dispersion.toml's [k2_k4])
  c        the phase speed of the measured mode of largest sigma (dispersion.toml's speed)
  q_s/phi_b  the transport length, from q_s and erosion_rate with their errors
Writes into FIGDIR (default DIR/figures of the first DIR):
  fig2_wind_scaling.png  (a) lambda against u*/u_th with q_s/phi_b on a second axis (lines: the fits
                         of the measured mode of largest sigma, dashed, and of lambda*, dotted), (b) c and phi_b
  figS7_c_lambda.png     (a) c lambda against q_s, of every mode of every folder (c with its error all
                         told, the roughness floor in it, so that the speeds at the floor weigh little),
                         (b) c lambda / q_s of each against its wavelength
and prints a table and the weighted linear fits (slope, intercept, the wind where the line crosses
zero, chi2) of lambda, c and q_s/phi_b against u*/u_th, of lambda* = K q_s/phi_b through 0, and of
c lambda = kappa q_s through 0 (per wind and over all).
A fit of n points has n - 2 degrees of freedom (n - 1 through 0): with three winds, one.

The figures are ripples.plots' (python/ripples/plots/): `python3 -m ripples.plots wind-scaling ...` makes
the same.
"""
import argparse

import ripples_figures  # noqa: F401 (makes ripples importable: python/ripples)
from ripples.plots.cli import run_wind_scaling, sys_exit_on_no_data


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dirs", nargs="+")
    ap.add_argument("-o", "--out")
    a = ap.parse_args()
    with sys_exit_on_no_data():
        run_wind_scaling(a.dirs, a.out)


if __name__ == "__main__":
    main()
