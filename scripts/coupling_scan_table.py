#!/usr/bin/env python3
"""The table of docs/coupling_convergence.md from a sweep of tests/data/validate/coupling_scan.toml.

    python3 scripts/coupling_scan_table.py SWEEP_DIR [--window T0]

Reads every finished run (SWEEP_DIR/<run>/summary.toml and case.toml; a sweep still running is
fine, its unfinished runs are skipped), groups the runs by (n_f, T_avg) and prints, per point:
the number of realisations (seeds), the ensemble mean of q_s, the scatter between realisations
(sample standard deviation), the error of the mean (scatter / sqrt(N)) and the mean of the runs'
own block errors. Then the halving comparisons (difference of two ensemble means against the
combined error of the two means, sqrt(e1^2 + e2^2)), the same difference paired by seed (the runs
of one seed start from the same poured bed), and a weighted straight-line fit of q_s against
T_avg at n_f = 10, extrapolated to T_avg -> 0.

q_s of a run is its steady-state value in summary.toml (MSER truncation, docs/transport.md).
With --window T0, q_s is instead the plain mean of /diagnostics/q_series/q_s from t >= T0 (read
with h5dump, no Python packages needed): a check that the MSER truncation does not bias points
whose transient differs. Standard library only.
"""
import argparse
import array
import math
import os
import subprocess
import sys
import tempfile
import tomllib

HEIGHTS = (0.5, 2, 5, 10, 50)  # d above the initial bed surface


def series_mean(run_h5, t0):
    """Mean of q_s(t) for t >= t0 from run.h5, via h5dump's binary output."""
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in ("time", "q_s"):
            path = os.path.join(tmp, name)
            subprocess.run(["h5dump", "-d", f"/diagnostics/q_series/{name}", "-b", "LE", "-o", path, run_h5],
                           check=True, stdout=subprocess.DEVNULL)
            a = array.array("d")
            with open(path, "rb") as f:
                a.frombytes(f.read())
            out[name] = a
    vals = [q for t, q in zip(out["time"], out["q_s"]) if t >= t0]
    return sum(vals) / len(vals)


def read_doubles(run_h5, dataset):
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "d")
        subprocess.run(["h5dump", "-d", dataset, "-b", "LE", "-o", path, run_h5], check=True, stdout=subprocess.DEVNULL)
        a = array.array("d")
        with open(path, "rb") as f:
            a.frombytes(f.read())
    return a


def wind_speeds(run_h5, t0, heights, column_depth):
    """Mean wind speed u over the profile samples with t >= t0, at the given heights above the
    initial bed surface (the column starts column_depth below it)."""
    z = read_doubles(run_h5, "/profiles/z")
    t = read_doubles(run_h5, "/profiles/time")
    u = read_doubles(run_h5, "/profiles/u")
    nz = len(z)
    rows = [i for i, ti in enumerate(t) if ti >= t0]
    out = []
    for h in heights:
        target = z[0] + column_depth + h
        k = min(range(nz), key=lambda j: abs(z[j] - target))
        out.append(sum(u[i * nz + k] for i in rows) / len(rows))
    return out


