#!/usr/bin/python3
"""Transport figures of the paper (Duran, Claudin & Andreotti 2014, SI Figs. S2-S5 and Fig. 2b)
from ripples output (docs/transport.md). Run with Debian's python3 (numpy, scipy, matplotlib, h5py).

  plot_transport.py run DIR [-o FIGDIR]            one run: Fig. S3a, S4, S5a
  plot_transport.py sweep DIR [--threshold FILE] [-o FIGDIR]
                                                   a sweep or a threshold folder: Fig. S2, 2b, S3b, S3c

Units are the grain's: d, sqrt(d/g), so u in sqrt(g d) and fluxes in d sqrt(g d). Every fit it
makes is printed and written beside the figures as fits.toml.

The figures are ripples.plots' (python/ripples/plots/): `python3 -m ripples.plots transport ...` makes
the same.
"""
import argparse
import os

import ripples_figures  # noqa: F401 (makes ripples importable: python/ripples)
from ripples.plots.cli import run_transport, sys_exit_on_no_data


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="what", required=True)
    a = sub.add_parser("run", help="figures of one run folder")
    a.add_argument("dir")
    a.add_argument("-o", "--output", default=None)
    b = sub.add_parser("sweep", help="figures of a sweep or threshold folder")
    b.add_argument("dir")
    b.add_argument("--threshold", default=None, help="threshold.toml (default: DIR/threshold.toml)")
    b.add_argument("-o", "--output", default=None)
    args = ap.parse_args()
    out = args.output or os.path.join(args.dir, "figures")
    with sys_exit_on_no_data():
        run_transport(args.dir, out, getattr(args, "threshold", None), mode=args.what)


if __name__ == "__main__":
    main()
