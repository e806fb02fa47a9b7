#!/usr/bin/env python3
"""The microscopic parameters' effect on transport: for each sweep of validation/microscopic/ found
in OUT, per wind the mean over its beds of q_s, the erosion rate phi_b and the reptation share, with
the error of the mean from the scatter between the beds (the runs' own block errors are not used:
one run's blocks understate the scatter between realisations), and u_th from the fit
q_s = A (u_* - u_th)^2 over the three winds (ripples.analysis.fit_threshold). Unfinished runs are
left out and counted.

    PYTHONPATH=build/python /usr/bin/python3 validation/microscopic/compare.py runs/microscopic"""
import math
import os
import sys

import numpy as np

import ripples

SETS = ["reference", "restitution_mode", "e_0.5", "e_0.7", "e_0.9", "mu_0.3", "mu_0.8", "kn_0.2", "kn_10"]


def mean_error(values):
    v = np.asarray(values, dtype=float)
    if v.size < 2:
        return (float(v.mean()) if v.size else math.nan), math.inf
    return float(v.mean()), float(v.std(ddof=1) / math.sqrt(v.size))


def main(out):
    print(f"{'set':17s} {'u*/u_th':>7s} {'beds':>4s} {'q_s':>16s} {'phi_b':>18s} {'reptation share':>16s}")
    for name in SETS:
        folder = os.path.join(out, name)
        if not os.path.isdir(folder):
            continue
        study = ripples.open_study(folder)
        by_wind = {}
        for run in study.finished:
            res = ripples.open(run)
            ratio = res.config["wind"]["u_star_over_threshold"]
            s = res.summary
            by_wind.setdefault(ratio, []).append((s["q_s"][0], s["erosion_rate"][0], s["reptation_share"][0],
                                                  res.config["wind"]["u_star"] or ratio * res.config["wind"]["u_threshold"]))
        u, q, qe = [], [], []
        for ratio in sorted(by_wind):
            rows = by_wind[ratio]
            qm = mean_error([r[0] for r in rows])
            pm = mean_error([r[1] for r in rows])
            rm = mean_error([r[2] for r in rows])
            print(f"{name:17s} {ratio:7.1f} {len(rows):4d} {qm[0]:8.4f} +- {qm[1]:.4f} {pm[0]:9.5f} +- {pm[1]:.5f} "
                  f"{rm[0]:7.3f} +- {rm[1]:.3f}")
            if len(rows) >= 2:
                u.append(ratio * 1.31)
                q.append(qm[0])
                qe.append(qm[1])
        if len(u) >= 2:
            try:
                fit = ripples.analysis.fit_threshold(np.array(u), np.array(q), np.array(qe))
                print(f"{name:17s} u_th = {fit['u_threshold'][0]:.3f} +- {fit['u_threshold'][1]:.3f} sqrt(g d), "
                      f"A = {fit['prefactor'][0]:.4f} +- {fit['prefactor'][1]:.4f} (chi2 {fit['chi2']:.2f}, "
                      f"{fit['dof']} dof)")
            except ValueError as e:
                print(f"{name:17s} no u_th: {e}")
        unfinished = len(study.runs) - len(study.finished)
        if unfinished:
            print(f"{name:17s} ({unfinished} runs not finished)")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