def stats(v):
    n = len(v)
    m = sum(v) / n
    sd = math.sqrt(sum((x - m) ** 2 for x in v) / (n - 1)) if n > 1 else float("nan")
    return n, m, sd, sd / math.sqrt(n) if n > 1 else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sweep_dir")
    ap.add_argument("--window", type=float, default=None, help="q_s = mean of q_s(t) for t >= this")
    ap.add_argument("--markdown", action="store_true", help="print the point table as Markdown")
    ap.add_argument("--profile", action="store_true",
                    help="also the wind speed u at 0.5, 2, 5, 10, 50 d above the bed (profile samples from t >= 20)")
    args = ap.parse_args()

    runs = {}  # (n_f, T_avg) -> {seed: (q, block error, steady, steady_start)}
    profiles = {}  # (n_f, T_avg) -> {seed: u at HEIGHTS}
    for name in sorted(os.listdir(args.sweep_dir)):
        d = os.path.join(args.sweep_dir, name)
        if not os.path.isfile(os.path.join(d, "summary.toml")):
            continue
        with open(os.path.join(d, "case.toml"), "rb") as f:
            case = tomllib.load(f)
        with open(os.path.join(d, "summary.toml"), "rb") as f:
            s = tomllib.load(f)
        key = (case["wind"]["solve_every"], case["wind"]["averaging_time"])
        q, e = s["q_s"]
        if args.window is not None:
            q = series_mean(os.path.join(d, "run.h5"), args.window)
        runs.setdefault(key, {})[case["bed"]["seed"]] = (q, e, s["steady"], s["steady_start"])
        if args.profile:
            profiles.setdefault(key, {})[case["bed"]["seed"]] = wind_speeds(
                os.path.join(d, "run.h5"), 20, HEIGHTS, case["wind"]["column_depth"])

    if not runs:
        sys.exit(f"no finished run in {args.sweep_dir}")
    est = "mean of q_s(t), t >= %g" % args.window if args.window is not None else "MSER steady state"
    print(f"q_s per run: {est}")
    points = {}
    if args.markdown:
        print("| n_f | T_avg | seeds | mean q_s | scatter (sd) | error of the mean | mean block error | steady start (mean) |")
        print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    else:
        print(f"{'n_f':>4} {'T_avg':>6} {'N':>3} {'mean':>7} {'sd':>6} {'sem':>6} {'blk':>6} {'t_st':>5} {'unsteady':>8}  runs")
    for key in sorted(runs, key=lambda k: (k[0] != 10, k[1], k[0])):
        r = runs[key]
        qs = [r[s][0] for s in sorted(r)]
        n, m, sd, sem = stats(qs)
        blk = sum(r[s][1] for s in r) / n
        tst = sum(r[s][3] for s in r) / n
        unsteady = sum(1 for s in r if not r[s][2])
        points[key] = (n, m, sd, sem, r)
        if args.markdown:
            print(f"| {key[0]} | {key[1]:g} | {n} | {m:.3f} | {sd:.3f} | {sem:.3f} | {blk:.3f} | {tst:.0f} |")
        else:
            print(f"{key[0]:>4} {key[1]:>6g} {n:>3} {m:7.3f} {sd:6.3f} {sem:6.3f} {blk:6.3f} {tst:5.1f} {unsteady:>8}  "
                  + " ".join(f"{s}:{r[s][0]:.2f}" for s in sorted(r)))

    print("\nhalving comparisons: a -> b, difference b - a, combined error of the two means, in sigma;"
          " paired by seed: mean difference and its error")
    pairs = [((20, 8), (10, 4)), ((10, 4), (5, 2)), ((5, 2), (2, 1)), ((10, 8), (10, 4)), ((10, 4), (10, 2)),
             ((10, 2), (10, 1)), ((10, 1), (10, 0.5)), ((10, 0.5), (10, 0.25)), ((20, 4), (10, 4)),
             ((10, 4), (5, 4)), ((5, 4), (2, 4))]
    for a, b in pairs:
        if a not in points or b not in points:
            continue
        na, ma, _, ea, ra = points[a]
        nb, mb, _, eb, rb = points[b]
        diff, err = mb - ma, math.hypot(ea, eb)
        common = sorted(set(ra) & set(rb))
        paired = ""
        if len(common) > 1:
            _, pm, _, pe = stats([rb[s][0] - ra[s][0] for s in common])
            paired = f"  paired ({len(common)}): {pm:+.3f} +- {pe:.3f} ({pm / pe:+.1f} sigma)"
        print(f"  ({a[0]}, {a[1]:g}) -> ({b[0]}, {b[1]:g}): {diff:+.3f} +- {err:.3f} ({diff / err:+.1f} sigma,"
              f" {100 * diff / ma:+.1f} %){paired}")

    if profiles:
        print("\nwind speed u [sqrt(g d)] at " + ", ".join(f"{h:g}" for h in HEIGHTS)
              + " d above the bed: ensemble mean +- error of the mean (scatter / sqrt(N))")
        for key in sorted(profiles, key=lambda k: (k[0] != 10, k[1], k[0])):
            r = profiles[key]
            cols = [stats([r[s][j] for s in r]) for j in range(len(HEIGHTS))]
            print(f"  ({key[0]}, {key[1]:g}): " + "  ".join(f"{c[1]:.3f} +- {c[3]:.3f}" for c in cols))
        for a, b in pairs:
            if a in profiles and b in profiles:
                ca = [stats([profiles[a][s][j] for s in profiles[a]]) for j in range(len(HEIGHTS))]
                cb = [stats([profiles[b][s][j] for s in profiles[b]]) for j in range(len(HEIGHTS))]
                print(f"  ({a[0]}, {a[1]:g}) -> ({b[0]}, {b[1]:g}): " + "  ".join(
                    f"{y[1] - x[1]:+.3f} ({(y[1] - x[1]) / math.hypot(x[3], y[3]):+.1f} sigma)" for x, y in zip(ca, cb)))

    line = sorted((k[1], points[k][1], points[k][3]) for k in points if k[0] == 10 and points[k][0] > 1)
    for tmax in (4, 8):
        pts = [p for p in line if p[0] <= tmax]
        if len(pts) < 3:
            continue
        w = [1 / p[2] ** 2 for p in pts]
        sw = sum(w)
        sx = sum(wi * p[0] for wi, p in zip(w, pts))
        sy = sum(wi * p[1] for wi, p in zip(w, pts))
        sxx = sum(wi * p[0] ** 2 for wi, p in zip(w, pts))
        sxy = sum(wi * p[0] * p[1] for wi, p in zip(w, pts))
        det = sw * sxx - sx * sx
        a0, a1 = (sxx * sy - sx * sxy) / det, (sw * sxy - sx * sy) / det
        e0, e1 = math.sqrt(sxx / det), math.sqrt(sw / det)
        chi2 = sum(wi * (p[1] - a0 - a1 * p[0]) ** 2 for wi, p in zip(w, pts))
        print(f"\nfit q_s = a + b T_avg at n_f = 10, T_avg <= {tmax:g} ({len(pts)} points): a = {a0:.3f} +- {e0:.3f},"
              f" b = {a1:+.3f} +- {e1:.3f} per sqrt(d/g), chi2 = {chi2:.1f} for {len(pts) - 2} dof")


if __name__ == "__main__":
    main()
